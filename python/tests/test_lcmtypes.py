"""reconf.lcmtypes: the message types lcm-gen made at build time, importable
and usable for encode and decode without the lcm module."""
import sys

import numpy as np

import reconf
from reconf import lcmtypes


def test_a_health_estimate_of_a_sample_encodes_and_decodes():
    sc = reconf.Scenario()
    p = sc.sample(5, 1)
    msg = lcmtypes.health_estimate_t()
    msg.mission_id, msg.step, msg.sequence = "m1", 3, 7
    msg.system_fingerprint = sc.fingerprint - (1 << 64) if sc.fingerprint >= 1 << 63 \
        else sc.fingerprint
    msg.state_dim, msg.param_dim, msg.particle_count = 4, 6, 5
    msg.states = p.states.tolist()
    msg.params = p.params.tolist()
    msg.weight_count, msg.weights = 0, []
    back = lcmtypes.health_estimate_t.decode(msg.encode())
    np.testing.assert_array_equal(np.array(back.states), p.states)
    np.testing.assert_array_equal(np.array(back.params), p.params)
    assert back.system_fingerprint % (1 << 64) == sc.fingerprint
    assert "lcm" not in sys.modules


def test_every_type_is_there_with_its_fingerprint():
    for name in ("advice_t", "decision_t", "health_estimate_t", "mission_t", "status_t"):
        cls = getattr(lcmtypes, name)
        raw = cls().encode()
        assert raw[:8] == cls._get_packed_fingerprint()
        assert isinstance(cls.decode(raw), cls)
