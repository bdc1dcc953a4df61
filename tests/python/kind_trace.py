"""Shared by the agreement tests (tests/python/test_progpy_*.py): run
reconf-kind (docs/kinds.md, "Tracing one unit") and read its CSV.
"""

import csv
import io
import os
import pathlib
import subprocess

ROOT = pathlib.Path(__file__).resolve().parents[2]
APPS = pathlib.Path(os.environ.get("RECONF_APPS", ROOT / "build" / "apps"))


def run_kind(kind, loads, sets=None, params=None, point=False, particles=1, fraction=None):
    """One unit of `kind` over `loads`: a dict of columns (lists; 'load' of
    row 0 is None, 'failed' are ints, the rest floats). Raises
    CalledProcessError when reconf-kind refuses."""
    args = [str(APPS / "reconf-kind"), "--kind", kind,
            "--loads", ",".join(repr(float(x)) for x in loads),
            "--particles", str(particles)]
    for key, value in (sets or {}).items():
        args += ["--set", f"{key}={value!r}"]
    for label, value in (params or {}).items():
        args += ["--param", f"{label}={value!r}"]
    if point:
        args.append("--point")
    if fraction is not None:
        args += ["--fraction", repr(float(fraction))]
    proc = subprocess.run(args, capture_output=True, text=True, check=True)
    rows = list(csv.DictReader(io.StringIO(proc.stdout)))
    columns = {}
    for name in rows[0].keys():
        values = []
        for row in rows:
            text = row[name]
            if name == "failed":
                values.append(int(text))
            elif name == "step":
                values.append(int(text))
            else:
                values.append(None if text == "" else float(text))
        columns[name] = values
    return columns


def relative_error(a, b, floor=1e-300):
    """|a - b| / max(|a|, |b|, floor)."""
    return abs(a - b) / max(abs(a), abs(b), floor)
