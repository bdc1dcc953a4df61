"""A ProgPy PrognosticsModel as a reconf kind (docs/python.md, "ProgPy models
as kinds"): no port, the model's own next_state steps the particles.

A mission step of a group is `substeps` calls of the model's next_state at
`dt` seconds (ProgPy's explicit Euler, as its simulate_to does), vectorised
over the particles (one array per state), each followed by apply_limits.
The model's inputs come from a function of each unit's load share; the
model's states that reconf does not track are held at their initial values;
states named as parameters are reconf parameters (drawn from a prior, never
changed: CentrifugalPumpWithWear's wear rates wA, wRadial, wThrust). A unit
has failed when any of the model's threshold_met events is true; what it
can deliver comes from a function of its states.
"""
from __future__ import annotations

from typing import Callable, Mapping, Optional, Sequence

import numpy as np

from .kinds import Key, Kind, Param, State

__all__ = ["progpy_kind"]


def progpy_kind(model, *, name: str, inputs: Callable, capacity: Callable, rating_kw: float,
                states: Optional[Sequence[str]] = None, params: Mapping[str, tuple] = None,
                dt: float = 1.0, substeps: int = 1, capacity_unit: str = "kW",
                delivers: str = "shaft", units: Mapping[str, str] = None,
                summary: str = "") -> Kind:
    """A reconf.Kind whose step is `model`'s next_state.

    model: a progpy PrognosticsModel object (its parameters as set).
    inputs(load, fraction, running, keys) -> dict of the model's inputs, each
        a number or an array (n,), for one unit: load its share in
        capacity_unit, fraction that share of the group's demand, running a
        bool, keys the unit's key values.
    capacity(x, keys) -> (n,): what a unit in model states x (a dict of
        arrays (n,): every state of the model) can deliver.
    rating_kw: the default of key `rating` (the weight of a unit's share).
    states: the model states reconf tracks (at most 8; default all those
        not in params), read by no sensor; their keys `x0_<state>` default to
        the model's initial state (model.initialize with the inputs at no
        load).
    params: {state: (mean, sd)}: model states that are reconf parameters.
    dt, substeps: a mission step is substeps steps of dt seconds.
    units: {state: unit} for labels (default "1").
    """
    params = dict(params or {})
    u0 = inputs(np.zeros(1), np.zeros(1), True, {"rating": rating_kw})
    x0 = {k: float(np.ravel(v)[0]) for k, v in dict(model.initialize(u0)).items()}
    all_states = list(model.states)
    tracked = list(states) if states is not None else [s for s in all_states if s not in params]
    missing = [s for s in list(tracked) + list(params) if s not in all_states]
    if missing:
        raise ValueError(f"progpy_kind {name!r}: {', '.join(missing)} not states of the model")
    units = dict(units or {})
    key_list = [Key("rating", capacity_unit, rating_kw, "weight of the unit's share", 0.0, 1e9,
                    "positive")]
    for s in tracked:
        key_list.append(Key(f"x0_{s}", units.get(s, "1"), abs(x0[s]),
                            f"{s} at step 0 (ProgPy state)", 0.0, 1e12))
    for p, (mean, sd) in params.items():
        key_list += [Key(f"{p}_mean", "1", float(mean), f"prior mean of {p}", 0.0, 1e12),
                     Key(f"{p}_sd", "1", float(sd), f"prior sd of {p}", 0.0, 1e12)]
    held = {s: x0[s] for s in all_states if s not in tracked and s not in params}
    step_dt, count = float(dt), int(substeps)

    class ProgPyKind(Kind):
        pass

    k = ProgPyKind()
    k.name, k.summary = name, summary or f"ProgPy {type(model).__name__} (next_state, dt {dt} s)"
    k.capacity_unit, k.delivers, k.rating = capacity_unit, delivers, "rating"
    k.keys = tuple(key_list)
    k.states = tuple(State(s, units.get(s, "1"), f"x0_{s}") for s in tracked)
    k.params = tuple(Param(p, "1", f"{p}_mean", f"{p}_sd") for p in params)

    def model_states(x, theta):
        """The model's full state, as a dict of arrays (n,)."""
        n = x.shape[-1]
        full = {s: np.full(n, v) for s, v in held.items()}
        full.update({s: x[i] for i, s in enumerate(tracked)})
        full.update({p: theta[i] for i, p in enumerate(params)})
        return full

    def advance(x, theta, load, fraction, running, keys):
        """One mission step of one unit: x (states, n) -> (states, n)."""
        if not running:
            return x
        state = model.StateContainer(model_states(x, theta))
        u = inputs(load, fraction, running, keys)
        for _ in range(count):
            state = model.apply_limits(model.next_state(state, u, step_dt))
        return np.array([np.ravel(state[s]) for s in tracked], dtype=float)

    def step(self, x, theta, load, fraction, running, keys):
        out = np.empty_like(x)
        for u in range(x.shape[0]):
            unit_keys = {name_: float(v[u]) for name_, v in keys.items()}
            out[u] = advance(x[u], theta[u], load[u], fraction[u], bool(running[u]), unit_keys)
        return out

    def point_step(self, x, theta, load, fraction, running, keys):
        return advance(x[:, None], theta[:, None], np.array([load]), np.array([fraction]),
                       bool(running), keys)[:, 0]

    def capacity_(self, x, keys):
        # theta is not known here: parameters are held at their prior means
        theta = np.array([[keys[f"{p}_mean"]] * x.shape[-1] for p in params]).reshape(
            len(params), x.shape[-1])
        return np.asarray(capacity(model_states(x, theta), keys), dtype=float)

    def failed(self, x, keys):
        theta = np.array([[keys[f"{p}_mean"]] * x.shape[-1] for p in params]).reshape(
            len(params), x.shape[-1])
        met = model.threshold_met(model.StateContainer(model_states(x, theta)))
        return np.logical_or.reduce([np.ravel(v) for v in met.values()]).astype(bool)

    def new_capacity(self, keys):
        return keys["rating"]

    ProgPyKind.step, ProgPyKind.point_step = step, point_step
    ProgPyKind.capacity, ProgPyKind.failed, ProgPyKind.new_capacity = capacity_, failed, new_capacity
    return k
