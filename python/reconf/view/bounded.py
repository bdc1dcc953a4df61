"""Bounded decoding of reconf's LCM messages, for the live page and the
Foxglove bridge.

lcm-gen's Python decoders trust the counts in a packet: a status with a
huge array count makes them loop or allocate without end. Every packet the
view receives is therefore walked here first, field by field, against the
message's layout (the .lcm files under lcmtypes/, repeated below and checked
against the generated classes by tests/python/test_view.py): its size, its
fingerprint, every count within its limit and within the bytes left, every
string 1..MAX_STRING bytes and NUL-terminated, no trailing bytes. Only a
packet that passes reaches the generated decoder.
"""
from __future__ import annotations

import struct
from typing import Dict, List, Tuple

from .. import lcmtypes

# Limits of the library (lib/include/reconf/system.h, particles.h): the
# largest count a field may carry.
MAX_STEPS = 64
MAX_UNITS = 16
MAX_CONFIGURATIONS = 1024
MAX_DIM = 2 * MAX_UNITS
MAX_PARTICLES = 100000
MAX_SEA_STATES = 8
# Strings: a mission id is at most 64 bytes, a configuration name 16 units'
# names; status texts and errors are shorter than this.
MAX_STRING = 4096

_SIZE = {"q": 8, "i": 4, "h": 2, "b": 1, "d": 8}

# (field, type, limit or array dimensions); type "s" is a string; a
# scalar's limit bounds it when it is used as an array count.
Field = Tuple[str, str, object]
SCHEMAS: Dict[str, List[Field]] = {
    "mission_t": [
        ("timestamp_us", "q", None), ("mission_id", "s", None),
        ("total_steps", "i", None), ("first_step", "i", None),
        ("speed_count", "i", MAX_STEPS), ("speed_mps", "d", ("speed_count",)),
        ("speed_sd_count", "i", MAX_STEPS), ("speed_sd_mps", "d", ("speed_sd_count",)),
        ("sea_state_count", "i", MAX_SEA_STATES),
        ("sea_state_weight", "d", ("sea_state_count",)),
        ("sea_state_speed_factor", "d", ("sea_state_count",)),
    ],
    "health_estimate_t": [
        ("timestamp_us", "q", None), ("sequence", "q", None), ("mission_id", "s", None),
        ("step", "i", None), ("system_fingerprint", "q", None),
        ("particle_count", "i", MAX_PARTICLES), ("state_dim", "i", MAX_DIM),
        ("param_dim", "i", MAX_DIM),
        ("states", "d", ("state_dim", "particle_count")),
        ("params", "d", ("param_dim", "particle_count")),
        ("weight_count", "i", MAX_PARTICLES), ("weights", "d", ("weight_count",)),
    ],
    "decision_t": [
        ("timestamp_us", "q", None), ("mission_id", "s", None), ("step", "i", None),
        ("health_sequence", "q", None), ("system_fingerprint", "q", None),
        ("configuration", "h", None), ("configuration_name", "s", None),
        ("unit_count", "h", MAX_UNITS), ("unit_on", "b", ("unit_count",)),
        ("predicted_risk", "d", None),
        ("plan_steps", "i", MAX_STEPS), ("plan_configuration", "h", ("plan_steps",)),
        ("plan_risk", "d", ("plan_steps",)),
        ("iterations", "q", None), ("nodes", "q", None), ("arena_bytes", "q", None),
        ("decision_s", "d", None),
        ("alternative_count", "h", MAX_CONFIGURATIONS),
        ("alternative_configuration", "h", ("alternative_count",)),
        ("alternative_visits", "q", ("alternative_count",)),
        ("alternative_value", "d", ("alternative_count",)),
        ("alternative_continuation_risk", "d", ("alternative_count",)),
        ("alternative_continuation_success", "d", ("alternative_count",)),
        ("alternative_exact", "h", ("alternative_count",)),
        ("status_code", "i", None), ("status_text", "s", None),
    ],
    "advice_t": [
        ("timestamp_us", "q", None), ("mission_id", "s", None), ("step", "i", None),
        ("health_sequence", "q", None), ("system_fingerprint", "q", None),
        ("reached", "b", None), ("success_before", "d", None), ("success", "d", None),
        ("lowered_m", "d", None), ("given_up_m", "d", None),
        ("added_steps", "i", None), ("changed_steps", "i", None),
        ("speed_count", "i", MAX_STEPS), ("speed_mps", "d", ("speed_count",)),
        ("plan_configuration", "h", ("speed_count",)), ("plan_risk", "d", ("speed_count",)),
        ("advice_s", "d", None),
    ],
    "status_t": [
        ("timestamp_us", "q", None), ("alive", "b", None), ("instance", "q", None),
        ("accepted", "q", None), ("rejected", "q", None),
        ("mission_known", "b", None), ("mission_id", "s", None),
        ("mission_session", "q", None), ("mission_steps", "i", None),
        ("last_sequence", "q", None), ("restored", "b", None),
        ("health_received", "q", None),
        ("rejected_malformed", "q", None), ("rejected_no_mission", "q", None),
        ("rejected_wrong_mission", "q", None), ("rejected_old_sequence", "q", None),
        ("rejected_step_backwards", "q", None), ("rejected_other_system", "q", None),
        ("rejected_invalid", "q", None), ("stale", "q", None), ("superseded", "q", None),
        ("missing", "q", None), ("queued", "i", None), ("planning", "b", None),
        ("missions_received", "q", None), ("rejected_mission_unauthorized", "q", None),
        ("rejected_mission_invalid", "q", None),
        ("decisions", "q", None), ("planned", "q", None), ("fallbacks", "q", None),
        ("deadline_overruns", "q", None),
        ("last_latency_ms", "d", None), ("max_latency_ms", "d", None),
        ("last_estimate_age_ms", "d", None), ("max_estimate_age_ms", "d", None),
        ("last_error", "s", None),
    ],
}


def max_bytes(type_name: str) -> int:
    """The largest packet of this type that fits every limit (the size check
    made before anything is read)."""
    total = 8
    limits = {f: lim for f, t, lim in SCHEMAS[type_name] if isinstance(lim, int)}
    for name, t, lim in SCHEMAS[type_name]:
        if t == "s":
            total += 4 + MAX_STRING
        elif isinstance(lim, tuple):
            n = 1
            for d in lim:
                n *= limits[d]
            total += n * _SIZE[t]
        else:
            total += _SIZE[t]
    return total


class Rejected(ValueError):
    """A packet that does not pass the bounds; the message says why."""


def check(type_name: str, raw: bytes) -> None:
    """Raise Rejected unless `raw` is a well-formed, bounded `type_name`."""
    cls = getattr(lcmtypes, type_name)
    if len(raw) > max_bytes(type_name):
        raise Rejected(f"{type_name}: {len(raw)} bytes, above {max_bytes(type_name)}")
    if raw[:8] != cls._get_packed_fingerprint():
        raise Rejected(f"{type_name}: not this type (fingerprint)")
    pos, end = 8, len(raw)
    counts: Dict[str, int] = {}
    for name, t, lim in SCHEMAS[type_name]:
        if t == "s":
            if end - pos < 4:
                raise Rejected(f"{type_name}.{name}: truncated")
            (n,) = struct.unpack_from(">I", raw, pos)
            pos += 4
            if n < 1 or n > MAX_STRING or n > end - pos or raw[pos + n - 1] != 0:
                raise Rejected(f"{type_name}.{name}: bad string length {n}")
            pos += n
        elif isinstance(lim, tuple):
            n = 1
            for d in lim:
                n *= counts[d]
            if n * _SIZE[t] > end - pos:
                raise Rejected(f"{type_name}.{name}: {n} values, beyond the packet")
            pos += n * _SIZE[t]
        else:
            if end - pos < _SIZE[t]:
                raise Rejected(f"{type_name}.{name}: truncated")
            (v,) = struct.unpack_from(">" + t, raw, pos)
            pos += _SIZE[t]
            if isinstance(lim, int):
                if v < 0 or v > lim:
                    raise Rejected(f"{type_name}.{name}: {v} outside 0..{lim}")
                counts[name] = v
    if pos != end:
        raise Rejected(f"{type_name}: {end - pos} trailing bytes")


def decode(type_name: str, raw: bytes):
    """The message, decoded by lcm-gen's decoder after check() passed."""
    check(type_name, raw)
    return getattr(lcmtypes, type_name).decode(raw)
