"""The particle_set keyword (docs/propagation.md): Scenario.sample and
simulate draw the prior estimate as scrambled Sobol points by default, the
same set as reconf-sim's default (--particle-set sobol) for the same seed;
particle_set="random" gives independent draws."""
import numpy as np
import pytest

import reconf


def test_sobol_sample_sits_on_the_priors_and_is_reproducible():
    sc = reconf.Scenario()
    a = sc.sample(256, 4, particle_set="sobol")
    b = sc.sample(256, 4, particle_set="sobol")
    r = sc.sample(256, 4, particle_set="random")
    default = sc.sample(256, 4)
    np.testing.assert_array_equal(a.params, b.params)
    np.testing.assert_array_equal(default.params, a.params)
    assert not np.array_equal(a.params, r.params)
    # Eq. 21 on the reference page: C_P, C_N of E1 and E2, then alpha of M1, M2.
    mean = np.array([1.4e-12, 1.2e-8, 1.4e-12, 1.2e-8, 0.1, 0.1])
    sd = np.array([2e-13, 2e-9, 2e-13, 2e-9, 3e-3, 3e-3])
    # 256 balanced points: the means sit well inside random sampling's sd / 16.
    assert np.all(np.abs(a.params.mean(axis=1) - mean) < 0.01 * sd)
    assert np.all(a.params >= 0)


def test_simulate_with_sobol_is_reconf_sims(sim_run):
    run = sim_run("--policy", "standard", "--monitor", "none", "--seed", 5, "--particles", 64,
                  "--particle-set", "sobol")
    got = reconf.simulate(reconf.Scenario(), policy="standard", monitor="none", seed=5,
                          particles=64, particle_set="sobol")
    np.testing.assert_allclose(got.risk, run.column("risk"), rtol=1e-5, atol=1e-12)
    default = reconf.simulate(reconf.Scenario(), policy="standard", monitor="none", seed=5,
                              particles=64)
    np.testing.assert_array_equal(default.estimate.params, got.estimate.params)
    plain = reconf.simulate(reconf.Scenario(), policy="standard", monitor="none", seed=5,
                            particles=64, particle_set="random")
    assert not np.array_equal(plain.estimate.params, got.estimate.params)


def test_unknown_particle_set_is_refused():
    sc = reconf.Scenario()
    with pytest.raises(ValueError, match="particle_set"):
        sc.sample(10, 1, particle_set="halton")
    with pytest.raises(ValueError, match="particle_set"):
        reconf.simulate(sc, particle_set=3)
