"""The reference vessel's failure modes as a ProgPy PrognosticsModel.

The equations and numbers are those of docs/reference.md: two diesel engines
(E1, E2) whose boost leak grows by Eq. 16 and two motors (M1, M2) whose
eccentricity grows by Eq. 17, the electrical chain sharing the demand among
the running units. One model time unit is one mission step (dt = 1): the leak
ODE is integrated over the step's 3.5 h of operation with fixed-step RK4.

The model's state is the health state reconfd plans on *and* the parameters
(C_P, C_N per engine, alpha per motor), so that ProgPy's particle filter
estimates both, as reconf's own filter does (docs/monitor.md). Process noise
is a small random walk on the parameters and a relative one on the
eccentricities (none on the leaks), which keeps ProgPy's particle filter,
which only resamples, from collapsing its particles onto a few values
(reconf's filter uses Metropolis moves for the same purpose).

Inputs (per step): which units run (E1_on ... M2_on, 0 or 1) and the
propulsion power the motors must deliver (motor_power_kw, from the step's
speed by vessel_power_kw). Outputs: the leak areas (m^2) and the natural
logarithm of the eccentricities, so that ProgPy's additive normal measurement
noise is docs/monitor.md's reading noise: N(0, 1e-4^2) m^2 on a leak, a 5%
log-normal error on an eccentricity.
"""

import math

import numpy as np
from progpy import PrognosticsModel

ENGINES = ("E1", "E2")
MOTORS = ("M1", "M2")
UNITS = ENGINES + MOTORS

# Health states in reconf's unit order (health_estimate_t.states rows) and
# parameters in its parameter order (health_estimate_t.params rows).
HEALTH_STATES = ("E1_leak_area_m2", "E2_leak_area_m2", "M1_eccentricity", "M2_eccentricity")
PARAMETERS = ("E1_c_p", "E1_c_n", "E2_c_p", "E2_c_n", "M1_alpha", "M2_alpha")

# The configurations in reconf's enumeration order (docs/reference.md): a
# non-empty set of engines times a non-empty set of motors; index 8 runs all.
CONFIGURATIONS = [
    (engines, motors)
    for engines in (("E1",), ("E2",), ("E1", "E2"))
    for motors in (("M1",), ("M2",), ("M1", "M2"))
]


def configuration_name(index):
    """reconf's name of configuration `index`: "E1+E2/M2"."""
    engines, motors = CONFIGURATIONS[index]
    return "+".join(engines) + "/" + "+".join(motors)


def configuration_units(index):
    """unit_on of configuration `index`, in unit order (E1, E2, M1, M2)."""
    engines, motors = CONFIGURATIONS[index]
    return [1 if unit in engines + motors else 0 for unit in UNITS]


# The vessel (Eqs. 10-15, Table 1 of docs/reference.md).
VESSEL = {
    "t_d": 0.2, "c_fr": 0.0043, "c_air": 0.8, "a_t_m2": 9.0, "s_m2": 100.0,
    "rho_w": 1023.0, "rho_air": 1.225, "d_m": 1.4, "w": 0.1,
}


def vessel_power_kw(speed_mps):
    """Propulsion power (kW) for a speed: thrust balances resistance, two
    propellers, K_T = 0.4 - 0.364 J, a quadratic in the propeller speed n."""
    v = VESSEL
    u = speed_mps
    resistance = (0.5 * v["c_fr"] * v["rho_w"] * u * u * v["s_m2"]
                  + 0.5 * v["c_air"] * v["rho_air"] * u * u * v["a_t_m2"])
    thrust = resistance / (1.0 - v["t_d"])
    a = 2.0 * v["rho_w"] * v["d_m"] ** 4
    # a (0.4 n^2 - 0.364 u (1 - w) n / D) = thrust
    qa, qb, qc = 0.4 * a, -0.364 * a * u * (1.0 - v["w"]) / v["d_m"], -thrust
    n = (-qb + math.sqrt(qb * qb - 4.0 * qa * qc)) / (2.0 * qa)
    j = u * (1.0 - v["w"]) / (n * v["d_m"])
    return 4.0 * math.pi * v["rho_w"] * n ** 3 * v["d_m"] ** 5 * (0.06 - 0.0545 * j) / 1000.0


# Table 3: engine speed (rpm) to the vibration factor f_N.
F_N_RPM = np.array([0.0, 800.0, 1000.0, 1800.0, 2000.0, 2500.0])
F_N = np.array([0.0, 0.1, 0.3, 0.1, 0.5, 1.0])


class VesselHealth(PrognosticsModel):
    """Boost leaks of E1, E2 and eccentricities of M1, M2 (docs/reference.md),
    with their parameters as states so that a filter estimates them."""

    inputs = ["E1_on", "E2_on", "M1_on", "M2_on", "motor_power_kw"]
    states = list(HEALTH_STATES + PARAMETERS)
    outputs = ["E1_leak_area_m2", "E2_leak_area_m2", "M1_log_eccentricity",
               "M2_log_eccentricity"]
    events = ["E1_leak_max", "E2_leak_max", "M1_failed", "M2_failed"]
    is_vectorized = True

    default_parameters = {
        # docs/reference.md: engine and leak (Eq. 16, Tables 2-4)
        "a_c_m2": 0.002, "p_rated_kw": 108.0, "f_residual": 0.25, "dp_rated_pa": 1.0e5,
        "p_amb_pa": 1.01325e5, "leak_max_m2": 0.01, "step_s": 12600.0, "rk4_substeps": 12,
        # electrical chain
        "eta": 0.85, "p_hotel_kw": 6.0,
        # motors (Eq. 17)
        "ecc_failed": 10.0,
        # the eccentricities' random walk: a 1% log-normal step per step
        "ecc_log_walk": 0.01,
        # Eq. 19 and the priors' means (Eq. 21)
        "x0": {
            "E1_leak_area_m2": 0.0, "E2_leak_area_m2": 0.0,
            "M1_eccentricity": 2e-3, "M2_eccentricity": 1e-5,
            "E1_c_p": 1.4e-12, "E1_c_n": 1.2e-8, "E2_c_p": 1.4e-12, "E2_c_n": 1.2e-8,
            "M1_alpha": 0.1, "M2_alpha": 0.1,
        },
        # ProgPy's process noise, a function of the state (vessel_process_noise):
        # an additive random walk with walk_sd per step (none on the health
        # states: an additive step would be cut at 0 while a leak is still 0;
        # a tenth of the prior's standard deviation on each parameter), and a
        # relative one on the eccentricities (ecc_log_walk)
        "process_noise": None,  # set below: the function is defined after the class
        "walk_sd": {
            "E1_c_p": 2e-14, "E1_c_n": 2e-10, "E2_c_p": 2e-14, "E2_c_n": 2e-10,
            "M1_alpha": 3e-4, "M2_alpha": 3e-4,
        },
        # docs/monitor.md's readings: the units' reading_sd_m2 and reading_log_sd
        "measurement_noise": {
            "E1_leak_area_m2": 1e-4, "E2_leak_area_m2": 1e-4,
            "M1_log_eccentricity": 0.05, "M2_log_eccentricity": 0.05,
        },
    }

    # parameters and states cannot go below 0 (Eq. 21 clamps the prior)
    state_limits = {name: (0.0, math.inf) for name in HEALTH_STATES + PARAMETERS}

    def initialize(self, u=None, z=None):
        return self.StateContainer(self.parameters["x0"])

    def _leak_rate(self, area, c_p, c_n, load_kw):
        """dA/dt (m^2/s) of a running engine delivering load_kw (Eq. 16)."""
        p = self.parameters
        g = 1.0 / (1.0 + area / p["a_c_m2"])
        p_max = p["p_rated_kw"] * (p["f_residual"] + (1.0 - p["f_residual"]) * g)
        u = np.minimum(load_kw / p_max, 1.0)
        p_int = p["p_amb_pa"] + p["dp_rated_pa"] * u * g
        boost = np.maximum((p_int ** 2 - p["p_amb_pa"] ** 2) / p["p_amb_pa"], 0.0)
        f_n = np.interp(1000.0 + 800.0 * u, F_N_RPM, F_N)
        return c_p * boost + c_n * f_n

    def _leak_step(self, area, c_p, c_n, load_kw, dt):
        """The leak after dt steps of running (RK4), capped at leak_max_m2."""
        p = self.parameters
        n = int(p["rk4_substeps"])
        h = dt * p["step_s"] / n
        for _ in range(n):
            k1 = self._leak_rate(area, c_p, c_n, load_kw)
            k2 = self._leak_rate(area + 0.5 * h * k1, c_p, c_n, load_kw)
            k3 = self._leak_rate(area + 0.5 * h * k2, c_p, c_n, load_kw)
            k4 = self._leak_rate(area + h * k3, c_p, c_n, load_kw)
            area = np.minimum(area + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), p["leak_max_m2"])
        return area

    def next_state(self, x, u, dt):
        p = self.parameters
        demand_kw = u["motor_power_kw"] / p["eta"] + p["p_hotel_kw"]
        engines_on = u["E1_on"] + u["E2_on"]
        new = {}
        for e in ENGINES:
            area = x[e + "_leak_area_m2"]
            if u[e + "_on"] > 0:
                area = self._leak_step(area, x[e + "_c_p"], x[e + "_c_n"],
                                       demand_kw / engines_on, dt)
            new[e + "_leak_area_m2"] = area
        # motors share the propulsion power among those running and not failed
        alive = {m: (u[m + "_on"] > 0) & (x[m + "_eccentricity"] < p["ecc_failed"])
                 for m in MOTORS}
        count = sum(alive[m].astype(float) for m in MOTORS)
        for m in MOTORS:
            ecc = x[m + "_eccentricity"]
            share = np.where(alive[m], 1.0 / np.maximum(count, 1.0), 0.0)
            power_kw = share * u["motor_power_kw"]
            grown = np.maximum(np.maximum(x[m + "_alpha"] * power_kw, 1.0) * (0.6 + share) * ecc,
                               ecc)
            new[m + "_eccentricity"] = np.where(alive[m], grown, ecc)
        for name in PARAMETERS:
            new[name] = x[name]
        return self.StateContainer(
            np.array([np.atleast_1d(new[name]) for name in self.states], dtype=float))

    def output(self, x):
        return self.OutputContainer(np.array([
            np.atleast_1d(x["E1_leak_area_m2"]), np.atleast_1d(x["E2_leak_area_m2"]),
            np.atleast_1d(np.log(np.maximum(x["M1_eccentricity"], 1e-300))),
            np.atleast_1d(np.log(np.maximum(x["M2_eccentricity"], 1e-300))),
        ], dtype=float))

    def event_state(self, x):
        """1 healthy, 0 at the event: the leak's distance to leak_max_m2; the
        eccentricity's, in decades from 1e-6 to ecc_failed."""
        p = self.parameters
        decades = math.log10(p["ecc_failed"]) + 6.0
        states = {}
        for e in ENGINES:
            states[e + "_leak_max"] = np.clip(1.0 - x[e + "_leak_area_m2"] / p["leak_max_m2"],
                                              0.0, 1.0)
        for m in MOTORS:
            ecc = np.maximum(x[m + "_eccentricity"], 1e-300)
            states[m + "_failed"] = np.clip(
                (math.log10(p["ecc_failed"]) - np.log10(ecc)) / decades, 0.0, 1.0)
        return states

    def threshold_met(self, x):
        p = self.parameters
        met = {e + "_leak_max": x[e + "_leak_area_m2"] >= p["leak_max_m2"] for e in ENGINES}
        met.update({m + "_failed": x[m + "_eccentricity"] >= p["ecc_failed"] for m in MOTORS})
        return met


def vessel_process_noise(model, x, dt=1):
    """VesselHealth's process noise (ProgPy calls it as the model's
    apply_process_noise): the parameters' additive walk (walk_sd), then the
    eccentricities' relative walk, since eccentricity spans six decades and
    an additive step of one size fits none. Draws from numpy's global
    generator, as ProgPy's own noise does."""
    p = model.parameters
    for name, sd in p["walk_sd"].items():
        row = model.states.index(name)
        x.matrix[row] += dt * np.random.normal(0, sd, size=x.matrix[row].shape)
    walk = p["ecc_log_walk"] * math.sqrt(dt)
    for m in MOTORS:
        row = model.states.index(m + "_eccentricity")
        x.matrix[row] *= np.exp(np.random.normal(0, walk, size=x.matrix[row].shape))
    return x


VesselHealth.default_parameters["process_noise"] = vessel_process_noise


# The priors of the parameters (Eq. 21): mean and standard deviation.
PRIORS = {
    "E1_c_p": (1.4e-12, 2e-13), "E1_c_n": (1.2e-8, 2e-9),
    "E2_c_p": (1.4e-12, 2e-13), "E2_c_n": (1.2e-8, 2e-9),
    "M1_alpha": (0.1, 3e-3), "M2_alpha": (0.1, 3e-3),
}


def prior_samples(model, count, rng):
    """`count` initial particles: the initial health state and parameters
    drawn from their priors (negative draws clamped to 0), as a dict of
    arrays keyed by model.states."""
    x0 = model.parameters["x0"]
    samples = {name: np.full(count, float(x0[name])) for name in HEALTH_STATES}
    for name in PARAMETERS:
        mean, sd = PRIORS[name]
        samples[name] = np.maximum(rng.normal(mean, sd, count), 0.0)
    return samples
