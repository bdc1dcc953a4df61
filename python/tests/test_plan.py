"""reconf.plan: the planner of reconf-sim on the same particles and seed, the
plan's risks the exact ones of its configurations, settings with the
library's defaults (the deadline the apps') and its checks, and failures as
reconf exceptions. Plans that are compared with another plan or run pass
deadline_ms=0 (and reconf-sim --deadline-ms 0): the default deadline, 5000
ms, can bind on a slow or busy machine, and then ends the searches at
different points (docs/python.md)."""
import threading

import numpy as np
import pytest

import reconf
from conftest import SCENARIOS


@pytest.mark.parametrize("scenario,seed", [(None, 1), (None, 2), ("three_gensets.ini", 3)])
def test_the_first_decision_is_reconf_sims(sim_run, scenario, seed):
    args = ["--policy", "mctsup", "--monitor", "none", "--seed", seed, "--iterations", 300,
            "--deadline-ms", 0]
    sc = reconf.Scenario()
    if scenario:
        args += ["--scenario", SCENARIOS / scenario]
        sc = reconf.load(SCENARIOS / scenario)
    run = sim_run(*args)
    plan = reconf.plan(sc, sc.sample(100, seed), rng=seed, iterations=300, deadline_ms=0)
    assert plan.chosen_name == run.rows[0]["configuration"]
    assert plan.configurations[0] == sc.configurations[plan.chosen]
    assert plan.predicted_risk[0] == pytest.approx(float(run.rows[0]["risk"]), rel=1e-5, abs=1e-12)
    assert len(plan.indices) == sc.steps and plan.stats["iterations"] == 300


def test_the_predicted_risks_are_those_of_the_plan_replayed():
    sc = reconf.load(SCENARIOS / "three_motors.ini")
    root = sc.sample(60, 9)
    plan = reconf.plan(sc, root, step=4, rng=reconf.Rng(2), iterations=200)
    assert len(plan.indices) == sc.steps - 4
    p, risks = root, []
    for k, c in enumerate(plan.indices):  # numpy integers are indices too
        assert c in sc.allowed(4 + k)
        p = sc.propagate(p, c, np.int64(4 + k))
        risks.append(sc.risk(p, c, 4 + k))
    np.testing.assert_array_equal(plan.predicted_risk, risks)
    assert plan.predicted_summed_risk == pytest.approx(sum(risks))


def test_the_same_seed_plans_the_same_and_threads_agree_with_the_library():
    sc = reconf.Scenario()
    root = sc.sample(80, 6)
    a = reconf.plan(sc, root, rng=4, iterations=150, deadline_ms=0)
    b = reconf.plan(sc, root, rng=4, iterations=150, deadline_ms=0)
    np.testing.assert_array_equal(a.indices, b.indices)
    two = reconf.plan(sc, root, rng=4, iterations=150, threads=2, deadline_ms=0)
    assert two.stats["iterations"] == 150 and two.chosen in sc.allowed(0)
    assert two.predicted_summed_risk <= b.predicted_summed_risk + 0.2


def test_the_defaults_are_the_librarys():
    d = reconf.planner_defaults(100)
    assert d["iterations"] == 10000 and d["rollout"] == "balanced"
    assert d["rollout_particles"] == 20 and reconf.planner_defaults(10)["rollout_particles"] == 10
    assert d["max_stored_sets"] is None and d["answer"] == "best-sequence"
    assert d["improve_kicks"] == 100000 and d["improve_kick_share"] == 0.25
    assert d["improve_min_kicks"] == 8 and d["objective"] == "success-then-steps"
    assert d["deadline_ms"] == 5000  # not the library's none: reconfd's and reconf-sim's
    sc = reconf.Scenario()
    root = sc.sample(30, 1)
    explicit = reconf.plan(sc, root, **dict(reconf.planner_defaults(30), iterations=100,
                                            deadline_ms=0))
    implicit = reconf.plan(sc, root, iterations=100, deadline_ms=0)
    np.testing.assert_array_equal(explicit.indices, implicit.indices)


def test_the_default_deadline_bounds_a_plan_and_0_switches_it_off():
    """Without an iteration budget the default deadline (5000 ms) is the
    budget: the plan ends at it, not before, and says so; deadline_ms=0
    with an iteration budget never says so. Only lower bounds of time are
    checked (the deadline cannot pass early), so no verdict depends on the
    machine's speed."""
    sc = reconf.Scenario()
    root = sc.sample(30, 1)
    bounded = reconf.plan(sc, root, iterations=0)
    assert bounded.stats["deadline_hit"] is True
    assert bounded.stats["seconds"] >= 5.0
    assert bounded.chosen in sc.allowed(0)
    off = reconf.plan(sc, root, iterations=100, deadline_ms=0)
    assert off.stats["deadline_hit"] is False and off.stats["iterations"] <= 100


def test_bad_settings_raise_with_the_librarys_message():
    sc = reconf.Scenario()
    root = sc.sample(30, 1)
    with pytest.raises(reconf.InputError) as info:
        reconf.plan(sc, root, iterations=0, deadline_ms=0)
    assert str(info.value) == \
        "planner settings: a positive iteration budget or deadline is needed"
    assert info.value.status == "RC_E_INVALID_ARG"
    with pytest.raises(reconf.InputError, match="rollout particles must be 1..particles"):
        reconf.plan(sc, root, rollout_particles=31)
    with pytest.raises(reconf.InputError, match="exploration: must be a finite number"):
        reconf.plan(sc, root, exploration=float("nan"))
    with pytest.raises(reconf.InputError, match="rollout: must be one of 'uniform'"):
        reconf.plan(sc, root, rollout="random")
    with pytest.raises(reconf.InputError, match="improve_kick_share"):
        reconf.plan(sc, root, improve_kick_share=-0.5)
    with pytest.raises(reconf.InputError, match="improve_min_kicks"):
        reconf.plan(sc, root, improve_min_kicks=100001)
    with pytest.raises(reconf.InputError, match="greedy_seed: must be True or False"):
        reconf.plan(sc, root, greedy_seed=1)
    with pytest.raises(reconf.InputError, match="step 0..15"):
        reconf.plan(sc, root, step=16)
    with pytest.raises(reconf.InputError, match="planner: memory_mib 0.01 with 1 thread: buffer or arena too small"):
        reconf.plan(sc, root, memory_mib=0.01)
    with pytest.raises(TypeError, match="unexpected keyword argument 'iteration'"):
        reconf.plan(sc, root, iteration=5)
    with pytest.raises(TypeError):
        reconf.plan(sc, "particles")


def test_a_deadline_before_any_answer_is_a_reconf_error():
    sc = reconf.load(SCENARIOS / "three_gensets.ini")
    with pytest.raises(reconf.Error) as info:
        reconf.plan(sc, sc.sample(300, 1), iterations=0, deadline_ms=1e-6)
    assert info.value.status == "RC_E_DEADLINE"
    assert str(info.value) == "plan: deadline passed before any answer existed"
    assert not isinstance(info.value, ValueError)


def test_plans_in_threads_at_once_are_the_plans_made_one_by_one():
    sc = reconf.Scenario()
    roots = [sc.sample(50, seed) for seed in (1, 2, 3)]
    alone = [reconf.plan(sc, r, rng=7, iterations=100, deadline_ms=0).indices for r in roots]
    together = [None] * 3

    def work(k):
        together[k] = reconf.plan(sc, roots[k], rng=7, iterations=100, deadline_ms=0).indices

    threads = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(alone, together):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("objective", ["time-to-shortfall", "success-then-time",
                                       "success-then-steps"])
def test_the_lost_mission_objectives_plan_as_reconf_sim(sim_run, objective):
    run = sim_run("--policy", "mctsup", "--monitor", "none", "--seed", 2, "--iterations", 300,
                  "--deadline-ms", 0, "--objective", objective)
    sc = reconf.Scenario()
    plan = reconf.plan(sc, sc.sample(100, 2), rng=2, iterations=300, deadline_ms=0,
                       objective=objective)
    assert plan.chosen_name == run.rows[0]["configuration"]
    # the loss is the objective's (docs/planner.md): the steps lost over the
    # mission's, with mission failure before it for the lexicographic one
    lost = (sc.steps - plan.predicted_steps_met) / sc.steps
    assert 0 <= plan.predicted_steps_met <= sc.steps
    failure = 1 - plan.predicted_success
    # success-then-steps: the steps lost and the steps short alike (summed risk)
    kept = (lost + plan.predicted_summed_risk / sc.steps) / 2
    expected = {"time-to-shortfall": lost, "success-then-time": failure + lost / 100,
                "success-then-steps": failure + kept / 100}[objective]
    assert plan.predicted_loss == pytest.approx(expected, abs=1e-12)
    with pytest.raises(reconf.InputError, match="objective: must be one of 'summed-risk'"):
        reconf.plan(sc, sc.sample(30, 1), objective="lexicographic")


def test_the_last_steps_are_solved_exactly():
    sc = reconf.Scenario()
    root = sc.sample(30, 1)
    # (deadline_ms=0: the walk must complete and the two are compared)
    last = reconf.plan(sc, root, step=sc.steps - 2, deadline_ms=0)
    assert last.stats["exact"] and last.stats["exact_complete"]
    assert last.stats["iterations"] == 0 and last.stats["exact_leaves"] <= 81
    searched = reconf.plan(sc, root, step=sc.steps - 2, exact_sequences=0, deadline_ms=0)
    assert not searched.stats["exact"] and searched.stats["iterations"] > 0
    # the optimum: no search does better on the same particles
    assert last.predicted_loss <= searched.predicted_loss + 1e-12
    whole = reconf.plan(sc, root, iterations=300)
    assert not whole.stats["exact"]
    assert set(["tree_seconds", "restart_seconds", "tree_improved_at"]) <= set(whole.stats)
    # the restarts' work: bounded by all the work before them (the floor of restarts)
    st = whole.stats
    assert st["improve_kicks"] > 0 and 0 <= st["kick_wins"] <= st["improve_kicks"]
    assert 0 < st["kick_work"] <= st["work_before_kicks"]



EXAMPLES = sorted(SCENARIOS.glob("*.ini")) + sorted((SCENARIOS / "advice").glob("*.ini"))


def test_every_examples_last_steps_are_answered_at_once():
    # The last one and two steps of every example, from the prior carried there
    # under the fallback configuration: where their sequences fit the default
    # bound (4,096, and a tree within the 10,000 iterations), the exact
    # solution's walk answers, complete, or a first plan that loses nothing (an
    # optimum too); never the tree's iterations beyond the root's children, the
    # local search or its restarts. (The rover's last two steps, 105^2
    # sequences, are over the bound: the search answers them.)
    exact = cases = 0
    for path in EXAMPLES:
        sc = reconf.load(path)
        root = sc.sample(100, 1)
        for t in range(sc.steps - 2):
            root = sc.propagate(root, sc.fallback(t), t)
        for first in (sc.steps - 2, sc.steps - 1):
            if first == sc.steps - 1:
                root = sc.propagate(root, sc.fallback(first - 1), first - 1)
            counts = [len(sc.allowed(t)) for t in range(first, sc.steps)]
            sequences = int(np.prod(counts))
            if sequences > 4096 or sum(np.cumprod(counts)) > 10000:
                continue
            cases += 1
            st = reconf.plan(sc, root, step=first, deadline_ms=0).stats
            if st["exact"]:
                exact += 1
                assert st["exact_complete"] and st["iterations"] == 0, path.name
                # every prefix at most once (the bound may cut them all: the first plan stands)
                assert st["exact_leaves"] <= sequences, path.name
                assert 0 < st["exact_nodes"] <= sum(np.cumprod(counts)), path.name
            else:
                assert st["first_plan_lossless"] and st["iterations"] <= counts[0], path.name
            assert st["improve_trials"] == 0 and st["improve_kicks"] == 0, path.name
    assert cases >= 2 * len(EXAMPLES) - 1 and exact >= cases // 2
