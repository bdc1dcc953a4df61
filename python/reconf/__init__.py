"""reconf: predictive reconfiguration by MCTS with Uncertainty Propagation.

The C library (planner, models, particle filter, closed-loop simulation) as
a CPython extension module, reconf._reconf; this file adds file loading and
the result types. docs/python.md in the repository describes the API.
"""
from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np

from ._reconf import (
    MAX_PARTICLES,
    MAX_STEPS,
    MAX_THREADS,
    MONITOR_STREAM,
    TRUTH_STREAM,
    Error,
    Filter,
    InputError,
    KindError,
    KindTable,
    Particles,
    Rng,
    Scenario,
    __version__,
    monitor_defaults,
    planner_defaults,
)
from . import _reconf
from .kinds import Key, Kind, Param, State
from .progpy_kind import progpy_kind

__all__ = [
    "Error", "InputError", "KindError", "Kind", "Key", "State", "Param", "KindTable",
    "progpy_kind", "Rng", "Scenario", "Particles", "Filter", "Plan", "Simulation",
    "load", "plan", "simulate", "planner_defaults", "monitor_defaults",
    "TRUTH_STREAM", "MONITOR_STREAM", "MAX_PARTICLES", "MAX_STEPS", "MAX_THREADS",
    "MAX_SCENARIO_BYTES", "__version__",
]

# The largest scenario file read, as the applications read (1 MiB).
MAX_SCENARIO_BYTES = 1 << 20


def _file_error(path: str, why: str) -> InputError:
    err = InputError(f"{path}: cannot read scenario: {why}")
    err.status, err.code = None, None  # raised here, not by the library
    return err


def load(path: "os.PathLike[str] | str", kinds=None) -> Scenario:
    """The scenario or system file at `path`, applied on top of the built-in
    reference (as reconf-sim --scenario); `kinds`: reconf.Kind objects its
    groups may name besides the built-in kinds. Only a regular file of at most
    MAX_SCENARIO_BYTES of UTF-8 text is read; a FIFO or device is refused
    without blocking. Raises InputError with the library's
    'path:line: [section] key: message' for bad contents."""
    path = os.fspath(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise _file_error(path, exc.strerror or str(exc)) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise _file_error(path, "not a regular file (a directory, FIFO, device or socket)")
    with os.fdopen(fd, "rb") as f:
        data = f.read(MAX_SCENARIO_BYTES + 1)
    if len(data) > MAX_SCENARIO_BYTES:
        raise _file_error(path, "file too large (1 MiB at most)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _file_error(path, f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return Scenario(text, path=path, kinds=kinds)


@dataclass(frozen=True)
class Plan:
    """One planner decision: the plan for every remaining step, this one first."""

    chosen: int                  # configuration to apply now (-1: the step allows none)
    configurations: List[str]    # names per remaining step ("none" for -1)
    indices: np.ndarray          # int64 configuration indices per remaining step
    predicted_risk: np.ndarray   # float64 step risk along the plan, full particle set
    predicted_summed_risk: float
    predicted_success: float     # fraction of particles never short on the plan
    predicted_steps_met: float   # expected steps before the first shortfall
    predicted_loss: float        # the objective's loss of the plan (no change penalties)
    tree_depth: int              # plan steps taken from tree nodes
    search_return: float         # the search's own return for the plan
    stats: Dict[str, Any]        # rc_planner_stats_t, field by field

    @property
    def chosen_name(self) -> str:
        return self.configurations[0]


def plan(scenario: Scenario, particles: Particles, **kwargs: Any) -> Plan:
    """Plan from `particles` (the estimate at the start of `step`) to the end
    of the mission with MCTSUP.

    Keywords: step=0 (0-based), previous (the configuration applied before:
    index, name or None for none; default the standard configuration, as
    reconf-sim's first step), rng=1 (a seed or an Rng), and every planner
    setting of planner_defaults() (the library's defaults for this particle
    count). Raises InputError for bad arguments, Error (status
    RC_E_DEADLINE) when a deadline passed before any answer."""
    return Plan(**_reconf.plan(scenario, particles, **kwargs))


@dataclass(frozen=True)
class Simulation:
    """A closed-loop mission: per-step arrays (index k is step k + 1) and totals."""

    step: np.ndarray              # int64, 1-based
    speed_mps: np.ndarray
    power_kw: np.ndarray
    configuration: np.ndarray     # int64 index applied (-1: none allowed)
    configuration_name: List[str]
    risk: np.ndarray              # the estimate's step risk after the step
    decision_s: np.ndarray
    true_short: np.ndarray        # int8: 1 / 0 for the true vehicle, -1 without one
    status: List[str]             # "planned", "deadline", ...
    state_quartiles: np.ndarray   # (steps, units, 3): q25, q50, q75 of each unit's state
    summed_risk: float
    last_risk: float
    success: bool                 # never short (monitor pf), or no risk (monitor none)
    short_steps: int
    first_short: Optional[int]    # 1-based
    unplannable: int
    decision_s_total: float
    estimate: Particles           # the estimate after the last step
    truth: Optional[Particles]    # the true vehicle after the last step (monitor pf)


def simulate(scenario: Scenario, **kwargs: Any) -> Simulation:
    """A closed-loop mission as reconf-sim runs it (the library's
    rc_sim_*): policy='standard' | 'greedy' | 'mctsup', monitor='pf' |
    'none', particles=100, seed=1, estimate=None (a Particles to start from
    instead of the prior sample), every planner setting of
    planner_defaults() (used by mctsup) and every monitor setting of
    monitor_defaults(). The same seed and settings give reconf-sim's run."""
    return Simulation(**_reconf.simulate(scenario, **kwargs))
