"""A reconf scenario as an environment of pomdpplanners (PyPI
`pomdpplanners`), for its POMCPOW: the continuous-observation POMDP solver
of the closed-loop benchmark (tools/benchmark --methods pomcpow,
docs/benchmark.md). Every model function is reconf's, through its Python
package: transitions `Scenario.propagate`, rewards `Scenario.short`,
readings `Scenario.read` and their likelihood `Scenario.reading_loglik`
(the filter's weighing, docs/monitor.md), actions `Scenario.allowed`.

pomdpplanners needs torch, ray and mlflow (about 7 GB installed), so it
lives in a virtual environment of its own, build/pomdpvenv
(`tools/pyvenv --pomdpplanners`); build/pyvenv does not carry it."""

import logging
import math
import random

import numpy as np

from POMDPPlanners.core.belief.particle_beliefs import WeightedParticleBeliefStateUpdate
from POMDPPlanners.core.environment.environment import (DiscreteActionsEnvironment, SpaceInfo,
                                                        SpaceType)
from POMDPPlanners.planners.mcts_planners.pomcpow import POMCPOW
from POMDPPlanners.utils.action_samplers import DiscreteActionSampler

import reconf

# pomdpplanners gives every environment and planner it makes (one each per
# decision) a logger of its own at INFO, with a console handler: the
# benchmark's process keeps INFO and below quiet.
logging.disable(logging.INFO)


class State:
    """Step t (0-based; t == steps is the mission's end) and one vehicle
    as a one-particle reconf.Particles (parameters do not change along the
    tree; states do)."""
    __slots__ = ("t", "particles")

    def __init__(self, t, particles):
        self.t, self.particles = t, particles


def reading_key(reading):
    """A hashable key of a reading: its values, None where a unit is not
    read (NaN, which equals nothing, not even itself)."""
    return tuple(None if math.isnan(v) else float(v) for v in reading)


class VehicleEnvironment(DiscreteActionsEnvironment):
    """The scenario's mission as pomdpplanners' environment. Reward: -1 for
    a step the vehicle cannot meet, else 0, so a return is minus the summed
    risk, as POMCP's (tools/reconf_pomdp.py). Actions are configuration
    indices; pomdpplanners' action sampler knows no state, so a
    configuration the step does not allow is applied as the step's fallback
    (Scenario.fallback), which it then equals in value; rollouts (uniform,
    to the mission's end) draw among the allowed ones only."""

    def __init__(self, scenario, rng):
        super().__init__(discount_factor=1.0, name="reconf",
                         space_info=SpaceInfo(action_space=SpaceType.DISCRETE,
                                              observation_space=SpaceType.CONTINUOUS),
                         reward_range=(-1.0, 0.0))
        self.sc, self.rng = scenario, rng
        self.allowed = [set(int(c) for c in scenario.allowed(t)) for t in range(scenario.steps)]
        self.allowed_list = [sorted(a) for a in self.allowed]

    def applied(self, t, action):
        return action if action in self.allowed[t] else self.sc.fallback(t)

    def get_actions(self):
        return list(range(len(self.sc.configurations)))

    def hash_action(self, action):
        return int(action)

    def is_terminal(self, state):
        return state.t >= self.sc.steps

    def sample_next_state(self, state, action, n_samples=1):
        if state.t >= self.sc.steps:
            return state
        c = self.applied(state.t, action)
        return State(state.t + 1, self.sc.propagate(state.particles, c, state.t))

    def sample_observation(self, next_state, action, n_samples=1):
        return reading_key(self.sc.read(next_state.particles, self.rng))

    def observation_log_probability(self, next_state, action, observations):
        return np.array([self.sc.reading_loglik(
            next_state.particles, np.array([math.nan if v is None else v for v in o]))[0]
            for o in observations])

    def transition_log_probability(self, state, action, next_states):
        raise NotImplementedError("the transition is deterministic; POMCPOW does not ask")

    def reward(self, state, action, next_state=None):
        if state.t >= self.sc.steps:
            return 0.0
        nxt = next_state if next_state is not None else self.sample_next_state(state, action)
        c = self.applied(state.t, action)
        return -1.0 if self.sc.short(nxt.particles, c, state.t)[0] else 0.0

    def is_equal_observation(self, observation1, observation2):
        return observation1 == observation2

    def hash_observation(self, observation):
        return observation

    def initial_state_dist(self):
        raise NotImplementedError("the benchmark starts each tree from the filter's particles")

    def initial_observation_dist(self):
        raise NotImplementedError("the benchmark starts each tree from the filter's particles")

    def simulate_random_rollout(self, state, action_sampler, max_depth, discount_factor, depth):
        """Uniform over each step's allowed configurations to the mission's
        end (as POMCP's rollouts; pomdpplanners' own stops at depth 10)."""
        total, t, particles = 0.0, state.t, state.particles
        while t < self.sc.steps:
            c = random.choice(self.allowed_list[t])
            particles = self.sc.propagate(particles, c, t)
            total -= 1.0 if self.sc.short(particles, c, t)[0] else 0.0
            t += 1
        return total


class PomcpowPolicy:
    """POMCPOW replanned at every step from the particle filter's estimate
    (the root's belief is the filter's weighted particles), `budget_s` of
    wall clock per decision, or `sims` simulations (tests: reproducible),
    the tree to the mission's end, no discount. Widening as Sunberg and
    Kochenderfer's POMCPOW paper: observations k_o = 5, alpha_o = 1/15;
    actions: every configuration may be tried (k_a = their count,
    alpha_a = 0). pomdpplanners draws from numpy's and Python's global
    generators; both are seeded from the vehicle's seed and the step."""

    K_O, ALPHA_O = 5.0, 1.0 / 15.0

    def __init__(self, scenario, budget_s, seed, sims=None):
        self.sc, self.budget_s, self.seed, self.sims = scenario, budget_s, seed, sims

    def __call__(self, estimate, t, previous):
        draws = random.Random((self.seed << 8) ^ t)
        random.seed(draws.getrandbits(64))
        np.random.seed(draws.getrandbits(32))
        env = VehicleEnvironment(self.sc, reconf.Rng(draws.getrandbits(63)))
        horizon = self.sc.steps - t
        budget = {"n_simulations": self.sims} if self.sims else \
            {"time_out_in_seconds": self.budget_s}
        planner = POMCPOW(environment=env, discount_factor=1.0, depth=horizon,
                          exploration_constant=float(horizon), k_o=self.K_O,
                          alpha_o=self.ALPHA_O, k_a=float(len(self.sc.configurations)), alpha_a=0.0,
                          name="pomcpow", action_sampler=DiscreteActionSampler(env.get_actions()),
                          **budget)
        states, params = estimate.states, estimate.params
        particles = [State(t, reconf.Particles(states[:, i:i + 1].copy(), params[:, i:i + 1].copy()))
                     for i in range(states.shape[1])]
        belief = WeightedParticleBeliefStateUpdate(particles=particles,
                                                   weights=[float(w) for w in estimate.weights])
        actions, _ = planner.action(belief)
        return env.applied(t, int(actions[0]))
