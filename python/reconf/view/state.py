"""What the live page shows, kept bounded: the mission, the applied and
planned configuration per step, the last decisions, each unit's weighted
quartiles per step and the daemon's last heartbeat (docs/deployment.md,
"The live page"). One LCM thread calls `receive`; the HTTP threads call
`snapshot`; a lock keeps them apart."""
from __future__ import annotations

import collections
import math
import threading
import time
from typing import Any, Callable, Dict, List, Optional

import numpy as np

from . import bounded
from .. import topics

# A heartbeat older than this is "no heartbeat" (reconfd beats at 1 Hz).
SILENCE_S = 3.0
DECISIONS_KEPT = 32  # the last decisions, for their alternatives and latency
CHANNEL_TYPES = {
    "RECONF_MISSION": "mission_t",
    "RECONF_HEALTH": "health_estimate_t",
    "RECONF_DECISION": "decision_t",
    "RECONF_STATUS": "status_t",
}
STATUS_COUNTERS = (
    "rejected_malformed", "rejected_no_mission", "rejected_wrong_mission",
    "rejected_old_sequence", "rejected_step_backwards", "rejected_other_system",
    "rejected_invalid", "stale", "superseded", "missing",
    "rejected_mission_unauthorized", "rejected_mission_invalid",
)


def weighted_quartiles(x: np.ndarray, w: Optional[np.ndarray]) -> List[float]:
    """The 25th, 50th and 75th percentiles of `x` under weights `w` (None:
    equal): reconf.topics' rule, the Foxglove topics' own (sorted, particle
    i stands at p_i = (S_i - w_i/2 - w_0/2) / (1 - w_0/2 - w_last/2), S_i its
    running normalised weight, and a quantile interpolates linearly between
    them; equal weights: the library's rc_particles_state_quantile,
    reconf-sim's quartile columns), so the page and a recording show the
    same numbers. NaN where there is none."""
    if x.size == 0:
        return [math.nan] * 3
    weights = [1.0] * x.size if w is None else [float(v) for v in w]
    return [math.nan if v is None else v
            for v in topics.weighted_quartiles([float(v) for v in x], weights)]


def _finite(v: float) -> Optional[float]:
    return float(v) if math.isfinite(v) else None


class ViewState:
    """The bounded state behind the page. `names` gives the system's
    unit, configuration and failure-level names from a scenario (see
    __main__), used only for messages whose system fingerprint is its."""

    def __init__(self, names: Optional[Dict[str, Any]] = None,
                 clock: Callable[[], float] = time.monotonic):
        self._lock = threading.Lock()
        self._clock = clock
        self._names = names or {}
        self._mission: Optional[Dict[str, Any]] = None
        self._applied: Dict[int, Dict[str, Any]] = {}
        self._decisions: "collections.deque[Dict[str, Any]]" = collections.deque(
            maxlen=DECISIONS_KEPT)
        self._quartiles: Dict[int, List[List[float]]] = {}
        self._estimate: Optional[Dict[str, Any]] = None
        self._status: Optional[Dict[str, Any]] = None
        self._status_at: Optional[float] = None
        self._heard_at: Optional[float] = None
        self._fingerprint: Optional[int] = None
        self._learned_names: Dict[int, str] = {}
        self._packets = {t: 0 for t in CHANNEL_TYPES.values()}
        self._refused = 0
        self._last_refusal = ""

    # --- receiving ---

    def receive(self, channel: str, raw: bytes) -> None:
        """One LCM packet: checked against the bounds, decoded, kept."""
        type_name = CHANNEL_TYPES.get(channel)
        if type_name is None:
            return
        try:
            msg = bounded.decode(type_name, raw)
        except (bounded.Rejected, ValueError, UnicodeDecodeError) as err:
            with self._lock:
                self._refused += 1
                self._last_refusal = str(err)[:200]
            return
        with self._lock:
            self._heard_at = self._clock()
            self._packets[type_name] += 1
            try:
                getattr(self, "_on_" + type_name)(msg)
            except (TypeError, ValueError, IndexError, OverflowError) as err:
                # a message well-formed in its bytes but not in its values
                # (say a NaN weight sum): counted, and the listener goes on
                self._refused += 1
                self._last_refusal = f"{type_name}: {err}"[:200]

    def _start_mission(self, mission_id: str) -> None:
        self._applied.clear()
        self._quartiles.clear()
        self._decisions.clear()
        self._estimate = None
        self._mission = {"id": mission_id, "speed": [], "sd": [], "total_steps": 0}

    def _on_mission_t(self, m) -> None:
        first = m.first_step
        if self._mission is None or m.mission_id != self._mission["id"]:
            self._start_mission(m.mission_id)
        elif first == 0:
            self._mission.update(speed=[], sd=[])
        mission = self._mission
        total = max(0, min(m.total_steps, bounded.MAX_STEPS))
        speed = (mission["speed"] + [None] * total)[:total]
        sd = (mission["sd"] + [None] * total)[:total]
        for k in range(m.speed_count):
            s = first + k
            if 0 <= s < total:
                speed[s] = _finite(m.speed_mps[k])
                sd[s] = _finite(m.speed_sd_mps[k]) if m.speed_sd_count else None
        mission.update(total_steps=total, speed=speed, sd=sd,
                       sea_states=m.sea_state_count, updated_from=first)

    def _on_decision_t(self, d) -> None:
        self._fingerprint = d.system_fingerprint % (1 << 64)
        if 0 <= d.configuration < bounded.MAX_CONFIGURATIONS:
            self._learned_names[d.configuration] = d.configuration_name
        entry = {
            "mission_id": d.mission_id, "step": d.step, "sequence": d.health_sequence,
            "configuration": d.configuration, "configuration_name": d.configuration_name,
            "unit_on": list(d.unit_on), "predicted_risk": _finite(d.predicted_risk),
            "plan": list(d.plan_configuration),
            "plan_risk": [_finite(r) for r in d.plan_risk],
            "iterations": d.iterations, "nodes": d.nodes, "decision_s": _finite(d.decision_s),
            "alternatives": [
                {"configuration": d.alternative_configuration[k],
                 "visits": d.alternative_visits[k],
                 "value": _finite(d.alternative_value[k]),
                 "risk": _finite(d.alternative_continuation_risk[k]),
                 "success": _finite(d.alternative_continuation_success[k]),
                 "exact": d.alternative_exact[k]}
                for k in range(d.alternative_count)],
            "status_code": d.status_code, "status_text": d.status_text,
        }
        self._decisions.append(entry)
        if self._mission is not None and d.mission_id == self._mission["id"] and \
                0 <= d.step < bounded.MAX_STEPS:
            self._applied[d.step] = {"configuration": d.configuration,
                                     "name": d.configuration_name,
                                     "risk": entry["predicted_risk"],
                                     "status_code": d.status_code}

    def _on_health_estimate_t(self, h) -> None:
        self._fingerprint = h.system_fingerprint % (1 << 64)
        weights = np.asarray(h.weights, dtype=float) \
            if h.weight_count and h.weight_count == h.particle_count else None
        if weights is not None and not (np.all(np.isfinite(weights)) and
                                        np.all(weights >= 0) and weights.sum() > 0):
            weights = None  # reconfd refuses such an estimate; show it unweighted
        quart = []
        for d in range(h.state_dim):
            x = np.asarray(h.states[d], dtype=float)
            ok = np.isfinite(x)
            quart.append([_finite(v) for v in weighted_quartiles(
                x[ok], None if weights is None else weights[ok])])
        if self._mission is not None and h.mission_id == self._mission["id"] and \
                0 <= h.step < bounded.MAX_STEPS:
            self._quartiles[h.step] = quart
        self._estimate = {"step": h.step, "sequence": h.sequence,
                          "particles": h.particle_count, "mission_id": h.mission_id}

    def _on_status_t(self, s) -> None:
        self._status_at = self._clock()
        if s.mission_known and (self._mission is None or self._mission["id"] != s.mission_id):
            # started after the mission message: its id and length from the
            # heartbeat, the speeds unknown until an update says them
            self._start_mission(s.mission_id)
            total = max(0, min(s.mission_steps, bounded.MAX_STEPS))
            self._mission.update(total_steps=total, speed=[None] * total, sd=[None] * total,
                                 sea_states=0, updated_from=None)
        self._status = {
            "alive": bool(s.alive), "instance": s.instance, "accepted": s.accepted,
            "rejected": s.rejected, "mission_known": bool(s.mission_known),
            "mission_id": s.mission_id, "health_received": s.health_received,
            "decisions": s.decisions, "planned": s.planned, "fallbacks": s.fallbacks,
            "deadline_overruns": s.deadline_overruns,
            "last_latency_ms": _finite(s.last_latency_ms),
            "max_latency_ms": _finite(s.max_latency_ms),
            "last_estimate_age_ms": _finite(s.last_estimate_age_ms),
            "queued": s.queued, "planning": bool(s.planning),
            "counters": {k: getattr(s, k) for k in STATUS_COUNTERS},
            "last_error": s.last_error,
        }

    # --- the page's JSON ---

    def _system(self) -> Dict[str, Any]:
        """Names from the scenario when the messages are its system's;
        otherwise what the messages say (configuration names learned from
        decisions, units numbered)."""
        n = self._names
        matches = bool(n) and self._fingerprint is not None and \
            n.get("fingerprint") == self._fingerprint
        if matches:
            return {"source": "scenario", "units": n["units"], "groups": n["groups"],
                    "state_labels": n["state_labels"], "wear_ranges": n["wear_ranges"],
                    "configurations": n["configurations"]}
        dims = len(self._quartiles[max(self._quartiles)]) if self._quartiles else 0
        names = [self._learned_names.get(c, "") for c in range(
            max(self._learned_names) + 1 if self._learned_names else 0)]
        note = "messages" if not n else (
            "messages (the scenario's fingerprint is not the messages' system's)"
            if self._fingerprint is not None else "scenario, when a message confirms it")
        return {"source": note, "units": [], "groups": [],
                "state_labels": [f"state {d + 1}" for d in range(dims)],
                "wear_ranges": [None] * dims, "configurations": names}

    def snapshot(self) -> Dict[str, Any]:
        """Everything the page draws, as JSON-ready values."""
        with self._lock:
            now = self._clock()
            age = None if self._status_at is None else now - self._status_at
            heard = None if self._heard_at is None else now - self._heard_at
            last = self._decisions[-1] if self._decisions else None
            timeline = self._timeline(last)
            return {
                "mission": None if self._mission is None else dict(self._mission),
                "timeline": timeline,
                "quartiles": {str(k): v for k, v in sorted(self._quartiles.items())},
                "estimate": self._estimate,
                "decision": last,
                "recent": [{"step": d["step"], "name": d["configuration_name"],
                            "decision_s": d["decision_s"], "status_code": d["status_code"]}
                           for d in list(self._decisions)[-8:]],
                "status": self._status,
                "heartbeat_age_s": age,
                "no_heartbeat": age is None or age > SILENCE_S,
                "heard_age_s": heard,
                "silent": heard is None or heard > SILENCE_S,
                "silence_s": SILENCE_S,
                "system": self._system(),
                "packets": dict(self._packets),
                "refused": self._refused,
                "last_refusal": self._last_refusal,
            }

    def _timeline(self, last: Optional[Dict[str, Any]]) -> List[Dict[str, Any]]:
        """Per step of the mission: the demand, the configuration applied
        (a decision for that step) or planned (the latest decision's plan),
        and its predicted risk."""
        if self._mission is None:
            return []
        rows = []
        current = last["step"] if last and last["mission_id"] == self._mission["id"] else -1
        for s in range(self._mission["total_steps"]):
            row = {"step": s, "speed": self._mission["speed"][s], "sd": self._mission["sd"][s],
                   "kind": "unknown", "configuration": None, "risk": None}
            if s in self._applied:
                a = self._applied[s]
                row.update(kind="applied", configuration=a["configuration"], risk=a["risk"],
                           name=a["name"], status_code=a["status_code"])
            if current >= 0 and s > current and s - current < len(last["plan"]):
                k = s - current
                row.update(kind="planned", configuration=last["plan"][k],
                           risk=last["plan_risk"][k], name=None)
            rows.append(row)
        return rows
