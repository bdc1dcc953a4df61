"""Particle sets as numpy arrays: samples are reconf-sim's, arrays go into
the library and come back unchanged, and bad arrays raise InputError naming
the row and the unit."""
import numpy as np
import pytest

import reconf


@pytest.fixture
def sc():
    return reconf.Scenario()


def test_a_sample_is_struct_of_arrays_from_the_initial_states(sc):
    p = sc.sample(50, 3)
    assert p.states.shape == (4, 50) and p.params.shape == (6, 50) and len(p) == 50
    assert p.states.dtype == np.float64 and p.states.flags.c_contiguous
    np.testing.assert_array_equal(p.weights, np.full(50, 1 / 50))
    assert np.all(p.states[2] == 0.002)   # M1 starts at 2e-3 (docs/system.md)
    assert np.all(p.states[3] == 1e-5)    # M2 at 1e-5
    assert p.params[4].std() > 0          # alpha drawn per particle
    with pytest.raises(ValueError):
        p.states[0, 0] = 1.0              # read-only


def test_the_same_seed_gives_the_same_sample_and_an_rng_continues(sc):
    a, b = sc.sample(20, 5), sc.sample(20, reconf.Rng(5))
    np.testing.assert_array_equal(a.params, b.params)
    rng = reconf.Rng(5)
    first, second = sc.sample(20, rng), sc.sample(20, rng)
    np.testing.assert_array_equal(first.params, a.params)
    assert not np.array_equal(second.params, first.params)


def test_arrays_round_trip_through_the_library(sc):
    rng = np.random.default_rng(0)
    states = rng.uniform(0, 1e-3, (4, 30))
    params = rng.uniform(0, 1, (6, 30))
    weights = rng.uniform(0.5, 2, 30)
    back = sc.validate(reconf.Particles(states, params, weights))
    np.testing.assert_array_equal(back.states, states)
    np.testing.assert_array_equal(back.params, params)
    np.testing.assert_allclose(back.weights, weights / weights.sum(), rtol=1e-15)
    # Any array-like of numbers, copied: changing the source later changes nothing.
    p = reconf.Particles(states.tolist(), params.astype(np.float32))
    states[0, 0] = 9.0
    assert p.states[0, 0] != 9.0
    np.testing.assert_array_equal(sc.validate(p).params, params.astype(np.float32))


def test_a_filter_and_a_simulation_hand_back_the_set_they_were_given(sc):
    p = sc.sample(40, 8)
    np.testing.assert_array_equal(reconf.Filter(sc, p).particles.states, p.states)
    run = reconf.simulate(sc, policy="standard", monitor="none", estimate=p)
    expect = p
    for t in range(sc.steps):
        expect = sc.propagate(expect, sc.standard, t)
    np.testing.assert_array_equal(run.estimate.states, expect.states)
    np.testing.assert_array_equal(run.estimate.params, p.params)


def bad(sc, states, params, weights=None):
    with pytest.raises(reconf.InputError) as info:
        sc.validate(reconf.Particles(states, params, weights))
    return info.value


def test_bad_arrays_are_refused_with_the_row_and_the_unit(sc):
    good = sc.sample(10, 1)
    s, p = good.states.copy(), good.params.copy()
    err = bad(sc, s[:3], p)
    assert str(err) == ("particles: states has 3 rows and params 6 where the system has 4 "
                        "state and 6 parameter dimensions")
    assert err.status == "RC_E_SIZE_MISMATCH"
    s2 = s.copy()
    s2[2, 5] = np.nan
    assert str(bad(sc, s2, p)) == "particles: states[2][5] (M1 eccentricity): NaN or infinity"
    p2 = p.copy()
    p2[1, 0] = -1e-9
    assert str(bad(sc, s, p2)) == "particles: params[1][0] (E1 c_n) = -1e-09: must be >= 0"
    assert "infinity" in str(bad(sc, s, p, np.full(10, np.inf)))
    assert str(bad(sc, s, p, np.zeros(10))) == \
        "particles: weights: their sum must be positive and finite"
    assert bad(sc, s, p, np.full(10, -1.0)).status == "RC_E_INVALID_ARG"


def test_shapes_are_checked_when_the_set_is_made(sc):
    good = sc.sample(10, 1)
    with pytest.raises(reconf.InputError, match="2-D array"):
        reconf.Particles(good.states[0], good.params)
    with pytest.raises(reconf.InputError, match="2-D array"):
        reconf.Particles([["a"] * 10] * 4, good.params)
    with pytest.raises(reconf.InputError, match="same number"):
        reconf.Particles(good.states, good.params[:, :9])
    with pytest.raises(reconf.InputError, match="one entry per particle"):
        reconf.Particles(good.states, good.params, np.ones(9))
    with pytest.raises(reconf.InputError, match="1..100000"):
        sc.validate(reconf.Particles(np.zeros((4, 0)), np.zeros((6, 0))))
    with pytest.raises(reconf.InputError, match="1..100000"):
        sc.sample(reconf.MAX_PARTICLES + 1)
    with pytest.raises(TypeError):
        sc.validate((good.states, good.params))


def test_propagate_risk_and_short_follow_reconf_sim(sc, sim_run):
    run = sim_run("--policy", "standard", "--monitor", "none", "--particles", 200, "--seed", 4)
    p = sc.sample(200, 4)
    for t, row in enumerate(run.rows):
        p = sc.propagate(p, "E1+E2/M1+M2", t)
        risk = sc.risk(p, sc.standard, t)
        assert risk == pytest.approx(float(row["risk"]), rel=1e-5, abs=1e-12)
        assert sc.short(p, sc.standard, t).mean() == pytest.approx(risk)
        m1 = np.quantile(p.states[2], [0.25, 0.5, 0.75])
        np.testing.assert_allclose(m1, [float(row[f"M1_eccentricity_q{q}"]) for q in (25, 50, 75)],
                                   rtol=1e-8)
    assert run.summed_risk > 0
