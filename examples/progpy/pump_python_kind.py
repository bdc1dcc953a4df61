"""Plan with ProgPy's own CentrifugalPumpWithWear object as the unit model
(no port): reconf.progpy_kind turns the model into a reconf kind whose step
is the model's next_state, and MCTSUP plans three pumps with it. Then the
same decision with the C port (kind centrifugal_pump) and the cost per
decision of each (docs/python.md, "ProgPy models as kinds").

The station is a chain of one stage, `flow` (m^3/h), and a demand mission
(no vessel; docs/system.md, "The chain"). The capacity below is the pump's
rating (m^3/h) times the flow it can deliver at full speed relative to a new
pump's, so impeller wear (A falling) takes capacity away. A mission step is
10 s of pump time (ten
ProgPy steps of 1 s) with wear rates drawn large enough (wA ~ N(1, 0.3))
that the impeller wears within the mission: time compressed so that wear
decides the plan.

Run: build/pyvenv/bin/python examples/progpy/pump_python_kind.py [iterations] [particles]
"""
import sys
import time
import warnings

import numpy as np
from progpy.models import CentrifugalPumpWithWear

import reconf

warnings.simplefilter("ignore")  # ProgPy warns that wA.. are states

W_RATED, V_RATED = 376.991, 471.2389  # ProgPy example inputs: wsync (rad/s, ~3600 rpm), V
P_SUC, P_DISCH, T_AMB = 239179.0, 928654.0, 290.0  # ProgPy's example inputs (Pa, Pa, K)

model = CentrifugalPumpWithWear()
lim, c = model.parameters["lim"], model.parameters["c"]


def inputs(load, fraction, running, keys):
    """A variable-speed drive: speed (and voltage) from 90 % to 100 % of
    rated as the unit's share goes from nothing to its rating. The pressures
    stay numbers (ProgPy's next_state wants them so when vectorised)."""
    level = 0.9 + 0.1 * np.minimum(1.0, np.asarray(load) / keys["rating"])
    return {"Tamb": T_AMB, "V": V_RATED * level, "wsync": W_RATED * level, "psuc": P_SUC,
            "pdisch": P_DISCH}


def full_speed_flow(A):
    """Q = c sqrt(A w^2 + psuc - pdisch) at rated speed (ProgPy's Qo, the b
    w Q term left out), m^3/s."""
    return c * np.sqrt(np.maximum(A * W_RATED**2 + P_SUC - P_DISCH, 0.0))


def capacity(x, keys):
    return keys["rating"] * full_speed_flow(x["A"]) / full_speed_flow(keys["x0_A"])


pump = reconf.progpy_kind(model, name="pump_progpy", inputs=inputs, capacity=capacity,
                          rating_kw=400.0, capacity_unit="m^3/h", delivers="flow",
                          params={"wA": (1.0, 0.3)}, dt=1.0, substeps=10,
                          states=["w", "Q", "Tt", "Tr", "To", "A", "rRadial", "rThrust"],
                          units={"w": "rad/s", "Q": "m^3/s", "Tt": "K", "Tr": "K", "To": "K",
                                 "A": "Pa s^2", "rRadial": "N m s", "rThrust": "N m s"})

SYSTEM = ("[chain]\nstages = flow\nunits = m^3/h\n"
          "[mission]\ndemands = 560, 700, 520, 760, 580, 680, 520, 760,\n"
          "  560, 720, 540, 860, 520, 900, 520, 950\n"
          "[system]\ngroups = pumps\n[pumps]\nkind = {kind}\nunits = P1, P2, P3\n")


def decide(scenario, iterations, particles, seed=1):
    root = scenario.sample(particles, seed)
    t0 = time.perf_counter()
    # deadline_ms=0: the time of `iterations`, not the default deadline's cut
    plan = reconf.plan(scenario, root, rng=seed, iterations=iterations, deadline_ms=0)
    return plan, time.perf_counter() - t0


def main():
    iterations = int(sys.argv[1]) if len(sys.argv) > 1 else 100
    particles = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    py = reconf.Scenario(SYSTEM.format(kind="pump_progpy"), kinds=[pump])
    cport = reconf.Scenario(SYSTEM.format(kind="centrifugal_pump"))
    for label, sc in (("ProgPy object (Python kind)", py), ("C port centrifugal_pump", cport)):
        plan, seconds = decide(sc, iterations, particles)
        print(f"{label}: {seconds:.3f} s per decision ({iterations} iterations, {particles} "
              f"particles); first steps {plan.configurations[:4]}, predicted summed risk "
              f"{plan.predicted_summed_risk:.4f}, group steps {plan.stats['group_steps']}")


if __name__ == "__main__":
    main()
