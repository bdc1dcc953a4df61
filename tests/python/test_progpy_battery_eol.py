"""The battery_eol kind against ProgPy's own BatteryElectroChemEOL
(docs/kind_battery_eol.md, "Agreement with ProgPy").

ProgPy integrates dqMax/dt = wq |i|, dRo/dt = wr |i|, dD/dt = wd |i| with
explicit Euler at its dt (simulate_to's default, 1 s); reconf steps the same
ODE in closed form over a mission step. At a current constant over the step
the ODE is linear in time, so Euler at any dt is the closed form up to
rounding: the trajectories must agree to 1e-9 relative, at ProgPy's default
dt and at a coarse one. A coefficient or the load-to-current mapping off by
1e-6 relative must be caught by the same comparison.

Run by tools/test: build/pyvenv/bin/python -m pytest -q tests/python
"""

import math

import pytest

from kind_trace import relative_error, run_kind

progpy_models = pytest.importorskip("progpy.models")

TOL = 1e-9
# A pack near the end of its life, so that the profile crosses
# qMaxThreshold: 5500 C at step 0, failed below 5320 C.
SETS = {"qmax_c": 5500.0, "ro_ohm": 0.13, "d_s": 7.1e6, "series": 96, "parallel": 20,
        "cell_voltage_v": 3.6, "step_hours": 0.5, "wd": 0.01}
PARAMS = {"q_fade": 0.0123, "wr": 1.7e-6}
# kW per step: varying, a zero, a step that crosses the threshold, then
# steps the failed pack does not carry.
LOADS = [15.0, 7.5, 0.0, 30.0, 22.0, 40.0, 40.0, 12.0, 0.0]
THRESHOLD = 5320.0
NEW_QMAX = 7600.0


def cell_current(load_kw, sets=SETS):
    """i = load 1000 / (V_cell series) / parallel (docs/kind_battery_eol.md)."""
    return load_kw * 1000.0 / (sets["cell_voltage_v"] * sets["series"]) / sets["parallel"]


def progpy_run(dt, wq=None, wr=None, wd=None, current_scale=1.0):
    """ProgPy's model over LOADS: its state at every step boundary, and
    each step's current. As in reconf's chain, a pack that has failed at the
    start of a step carries nothing during it."""
    model = progpy_models.BatteryElectroChemEOL(
        wq=-PARAMS["q_fade"] if wq is None else wq,
        wr=PARAMS["wr"] if wr is None else wr,
        wd=SETS["wd"] if wd is None else wd,
        qMaxThreshold=THRESHOLD,
        # ProgPy's x0 is the new cell (its event state is relative to it);
        # the run starts from the worn pack's state.
        x0={"qMax": NEW_QMAX, "Ro": 0.117215, "D": 7e6},
        process_noise=0.0)
    start = model.StateContainer({"qMax": SETS["qmax_c"], "Ro": SETS["ro_ohm"], "D": SETS["d_s"]})
    step_s = SETS["step_hours"] * 3600.0
    carried = {}

    def future_loading(t, x=None):
        k = min(int(t // step_s), len(LOADS) - 1)
        if k not in carried:  # the first call of a step sees its start state
            down = x is not None and x["qMax"] < THRESHOLD
            carried[k] = 0.0 if down else LOADS[k]
        return model.InputContainer({"i": cell_current(carried[k]) * current_scale})

    result = model.simulate_to(len(LOADS) * step_s, future_loading, dt=dt, save_freq=step_s,
                               events=[], x=start)
    times = list(result.times)
    assert len(times) == len(LOADS) + 1
    for k, t in enumerate(times):
        assert t == pytest.approx(k * step_s, abs=1e-6)
    states = [{name: float(x[name]) for name in ("qMax", "Ro", "D")} for x in result.states]
    substeps = len(LOADS) * math.ceil(step_s / dt)
    return states, [carried[k] for k in range(len(LOADS))], model, substeps


def mismatch(trace, progpy):
    """The largest relative difference over the run of the three states, and
    of their changes since step 0 (D changes by 1e-5 of itself: its change
    is what tells wd). A change's difference is counted beyond the rounding
    of ProgPy's sum of one Euler increment per substep (half an ulp of the
    state each, 2^-53 |x| per substep)."""
    states, _, _, substeps = progpy
    worst = 0.0
    for k, x in enumerate(states):
        for ours, theirs in (("qmax_c", "qMax"), ("ro_ohm", "Ro"), ("d_s", "D")):
            worst = max(worst, relative_error(trace[ours][k], x[theirs]))
            if k > 0:
                mine = trace[ours][k] - trace[ours][0]
                their = x[theirs] - states[0][theirs]
                rounding = substeps * 2.0**-53 * max(abs(x[theirs]), abs(states[0][theirs]))
                excess = max(abs(mine - their) - rounding, 0.0)
                worst = max(worst, excess / max(abs(mine), abs(their), 1e-300))
    return worst


@pytest.fixture(scope="module")
def trace():
    return run_kind("battery_eol", LOADS, sets=SETS, params=PARAMS)


@pytest.mark.parametrize("dt", [1.0, 60.0])
def test_the_trajectory_is_progpys_to_1e_9(trace, dt):
    run = progpy_run(dt)
    states, carried, model, _ = run
    worst = mismatch(trace, run)
    print(f"battery_eol vs ProgPy BatteryElectroChemEOL, dt {dt} s: "
          f"largest relative difference {worst:.3g}")
    assert worst <= TOL
    # The same steps are carried (the crossing, then nothing) ...
    assert trace["load"][1:] == carried
    assert carried[2] == 0.0  # a zero load
    # ... and the same failure (threshold_met) and wear (1 - event_state).
    crossed = [model.threshold_met(x)["InsufficientCapacity"] for x in
               (model.StateContainer(s) for s in states)]
    assert [bool(f) for f in trace["failed"]] == [bool(c) for c in crossed]
    # The profile crosses the threshold in a step that carries load, and the
    # failed pack carries nothing in the steps that ask for load after it.
    first = crossed.index(True)
    assert 2 <= first <= len(LOADS) - 2 and carried[first - 1] > 0.0
    assert all(c == 0.0 for c in carried[first:]) and any(LOADS[first:])
    for k, x in enumerate(states):
        es = model.event_state(model.StateContainer(x))["InsufficientCapacity"]
        assert min(max(1.0 - trace["wear"][k], 0.0), 1.0) == pytest.approx(es, abs=1e-9)
        assert trace["wear"][k] == pytest.approx(
            (NEW_QMAX - x["qMax"]) / (NEW_QMAX - THRESHOLD), rel=1e-9)


@pytest.mark.parametrize("change", ["wq", "wr", "wd", "current"])
def test_a_coefficient_off_by_1e_6_is_caught(trace, change):
    """The comparison is sharp: ProgPy run with one coefficient (or the
    current) 1e-6 relative off no longer agrees to 1e-9."""
    scale = 1.0 + 1e-6
    kwargs = {"wq": -PARAMS["q_fade"] * scale} if change == "wq" else \
        {"wr": PARAMS["wr"] * scale} if change == "wr" else \
        {"wd": SETS["wd"] * scale} if change == "wd" else {"current_scale": scale}
    assert mismatch(trace, progpy_run(60.0, **kwargs)) > 10 * TOL


def test_point_step_and_particles_give_the_same_trace(trace):
    point = run_kind("battery_eol", LOADS, sets=SETS, params=PARAMS, point=True)
    many = run_kind("battery_eol", LOADS, sets=SETS, params=PARAMS, particles=64)
    assert point == trace and many == trace


def test_capacity_is_the_least_of_rating_sag_and_energy(trace):
    """capacity = min(P_rated, S P (V - dV) dV / Ro, S P u qMax V / T), 0 once
    failed (docs/kind_battery_eol.md), with the kind's defaults for the keys
    not set here."""
    cells = SETS["series"] * SETS["parallel"]
    volts, sag, usable, rated = SETS["cell_voltage_v"], 0.6, 0.8, 15.0
    step_s = SETS["step_hours"] * 3600.0
    for k in range(len(LOADS) + 1):
        q, ro = trace["qmax_c"][k], trace["ro_ohm"][k]
        want = 0.0 if q < THRESHOLD else min(
            rated, cells * (volts - sag) * sag / ro / 1000.0,
            cells * usable * q * volts / step_s / 1000.0)
        assert trace["capacity"][k] == pytest.approx(want, rel=1e-12, abs=1e-12)
    # A sag-limited pack: Ro high enough that the sag limit binds.
    worn = run_kind("battery_eol", [0.0], sets=dict(SETS, ro_ohm=0.4), params=PARAMS)
    assert worn["capacity"][0] == pytest.approx(cells * 3.0 * 0.6 / 0.4 / 1000.0, rel=1e-12)
    assert worn["capacity"][0] < rated
    assert math.isfinite(worn["capacity"][1])
