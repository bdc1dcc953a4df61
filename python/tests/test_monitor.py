"""The particle filter and readings: reconf-sim's monitored mission spelt out
in Python with the documented streams, the filter's counts, and bad readings
refused with the estimate unchanged."""
import numpy as np
import pytest

import reconf


def test_the_monitored_mission_spelt_out_is_reconf_sims(sim_run):
    seed, n = 6, 50
    run = sim_run("--policy", "standard", "--monitor", "pf", "--seed", seed, "--particles", n)
    sc = reconf.Scenario()
    truth_rng = reconf.Rng(seed ^ reconf.TRUTH_STREAM)
    truth = sc.sample(1, truth_rng, particle_set="random")  # reconf-sim's true vehicle
    # the estimate: reconf-sim's default prior set, Sobol
    f = reconf.Filter(sc, sc.sample(n, seed), rng=seed ^ reconf.MONITOR_STREAM)
    shorts = []
    for t, row in enumerate(run.rows):
        c = sc.fallback(t)
        truth = sc.propagate(truth, c, t)
        shorts.append("YES" if sc.short(truth, c, t)[0] else "no")
        f.step(c, t, sc.read(truth, truth_rng))
        est = f.particles
        assert sc.risk(est, c, t) == pytest.approx(float(row["risk"]), rel=1e-5, abs=1e-12)
        np.testing.assert_allclose(np.quantile(est.states[0], 0.5),
                                   float(row["E1_leak_area_m2_q50"]), rtol=1e-8)
    assert shorts == run.short
    counts = f.counts
    assert counts["resamplings"] == sc.steps and f.steps == sc.steps
    assert counts["proposed"] == reconf.monitor_defaults()["moves"] * n * sc.steps
    assert 0 < counts["accepted"] <= counts["proposed"]


def test_readings_follow_the_noise_model():
    sc = reconf.Scenario("[engine]\nreading_sd_m2 = 1e-5\n")  # each unit's sensor noise
    truth = sc.sample(1, 2)
    rng = reconf.Rng(1)
    r = np.array([sc.read(truth, rng) for _ in range(2000)])
    assert r.shape == (2000, 4)
    assert abs(r[:, 0].mean() - truth.states[0, 0]) < 1e-6
    assert r[:, 0].std() == pytest.approx(1e-5, rel=0.1)
    log_ratio = np.log(r[:, 2] / truth.states[2, 0])
    assert log_ratio.std() == pytest.approx(0.05, rel=0.1)
    with pytest.raises(reconf.InputError, match="one particle"):
        sc.read(sc.sample(2, 1))
    with pytest.raises(reconf.InputError, match="moves: must be an int from 0 to 100"):
        sc.read(truth, moves=101)


def test_a_bad_reading_is_refused_and_changes_nothing():
    sc = reconf.Scenario()
    f = reconf.Filter(sc, sc.sample(20, 1), rng=reconf.Rng(3))
    before = f.particles
    with pytest.raises(reconf.InputError) as info:
        f.step("E1+E2/M1+M2", 0, [1e-4, 1e-4, -1e-3, 1e-5])
    assert info.value.status == "RC_E_INVALID_ARG"
    assert "eccentricity reading not above 0" in str(info.value)
    with pytest.raises(reconf.InputError, match="1-D array of 4 numbers"):
        f.step(8, 0, [1e-4, 1e-4, 1e-3])
    with pytest.raises(reconf.InputError):
        f.step(8, 0, [np.nan, 1e-4, 1e-3, 1e-5])
    np.testing.assert_array_equal(f.particles.states, before.states)
    assert f.steps == 0
    with pytest.raises(reconf.InputError, match="move_scale"):
        reconf.Filter(sc, before, move_scale=-1)
    with pytest.raises(reconf.InputError, match="reading_log_sd"):
        reconf.Scenario("[motor]\nreading_log_sd = -1\n")


def test_reading_loglik_is_the_filters_weighing():
    # One filter step from equal weights: the estimate is resampled from
    # weights exp(loglik) (docs/monitor.md); without the resampling one
    # cannot watch them, so the check is the formula itself, per particle.
    sc = reconf.Scenario()
    p = sc.sample(8, 3)
    truth = sc.sample(1, 9)
    r = sc.read(truth, reconf.Rng(4))
    ll = sc.reading_loglik(p, r)
    assert ll.shape == (8,) and np.all(ll <= 0.0)
    sd_leak = reconf.Scenario().dump()  # the keys' defaults, as the docs give them
    assert "reading_sd_m2 = 0.0001" in sd_leak and "reading_log_sd = 0.05" in sd_leak
    z_leak = (r[:2, None] - p.states[:2]) / 1e-4
    z_ecc = (np.log(r[2:, None]) - np.log(p.states[2:])) / 0.05
    want = -0.5 * ((z_leak ** 2).sum(axis=0) + (z_ecc ** 2).sum(axis=0))
    np.testing.assert_allclose(ll, want, rtol=1e-9)
    # at its own state a particle's reading is the likeliest: 0
    own = p.states[:, 0].copy()
    assert sc.reading_loglik(p, own)[0] == 0.0
    with pytest.raises(reconf.Error, match="log-normal"):
        sc.reading_loglik(p, np.array([r[0], r[1], r[2], -1.0]))
    with pytest.raises(reconf.Error, match="one per state dimension"):
        sc.reading_loglik(p, r[:3])
