"""A reconf scenario as a POMDP for pomdp-py (docs/benchmark.md, "POMCP").

The state is one vehicle: the mission step, every unit's degradation state and
its model parameters. An action is a configuration the step allows. The
transition is reconf's failure models for one particle (Scenario.propagate),
the reward minus one when the vehicle falls short of the step's demand
(Scenario.short), and the observation the health monitor's reading of every
unit (Scenario.read), binned: POMCP matches observations exactly, so raw
readings (continuous) would give every simulation its own branch and leave
no particles below the root's children. Every function of the models comes
from the reconf package: nothing here re-implements them.
"""

import math
import random

import numpy as np
import pomdp_py

import reconf


class VehicleState(pomdp_py.State):
    """Step t (0-based; t == steps is the mission's end), the unit states
    and parameters as tuples of floats (hashable, as pomdp-py's particle
    beliefs need)."""

    def __init__(self, t, states, params, particles=None):
        self.t, self.states, self.params = t, states, params
        self._hash = hash((t, states, params))
        # The one-particle set of these values, made once: a simulated step
        # reads it three times (transition, reading, reward).
        self._particles = particles

    def __hash__(self):
        return self._hash

    def __eq__(self, other):
        return (isinstance(other, VehicleState) and self.t == other.t and
                self.states == other.states and self.params == other.params)

    def particles(self):
        if self._particles is None:
            self._particles = reconf.Particles(np.array(self.states)[:, None],
                                               np.array(self.params)[:, None])
        return self._particles


class Configuration(pomdp_py.Action):
    def __init__(self, index):
        self.index = index

    def __hash__(self):
        return self.index

    def __eq__(self, other):
        return isinstance(other, Configuration) and self.index == other.index


class Reading(pomdp_py.Observation):
    """The binned reading of every state dimension (a tuple of ints)."""

    def __init__(self, bins):
        self.bins = bins

    def __hash__(self):
        return hash(self.bins)

    def __eq__(self, other):
        return isinstance(other, Reading) and self.bins == other.bins


def bin_reading(values, width):
    """Each reading on a logarithmic grid of relative width `width` (0.1:
    bins 10% wide); readings at or below 0, and the NaN of a state the
    monitor does not read (a pump's flow, say), share bin None. width 0 or
    less: one bin for every reading (the tree ignores observations)."""
    if width <= 0.0:
        return ()
    scale = math.log1p(width)
    return tuple(math.floor(math.log(v) / scale) if v > 0.0 and math.isfinite(v) else None
                 for v in values)


class Transition(pomdp_py.TransitionModel):
    def __init__(self, scenario):
        self.sc = scenario

    def sample(self, state, action):
        if state.t >= self.sc.steps:
            return state
        nxt = self.sc.propagate(state.particles(), action.index, state.t)
        return VehicleState(state.t + 1, tuple(float(v) for v in nxt.states[:, 0]), state.params,
                            nxt)


class Observations(pomdp_py.ObservationModel):
    """Readings drawn with the monitor's noise model from `rng` (a
    reconf.Rng: the decision's draws are reproducible)."""

    def __init__(self, scenario, rng, width):
        self.sc, self.rng, self.width = scenario, rng, width

    def sample(self, next_state, action):
        values = self.sc.read(next_state.particles(), self.rng)
        return Reading(bin_reading(values, self.width))


class Reward(pomdp_py.RewardModel):
    """Minus one for a step the vehicle cannot meet: summed risk, the
    paper's objective, as a sum of rewards."""

    def __init__(self, scenario):
        self.sc = scenario

    def sample(self, state, action, next_state):
        if state.t >= self.sc.steps:
            return 0.0
        return -1.0 if self.sc.short(next_state.particles(), action.index, state.t)[0] else 0.0


class Policy(pomdp_py.RolloutPolicy):
    """The allowed configurations of the state's step; rollouts choose
    among them uniformly (pomdp-py's default rollout, the paper's)."""

    def __init__(self, scenario):
        self.sc = scenario
        self.actions = [[Configuration(int(c)) for c in scenario.allowed(t)]
                        for t in range(scenario.steps)]

    def get_all_actions(self, state=None, history=None):
        t = 0 if state is None else min(state.t, self.sc.steps - 1)
        return self.actions[t]

    def rollout(self, state, history=None):
        return random.choice(self.get_all_actions(state))


def belief_from(estimate, t, n, rng):
    """n equal-weight states drawn from the weighted estimate (systematic
    resampling with one offset from `rng`, a random.Random)."""
    w = np.asarray(estimate.weights, dtype=float)
    cum = np.cumsum(w / w.sum())
    picks = np.searchsorted(cum, (rng.random() + np.arange(n)) / n)
    picks = np.minimum(picks, len(w) - 1)
    states, params = estimate.states, estimate.params
    return pomdp_py.Particles([
        VehicleState(t, tuple(float(v) for v in states[:, i]), tuple(float(v) for v in params[:, i]))
        for i in picks])


class PomcpPolicy:
    """POMCP replanned at every step from the particle filter's estimate:
    a new tree whose belief is the filter's particles (the usual answer to
    particle deprivation with continuous observations; the tree then never
    has to carry a belief past a real reading). `budget_s` of wall clock
    per decision, the tree to the mission's end, no discount. With the same
    seed and a count of simulations (`sims`) the same decision."""

    def __init__(self, scenario, budget_s, seed, width=0.1, exploration=None, particles=None,
                 sims=None):
        self.sc, self.budget_s, self.seed, self.sims = scenario, budget_s, seed, sims
        self.width, self.exploration, self.particles = width, exploration, particles
        self.policy = Policy(scenario)
        self.transition, self.reward = Transition(scenario), Reward(scenario)
        self.last_sims = 0

    def __call__(self, estimate, t, previous):
        draws = random.Random((self.seed << 8) ^ t)
        random.seed(draws.getrandbits(64))  # pomdp-py draws from the module's generator
        n = self.particles or len(estimate.weights)
        belief = belief_from(estimate, t, n, draws)
        obs = Observations(self.sc, reconf.Rng(draws.getrandbits(63)), self.width)
        agent = pomdp_py.Agent(belief, self.policy, self.transition, obs, self.reward)
        horizon = self.sc.steps - t
        # UCB1's constant on the scale of the returns (0 to -horizon)
        c = self.exploration if self.exploration is not None else float(horizon)
        # sims (tests): a count of simulations instead of the clock, reproducible
        budget = {"num_sims": self.sims, "planning_time": -1.0} if self.sims else \
            {"planning_time": self.budget_s}
        planner = pomdp_py.POMCP(max_depth=horizon, discount_factor=1.0, **budget,
                                 exploration_const=c,
                                 rollout_policy=self.policy, show_progress=False)
        action = planner.plan(agent)
        self.last_sims = planner.last_num_sims
        return action.index
