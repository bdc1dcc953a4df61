"""reconf.progpy_kind: a ProgPy model object as a kind. One step of the
kind is the model's own next_state, `substeps` times at dt, with the inputs
of the unit's share; and the planner plans with it."""
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import reconf

progpy = pytest.importorskip("progpy")
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples" / "progpy"))
import pump_python_kind as example  # noqa: E402

warnings.simplefilter("ignore")


def test_a_step_is_the_models_next_state_at_the_units_share():
    sc = reconf.Scenario(example.SYSTEM.format(kind="pump_progpy"), kinds=[example.pump])
    root = sc.sample(8, 3)
    step = 2
    out = sc.propagate(root, sc.standard, step)
    demand = sc.motor_power_kw[step]
    model, tracked = example.model, [s.label for s in example.pump.states]
    keys = {k.name: k.default for k in example.pump.keys}
    for unit in range(3):
        rows = [sc.state_labels.index(f"P{unit + 1} {s}") for s in tracked]
        wa = sc.param_labels.index(f"P{unit + 1} wA")
        x = {s: root.states[rows][i].copy() for i, s in enumerate(tracked)}
        x.update({"QLeak": np.full(8, model.initialize(example.inputs(
            np.zeros(1), np.zeros(1), True, keys))["QLeak"]), "wRadial": np.zeros(8),
            "wThrust": np.zeros(8), "wA": root.params[wa]})
        state = model.StateContainer(x)
        u = example.inputs(np.full(8, demand / 3), np.full(8, 1 / 3), True, keys)
        for _ in range(10):
            state = model.apply_limits(model.next_state(state, u, 1.0))
        want = np.array([np.ravel(state[s]) for s in tracked])
        np.testing.assert_allclose(out.states[rows], want, rtol=1e-12, atol=0)
    assert not np.array_equal(out.states, root.states)


def test_the_planner_plans_with_the_progpy_object():
    sc = reconf.Scenario(example.SYSTEM.format(kind="pump_progpy"), kinds=[example.pump])
    # A ProgPy object per call is slow: on a busy machine the default 1 s deadline
    # can pass before the first plan exists; the 8 iterations bound it instead.
    plan = reconf.plan(sc, sc.sample(10, 1), rng=1, iterations=8, deadline_ms=0)
    assert plan.chosen >= 0 and len(plan.configurations) == sc.steps
    assert sc.groups == (("pumps", "pump_progpy", ("P1", "P2", "P3")),)
