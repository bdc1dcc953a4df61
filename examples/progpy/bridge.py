"""ProgPy to reconfd over LCM: a ProgPy particle filter estimates the health
of a simulated vessel, each estimate goes to reconfd as a
reconf.health_estimate_t, and the configuration reconfd decides is applied
to the vessel for the next step (docs/progpy.md).

Each mission step k (0-based):
1. the filter's particles (progpy.state_estimators.ParticleFilter, model
   vessel_model.VesselHealth) are encoded as the estimate of step k:
   health states into `states`, parameters into `params`, in reconf's unit
   order, equal weights (ProgPy's filter resamples at every estimate);
2. reconfd answers with a reconf.decision_t for that sequence, which is
   checked against the vessel's configurations (fingerprint, index, name,
   units, status, plan);
3. the true vessel (the same model, its parameters drawn from the priors,
   no noise) runs the step in that configuration and is read with the
   model's measurement noise; the filter takes the reading.

Every random draw comes from the seed: the true vessel and the prior from
numpy Generators seeded with --seed, ProgPy's own noise and resampling from
numpy's global generator, which ProgPy uses and which is seeded here.

usage: python bridge.py --types DIR --fingerprint HEX [--steps N] [...]
Exit status: 0 done, 1 failure (no answer, a bad decision), 2 bad input.
"""

import argparse
import select
import struct
import sys
import time

import numpy as np

import vessel_model as vm

# The reference mission (docs/reference.md), m/s.
REFERENCE_SPEEDS = [4.4, 5.35, 4.2, 5.55, 4.5, 5.15, 4.2, 5.55, 4.4, 5.45, 4.3, 5.9,
                    4.2, 6.0, 4.2, 6.1]


class BridgeError(Exception):
    """A failure while running: no answer, or an answer that fails a check."""


def _reconf_modules():
    return [k for k in sys.modules if k == "reconf" or k.startswith("reconf.")]


def load_types(types_dir):
    """The Python message types lcm-gen --python wrote into types_dir. The
    generated package is named reconf, as reconf's Python package is: the
    package's modules (if imported) are set aside while the generated one is
    imported and put back after, so that both can be used in one process."""
    saved = {k: sys.modules.pop(k) for k in _reconf_modules()}
    sys.path.insert(0, types_dir)
    try:
        import reconf as types  # noqa: E402  (generated package)
    finally:
        sys.path.remove(types_dir)
        for k in _reconf_modules():
            del sys.modules[k]
        sys.modules.update(saved)
    return types


def signed64(value):
    """An unsigned 64-bit fingerprint as LCM's int64_t."""
    return value - (1 << 64) if value >= (1 << 63) else value


def encode_estimate(types, particles, weights, mission_id, sequence, step, fingerprint):
    """A reconf.health_estimate_t from particles (a mapping of the model's
    state names to arrays of one value per particle) and weights (None for
    equal weights, else one non-negative weight per particle)."""
    msg = types.health_estimate_t()
    msg.timestamp_us = int(time.time() * 1e6)
    msg.sequence = sequence
    msg.mission_id = mission_id
    msg.step = step
    msg.system_fingerprint = signed64(fingerprint)
    count = len(particles[vm.HEALTH_STATES[0]])
    msg.particle_count = count
    msg.state_dim = len(vm.HEALTH_STATES)
    msg.param_dim = len(vm.PARAMETERS)
    msg.states = [[float(v) for v in particles[name]] for name in vm.HEALTH_STATES]
    msg.params = [[float(v) for v in particles[name]] for name in vm.PARAMETERS]
    if weights is None:
        msg.weight_count, msg.weights = 0, []
    else:
        if len(weights) != count:
            raise ValueError(f"{len(weights)} weights for {count} particles")
        msg.weight_count, msg.weights = count, [float(w) for w in weights]
    return msg


def encode_mission(types, mission_id, speeds):
    msg = types.mission_t()
    msg.timestamp_us = int(time.time() * 1e6)
    msg.mission_id = mission_id
    msg.total_steps = len(speeds)
    msg.first_step = 0
    msg.speed_count = len(speeds)
    msg.speed_mps = list(speeds)
    return msg


def check_decision(d, fingerprint, mission_id, steps, step):
    """The configuration index of decision d for step `step`, after the
    checks a client makes; BridgeError saying what is wrong otherwise."""
    if d.system_fingerprint != signed64(fingerprint):
        raise BridgeError(f"decision for another system ({d.system_fingerprint & (2**64 - 1):016x})")
    if d.mission_id != mission_id or d.step != step:
        raise BridgeError(f"decision for {d.mission_id} step {d.step}, expected step {step}")
    if d.status_code != 0:
        raise BridgeError(f"step {step}: reconfd fell back: {d.status_text}")
    c = d.configuration
    if not 0 <= c < len(vm.CONFIGURATIONS):
        raise BridgeError(f"step {step}: configuration {c} is not one of the vessel's")
    if d.configuration_name != vm.configuration_name(c):
        raise BridgeError(f"step {step}: configuration {c} named {d.configuration_name}")
    if list(d.unit_on) != vm.configuration_units(c):
        raise BridgeError(f"step {step}: unit_on {list(d.unit_on)} is not {vm.configuration_name(c)}")
    if d.plan_steps != steps - step or d.plan_configuration[0] != c:
        raise BridgeError(f"step {step}: a plan of {d.plan_steps} steps starting with "
                          f"{d.plan_configuration[:1]}")
    if not 0.0 <= d.predicted_risk <= 1.0:
        raise BridgeError(f"step {step}: predicted risk {d.predicted_risk}")
    return c


class Link:
    """reconfd's channels on one LCM instance: heartbeats and decisions in,
    missions and estimates out."""

    def __init__(self, lcm_module, types, url):
        self.types = types
        self.lc = lcm_module.LCM(url)
        self.statuses = []
        self.decisions = []
        self.malformed = 0
        self.busy_at = 0.0  # when a status last said reconfd plans or has an estimate queued
        self.lc.subscribe("RECONF_STATUS", self._on_status)
        self.lc.subscribe("RECONF_DECISION", self._on_decision)

    # Packets come from outside: one that does not decode (another type, a
    # truncation; lcm-gen's decoders raise ValueError or struct.error) is
    # counted and dropped; at most MAX_KEPT messages are kept.
    MAX_KEPT = 100000

    def _keep(self, kept, decode, data):
        try:
            msg = decode(data)
        except (ValueError, struct.error, UnicodeDecodeError):
            self.malformed += 1
            return
        if len(kept) < self.MAX_KEPT:
            kept.append(msg)

    def _on_status(self, channel, data):
        self._keep(self.statuses, self.types.status_t.decode, data)
        if self.statuses and (self.statuses[-1].planning or self.statuses[-1].queued):
            self.busy_at = time.monotonic()

    def _on_decision(self, channel, data):
        self._keep(self.decisions, self.types.decision_t.decode, data)

    MAX_WAIT_S = 1800.0  # a safety net against a daemon that plans forever

    def wait(self, done, timeout_s, what):
        """Handle messages until done(), or until timeout_s have passed since
        the later of the start and the last status saying reconfd is busy
        (planning, or an estimate queued): a long plan on a slow machine is
        waited for while the heartbeat says it is being made (BridgeError)."""
        start = time.monotonic()
        cap = start + max(timeout_s, self.MAX_WAIT_S)
        while not done():
            end = min(max(start, self.busy_at) + timeout_s, cap)
            left = end - time.monotonic()
            if left <= 0:
                raise BridgeError(f"no {what}, and no status saying reconfd plans, for {timeout_s} s")
            ready, _, _ = select.select([self.lc.fileno()], [], [], min(left, 0.1))
            if ready:
                self.lc.handle()

    def publish(self, channel, msg):
        self.lc.publish(channel, msg.encode())


def make_filter(model, particles, rng):
    """ProgPy's particle filter over `particles` samples of the prior."""
    from progpy.state_estimators import ParticleFilter
    from progpy.uncertain_data import UnweightedSamples
    x0 = UnweightedSamples(vm.prior_samples(model, particles, rng), _type=model.StateContainer)
    return ParticleFilter(model, x0, measurement_noise=model.parameters["measurement_noise"])


def run(types, lcm_module, url, fingerprint, steps, particles, seed, timeout_s, log=print):
    """The closed loop for `steps` steps of the reference mission. Returns one
    record per step: the sequence, the particles sent (copies of the
    filter's), the decision and the reading."""
    np.random.seed(seed)  # ProgPy's noise and resampling use numpy's global generator
    model = vm.VesselHealth()
    truth_rng = np.random.default_rng(seed)
    prior_rng = np.random.default_rng(seed + 1)
    filt = make_filter(model, particles, prior_rng)
    truth = model.StateContainer({k: float(v[0]) for k, v in
                                  vm.prior_samples(model, 1, truth_rng).items()})
    noise = model.parameters["measurement_noise"]
    speeds = REFERENCE_SPEEDS
    mission_id = f"progpy-{seed}"
    link = Link(lcm_module, types, url)
    link.wait(lambda: link.statuses, timeout_s, "heartbeat from reconfd")
    link.publish("RECONF_MISSION", encode_mission(types, mission_id, speeds))
    link.wait(lambda: any(s.mission_known and s.mission_id == mission_id
                          for s in link.statuses), timeout_s, "mission accepted")
    records = []
    for step in range(steps):
        x = filt.x
        sent = {name: np.array(x.key(name), dtype=float) for name in model.states}
        sequence = step + 1
        link.publish("RECONF_HEALTH", encode_estimate(types, sent, None, mission_id, sequence,
                                                      step, fingerprint))
        link.wait(lambda: any(d.health_sequence == sequence for d in link.decisions),
                  timeout_s, f"decision for step {step + 1}")
        decision = next(d for d in link.decisions if d.health_sequence == sequence)
        c = check_decision(decision, fingerprint, mission_id, len(speeds), step)
        units = vm.configuration_units(c)
        u = model.InputContainer({"E1_on": units[0], "E2_on": units[1], "M1_on": units[2],
                                  "M2_on": units[3],
                                  "motor_power_kw": vm.vessel_power_kw(speeds[step])})
        truth = model.next_state(truth, u, 1.0)
        z_true = model.output(truth)
        reading = {k: float(z_true[k]) + truth_rng.normal(0.0, noise[k]) for k in model.outputs}
        filt.estimate(step + 1.0, u, model.OutputContainer(reading), dt=1.0)
        log(f"step {step + 1}: {vm.configuration_name(c)} (risk {decision.predicted_risk:.3f});"
            f" M1 eccentricity true {float(truth['M1_eccentricity']):.3e}, estimated median "
            f"{np.median(filt.x.key('M1_eccentricity')):.3e}")
        records.append({"sequence": sequence, "particles": sent, "decision": decision,
                        "reading": reading})
    return records


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--types", required=True, help="directory of lcm-gen --python's output")
    p.add_argument("--fingerprint", required=True,
                   help="reconfd's system fingerprint (16 hex digits, printed at its start)")
    p.add_argument("--lcm-url", default="udpm://239.255.76.67:7667?ttl=0")
    p.add_argument("--steps", type=int, default=16, help="mission steps to run, 1..16")
    p.add_argument("--particles", type=int, default=100, help="filter particles, 1..100000")
    p.add_argument("--seed", type=int, default=1, help="seed, 0..2^32-2")
    p.add_argument("--timeout-s", type=float, default=30.0, help="wait per answer, 0.1..3600")
    a = p.parse_args(argv)
    try:
        a.fingerprint_value = int(a.fingerprint, 16)
        if len(a.fingerprint) != 16:
            raise ValueError
    except ValueError:
        p.error(f"--fingerprint '{a.fingerprint}': not 16 hex digits")
    if not 1 <= a.steps <= len(REFERENCE_SPEEDS):
        p.error(f"--steps {a.steps}: not in 1..{len(REFERENCE_SPEEDS)}")
    if not 1 <= a.particles <= 100000:
        p.error(f"--particles {a.particles}: not in 1..100000")
    if not 0 <= a.seed <= 2**32 - 2:
        p.error(f"--seed {a.seed}: not in 0..2^32-2")
    if not 0.1 <= a.timeout_s <= 3600:
        p.error(f"--timeout-s {a.timeout_s}: not in 0.1..3600")
    return a


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    import lcm
    types = load_types(a.types)
    try:
        run(types, lcm, a.lcm_url, a.fingerprint_value, a.steps, a.particles, a.seed,
            a.timeout_s)
    except BridgeError as e:
        print(f"bridge: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
