"""The centrifugal_pump kind against ProgPy's own CentrifugalPumpWithWear.

ProgPy integrates the pump's twelve states by explicit Euler at dt = 1 s;
reconf's kind holds the speed, the flow and the temperatures at their
quasi-steady values and integrates the wear over a whole mission step in
closed form (docs/kind_centrifugal_pump.md). The schemes differ, so the
trajectories are compared within a bound derived, step by step, from what
makes them differ (each term below is measured on the runs, not fitted):

* the flow: reconf's pump holds the flow it is given through the step (its
  speed follows the impeller's wear); ProgPy's, at constant inputs for the
  step, holds its speed, and its flow falls as A does. The wear of A over a
  step, wA times the integral of Q^2, differs by at most the step's A wear
  times the fractional fall of Q^2 over the step (first order: half of it);
* the speed: the friction coefficients grow as exp(w_r * integral of w^2);
  the exponents differ by at most the step's exponent times the relative
  change of w^2 over the step in either run;
* the start of each step: w and Q settle within seconds of a new input
  (a transient of at most TRANSIENT_S of the step); Euler's error at
  dt = 1 s is of order dt / step, below that;
* the temperatures: ProgPy's lag behind the friction heat by the thermal
  time constants (the slowest, tau, from ProgPy's own Jacobian); reconf's
  are the steady values. The difference is at most what a first-order lag
  could leave of the way to ProgPy's own steady values at its end point
  (all of it, at most), plus the rise times the ratio of the two operating points' heats
  r w^2 (reconf's speed holds the flow, ProgPy's is held).

The wear rates are accelerated (a step of 2 h) so that the test takes
seconds and a limit is passed within the profile: the impeller's in one
case, the thrust bearing's in another. The failure step must agree.
"""

import csv
import io
import math
import os
import pathlib
import subprocess
import warnings

import numpy as np
import pytest

progpy = pytest.importorskip("progpy")
from progpy.models import CentrifugalPumpWithWear  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
APPS = pathlib.Path(os.environ.get("RECONF_APPS", ROOT / "build" / "apps"))

STEP_HOURS = 2.0
DT = 1.0  # ProgPy's Euler step, s
TRANSIENT_S = 30.0  # w and Q settle within this after an input change
V_PER_WSYNC = 1.25  # the drive's volts per rad/s (ProgPy's pump example: wsync = 0.8 V)
PSUC, PDISCH, TAMB = 239179.0, 928654.0, 290.0

# Three pumps over load profiles (m^3/h per step) with accelerated wear:
# the first wears its impeller out holding its flow, the second overheats
# its thrust bearing, the third is asked for more than it can deliver and
# runs flat out (at its speed limit, its flow falling with A) until its
# impeller is worn out.
CASES = [
    {"wA": 8e-3, "wRadial": 1.0e-11, "wThrust": 1.5e-11,
     "loads": [350, 320, 340, 330, 320, 330, 310]},
    {"wA": 1.0e-4, "wRadial": 2.0e-11, "wThrust": 1.9e-10,
     "loads": [300, 360, 330, 380, 340, 340, 340]},
    {"wA": 8e-3, "wRadial": 1.0e-11, "wThrust": 1.5e-11,
     "loads": [420, 420, 420, 420, 420, 420, 420]},
]
MAX_SPEED = 376.991118431  # the kind's default speed limit, rad/s


def reconf_trace(case):
    args = [str(APPS / "reconf-kind"), "--kind", "centrifugal_pump",
            "--set", f"step_hours={STEP_HOURS}",
            "--loads", ",".join(str(x) for x in case["loads"])]
    for label in ("wA", "wRadial", "wThrust"):
        args += ["--param", f"{label}={case[label]!r}"]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(out)))


class Progpy:
    """ProgPy's model over every case at once (its next_state is vectorised)."""

    def __init__(self, cases):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.m = CentrifugalPumpWithWear()
        self.n = len(cases)
        x0 = self.m.parameters["x0"]
        self.x = {k: np.full(self.n, float(x0[k])) for k in self.m.states if k in x0}
        for k in ("wA", "wRadial", "wThrust"):
            self.x[k] = np.array([float(c[k]) for c in cases])
        self.x["QLeak"] = np.zeros(self.n)
        self.x["QLeak"] = self.next({**self.x}, self.inputs(np.full(self.n, 376.99)), 0.0)["QLeak"]

    def inputs(self, wsync):
        # A mapping (next_state reads it by name) with the pressures as
        # numbers: ProgPy's vectorised QLeak expects them so.
        return {"Tamb": TAMB, "V": V_PER_WSYNC * wsync, "pdisch": PDISCH, "psuc": PSUC,
                "wsync": wsync}

    def next(self, x, u, dt):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            y = self.m.next_state(x, u, dt)
        return {k: np.asarray(y[k], dtype=float).reshape(self.n) for k in self.m.states}

    def rates(self, x, u):
        """ProgPy's derivatives, from one Euler step of 1 s."""
        y = self.next(x, u, 1.0)
        return {k: y[k] - x[k] for k in self.m.states}

    def operating_point(self, flow_m3s):
        """The inputs that hold Qout = flow at the current wear (ProgPy's own
        dQ/dt = 0 and dw/dt = 0, found by bisection on its next_state), and
        the state there with its temperatures settled."""
        x = {**self.x}
        x["Q"] = flow_m3s + x["QLeak"]
        u_any = self.inputs(np.full(self.n, 376.99))
        lo, hi = np.full(self.n, 50.0), np.full(self.n, 1000.0)
        for _ in range(80):  # the speed at which Q = flow is steady
            x["w"] = 0.5 * (lo + hi)
            up = self.rates(x, u_any)["Q"] > 0.0
            hi, lo = np.where(up, x["w"], hi), np.where(up, lo, x["w"])
        x["w"] = 0.5 * (lo + hi)
        lo, hi = x["w"] * 1.0000001, x["w"] * 1.2
        for _ in range(80):  # the supply speed at which that w is steady
            wsync = 0.5 * (lo + hi)
            up = self.rates(x, self.inputs(wsync))["w"] > 0.0
            hi, lo = np.where(up, wsync, hi), np.where(up, lo, wsync)
        u = self.inputs(0.5 * (lo + hi))
        return x, u

    def settle_temperatures(self, x, u):
        """ProgPy's thermal equations are affine in (Tt, Tr, To): their
        fixed point from the rates at four points (Newton, exact). Returns
        the slowest time constant too."""
        names = ("Tt", "Tr", "To")
        f0 = self.rates(x, u)
        jac = np.zeros((self.n, 3, 3))
        for j, k in enumerate(names):
            xp = {**x, k: x[k] + 1.0}
            fp = self.rates(xp, u)
            for i, kk in enumerate(names):
                jac[:, i, j] = fp[kk] - f0[kk]
        rhs = np.stack([f0[k] for k in names], axis=1)
        delta = np.linalg.solve(jac, rhs[..., None])[..., 0]
        for j, k in enumerate(names):
            x[k] = x[k] - delta[:, j]
        tau = -1.0 / np.max(np.linalg.eigvals(jac).real, axis=1)
        return x, tau

    def run_step(self, u, seconds):
        """Euler at DT with constant inputs; the first crossing of a limit."""
        lim = self.m.parameters["lim"]
        crossed = np.zeros(self.n, dtype=bool)
        x = self.x
        for _ in range(int(round(seconds / DT))):
            x = self.next(x, u, DT)
            crossed |= ((x["A"] <= lim["A"]) | (x["Tt"] >= lim["Tt"]) | (x["Tr"] >= lim["Tr"])
                        | (x["To"] >= lim["To"]))
        self.x = x
        return crossed


def run_both():
    """Both models over every case. ProgPy's pump is given, each step, the
    flow reconf's carries: its load, or its capacity when the load exceeds
    it (then ProgPy's pump must turn at the speed limit: checked)."""
    traces = [reconf_trace(c) for c in CASES]
    pp = Progpy(CASES)
    steps = len(CASES[0]["loads"])
    seconds = STEP_HOURS * 3600.0
    rows = []  # per step: ProgPy's state at its start and end, its failure, its tau
    flow = np.zeros(len(CASES))
    for t in range(steps):
        for c, trace in enumerate(traces):
            carried = min(CASES[c]["loads"][t], float(trace[t]["capacity"]))
            flow[c] = carried / 3600.0 if carried > 0.0 else flow[c]  # failed: as it was
        x, u = pp.operating_point(flow)
        if t == 0:
            x, tau = pp.settle_temperatures(x, u)  # a warm pump at step 0
        pp.x = {**x}
        start = {**x}
        crossed = pp.run_step(u, seconds)
        failed = rows[-1]["failed"] if rows else np.zeros(len(CASES), dtype=bool)
        steady, _ = pp.settle_temperatures({**pp.x}, u)  # where ProgPy's are heading
        rows.append({"start": start, "end": {**pp.x}, "steady": steady, "failed": failed | crossed,
                     "tau": tau})
    return traces, rows


@pytest.fixture(scope="module")
def both():
    if not (APPS / "reconf-kind").exists():
        pytest.fail(f"{APPS / 'reconf-kind'} missing: build the release apps first")
    return run_both()


def reconf_state(row):
    return {"A": float(row["impeller_area"]), "rRadial": float(row["r_radial"]),
            "rThrust": float(row["r_thrust"]), "Tt": float(row["thrust_temperature_k"]),
            "Tr": float(row["radial_temperature_k"]), "To": float(row["oil_temperature_k"]),
            "w": float(row["speed_rad_s"]), "failed": row["failed"] == "1"}


def test_failure_steps_agree(both):
    traces, rows = both
    for c, trace in enumerate(traces):
        ours = [reconf_state(r)["failed"] for r in trace[1:]]
        theirs = [bool(r["failed"][c]) for r in rows]
        assert any(theirs), f"case {c}: no limit is passed in ProgPy's run (the test lost its point)"
        assert ours.index(True) == theirs.index(True), (c, ours, theirs)


def wear_bounds(c, t, row, ours_prev, ours):
    """The bounds of the module's docstring for case c after step t."""
    s, e = row["start"], row["end"]
    seconds = STEP_HOURS * 3600.0
    transient = TRANSIENT_S / seconds
    q_fall = abs(s["Q"][c] ** 2 - e["Q"][c] ** 2) / s["Q"][c] ** 2
    dA = abs(ours_prev["A"] - ours["A"])
    w2_pp = abs(e["w"][c] ** 2 - s["w"][c] ** 2) / s["w"][c] ** 2
    w2_rc = abs(ours["w"] ** 2 - s["w"][c] ** 2) / s["w"][c] ** 2
    g = {k: math.log(ours[k] / ours_prev[k]) for k in ("rRadial", "rThrust")}
    return {"A": dA * (q_fall + transient),
            "rRadial": g["rRadial"] * (w2_pp + w2_rc + transient),
            "rThrust": g["rThrust"] * (w2_pp + w2_rc + transient)}


def test_capacity_is_the_flow_at_the_speed_limit(both):
    """Where reconf's pump is asked for more than its capacity, ProgPy's pump
    passing that capacity turns at the speed limit (the capacity's w)."""
    traces, rows = both
    checked = 0
    for c, trace in enumerate(traces):
        for t, row in enumerate(rows):
            if reconf_state(trace[t])["failed"]:
                break
            if CASES[c]["loads"][t] > float(trace[t]["capacity"]):
                # Exact where both start from one state (step 0); later, A
                # differs by the wear bound, and w ~ A^(-1/2) at most.
                a_rc, a_pp = reconf_state(trace[t])["A"], row["start"]["A"][c]
                tol = 1e-9 if t == 0 else abs(a_rc - a_pp) / a_rc
                w = row["start"]["w"][c]
                assert abs(w - MAX_SPEED) <= tol * MAX_SPEED, (c, t, w, tol)
                checked += 1
    assert checked >= 3


def test_wear_agrees_within_the_bound(both):
    traces, rows = both
    for c, trace in enumerate(traces):
        err = {"A": 0.0, "rRadial": 0.0, "rThrust": 0.0}  # accumulated bounds
        for t, row in enumerate(rows):
            ours_prev, ours = reconf_state(trace[t]), reconf_state(trace[t + 1])
            if ours["failed"]:  # reconf's pump stops at the limit, ProgPy's runs on
                break
            b = wear_bounds(c, t, row, ours_prev, ours)
            err["A"] += b["A"]
            err["rRadial"] += b["rRadial"]
            err["rThrust"] += b["rThrust"]
            theirs = {k: row["end"][k][c] for k in ("A", "rRadial", "rThrust")}
            # A: an absolute bound on its wear; r: on the log of its growth.
            assert abs(ours["A"] - theirs["A"]) <= err["A"], (c, t, ours["A"], theirs["A"], err)
            for k in ("rRadial", "rThrust"):
                d = abs(math.log(ours[k] / theirs[k]))
                assert d <= err[k], (c, t, k, ours[k], theirs[k], d, err[k])
            # The bound is tight enough to matter: a tenth of the step's wear.
            assert b["A"] <= 0.1 * abs(ours_prev["A"] - ours["A"]) + 1e-12


def test_temperatures_agree_within_the_lag(both):
    traces, rows = both
    seconds = STEP_HOURS * 3600.0
    for c, trace in enumerate(traces):
        for t, row in enumerate(rows):
            ours_prev, ours = reconf_state(trace[t]), reconf_state(trace[t + 1])
            if ours["failed"] or (t > 0 and ours_prev["failed"]):
                break
            tau = row["tau"][c]
            s, e = row["start"], row["end"]
            # Steady, each rise is a sum of heats r w^2 times constants:
            # the two operating points' rises differ by the heats' ratios.
            ratios = [ours["w"] ** 2 * ours[r] / (e["w"][c] ** 2 * e[r][c])
                      for r in ("rRadial", "rThrust")]
            heat = max(abs(q - 1.0) for q in ratios)
            # ProgPy's lag: its temperatures head from where the step starts
            # to their steady values at its end point (ProgPy's own fixed
            # point, S away). A first-order lag would leave S (e + f) of it
            # (f = tau / step, e = exp(-1 / f)); the three temperatures are
            # coupled and the heat moves within the step, so the bound is the
            # whole of S: the quasi-steady error is at most the transient.
            # (Coupled, one temperature can overshoot by what another
            # still has to travel: the largest S of the three bounds each.)
            travel = max(abs(row["steady"][k][c] - s[k][c]) for k in ("Tt", "Tr", "To"))
            for k in ("Tt", "Tr", "To"):
                rise = row["steady"][k][c] - TAMB
                bound = travel + rise * heat + 1e-6
                d = abs(ours[k] - e[k][c])
                # The steady values alone differ by the heats' ratio only.
                assert abs(ours[k] - row["steady"][k][c]) <= rise * heat + 1e-6, (c, t, k)
                assert d <= bound, (c, t, k, ours[k], e[k][c], d, bound)
