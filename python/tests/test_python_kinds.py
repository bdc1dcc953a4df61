"""Kinds written in Python (reconf.Kind, docs/python.md): a Python copy of the
built-in eccentricity kind plans, propagates, filters and simulates exactly
as the C kind does; and every way user code can fail becomes a KindError
naming the kind and the call, never a crash or a plan."""
import math

import numpy as np
import pytest

import reconf
from py_eccentricity import PyEccentricity

C_TEXT = "[motor]\nkind = eccentricity\n"
PY_TEXT = "[motor]\nkind = eccentricity_py\n"


def pair(extra=""):
    return (reconf.Scenario(C_TEXT + extra),
            reconf.Scenario(PY_TEXT + extra, kinds=[PyEccentricity()]))


def plan_fields(p):
    stats = {k: v for k, v in p.stats.items() if not k.endswith("seconds")}  # times vary
    return (p.chosen, p.configurations, p.indices.tolist(), p.predicted_risk.tolist(),
            p.predicted_summed_risk, p.predicted_success, p.predicted_steps_met,
            p.predicted_loss, p.tree_depth, p.search_return, stats)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_python_copy_of_eccentricity_plans_as_the_c_kind(seed):
    sc_c, sc_p = pair()
    assert sc_p.groups[1][1] == "eccentricity_py"
    assert sc_p.state_labels == sc_c.state_labels and sc_p.param_labels == sc_c.param_labels
    root = sc_c.sample(100, seed)
    assert np.array_equal(sc_p.sample(100, seed).params, root.params)
    # (deadline_ms=0 in every comparison here: the Python kind is slower, so
    # the default deadline would end its search at another point)
    plans = [reconf.plan(sc, root, rng=seed, iterations=300, deadline_ms=0) for sc in (sc_c, sc_p)]
    assert plan_fields(plans[0]) == plan_fields(plans[1])
    assert plans[0].stats["iterations"] == 300


def test_threads_take_the_gil_and_agree_with_the_c_kind():
    sc_c, sc_p = pair()
    root = sc_c.sample(60, 4)
    plans = [reconf.plan(sc, root, rng=4, iterations=200, threads=2, deadline_ms=0)
             for sc in (sc_c, sc_p)]
    assert plan_fields(plans[0]) == plan_fields(plans[1])


def test_one_step_risk_and_shortfall_agree():
    # A slow motor wears visibly within a step: alpha large, ratings low.
    extra = "alpha_mean = 0.5\nrated_power_kw = 20\n[motor.M2]\neccentricity = 8.0\n"
    sc_c, sc_p = pair(extra)
    root = sc_c.sample(50, 5)
    for step in range(0, sc_c.steps, 3):
        for config in sc_c.allowed(step)[:6]:
            a, b = sc_c.propagate(root, config, step), sc_p.propagate(root, config, step)
            assert np.array_equal(a.states, b.states)
            assert sc_c.risk(a, config, step) == sc_p.risk(b, config, step)
            assert np.array_equal(sc_c.short(a, config, step), sc_p.short(b, config, step))
    moved = sc_p.propagate(root, sc_p.standard, 5).states
    assert not np.array_equal(moved, root.states)  # the kind did step


def test_a_closed_loop_mission_with_the_filter_agrees():
    sc_c, sc_p = pair()
    runs = [reconf.simulate(sc, policy="mctsup", monitor="pf", particles=40, seed=2,
                            iterations=60, deadline_ms=0) for sc in (sc_c, sc_p)]
    assert runs[0].configuration_name == runs[1].configuration_name
    assert runs[0].summed_risk == runs[1].summed_risk
    assert np.array_equal(runs[0].state_quartiles, runs[1].state_quartiles)
    assert np.array_equal(runs[0].estimate.states, runs[1].estimate.states)


def test_unit_keys_reach_the_methods_and_the_dump_reads_back():
    seen = []

    class Spy(PyEccentricity):
        def capacity(self, x, keys):
            seen.append(dict(keys))
            return super().capacity(x, keys)

    kind = Spy()
    text = PY_TEXT + "rated_power_kw = 30\n[motor.M2]\nrated_power_kw = 42\n"
    sc = reconf.Scenario(text, kinds=[kind])
    root = sc.sample(10, 1)
    sc.risk(root, sc.standard, 0)
    assert {k["rated_power_kw"] for k in seen} == {30.0, 42.0}

    class Writer(PyEccentricity):
        def capacity(self, x, keys):
            keys["rated_power_kw"] = 1e6  # the keys are read-only
            return super().capacity(x, keys)

    sc_w = reconf.Scenario(text, kinds=[Writer()])
    with pytest.raises(reconf.KindError, match="call 'capacity': TypeError"):
        sc_w.risk(root, sc.standard, 0)
    dumped = sc.dump()
    assert "kind = eccentricity_py" in dumped and "rated_power_kw = 42" in dumped
    back = reconf.Scenario(dumped, kinds=[PyEccentricity()])
    assert back.fingerprint == sc.fingerprint
    with pytest.raises(reconf.InputError, match="unknown kind"):
        reconf.Scenario(dumped)  # not given the kind


# --- Errors in user code ---


class Faulty(PyEccentricity):
    """The Python eccentricity, with one method made to fail when `fault`
    names it."""

    name = "faulty"

    def __init__(self, where, how):
        self.where, self.how = where, how

    def _spoil(self, call, value):
        if call != self.where:
            return value
        if self.how == "raise":
            raise ZeroDivisionError("user code divided by zero")
        if self.how == "nan":
            value = np.array(value, dtype=float)
            value.reshape(-1)[-1] = math.nan
            return value
        if self.how == "inf":
            value = np.array(value, dtype=float)
            value.reshape(-1)[0] = math.inf
            return value
        if self.how == "negative":
            return -np.abs(np.array(value, dtype=float)) - 1.0
        if self.how == "shape":
            v = np.array(value)
            return v[..., :1] if v.shape[-1] > 1 else np.append(v, v)
        if self.how == "dtype":
            return np.array(value).astype(complex)
        if self.how == "object":
            return "not an array"
        raise AssertionError(self.how)

    def step(self, x, theta, load, fraction, running, keys):
        return self._spoil("step", super().step(x, theta, load, fraction, running, keys))

    def point_step(self, x, theta, load, fraction, running, keys):
        return self._spoil("point_step",
                           super().point_step(x, theta, load, fraction, running, keys))

    def capacity(self, x, keys):
        return self._spoil("capacity", super().capacity(x, keys))

    def failed(self, x, keys):
        out = super().failed(x, keys)
        if self.where == "failed":
            if self.how == "raise":
                raise KeyError("no such thing")
            return out.astype(float) if self.how == "dtype" else out[:1]
        return out


FAULTY_TEXT = "[motor]\nkind = faulty\n"


def faulty_scenario(where, how):
    return reconf.Scenario(FAULTY_TEXT, kinds=[Faulty(where, how)])


CASES = [
    ("step", "raise", "ZeroDivisionError: user code divided by zero"),
    ("step", "nan", "returned NaN"),
    ("step", "inf", "returned an infinity"),
    ("step", "negative", "returned a negative value"),
    ("step", "shape", r"returned shape \(2, 1, 1\) where \(2, 1, \d+\)"),
    ("step", "dtype", "dtype complex128"),
    ("step", "object", "dtype <U12"),
    ("capacity", "raise", "ZeroDivisionError"),
    ("capacity", "nan", "returned NaN"),
    ("capacity", "shape", r"returned shape \(1,\) where \(\d+,\)"),
    ("failed", "raise", "KeyError"),
    ("failed", "dtype", "where a bool array of shape"),
    ("failed", "shape", "where a bool array of shape"),
    ("point_step", "raise", "ZeroDivisionError"),
    ("point_step", "nan", "returned NaN"),
    ("point_step", "shape", r"returned shape \(2,\) where \(1,\)"),
]


@pytest.mark.parametrize("where,how,message", CASES)
def test_an_error_in_user_code_is_a_kind_error_naming_kind_and_call(where, how, message):
    sc = faulty_scenario(where, how)
    root = sc.sample(30, 1)
    with pytest.raises(reconf.KindError, match=f"kind 'faulty', call '{where}': .*{message}") as e:
        reconf.plan(sc, root, rng=1, iterations=50)
    assert e.value.kind == "faulty" and e.value.call == where
    assert isinstance(e.value, reconf.Error)
    if how == "raise":
        assert isinstance(e.value.__cause__, (ZeroDivisionError, KeyError))


@pytest.mark.parametrize("where", ["step", "capacity", "failed"])
def test_every_binding_raises_it(where):
    how = "raise"
    sc = faulty_scenario(where, how)
    root = sc.sample(20, 1)
    calls = [lambda: reconf.simulate(sc, policy="standard", monitor="pf", particles=20),
             lambda: reconf.simulate(sc, policy="mctsup", monitor="none", particles=20,
                                     iterations=20)]
    if where != "capacity":  # a transition asks which units failed, never their capacity
        calls += [lambda: sc.propagate(root, sc.standard, 0)]
    if where == "capacity":  # the step risk asks what the units deliver
        calls += [lambda: sc.risk(root, sc.standard, 0), lambda: sc.short(root, sc.standard, 0)]
    for run in calls:
        with pytest.raises(reconf.KindError, match=f"kind 'faulty', call '{where}'"):
            run()


def test_the_filter_raises_it_and_the_scenario_works_again_afterwards():
    kind = Faulty("step", "raise")
    sc = reconf.Scenario(FAULTY_TEXT, kinds=[kind])
    root = sc.sample(20, 1)
    f = reconf.Filter(sc, root, rng=1)
    truth = sc.sample(1, 9)
    with pytest.raises(reconf.KindError, match="call 'step'"):
        f.step(sc.standard, 0, sc.read(truth, rng=2))
    kind.where = None  # fixed: the next calls run
    f.step(sc.standard, 0, sc.read(truth, rng=2))
    # a Python kind is slow: the iterations bound the plan, not the default deadline
    ok = reconf.plan(sc, root, rng=1, iterations=50, deadline_ms=0)
    assert ok.chosen >= 0


def test_check_refuses_a_unit_with_its_own_words_and_its_exceptions_are_kind_errors():
    class Picky(PyEccentricity):
        name = "picky"

        def check(self, keys, steps, max_load):
            if keys["rated_power_kw"] > 100:
                return "a motor this large overheats"
            if keys["rated_power_kw"] == 99:
                raise RuntimeError("boom")
            return None

    reconf.Scenario("[motor]\nkind = picky\n", kinds=[Picky()])
    with pytest.raises(reconf.InputError, match="a motor this large overheats"):
        reconf.Scenario("[motor]\nkind = picky\nrated_power_kw = 150\n", kinds=[Picky()])
    with pytest.raises(reconf.KindError, match="kind 'picky', call 'check': RuntimeError: boom"):
        reconf.Scenario("[motor]\nkind = picky\nrated_power_kw = 99\n", kinds=[Picky()])


def bad_kind(**attrs):
    return type("Bad", (PyEccentricity,), {"name": "bad", **attrs})()


@pytest.mark.parametrize("kind,message", [
    (bad_kind(rating="nope"), "rating names no key"),
    (bad_kind(states=(reconf.State("e", "1", "nope"),)), "initial names no key"),
    (bad_kind(states=(reconf.State("e", "1", "eccentricity", "sometimes", "x"),)), "reading"),
    (bad_kind(params=(reconf.Param("a", "1", "alpha_mean", "nope"),)), "sd names no key"),
    (bad_kind(keys=PyEccentricity.keys + (reconf.Key("growth_base", "1", 1.0),)), "two keys"),
    (bad_kind(keys=PyEccentricity.keys + (reconf.Key("neg", "1", -1.0),)), "default -1.0"),
    (bad_kind(keys=PyEccentricity.keys + (reconf.Key("x", "1", 1.0, range="odd"),)), "range"),
    (bad_kind(states=()), "states"),
    (bad_kind(delivers=""), "delivers"),
    (bad_kind(name="eccentricity"), "registered already"),
    (bad_kind(name="a_name_much_longer_than_the_limit"), "name"),
])
def test_an_unsound_description_is_refused_with_the_kind_named(kind, message):
    with pytest.raises(reconf.InputError, match=message):
        reconf.Scenario(PY_TEXT, kinds=[kind])


def test_kinds_must_be_kinds():
    with pytest.raises(TypeError):
        reconf.Scenario(PY_TEXT, kinds=[object()])
    with pytest.raises(TypeError):
        reconf.Scenario(PY_TEXT, kinds=42)
