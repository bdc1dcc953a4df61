"""reconf.simulate: the same mission as reconf-sim for the same seed and
policy, step by step (configuration, risk, quartiles, status, the true
vehicle) and in its summed risk; the default deadline and a deadline that
passes at once. Runs compared with reconf-sim's pass deadline_ms=0 and
--deadline-ms 0: the default deadline binds on a slow or busy machine."""
import numpy as np
import pytest

import reconf
from conftest import SCENARIOS

CASES = [
    ("standard", "none", None),
    ("standard", "pf", None),
    ("greedy", "pf", None),
    ("greedy", "none", "reference_restricted.ini"),
    ("mctsup", "none", None),
    ("mctsup", "pf", "three_gensets.ini"),
]


@pytest.mark.parametrize("policy,monitor,scenario", CASES)
def test_the_mission_is_reconf_sims(sim_run, policy, monitor, scenario):
    seed, particles = 3, 60
    args = ["--policy", policy, "--monitor", monitor, "--seed", seed, "--particles", particles,
            "--iterations", 200, "--deadline-ms", 0]
    sc = reconf.Scenario()
    if scenario:
        args += ["--scenario", SCENARIOS / scenario]
        sc = reconf.load(SCENARIOS / scenario)
    run = sim_run(*args)
    got = reconf.simulate(sc, policy=policy, monitor=monitor, seed=seed, particles=particles,
                          iterations=200, deadline_ms=0)
    assert got.configuration_name == run.column("configuration", str)
    np.testing.assert_allclose(got.risk, run.column("risk"), rtol=1e-5, atol=1e-12)
    assert got.status == run.column("status", str)
    for u, unit in enumerate(sc.units):
        kind = "leak_area_m2" if sc.groups[0][2].count(unit) else "eccentricity"
        for k, q in enumerate((25, 50, 75)):
            np.testing.assert_allclose(got.state_quartiles[:, u, k],
                                       run.column(f"{unit}_{kind}_q{q}"), rtol=1e-8)
    shown = {-1: "-", 0: "no", 1: "YES"}
    assert [shown[s] for s in got.true_short] == run.short
    assert round(got.summed_risk, 4) == run.summed_risk
    assert got.summed_risk == pytest.approx(got.risk.sum())
    if monitor == "pf":
        expect = ("true vehicle: never short, mission accomplished" if got.success else
                  f"true vehicle: short on {got.short_steps} step"
                  f"{'' if got.short_steps == 1 else 's'}, first on step {got.first_short}")
        assert run.truth_line == expect
        assert got.truth is not None and len(got.truth) == 1
    else:
        assert got.truth is None and got.first_short is None


def test_the_summed_risk_is_reconf_sims_over_seeds(sim_run):
    sc = reconf.Scenario()
    for seed in (1, 2):
        run = sim_run("--policy", "mctsup", "--monitor", "pf", "--seed", seed,
                      "--iterations", 100, "--deadline-ms", 0)
        got = reconf.simulate(sc, policy="mctsup", monitor="pf", seed=seed, iterations=100,
                              deadline_ms=0)
        assert round(got.summed_risk, 4) == run.summed_risk
        assert got.decision_s_total > 0 and np.all(got.decision_s > 0)


def test_a_given_estimate_replaces_the_prior_sample():
    sc = reconf.Scenario()
    a = reconf.simulate(sc, policy="greedy", monitor="none", seed=5, particles=40)
    b = reconf.simulate(sc, policy="greedy", monitor="none", seed=99, estimate=sc.sample(40, 5))
    np.testing.assert_array_equal(a.configuration, b.configuration)
    np.testing.assert_array_equal(a.risk, b.risk)


def test_a_deadline_that_passes_at_once_still_decides_every_step():
    """simulate shares plan's settings, the default deadline (5000 ms)
    included; a deadline that passes before any answer falls back, as
    reconf-sim does (status "deadline"), so every step has a configuration.
    Either status is accepted: no verdict depends on the machine's speed."""
    sc = reconf.Scenario()
    got = reconf.simulate(sc, policy="mctsup", monitor="none", particles=20, iterations=0,
                          deadline_ms=1e-6)
    assert len(got.status) == sc.steps
    assert set(got.status) <= {"planned", "deadline"}
    assert all(c in sc.allowed(k) for k, c in enumerate(got.configuration))
    assert reconf.planner_defaults(20)["deadline_ms"] == 5000


def test_bad_arguments_raise():
    sc = reconf.Scenario()
    with pytest.raises(reconf.InputError, match="policy: must be"):
        reconf.simulate(sc, policy="daemon")
    with pytest.raises(reconf.InputError, match="monitor: must be"):
        reconf.simulate(sc, monitor="kalman")
    with pytest.raises(reconf.InputError, match="particles: must be an int 1..100000"):
        reconf.simulate(sc, particles=0)
    with pytest.raises(reconf.InputError, match="estimate: its count"):
        reconf.simulate(sc, particles=10, estimate=sc.sample(11, 1))
    with pytest.raises(reconf.InputError, match="move_scale: must be a finite number"):
        reconf.simulate(sc, move_scale=-1.0)
    with pytest.raises(reconf.InputError, match="seed"):
        reconf.simulate(sc, seed=-1)
    with pytest.raises(TypeError, match="unexpected keyword argument 'polcy'"):
        reconf.simulate(sc, polcy="greedy")


def simulated_as_reconf_sim(sim_run, sc, ini, model):
    """reconf.simulate of MCTSUP on scenario `sc` (read from `ini`) with the
    demand model, checked step by step against reconf-sim's run of the same
    seed: the true speeds, the risks and the configurations. Returns it."""
    run = sim_run("--scenario", ini, "--policy", "mctsup", "--seed", 2, "--particles", 30,
                  "--iterations", 100, "--deadline-ms", 0, "--demand-model", model)
    got = reconf.simulate(sc, policy="mctsup", seed=2, particles=30, iterations=100,
                          deadline_ms=0, demand_model=model)
    np.testing.assert_allclose(got.speed_mps, run.column("speed_mps"), rtol=1e-5)
    np.testing.assert_allclose(got.risk, run.column("risk"), rtol=1e-5, atol=1e-12)
    assert got.configuration_name == run.column("configuration", str)
    return got


def test_uncertain_demand_is_reconf_sims(sim_run, tmp_path):
    """With a speed standard deviation the true vehicle's speeds are its own
    draws, the same as reconf-sim's for the same seed, with either demand
    model; a bad model name raises."""
    ini = tmp_path / "sd.ini"
    ini.write_text("[mission]\nspeed_sd_fraction = 0.1\n")
    sc = reconf.load(ini)
    for model in ("distribution", "mean"):
        got = simulated_as_reconf_sim(sim_run, sc, ini, model)
    assert not np.allclose(got.speed_mps, sc.speed_mps)
    with pytest.raises(reconf.InputError, match="demand_model: must be"):
        reconf.simulate(sc, demand_model="median")


def test_sea_states_are_reconf_sims(sim_run, tmp_path):
    """With sea states (docs/demand.md) the true vehicle's speeds are one
    factor times the mission's for the whole run, the same as reconf-sim's
    for the same seed, with either demand model."""
    ini = tmp_path / "sea.ini"
    ini.write_text("[mission]\nsea_state_weights = 1, 1\nsea_state_speed_factors = 1, 1.1\n")
    sc = reconf.load(ini)
    for model in ("distribution", "mean"):
        got = simulated_as_reconf_sim(sim_run, sc, ini, model)
        factor = np.asarray(got.speed_mps) / np.asarray(sc.speed_mps)
        np.testing.assert_allclose(factor, factor[0], rtol=1e-12)
        assert factor[0] == pytest.approx(1.0) or factor[0] == pytest.approx(1.1)
