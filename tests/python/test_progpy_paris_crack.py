"""The paris_crack kind against ProgPy's own ParisLawCrackGrowth
(docs/kind_paris_crack.md, "Agreement with ProgPy").

ProgPy integrates dc_l/dt = c (k_max - k_min)^m dndt with explicit Euler
at its dt; its future_loading(t, x) receives the state, so it is fed the
stress-intensity range of the current crack, dK = Y dS sqrt(pi c_l). reconf
steps the same ODE, da/dt = R a^(m/2), in closed form over a mission step
(exact at a constant load). The schemes differ, so the test bounds the
difference by Euler's global error bound, computed per step from the
trajectory, checks its sign (Euler falls behind a convex, growing
solution) and that it is first order in dt (Richardson: 2 a(dt/2) - a(dt)
is much closer), and that a coefficient 1e-4 relative off is caught.

Run by tools/test: build/pyvenv/bin/python -m pytest -q tests/python
"""

import math

import pytest

from kind_trace import run_kind

paris_law = pytest.importorskip("progpy.models.experimental.paris_law")

# A shaft near the end of its life, so that the profile crosses the limit.
SETS = {"crack_m": 4.6e-3, "crack_limit_m": 5e-3, "stress_per_kw": 10.0,
        "geometry_factor": 0.73, "paris_m": 3.0, "cycles_per_hour": 18000.0,
        "step_hours": 0.5}
PARAMS = {"c": 7.3e-12}
# kW per step: varying, a zero, the crossing, then steps the failed unit
# does not carry.
LOADS = [10.0, 5.0, 0.0, 12.0, 15.0, 15.0, 15.0, 15.0, 8.0, 0.0]
EPS = 2.0**-53


def delta_k(load_kw, crack_m, sets=SETS):
    """dK = Y dS sqrt(pi a), dS = stress_per_kw L (docs/kind_paris_crack.md)."""
    return sets["geometry_factor"] * sets["stress_per_kw"] * load_kw * math.sqrt(math.pi * crack_m)


def progpy_run(dt, c=None, m=None, dndt_scale=1.0, dk_scale=1.0):
    """ProgPy's model over LOADS: the crack at every step boundary and each
    step's load. A unit failed at the start of a step carries nothing."""
    model = paris_law.ParisLawCrackGrowth(
        c=PARAMS["c"] if c is None else c, m=SETS["paris_m"] if m is None else m,
        dndt=SETS["cycles_per_hour"] / 3600.0 * dndt_scale, crack_limit=SETS["crack_limit_m"],
        x0={"c_l": SETS["crack_m"]}, process_noise=0.0, measurement_noise=0.0)
    step_s = SETS["step_hours"] * 3600.0
    carried = {}

    def future_loading(t, x=None):
        k = min(int(t // step_s), len(LOADS) - 1)
        a = SETS["crack_m"] if x is None else float(x["c_l"])
        if k not in carried:  # the first call of a step sees its start state
            carried[k] = 0.0 if (x is not None and a > SETS["crack_limit_m"]) else LOADS[k]
        return model.InputContainer({"k_max": delta_k(carried[k], a) * dk_scale, "k_min": 0.0})

    result = model.simulate_to(len(LOADS) * step_s, future_loading, dt=dt, save_freq=step_s,
                               events=[])
    assert len(result.times) == len(LOADS) + 1
    for k, t in enumerate(result.times):
        assert t == pytest.approx(k * step_s, abs=1e-6)
    crack = [float(x["c_l"]) for x in result.states]
    return crack, [carried[k] for k in range(len(LOADS))], model


def euler_bounds(trace, dt):
    """Euler's global error bound at every step boundary for a' = f(a) =
    R a^p (p = m / 2 >= 1 here): per substep e' <= (1 + dt L) e + dt^2 M / 2
    with L = max f' = p R a^(p-1) and M = max f' f = p R^2 a^(2p-1), both
    largest at the step's end (the exact solution, above Euler's), so over
    a step of n substeps e_k <= e_(k-1) (1 + dt L)^n + dt M ((1 + dt L)^n - 1) / (2 L);
    plus the rounding of n additions, n 2^-53 a."""
    p = SETS["paris_m"] / 2.0
    step_s = SETS["step_hours"] * 3600.0
    n = math.ceil(step_s / dt)
    dndt = SETS["cycles_per_hour"] / 3600.0
    bounds, e = [0.0], 0.0
    for k, load in enumerate(trace["load"][1:]):
        a_end = trace["crack_m"][k + 1]
        r = PARAMS["c"] * (SETS["geometry_factor"] * SETS["stress_per_kw"] * load
                           * math.sqrt(math.pi)) ** SETS["paris_m"] * dndt
        if r > 0.0:
            lip = p * r * a_end ** (p - 1.0)
            m2 = p * r * r * a_end ** (2.0 * p - 1.0)
            grow = (1.0 + dt * lip) ** n
            e = e * grow + dt * m2 * (grow - 1.0) / (2.0 * lip)
        e += n * EPS * a_end
        bounds.append(e)
    return bounds


@pytest.fixture(scope="module")
def trace():
    return run_kind("paris_crack", LOADS, sets=SETS, params=PARAMS)


@pytest.mark.parametrize("dt", [1.0, 10.0])
def test_progpys_euler_is_within_its_error_bound_of_the_closed_form(trace, dt):
    crack, carried, model = progpy_run(dt)
    bounds = euler_bounds(trace, dt)
    worst_diff = worst_ratio = 0.0
    for k, a in enumerate(crack):
        ours = trace["crack_m"][k]
        diff = ours - a
        # Euler falls behind (up to rounding), and by no more than its bound.
        assert diff >= -(len(LOADS) * math.ceil(1800.0 / dt)) * EPS * ours
        assert abs(diff) <= bounds[k], f"step {k}: {diff} > bound {bounds[k]}"
        worst_diff = max(worst_diff, abs(diff) / ours)
        worst_ratio = max(worst_ratio, abs(diff) / bounds[k] if bounds[k] else 0.0)
    print(f"paris_crack vs ProgPy ParisLawCrackGrowth, dt {dt} s: largest relative "
          f"difference {worst_diff:.3g}, at most {worst_ratio:.2f} of Euler's bound")
    # The bound is not vacuous: below 1e-3 of the crack's growth at these dt.
    growth = trace["crack_m"][-1] - trace["crack_m"][0]
    assert bounds[-1] < 1e-3 * growth
    # The same steps are carried: the crossing, then nothing.
    assert trace["load"][1:] == carried and carried[2] == 0.0
    crossed = [model.threshold_met(model.StateContainer({"c_l": a}))["CGF"] for a in crack]
    assert [bool(f) for f in trace["failed"]] == [bool(c) for c in crossed]
    first = crossed.index(True)
    assert 2 <= first <= len(LOADS) - 2 and carried[first - 1] > 0.0
    assert all(c == 0.0 for c in carried[first:]) and any(LOADS[first:])
    for k, a in enumerate(trace["crack_m"]):  # wear = 1 - ProgPy's event state
        es = model.event_state(model.StateContainer({"c_l": a}))["CGF"]
        assert 1.0 - trace["wear"][k] == pytest.approx(es, abs=1e-12)
        assert trace["wear"][k] == pytest.approx(trace["crack_m"][k] / SETS["crack_limit_m"],
                                                 rel=1e-12)


def test_the_difference_is_eulers_first_order_error(trace):
    """Halving dt halves the difference, and Richardson's 2 a(dt/2) - a(dt)
    removes it to second order: what is left of the difference is Euler's."""
    coarse, _, _ = progpy_run(4.0)
    fine, _, _ = progpy_run(2.0)
    for k in range(1, len(LOADS) + 1):
        ours = trace["crack_m"][k]
        d_coarse, d_fine = ours - coarse[k], ours - fine[k]
        assert d_fine == pytest.approx(d_coarse / 2.0, rel=0.02)
        assert abs(ours - (2.0 * fine[k] - coarse[k])) <= 0.01 * abs(d_fine)


@pytest.mark.parametrize("change", ["c", "m", "dndt", "dK"])
def test_a_coefficient_off_by_1e_4_is_caught(trace, change):
    """ProgPy run with c, m, dndt or dK 1e-4 relative off leaves the bound."""
    scale = 1.0 + 1e-4
    kwargs = {"c": PARAMS["c"] * scale} if change == "c" else \
        {"m": SETS["paris_m"] * scale} if change == "m" else \
        {"dndt_scale": scale} if change == "dndt" else {"dk_scale": scale}
    crack, _, _ = progpy_run(1.0, **kwargs)
    bounds = euler_bounds(trace, 1.0)
    assert any(abs(trace["crack_m"][k] - a) > bounds[k] for k, a in enumerate(crack))


def test_point_step_and_particles_give_the_same_trace(trace):
    point = run_kind("paris_crack", LOADS, sets=SETS, params=PARAMS, point=True)
    many = run_kind("paris_crack", LOADS, sets=SETS, params=PARAMS, particles=64)
    assert point == trace and many == trace
    assert all(c == (10.0 if not f else 0.0) for c, f in zip(trace["capacity"], trace["failed"]))
