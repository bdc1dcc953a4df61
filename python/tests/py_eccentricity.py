"""The built-in eccentricity kind (lib/src/kinds/eccentricity.c, Eq. 17)
written again in Python with reconf.Kind: the tests plan with both and
compare, and examples measure the cost of a kind in Python."""
import numpy as np

import reconf
from reconf import Key, Param, State


class PyEccentricity(reconf.Kind):
    name = "eccentricity_py"
    summary = "the eccentricity kind (Eq. 17) in Python"
    capacity_unit = "kW"
    delivers = "shaft"
    keys = (
        Key("rated_power_kw", "kW", 35.0, "rating of the motor", 0.0, 1e6),
        Key("failure_eccentricity", "1", 10.0, "eccentricity at which the motor fails", 1e-9,
            1e6, "positive"),
        Key("growth_base", "1", 0.6, "the 0.6 of Eq. 17", 0.0, 10.0),
        Key("alpha_mean", "1/kW", 0.1, "mean of the prior of alpha", 0.0, 1e3),
        Key("alpha_sd", "1/kW", 3e-3, "sd of the prior of alpha", 0.0, 1e3),
        Key("eccentricity", "1", 2e-3, "initial eccentricity", 0.0, 1e6),
        Key("reading_log_sd", "1", 0.05, "noise of a reading", 1e-6, 10.0, "positive"),
    )
    states = (State("eccentricity", "1", "eccentricity", "log_normal", "reading_log_sd"),)
    params = (Param("alpha", "1/kW", "alpha_mean", "alpha_sd"),)
    rating = "rated_power_kw"

    def step(self, x, theta, load, fraction, running, keys):
        e, alpha = x[:, 0, :], theta[:, 0, :]
        base = keys["growth_base"][:, None]
        grown = np.maximum(alpha * load, 1.0) * (base + fraction) * e  # Eq. 17
        x[:, 0, :] = np.maximum(grown, e)
        return x

    def point_step(self, x, theta, load, fraction, running, keys):
        e = x[0]
        grown = max(theta[0] * load, 1.0) * (keys["growth_base"] + fraction) * e
        return np.array([max(grown, e)])

    def capacity(self, x, keys):
        return np.where(x[0] >= keys["failure_eccentricity"], 0.0, keys["rated_power_kw"])

    def failed(self, x, keys):
        return x[0] >= keys["failure_eccentricity"]

    def wear_range(self, d, keys):
        return (0.0, keys["failure_eccentricity"])

    def new_capacity(self, keys):
        return keys["rated_power_kw"]
