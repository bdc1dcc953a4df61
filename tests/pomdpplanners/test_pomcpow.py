"""tools/reconf_pomcpow.py (docs/benchmark.md, "POMCPOW"): pomdpplanners'
POMCPOW on reconf's models. Its environment's transition, reward and
reading likelihood are reconf's; a configuration a step does not allow is
applied as the step's fallback; rollouts go to the mission's end; the
policy decides an allowed configuration, the same one for the same seed;
tools/benchmark runs it. Run by tools/test in build/pomdpvenv
(tools/pyvenv --pomdpplanners): build/pomdpvenv/bin/python -m pytest -q tests/pomdpplanners
"""

import math
import pathlib
import subprocess
import sys

import numpy as np

import reconf

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
import reconf_pomcpow  # noqa: E402

# four steps of the reference: the last one hard enough to lose vehicles
SHORT = reconf.Scenario("[mission]\nspeeds_mps = 5.5, 5.9, 6.0, 6.1\n")
RESTRICTED = reconf.load(str(ROOT / "scenarios" / "reference_restricted.ini"))


def one(sc, seed):
    return sc.sample(1, seed, particle_set="random")


def test_the_environment_is_reconfs_models():
    env = reconf_pomcpow.VehicleEnvironment(SHORT, reconf.Rng(3))
    s0 = reconf_pomcpow.State(0, one(SHORT, 5))
    for c in range(len(SHORT.configurations)):
        s1 = env.sample_next_state(s0, c)
        want = SHORT.propagate(s0.particles, c, 0)
        assert s1.t == 1
        np.testing.assert_array_equal(s1.particles.states, want.states)
        np.testing.assert_array_equal(s1.particles.params, s0.particles.params)
        assert env.reward(s0, c, s1) == (-1.0 if SHORT.short(want, c, 0)[0] else 0.0)
    reading = env.sample_observation(s1, 0)
    assert reading == reconf_pomcpow.reading_key(SHORT.read(s1.particles, reconf.Rng(3)))
    ll = env.observation_log_probability(s1, 0, [reading])
    assert ll.shape == (1,) and ll[0] == SHORT.reading_loglik(s1.particles, np.array(reading))[0]
    assert env.is_terminal(reconf_pomcpow.State(SHORT.steps, s0.particles))
    assert env.get_actions() == list(range(len(SHORT.configurations)))


def test_a_reading_key_is_hashable_and_equal_to_itself_where_a_unit_is_not_read():
    key = reconf_pomcpow.reading_key(np.array([1.5, math.nan]))
    assert key == (1.5, None) and key == reconf_pomcpow.reading_key(np.array([1.5, math.nan]))
    assert hash(key) == hash((1.5, None))


def test_a_configuration_the_step_does_not_allow_is_the_steps_fallback():
    env = reconf_pomcpow.VehicleEnvironment(RESTRICTED, reconf.Rng(1))
    t = next(t for t in range(RESTRICTED.steps)
             if len(RESTRICTED.allowed(t)) < len(RESTRICTED.configurations))
    banned = next(c for c in range(len(RESTRICTED.configurations))
                  if c not in set(int(a) for a in RESTRICTED.allowed(t)))
    assert env.applied(t, banned) == RESTRICTED.fallback(t)
    s = reconf_pomcpow.State(t, one(RESTRICTED, 2))
    np.testing.assert_array_equal(env.sample_next_state(s, banned).particles.states,
                                  env.sample_next_state(s, RESTRICTED.fallback(t)).particles.states)


class Counting:
    """A scenario whose propagate calls are counted."""

    def __init__(self, sc):
        self.sc, self.calls = sc, []

    def __getattr__(self, name):
        return getattr(self.sc, name)

    def propagate(self, particles, c, t):
        self.calls.append((t, c))
        return self.sc.propagate(particles, c, t)


def test_rollouts_go_to_the_missions_end_over_allowed_configurations():
    env = reconf_pomcpow.VehicleEnvironment(RESTRICTED, reconf.Rng(1))
    counting = Counting(RESTRICTED)
    env.sc = counting
    value = env.simulate_random_rollout(reconf_pomcpow.State(2, one(RESTRICTED, 4)), None, 10, 1.0, 0)
    assert [t for t, _ in counting.calls] == list(range(2, RESTRICTED.steps))
    assert all(c in set(int(a) for a in RESTRICTED.allowed(t)) for t, c in counting.calls)
    assert -(RESTRICTED.steps - 2) <= value <= 0.0 and value == int(value)


def test_pomcpow_decides_an_allowed_configuration_reproducibly():
    est = RESTRICTED.sample(30, 4)
    for t in (0, 5):
        a = reconf_pomcpow.PomcpowPolicy(RESTRICTED, 0.0, seed=7, sims=80)(est, t, -1)
        b = reconf_pomcpow.PomcpowPolicy(RESTRICTED, 0.0, seed=7, sims=80)(est, t, -1)
        assert a == b and a in [int(c) for c in RESTRICTED.allowed(t)]


def test_the_benchmark_runs_pomcpow(tmp_path):
    scen = tmp_path / "short.ini"
    scen.write_text(SHORT.dump())
    out = tmp_path / "rows.csv"
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "benchmark"), "--scenario", str(scen),
                           "--vehicles", "2", "--budget-ms", "20", "--particles", "30",
                           "--methods", "mctsup,pomcpow", "--csv", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = {line.split()[0]: line.split() for line in proc.stdout.splitlines()[2:]}
    assert list(rows) == ["mctsup", "pomcpow"]
    lo, hi = (float(x) for x in rows["pomcpow"][2].split("-"))
    assert lo <= float(rows["pomcpow"][1]) <= hi and 0.0 <= float(rows["pomcpow"][3]) <= 4.0
    assert len(out.read_text().splitlines()) == 1 + 2 * 2
