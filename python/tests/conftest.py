"""Shared by the reconf Python tests: where the repository and the built
reconf-sim are, and reconf-sim's run of the same settings, parsed."""
import csv
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"


def reconf_sim_path() -> Path:
    """build/apps/reconf-sim (tools/build release), or $RECONF_SIM."""
    path = Path(os.environ.get("RECONF_SIM", REPO / "build" / "apps" / "reconf-sim"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"{path}: no reconf-sim to compare with; run tools/build release "
                    "or set RECONF_SIM", pytrace=False)
    return path


class SimRun:
    """One reconf-sim mission: its CSV rows, its table's short column, its
    summary line and its true-vehicle line."""

    def __init__(self, args, tmp_path):
        csv_path = tmp_path / "run.csv"
        proc = subprocess.run([str(reconf_sim_path()), *args, "--csv", str(csv_path)],
                              capture_output=True, text=True, timeout=900)
        assert proc.returncode == 0, proc.stderr
        with open(csv_path, newline="") as f:
            self.rows = list(csv.DictReader(f))
        lines = proc.stdout.splitlines()
        table = [line.split() for line in lines if line[:4].strip().isdigit()]
        self.short = [t[-2] for t in table]  # "-", "no" or "YES"
        summary = next(line for line in lines if line.startswith("summary:"))
        self.summed_risk = float(summary.split("summed risk ")[1].split(",")[0])
        self.truth_line = next((line for line in lines if line.startswith("true vehicle:")), None)
        self.stdout = proc.stdout

    def column(self, name, kind=float):
        return [kind(r[name]) for r in self.rows]


@pytest.fixture
def sim_run(tmp_path):
    """sim_run(*args): reconf-sim run with those arguments."""
    count = [0]

    def run(*args):
        count[0] += 1
        where = tmp_path / f"run{count[0]}"
        where.mkdir()
        return SimRun([str(a) for a in args], where)

    return run


def run_reconf_sim_stderr(*args):
    """reconf-sim's exit status and stderr for a run expected to fail."""
    proc = subprocess.run([str(reconf_sim_path()), *map(str, args)], capture_output=True,
                          text=True, timeout=300)
    return proc.returncode, proc.stderr.strip()
