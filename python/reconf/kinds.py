"""Unit kinds written in Python (docs/python.md, "Kinds in Python").

A kind is a failure model of one type of unit. Subclass `Kind`, describe its
scenario keys, state and parameter dimensions in class attributes, write its
step, capacity and (optionally) failed as numpy code vectorised over
particles, and pass an instance to `reconf.Scenario(text, kinds=[...])` or
`reconf.load(path, kinds=[...])`: the scenario's groups may then say
`kind = <its name>`, and the C planner, the chain, the particle filter and
the simulation call its methods through the extension (kinds.c).

An error in a method (an exception, a result of the wrong shape or dtype, a
NaN, an infinity or a negative value) stops the library's call and raises
`reconf.KindError` naming the kind and the call.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ._reconf import InputError, KindTable

__all__ = ["Kind", "Key", "State", "Param"]

# kind.h's rc_range_t and rc_reading_t, by name.
_RANGES = {"nonneg": 0, "positive": 1, "fraction": 2, "unit": 3, "efficiency": 4}
_READINGS = {None: 0, "normal": 1, "log_normal": 2}


@dataclass(frozen=True)
class Key:
    """A scenario key: its values are numbers in a unit's section (or the
    group's, for every unit). `lo` is the smallest non-zero value allowed (0:
    none), `hi` the largest; `range` one of nonneg (>= 0), positive (> 0),
    fraction (0 <= x < 1), unit (0 <= x <= 1), efficiency (0 < x <= 1)."""

    name: str
    unit: str
    default: float
    meaning: str = ""
    lo: float = 0.0
    hi: float = 1e6
    range: str = "nonneg"
    group_wide: bool = False


@dataclass(frozen=True)
class State:
    """A state dimension: its value at step 0 is key `initial`; a sensor
    reads it with `reading` None (not read), "normal" (r = x + N(0, s^2)) or
    "log_normal" (r = x exp(N(0, s^2))), s being key `noise`."""

    label: str
    unit: str
    initial: str
    reading: Optional[str] = None
    noise: Optional[str] = None


@dataclass(frozen=True)
class Param:
    """A parameter dimension: drawn from a normal prior of mean key `mean` and
    standard deviation key `sd`, clamped at 0 (Eq. 21); constant along a
    mission."""

    label: str
    unit: str
    mean: str
    sd: str


class Kind:
    """A unit kind in Python. Class attributes:

    name, summary, capacity_unit ("kW", "m^3/h"), delivers (the stage its
    groups supply: "electrical" or "shaft"), keys (Key), states (State),
    params (Param), rating (the name of the key that weights a unit's share
    of its group's demand).

    Methods, vectorised over the n particles of a set (every array float64
    unless said; `keys` maps each key's name to its value: a float for one
    unit, a float64 array (units,) for a group's step; read-only):

    step(x, theta, load, fraction, running, keys) -> states (units, states, n)
        One mission step of a group's units. x (units, states, n) the states
        at its start (a fresh array you may change and return), theta (units,
        params, n), load and fraction (units, n): the share of the group's
        demand each unit carries, in capacity_unit and as a fraction (0 when
        off or failed), running (units,) bool: commanded on.
    capacity(x, keys) -> (n,): what one running unit in states x (states, n)
        can deliver.
    failed(x, keys) -> bool (n,): whether it has failed (carries nothing). Leave
        it None when units of the kind never fail outright.
    wear_range(d, keys) -> None or (new, failed): where state d measures wear.
    check(keys, steps, max_load) -> None or a str saying why the unit's
        numbers do not work over a mission of `steps` steps at up to max_load.
    new_capacity(keys), worst_capacity(keys) -> float: bounds on capacity (a
        new unit's; the worst reachable, 0 unless you know better).
    point_step(x, theta, load, fraction, running, keys) -> (states,): one
        unit's point estimate (rollouts); by default step() with one unit and
        one particle.

    Every returned value must be finite and >= 0 (the library's particle
    sets hold no other states)."""

    name: str = ""
    summary: str = ""
    capacity_unit: str = "kW"
    delivers: str = "shaft"
    keys: Sequence[Key] = ()
    states: Sequence[State] = ()
    params: Sequence[Param] = ()
    rating: str = ""
    failed: Any = None

    def step(self, x, theta, load, fraction, running, keys):
        raise NotImplementedError(f"kind {self.name!r} has no step()")

    def capacity(self, x, keys):
        raise NotImplementedError(f"kind {self.name!r} has no capacity()")

    def wear_range(self, d: int, keys: Mapping[str, float]):
        return None

    def check(self, keys: Mapping[str, float], steps: int, max_load: float):
        return None

    def new_capacity(self, keys: Mapping[str, float]) -> float:
        x0 = np.array([[keys[s.initial]] for s in self.states], dtype=float)
        return float(np.asarray(self.capacity(x0, keys)).reshape(-1)[0])

    def worst_capacity(self, keys: Mapping[str, float]) -> float:
        return 0.0

    def point_step(self, x, theta, load, fraction, running, keys):
        group = {k: np.array([v]) for k, v in keys.items()}
        out = self.step(x[None, :, None].copy(), theta[None, :, None], np.array([[load]]),
                        np.array([[fraction]]), np.array([bool(running)]), group)
        return np.asarray(out)[0, :, 0]

    # --- The C table ---

    def _refuse(self, why: str) -> InputError:
        err = InputError(f"kind {self.name!r}: {why}")
        err.status, err.code = "RC_E_INVALID_ARG", 1
        return err

    def _key_rows(self):
        rows, names = [], []
        for k in self.keys:
            if not isinstance(k, Key):
                raise self._refuse("keys must be reconf.Key")
            if k.name in names:
                raise self._refuse(f"two keys named {k.name!r}")
            if k.range not in _RANGES:
                raise self._refuse(f"key {k.name!r}: range must be one of {', '.join(_RANGES)}")
            v = float(k.default)
            ok = {"nonneg": v >= 0, "positive": v > 0, "fraction": 0 <= v < 1,
                  "unit": 0 <= v <= 1, "efficiency": 0 < v <= 1}[k.range]
            if not (math.isfinite(v) and ok and (v == 0 or k.lo <= v) and v <= k.hi):
                raise self._refuse(f"key {k.name!r}: default {v} is outside its range "
                                   f"({k.range}, limits {k.lo} .. {k.hi})")
            names.append(k.name)
            rows.append((k.name, k.unit, k.meaning or k.name, _RANGES[k.range], float(k.lo),
                         float(k.hi), bool(k.group_wide), v))
        return rows, names

    def table(self) -> KindTable:
        """The C kind table whose functions call this object's methods (the
        scenario calls it; each scenario has its own)."""
        if not isinstance(self.name, str) or not self.name:
            raise InputError("a reconf.Kind needs a name")
        rows, names = self._key_rows()

        def index(key: Optional[str], what: str) -> int:
            if key not in names:
                raise self._refuse(f"{what} names no key ({key!r})")
            return names.index(key)

        states = []
        for s in self.states:
            if s.reading not in _READINGS:
                raise self._refuse(f"state {s.label!r}: reading must be None, 'normal' or "
                                   "'log_normal'")
            noise = index(s.noise, f"state {s.label!r}'s noise") if s.reading else 0
            states.append((s.label, s.unit, index(s.initial, f"state {s.label!r}'s initial"),
                           _READINGS[s.reading], noise))
        params = [(p.label, p.unit, index(p.mean, f"parameter {p.label!r}'s mean"),
                   index(p.sd, f"parameter {p.label!r}'s sd")) for p in self.params]
        return KindTable(self, self.name, self.summary or self.name, self.capacity_unit,
                         self.delivers, rows, states, params, index(self.rating, "rating"),
                         self.failed is not None)
