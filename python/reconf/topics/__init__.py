"""The reconf channels as JSON topics, for Foxglove (docs/deployment.md,
"Watching a run in Foxglove").

One topic per channel the daemon uses: "/reconf/<name>" on the LCM channel
"RECONF_<NAME>", with the JSON Schema <name>.json of this directory. The
schemas are written once, here: reconf-decisions --mcap embeds the same
files (apps/topics_json.c), and message_dict below is driven by them, so the
live bridge (reconf.foxglove_bridge) publishes what the MCAP file holds.

A message's JSON object has the schema's properties, each the LCM field of
that name: numbers as they are (NaN and infinities as null), the system
fingerprint as 16 hex digits (a JSON number loses bits above 2^53); a
health estimate carries, instead of its particles, "state_quartiles": for
every state dimension the weighted 25th, 50th and 75th percentiles
(weighted_quartiles).
"""
from __future__ import annotations

import json
import math
from importlib import resources
from typing import Any, Dict, List, Optional, Sequence

NAMES = ("mission", "health", "decision", "status", "advice")
# the generated LCM type of each topic (reconf.lcmtypes)
LCM_TYPES = {"mission": "mission_t", "health": "health_estimate_t", "decision": "decision_t",
             "status": "status_t", "advice": "advice_t"}
QUARTILES = (0.25, 0.5, 0.75)
HEX64 = "^[0-9a-f]{16}$"


def topic(name: str) -> str:
    return "/reconf/" + name


def default_channel(name: str) -> str:
    return "RECONF_" + name.upper()


def schema_text(name: str) -> str:
    """The JSON Schema of a topic, as the file holds it."""
    if name not in NAMES:
        raise ValueError(f"no topic {name!r} (one of {', '.join(NAMES)})")
    return resources.files(__name__).joinpath(name + ".json").read_text(encoding="utf-8")


def schema(name: str) -> Dict[str, Any]:
    return json.loads(schema_text(name))


def weighted_quartiles(values: Sequence[float], weights: Sequence[float]) -> List[Optional[float]]:
    """apps/topics_json.c's topics_weighted_quartiles: the (value, weight)
    pairs sorted by value then weight; with w_i the weights over their
    total and S_i their running sum, particle i stands at
    p_i = (S_i - w_i/2 - w_0/2) / (1 - w_0/2 - w_last/2), and each quartile
    interpolates linearly between the particles around it (equal weights:
    p_i = i/(n-1), the library's rc_particles_state_quantile). The same
    operations in the same order as the C code, one addition at a time
    (Python's sum() of floats is compensated and would differ in the last
    bit). None for all three when a value or weight is not finite, a weight
    is negative or the total is not positive."""
    pairs = list(zip(values, weights))
    if not pairs or any(not (math.isfinite(v) and math.isfinite(w) and w >= 0.0)
                        for v, w in pairs):
        return [None, None, None]
    pairs.sort()
    total = 0.0
    for _, w in pairs:
        total += w
    if not (total > 0.0 and math.isfinite(total)):
        return [None, None, None]
    x_last = pairs[-1][0]
    w0 = pairs[0][1] / total
    span = 1.0 - w0 / 2.0 - pairs[-1][1] / total / 2.0
    out: List[Optional[float]] = []
    if len(pairs) > 1 and span > 0.0:
        cum, p_prev, x_prev = 0.0, 0.0, pairs[0][0]
        for i, (x, w) in enumerate(pairs):
            wi = w / total
            cum += wi
            p = (cum - wi / 2.0 - w0 / 2.0) / span
            while len(out) < len(QUARTILES) and QUARTILES[len(out)] <= p:
                q = QUARTILES[len(out)]
                out.append(x if i == 0 else x_prev + (q - p_prev) * (x - x_prev) / (p - p_prev))
            if len(out) == len(QUARTILES):
                break
            p_prev, x_prev = p, x
    while len(out) < len(QUARTILES):
        out.append(x_last)
    return out


def system_names(scenario) -> Dict[str, Any]:
    """What labels an estimate's dimensions, from a reconf.Scenario: its
    fingerprint, each state dimension's label ("E1 leak_area_m2") and wear
    range ((new, failed) or None), as reconf-decisions --scenario does."""
    return {"fingerprint": scenario.fingerprint, "state_labels": list(scenario.state_labels),
            "wear_ranges": list(scenario.wear_ranges)}


def _state_quartiles(msg, names: Optional[Dict[str, Any]] = None) -> List[Dict[str, Any]]:
    n = msg.particle_count
    weights = list(msg.weights) if msg.weight_count > 0 else [1.0] * n
    labelled = names is not None and \
        msg.system_fingerprint % (1 << 64) == names["fingerprint"] and \
        msg.state_dim == len(names["state_labels"])
    rows = []
    for d in range(msg.state_dim):
        q25, median, q75 = weighted_quartiles(list(msg.states[d])[:n], weights)
        row: Dict[str, Any] = {"dim": d}
        if labelled:
            row["label"] = names["state_labels"][d]
            wear = names["wear_ranges"][d]
            if wear is not None:
                row["new_value"], row["failed_value"] = float(wear[0]), float(wear[1])
        row.update({"q25": q25, "median": median, "q75": q75})
        rows.append(row)
    return rows


def _value(prop: Dict[str, Any], v: Any) -> Any:
    kind = prop["type"]
    if kind == "array":
        return [_value(prop["items"], x) for x in v]
    if prop.get("pattern") == HEX64:
        return format(int(v) % (1 << 64), "016x")
    if kind == "boolean":
        return bool(v)
    if kind == "integer":
        return int(v)
    if kind == "string":
        return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)
    v = float(v)
    return v if math.isfinite(v) else None


def message_dict(name: str, msg, schemas: Optional[Dict[str, Dict[str, Any]]] = None,
                 names: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """The JSON object of a decoded LCM message (reconf.lcmtypes) of topic
    `name`, as reconf-decisions --mcap writes it (with `names`, from
    system_names, as it writes it with --scenario)."""
    props = (schemas[name] if schemas else schema(name))["properties"]
    out: Dict[str, Any] = {}
    for key, prop in props.items():
        if key == "state_quartiles":
            out[key] = _state_quartiles(msg, names)
        else:
            out[key] = _value(prop, getattr(msg, key))
    return out


def message_json(name: str, msg, schemas: Optional[Dict[str, Dict[str, Any]]] = None,
                 names: Optional[Dict[str, Any]] = None) -> bytes:
    return json.dumps(message_dict(name, msg, schemas, names), allow_nan=False,
                      separators=(",", ":")).encode("utf-8")
