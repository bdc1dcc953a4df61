"""tools/benchmark and tools/reconf_pomdp.py (docs/benchmark.md): the
benchmark's closed loop is reconf-sim's, POMCP's model is reconf's models,
the summary's statistics are right, and bad input is refused.
Run by tools/test: tools/netns build/pyvenv/bin/python -m pytest -q tests/python
"""

import importlib.machinery
import importlib.util
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import reconf

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools"))
import reconf_pomdp  # noqa: E402

# four steps of the reference: the last one hard enough to lose vehicles
SHORT = reconf.Scenario("[mission]\nspeeds_mps = 5.5, 5.9, 6.0, 6.1\n")


def load_tool():
    loader = importlib.machinery.SourceFileLoader("benchmark", str(ROOT / "tools" / "benchmark"))
    spec = importlib.util.spec_from_loader("benchmark", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


bench = load_tool()


@pytest.mark.parametrize("seed", [3, 8])
def test_the_loop_is_reconf_sims(seed):
    """The Python loop drives the vehicle reconf.simulate drives: the same
    planner on the same estimates gives the same configurations and the same
    true shortfalls (so POMCP, ce and oracle meet the same vehicles)."""
    settings = {"iterations": 200, "deadline_ms": 0}
    run = reconf.simulate(reconf.Scenario(), policy="mctsup", monitor="pf", seed=seed,
                          particles=40, **settings)
    rng = reconf.Rng(seed)
    loop = bench.Loop(reconf.Scenario(), seed, 40)
    shorts, took = loop.run(lambda est, t, prev, truth: reconf.plan(
        reconf.Scenario(), est, step=t, previous=prev, rng=rng, **settings).chosen)
    assert loop.configurations == [int(c) for c in run.configuration]
    assert shorts == [bool(s) for s in run.true_short]
    assert len(took) == 16


def test_wilson_intervals():
    lo, hi = bench.wilson(5, 10)
    assert (round(lo, 4), round(hi, 4)) == (0.2366, 0.7634)
    assert bench.wilson(0, 10)[0] == 0.0 and round(bench.wilson(0, 10)[1], 4) == 0.2775
    assert round(bench.wilson(10, 10)[0], 4) == 0.7225 and bench.wilson(10, 10)[1] == 1.0


def test_the_pomdp_is_reconfs_models():
    sc = reconf.Scenario()
    est = sc.sample(5, 2)
    s = reconf_pomdp.VehicleState(0, tuple(est.states[:, 1]), tuple(est.params[:, 1]))
    c = reconf_pomdp.Configuration(sc.standard)
    nxt = reconf_pomdp.Transition(sc).sample(s, c)
    expect = sc.propagate(s.particles(), sc.standard, 0)
    assert nxt.t == 1 and nxt.params == s.params
    np.testing.assert_array_equal(np.array(nxt.states), expect.states[:, 0])
    r = reconf_pomdp.Reward(sc).sample(s, c, nxt)
    assert r == (-1.0 if sc.short(expect, sc.standard, 0)[0] else 0.0)
    # the actions are the step's allowed configurations
    acts = reconf_pomdp.Policy(sc).get_all_actions(s)
    assert sorted(a.index for a in acts) == sorted(int(a) for a in sc.allowed(0))


def test_readings_are_binned_on_a_log_grid():
    b = reconf_pomdp.bin_reading
    assert b([1.0, 1.05, 1.2], 0.1) == (0, 0, 1)
    assert b([0.0, -1.0, float("nan"), float("inf")], 0.1) == (None, None, None, None)
    assert b([1.0, 5.0], 0.0) == ()  # one bin: the tree ignores readings


def test_pomcp_decides_an_allowed_configuration_reproducibly():
    sc = SHORT
    est = sc.sample(30, 4)
    one = reconf_pomdp.PomcpPolicy(sc, 0.0, seed=7, sims=60)
    two = reconf_pomdp.PomcpPolicy(sc, 0.0, seed=7, sims=60)
    a, b = one(est, 1, sc.standard), two(est, 1, sc.standard)
    assert a == b and a in [int(c) for c in sc.allowed(1)]
    assert one.last_sims == 60


def test_the_tool_runs_every_method_and_prints_the_table(tmp_path):
    scen = tmp_path / "short.ini"
    scen.write_text(SHORT.dump())
    out = tmp_path / "rows.csv"
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "benchmark"), "--scenario", str(scen),
                           "--vehicles", "2", "--budget-ms", "20", "--particles", "30",
                           "--csv", str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = {line.split()[0]: line.split() for line in proc.stdout.splitlines()[2:]}
    assert list(rows) == list(bench.DEFAULT_METHODS)
    for m, cols in rows.items():
        success = float(cols[1])
        lo, hi = (float(x) for x in cols[2].split("-"))
        assert lo <= success <= hi and 0.0 <= float(cols[3]) <= 4.0
    lines = out.read_text().splitlines()
    assert lines[0].startswith("method,seed,success") and len(lines) == 1 + 2 * len(bench.DEFAULT_METHODS)


@pytest.mark.parametrize("args,message", [
    (["--methods", "mctsup,pomdp"], "pomdp"),
    (["--methods", "mctsup,mctsup"], "a method twice"),
    (["--vehicles", "0"], "--vehicles must be"),
    (["--budget-ms", "0"], "--budget-ms must be"),
    (["--particles", "0"], "--particles must be"),
    (["--pomcp-bins", "-1"], "--pomcp-bins must be"),
    (["--methods", "pomcpow"], "tools/pyvenv --pomdpplanners"),  # not in build/pyvenv
])
def test_bad_input_is_refused(args, message):
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "benchmark")] + args,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and message in proc.stderr


def test_a_bad_scenario_is_refused_with_its_error(tmp_path):
    bad = tmp_path / "bad.ini"
    bad.write_text("[mission]\nspeeds_mps = fast\n")
    proc = subprocess.run([sys.executable, str(ROOT / "tools" / "benchmark"), "--scenario", str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "speeds_mps" in proc.stderr


def run_tool(*args):
    return subprocess.run([sys.executable, str(ROOT / "tools" / "benchmark")] + [str(a) for a in args],
                          capture_output=True, text=True, timeout=600)


def test_shards_merge_to_the_whole_run(tmp_path):
    scen = tmp_path / "short.ini"
    scen.write_text(SHORT.dump())
    common = ["--scenario", scen, "--methods", "standard,greedy,mctsup", "--particles", "30",
              "--budget-ms", "20"]
    whole = run_tool(*common, "--vehicles", "3", "--seed", "5", "--csv", tmp_path / "all.csv")
    one = run_tool(*common, "--vehicles", "2", "--seed", "5", "--csv", tmp_path / "a.csv")
    two = run_tool(*common, "--vehicles", "1", "--seed", "7", "--csv", tmp_path / "b.csv")
    assert whole.returncode == one.returncode == two.returncode == 0
    merged = run_tool("--merge", tmp_path / "a.csv", tmp_path / "b.csv")
    assert merged.returncode == 0, merged.stderr
    again = run_tool("--merge", tmp_path / "all.csv")

    def table(text):  # the decision-time column varies from run to run
        return [line.split()[:4] + line.split()[5:] for line in text.splitlines()[2:]]
    assert table(merged.stdout) == table(again.stdout) and len(table(merged.stdout)) == 3
    # standard and greedy are deterministic: the same whole table as the run itself
    assert table(merged.stdout)[:2] == table(whole.stdout)[:2]


def test_the_figure_is_drawn_from_the_rows(tmp_path):
    rows = tmp_path / "rows.csv"
    rows.write_text("method,seed,success,steps_met,mean_decision_s,max_decision_s\n"
                    "standard,1,0,3,0.0,0.0\nstandard,2,1,4,0.0,0.0\n"
                    "oracle,1,1,4,0.01,0.01\noracle,2,1,4,0.01,0.01\n")
    png = tmp_path / "fig.png"
    proc = run_tool("--merge", rows, "--figure", png, "--title", "two vehicles")
    assert proc.returncode == 0, proc.stderr
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
    assert width > 300 and height > 300


def test_a_bad_merge_is_refused(tmp_path):
    good = tmp_path / "good.csv"
    good.write_text("method,seed,success,steps_met,mean_decision_s,max_decision_s\n"
                    "standard,1,1,4,0.0,0.0\ngreedy,1,0,3,0.0,0.0\n")
    twice = tmp_path / "twice.csv"
    twice.write_text(good.read_text() + "greedy,1,1,4,0.0,0.0\n")
    uneven = tmp_path / "uneven.csv"
    uneven.write_text(good.read_text() + "greedy,2,1,4,0.0,0.0\n")
    bad_value = tmp_path / "bad.csv"
    bad_value.write_text(good.read_text() + "standard,2,7,4,0.0,0.0\n")
    words = tmp_path / "words.csv"
    words.write_text(good.read_text() + "standard,two,1,4,0.0,0.0\n")
    other = tmp_path / "other.csv"
    other.write_text("a,b\n1,2\n")
    for path, message in [(twice, "greedy seed 1 twice"), (uneven, "same seeds"),
                          (bad_value, "out of range"), (words, "not a number"),
                          (other, "not a benchmark CSV"), (tmp_path / "none.csv", "No such file")]:
        proc = run_tool("--merge", path)
        assert proc.returncode == 2 and message in proc.stderr, (path, proc.stderr)
    assert run_tool("--merge", good).returncode == 0


def test_a_dask_run_is_the_run_in_turn(tmp_path):
    """--workers: each vehicle a task on a LocalCluster (127.0.0.1); the
    deterministic methods' rows are those of the run in turn."""
    scen = tmp_path / "short.ini"
    scen.write_text(SHORT.dump())
    common = ["--scenario", scen, "--methods", "standard,greedy", "--particles", "30",
              "--vehicles", "3", "--seed", "2"]
    alone = run_tool(*common, "--csv", tmp_path / "alone.csv")
    dask = run_tool(*common, "--workers", "2", "--csv", tmp_path / "dask.csv")
    assert alone.returncode == 0 and dask.returncode == 0, dask.stderr
    assert (tmp_path / "alone.csv").read_text() == (tmp_path / "dask.csv").read_text()


@pytest.mark.parametrize("args,message", [
    (["--workers", "0"], "--workers must be 1..256"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "a --scheduler's cluster"),
    (["--scheduler", "127.0.0.1:8786"], "tcp://HOST:PORT"),
])
def test_bad_dask_flags_are_refused(args, message):
    proc = run_tool(*args)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
