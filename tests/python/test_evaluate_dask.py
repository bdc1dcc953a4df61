"""tools/evaluate_dask (docs/results.md): a Dask evaluation, on a
LocalCluster and on a scheduler given by address (loopback only), merges to
exactly the single-machine run; bad input and failing shards are refused.
Run by tools/test: tools/netns build/pyvenv/bin/python -m pytest -q tests/python
"""

import os
import pathlib
import socket
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
APPS = pathlib.Path(os.environ.get("RECONF_APPS", ROOT / "build" / "apps"))
TOOL = [sys.executable, str(ROOT / "tools" / "evaluate_dask")]
FLAGS = ["--policy", "standard,greedy", "--particles", "20", "--seed", "11"]
RUNS = "5"


def summary(text):
    return [line for line in text.splitlines() if line.startswith(("standard ", "greedy "))]


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    """The single-machine run: its CSV and its summary."""
    out = tmp_path_factory.mktemp("single") / "all.csv"
    # evaluate_dask plans without a deadline unless told (docs/results.md)
    proc = subprocess.run([str(APPS / "reconf-sim"), "--runs", RUNS, "--csv", str(out),
                           "--deadline-ms", "0"] + FLAGS,
                          capture_output=True, text=True, check=True)
    return out.read_text(), summary(proc.stdout)


def evaluate(tmp_path, *args):
    out = tmp_path / "eval.csv"
    proc = subprocess.run(TOOL + ["--runs", RUNS, "--sim", str(APPS / "reconf-sim"), "--out",
                                  str(out)] + list(args) + ["--"] + FLAGS,
                          capture_output=True, text=True, timeout=900)
    return proc, out


def test_local_cluster_equals_single_machine(tmp_path, single):
    proc, out = evaluate(tmp_path, "--shards", "2", "--workers", "2")
    assert proc.returncode == 0, proc.stderr
    assert "5 runs in 2 shards on a LocalCluster (2 workers)" in proc.stderr
    csv, rates = single
    assert out.read_text() == csv  # rows, settings and all: the merged file is shard 1/1
    assert summary(proc.stdout) == rates and len(rates) == 2


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_scheduler_address_equals_single_machine(tmp_path, single):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = str(pathlib.Path(sys.executable).parent / "dask")
    log = open(tmp_path / "cluster.log", "w")
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=log, stderr=log)
    worker = subprocess.Popen([dask, "worker", address, "--host", "127.0.0.1", "--nworkers", "1",
                               "--nthreads", "2", "--no-dashboard"], stdout=log, stderr=log)
    try:
        for _ in range(3000):  # the worker registered (a safety net of 5 minutes)
            if "Register worker" in (tmp_path / "cluster.log").read_text():
                break
            time.sleep(0.1)
        proc, out = evaluate(tmp_path, "--shards", "2", "--scheduler", address)
        assert proc.returncode == 0, proc.stderr + (tmp_path / "cluster.log").read_text()
        assert f"in 2 shards on {address}" in proc.stderr
        csv, rates = single
        assert out.read_text() == csv
        assert summary(proc.stdout) == rates
    finally:
        for p in (worker, scheduler):
            p.terminate()
            p.wait(timeout=300)
        log.close()


@pytest.mark.parametrize("args, message", [
    (["--runs", "0"], "--runs 0: not in"),
    (["--shards", "9"], "--shards 9: not in 1..5"),
    (["--scheduler", "somewhere"], "not tcp://HOST:PORT"),
    (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--workers is for the LocalCluster"),
    (["--", "--shard", "1/2"], "sets --runs, --shard and --csv itself"),
    (["--sim", "/nonexistent/reconf-sim"], "no executable reconf-sim"),
])
def test_bad_input_exits_2(tmp_path, args, message):
    cmd = TOOL + (["--runs", RUNS] if args[0] != "--runs" else []) + args
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert message in proc.stderr


def test_failing_shard_is_reported(tmp_path):
    out = tmp_path / "eval.csv"
    proc = subprocess.run(TOOL + ["--runs", RUNS, "--shards", "2", "--workers", "1", "--sim",
                                  str(APPS / "reconf-sim"), "--out", str(out), "--",
                                  "--particles", "0"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 2
    assert "shard 1/2: reconf-sim exited 2: reconf-sim: --particles '0'" in proc.stderr
    assert not out.exists()
