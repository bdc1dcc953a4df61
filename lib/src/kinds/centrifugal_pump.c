/* The centrifugal_pump kind (kind.h): ProgPy's CentrifugalPumpWithWear
 * reduced to a mission step of hours (docs/kind_centrifugal_pump.md).
 *
 * ProgPy integrates twelve states at a time step of a second. Over a step
 * of a day only three of them matter: the impeller coefficient A and the
 * bearings' friction coefficients rRadial, rThrust, which wear. The speed
 * and the flow settle in seconds and the temperatures within hours, so the
 * kind holds them at their quasi-steady values: the speed that delivers the
 * flow the chain gives the unit (from ProgPy's flow equation at dQ/dt = 0)
 * and the temperatures at which the bearings' friction heat leaves (from
 * its thermal equations at dT/dt = 0). At a constant flow A falls linearly;
 * r grows exponentially with the integral of w^2, taken by the trapezoid
 * between the step's two ends. A pump has failed when one of ProgPy's four
 * limits is passed: A at or below its limit, a bearing or the oil at or
 * above its temperature limit. */
#include "reconf/kinds_builtin.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

#define AT(member) offsetof(rc_centrifugal_pump_t, member)
#define SECONDS_PER_HOUR 3600.0
/* Beyond e^700 a double overflows; a friction grown by that much has
 * overheated its bearing long before, so the growth is capped there. */
#define MAX_GROWTH_EXPONENT 700.0
/* A load whose speed now is below this fraction of the speed limit is
 * within the pump's capacity whatever the rounding (pump_step): the flow at
 * the limit is then above the load by at least half the speed's margin
 * (the flow's elasticity in w is at least 1/2), 1e-7 relative, and the
 * roots round at about 1e-16. */
#define HOLD_MARGIN (1.0 - 2e-7)

enum { S_AREA, S_RADIAL, S_THRUST, S_THRUST_K, S_RADIAL_K, S_OIL_K, S_SPEED, S_FLOW };
enum { P_WA, P_WRADIAL, P_WTHRUST };

static const rc_kind_key_t keys[] = {
    {"step_hours", "h", "duration of one mission step (group-wide)", RC_RANGE_POSITIVE, 1e-6, 1e4,
     1, AT(step_hours), 1, 0},
    {"ambient_temperature_k", "K", "Tamb: ambient temperature (group-wide)", RC_RANGE_POSITIVE,
     1.0, 1000.0, 1, AT(ambient_k), 1, 0},
    {"suction_pressure_pa", "Pa", "psuc: suction header pressure (group-wide)", RC_RANGE_NONNEG,
     0.0, 1e8, 1, AT(suction_pa), 1, 0},
    {"discharge_pressure_pa", "Pa", "pdisch: discharge header pressure (group-wide)",
     RC_RANGE_POSITIVE, 1.0, 1e8, 1, AT(discharge_pa), 1, 0},
    {"max_speed_rad_s", "rad/s", "the fastest the drive turns the pump", RC_RANGE_POSITIVE, 1e-3,
     1e4, 0, AT(max_speed_rad_s), 1, 0},
    {"head_coefficient", "Pa s^2/m^3", "b in ppump = A w^2 + b w Q", RC_RANGE_NONNEG, 0.0, 1e9, 0,
     AT(head_b), 1, 0},
    {"flow_coefficient", "m^3/(s Pa^0.5)", "c in Q = c sqrt(ppump + psuc - pdisch)",
     RC_RANGE_POSITIVE, 1e-12, 1.0, 0, AT(flow_c), 1, 0},
    {"leak_coefficient", "m^3/(s Pa^0.5)", "cLeak ALeak: internal leak QLeak = -it sqrt(pdisch - psuc)",
     RC_RANGE_NONNEG, 0.0, 1e-3, 0, AT(leak_c), 1, 0},
    {"impeller_area", "Pa s^2", "A at step 0 (ProgPy's impeller area: ppump = A w^2 + ...)",
     RC_RANGE_POSITIVE, 1e-6, 1e6, 0, AT(area), 1, 0},
    {"impeller_area_limit", "Pa s^2", "the pump has failed once A is at or below it",
     RC_RANGE_POSITIVE, 1e-6, 1e6, 0, AT(area_limit), 1, 0},
    {"r_radial", "N m s", "rRadial at step 0: radial bearing friction coefficient",
     RC_RANGE_POSITIVE, 1e-15, 1.0, 0, AT(r_radial), 1, 0},
    {"r_thrust", "N m s", "rThrust at step 0: thrust bearing friction coefficient",
     RC_RANGE_POSITIVE, 1e-15, 1.0, 0, AT(r_thrust), 1, 0},
    {"h_thrust_ambient", "W/K", "HThrust1: thrust bearing to ambient", RC_RANGE_POSITIVE, 1e-9,
     1e6, 0, AT(h_thrust_amb), 1, 0},
    {"h_thrust_oil", "W/K", "HThrust2: thrust bearing to oil", RC_RANGE_POSITIVE, 1e-9, 1e6, 0,
     AT(h_thrust_oil), 1, 0},
    {"h_radial_ambient", "W/K", "HRadial1: radial bearing to ambient", RC_RANGE_POSITIVE, 1e-9,
     1e6, 0, AT(h_radial_amb), 1, 0},
    {"h_radial_oil", "W/K", "HRadial2: radial bearing to oil", RC_RANGE_POSITIVE, 1e-9, 1e6, 0,
     AT(h_radial_oil), 1, 0},
    {"h_oil_thrust", "W/K", "HOil1: oil to thrust bearing", RC_RANGE_POSITIVE, 1e-9, 1e6, 0,
     AT(h_oil_thrust), 1, 0},
    {"h_oil_radial", "W/K", "HOil2: oil to radial bearing", RC_RANGE_POSITIVE, 1e-9, 1e6, 0,
     AT(h_oil_radial), 1, 0},
    {"h_oil_ambient", "W/K", "HOil3: oil to ambient", RC_RANGE_POSITIVE, 1e-9, 1e6, 0,
     AT(h_oil_amb), 1, 0},
    {"thrust_limit_k", "K", "the pump has failed once Tt is at or above it", RC_RANGE_POSITIVE,
     1.0, 2000.0, 0, AT(thrust_limit_k), 1, 0},
    {"radial_limit_k", "K", "the pump has failed once Tr is at or above it", RC_RANGE_POSITIVE,
     1.0, 2000.0, 0, AT(radial_limit_k), 1, 0},
    {"oil_limit_k", "K", "the pump has failed once To is at or above it", RC_RANGE_POSITIVE, 1.0,
     2000.0, 0, AT(oil_limit_k), 1, 0},
    {"thrust_temperature_k", "K", "Tt at step 0", RC_RANGE_POSITIVE, 1.0, 2000.0, 0,
     AT(thrust_k), 1, 0},
    {"radial_temperature_k", "K", "Tr at step 0", RC_RANGE_POSITIVE, 1.0, 2000.0, 0,
     AT(radial_k), 1, 0},
    {"oil_temperature_k", "K", "To at step 0", RC_RANGE_POSITIVE, 1.0, 2000.0, 0, AT(oil_k), 1,
     0},
    {"w_a_mean", "Pa s^3/m^6", "mean of the prior of wA: dA/dt = -wA Q^2", RC_RANGE_NONNEG, 0.0,
     1e3, 0, AT(w_a_mean), 1, 0},
    {"w_a_sd", "Pa s^3/m^6", "standard deviation of the prior of wA", RC_RANGE_NONNEG, 0.0, 1e3,
     0, AT(w_a_sd), 1, 0},
    {"w_radial_mean", "s", "mean of the prior of wRadial: drRadial/dt = wRadial rRadial w^2",
     RC_RANGE_NONNEG, 0.0, 1e-3, 0, AT(w_radial_mean), 1, 0},
    {"w_radial_sd", "s", "standard deviation of the prior of wRadial", RC_RANGE_NONNEG, 0.0, 1e-3,
     0, AT(w_radial_sd), 1, 0},
    {"w_thrust_mean", "s", "mean of the prior of wThrust: drThrust/dt = wThrust rThrust w^2",
     RC_RANGE_NONNEG, 0.0, 1e-3, 0, AT(w_thrust_mean), 1, 0},
    {"w_thrust_sd", "s", "standard deviation of the prior of wThrust", RC_RANGE_NONNEG, 0.0, 1e-3,
     0, AT(w_thrust_sd), 1, 0},
    {"temperature_reading_sd_k", "K", "noise of a bearing or oil temperature reading",
     RC_RANGE_POSITIVE, 1e-6, 100.0, 0, AT(temperature_reading_sd_k), 1, 0},
    {"speed_reading_sd_rad_s", "rad/s", "noise of a speed reading", RC_RANGE_POSITIVE, 1e-6,
     1000.0, 0, AT(speed_reading_sd_rad_s), 1, 0},
};

static const rc_kind_state_t states[] = {
    [S_AREA] = {"impeller_area", "Pa s^2", AT(area), RC_READING_NONE, 0},
    [S_RADIAL] = {"r_radial", "N m s", AT(r_radial), RC_READING_NONE, 0},
    [S_THRUST] = {"r_thrust", "N m s", AT(r_thrust), RC_READING_NONE, 0},
    [S_THRUST_K] = {"thrust_temperature_k", "K", AT(thrust_k), RC_READING_NORMAL,
                    AT(temperature_reading_sd_k)},
    [S_RADIAL_K] = {"radial_temperature_k", "K", AT(radial_k), RC_READING_NORMAL,
                    AT(temperature_reading_sd_k)},
    [S_OIL_K] = {"oil_temperature_k", "K", AT(oil_k), RC_READING_NORMAL,
                 AT(temperature_reading_sd_k)},
    [S_SPEED] = {"speed_rad_s", "rad/s", AT(speed0), RC_READING_NORMAL,
                 AT(speed_reading_sd_rad_s)},
    [S_FLOW] = {"flow_m3h", "m^3/h", AT(flow0), RC_READING_NONE, 0},
};

static const rc_kind_param_t params[] = {
    [P_WA] = {"wA", "Pa s^3/m^6", AT(w_a_mean), AT(w_a_sd)},
    [P_WRADIAL] = {"wRadial", "s", AT(w_radial_mean), AT(w_radial_sd)},
    [P_WTHRUST] = {"wThrust", "s", AT(w_thrust_mean), AT(w_thrust_sd)},
};

/* ProgPy's defaults (CentrifugalPumpBase.default_parameters and the inputs of
 * its pump example) where they fit; the wear rates, the speed limit, the
 * step and the reading noise are this kind's (docs say why). */
static void defaults(rc_kind_block_t *b) {
  memset(b, 0, sizeof *b);
  const rc_centrifugal_pump_t u = {
      .step_hours = 24.0,
      .ambient_k = 290.0,
      .suction_pa = 239179.0,
      .discharge_pa = 928654.0,
      .max_speed_rad_s = 376.991118431, /* 3600 rpm, ProgPy's x0 */
      .head_b = 17984.6,
      .flow_c = 8.24123e-5,
      .leak_c = 1e-10,
      .area = 12.7084,
      .area_limit = 9.5,
      .r_radial = 1.8e-6,
      .r_thrust = 1.4e-6,
      .h_thrust_amb = 0.0034,
      .h_thrust_oil = 0.0026,
      .h_radial_amb = 0.0018,
      .h_radial_oil = 0.020,
      .h_oil_thrust = 1.0,
      .h_oil_radial = 3.0,
      .h_oil_amb = 1.5,
      .thrust_limit_k = 370.0,
      .radial_limit_k = 370.0,
      .oil_limit_k = 350.0,
      .thrust_k = 290.0,
      .radial_k = 290.0,
      .oil_k = 290.0,
      .w_a_mean = 7e-5,
      .w_a_sd = 7e-6,
      .w_radial_mean = 6e-13,
      .w_radial_sd = 6e-14,
      .w_thrust_mean = 8e-13,
      .w_thrust_sd = 8e-14,
      .temperature_reading_sd_k = 0.5,
      .speed_reading_sd_rad_s = 0.5,
  };
  rc_centrifugal_pump_set(b, &u);
}

/* What the per-particle arithmetic needs, worked out once per call (once
 * per unit and particle block on the vectorised paths): the keys it reads,
 * the head the pump lifts, the leak, and the steady temperature rises per
 * watt of friction heat. The fields are read from the block one by one
 * (not the whole struct copied out), and the products the equations take
 * of keys alone (c^2, c^4, 4 c^2, wmax^2, the step in seconds) are taken
 * here: each is the same subexpression, in the same order, that the point
 * arithmetic evaluates, so the results are the same bits.
 *
 * At dT/dt = 0 ProgPy's three thermal equations are linear in the heats
 * qt = rThrust w^2 and qr = rRadial w^2:
 *   theta_o = (HOil1 qt / Gt + HOil2 qr / Gr) / Geff,
 *   theta_t = (qt + HThrust2 theta_o) / Gt, theta_r = (qr + HRadial2 theta_o) / Gr,
 * with theta = T - Tamb, Gt = HThrust1 + HThrust2, Gr = HRadial1 + HRadial2
 * and Geff = HOil3 + HOil1 HThrust1 / Gt + HOil2 HRadial1 / Gr > 0. */
typedef struct {
  double k[3][2];  /* theta of (Tt, Tr, To) per watt of (qt, qr) */
  double rise[3];  /* limit - Tamb of (Tt, Tr, To) */
  double ambient_k;
} thermal_t;

typedef struct {
  thermal_t th;
  double step_s;         /* step_hours in seconds */
  double max_speed;      /* max_speed_rad_s */
  double max_w2;         /* its square: speed_limit's start */
  double head_b, flow_c; /* b and c */
  double c2, c4, c2x4;   /* c^2, c^2 c^2 and 4 c^2 (flow_at, flow_terms) */
  double lift_pa;        /* pdisch - psuc > 0 (check_keys) */
  double leak_m3s;       /* ProgPy's QLeak: negative, the discharge leaks back */
  double area_limit, limit_k[3]; /* the four failure limits: A; Tt, Tr, To */
} pump_t;

static double key(const rc_kind_block_t *b, size_t offset) { return rc_kind_value(b, offset); }

static thermal_t thermal_of(const rc_kind_block_t *b) {
  const double h_thrust_amb = key(b, AT(h_thrust_amb)), h_thrust_oil = key(b, AT(h_thrust_oil));
  const double h_radial_amb = key(b, AT(h_radial_amb)), h_radial_oil = key(b, AT(h_radial_oil));
  const double h_oil_thrust = key(b, AT(h_oil_thrust)), h_oil_radial = key(b, AT(h_oil_radial));
  const double gt = h_thrust_amb + h_thrust_oil, gr = h_radial_amb + h_radial_oil;
  const double geff =
      key(b, AT(h_oil_amb)) + h_oil_thrust * h_thrust_amb / gt + h_oil_radial * h_radial_amb / gr;
  const double oil_t = h_oil_thrust / (gt * geff), oil_r = h_oil_radial / (gr * geff);
  thermal_t t;
  t.k[0][0] = (1.0 + h_thrust_oil * oil_t) / gt;
  t.k[0][1] = h_thrust_oil * oil_r / gt;
  t.k[1][0] = h_radial_oil * oil_t / gr;
  t.k[1][1] = (1.0 + h_radial_oil * oil_r) / gr;
  t.k[2][0] = oil_t;
  t.k[2][1] = oil_r;
  t.ambient_k = key(b, AT(ambient_k));
  t.rise[0] = key(b, AT(thrust_limit_k)) - t.ambient_k;
  t.rise[1] = key(b, AT(radial_limit_k)) - t.ambient_k;
  t.rise[2] = key(b, AT(oil_limit_k)) - t.ambient_k;
  return t;
}

static pump_t pump_of(const rc_kind_block_t *b) {
  pump_t p;
  p.th = thermal_of(b);
  p.step_s = key(b, AT(step_hours)) * SECONDS_PER_HOUR;
  p.max_speed = key(b, AT(max_speed_rad_s));
  p.max_w2 = p.max_speed * p.max_speed;
  p.head_b = key(b, AT(head_b));
  p.flow_c = key(b, AT(flow_c));
  p.c2 = p.flow_c * p.flow_c;
  p.c4 = p.c2 * p.c2;
  p.c2x4 = 4.0 * p.c2;
  p.lift_pa = key(b, AT(discharge_pa)) - key(b, AT(suction_pa));
  p.leak_m3s = -key(b, AT(leak_c)) * sqrt(fabs(p.lift_pa));
  p.area_limit = key(b, AT(area_limit));
  p.limit_k[0] = key(b, AT(thrust_limit_k));
  p.limit_k[1] = key(b, AT(radial_limit_k));
  p.limit_k[2] = key(b, AT(oil_limit_k));
  return p;
}

/* The steady flow at speed w (ProgPy's dQ/dt = 0: Q = c sqrt(A w^2 + b w Q
 * - lift)): the larger root of Q^2 / c^2 - b w Q - (A w^2 - lift) = 0, the
 * stable one; 0 when there is none (the pump cannot lift the head). */
static inline double flow_at(const pump_t *p, double area, double w) {
  const double bw = p->head_b * w;
  const double disc = p->c4 * bw * bw + p->c2x4 * (area * w * w - p->lift_pa);
  return disc < 0.0 ? 0.0 : 0.5 * (p->c2 * bw + sqrt(disc));
}

/* The speed at which the pump passes flow q (m^3/s) against the lift: the
 * positive root of A w^2 + b q w - (q^2 / c^2 + lift) = 0 (the roots'
 * product is negative, so there is one). A held flow asks it at two values
 * of A: the terms of q alone (b q, (b q)^2, q^2 / c^2 + lift) are taken
 * once (flow_terms), the same subexpressions in the same order. */
typedef struct {
  double bq, bq2, head;
} flow_terms_t;

static inline flow_terms_t flow_terms(const pump_t *p, double q) {
  const double bq = p->head_b * q;
  return (flow_terms_t){.bq = bq, .bq2 = bq * bq, .head = q * q / p->c2 + p->lift_pa};
}

static inline double speed_at(const flow_terms_t *f, double area) {
  return (-f->bq + sqrt(f->bq2 + 4.0 * area * f->head)) / (2.0 * area);
}

/* The steady temperatures (Tt, Tr, To) at speed w with frictions rr, rt. */
static inline void temperatures(const thermal_t *th, double rr, double rt, double w, double *t) {
  const double qt = rt * w * w, qr = rr * w * w;
  for (int j = 0; j < 3; j++) {
    t[j] = th->ambient_k + th->k[j][0] * qt + th->k[j][1] * qr;
  }
}

/* The fastest the pump may turn with frictions rr, rt: its speed limit, or
 * the speed at which a temperature reaches its limit (each rises as w^2).
 * When no temperature binds, the root of wmax^2 is wmax itself: in binary
 * floating point the correctly rounded square root of a rounded square is
 * the number squared (no overflow or underflow: max_speed_rad_s is within
 * 1e-3..1e4), so the square root is not taken. */
static inline double speed_limit(const pump_t *p, double rr, double rt) {
  double w2 = p->max_w2;
  int bound = 0;
  for (int j = 0; j < 3; j++) {
    const double per_w2 = p->th.k[j][0] * rt + p->th.k[j][1] * rr;
    if (per_w2 > 0.0 && p->th.rise[j] < w2 * per_w2) {
      w2 = p->th.rise[j] / per_w2;
      bound = 1;
    }
  }
  return bound ? sqrt(w2 > 0.0 ? w2 : 0.0) : p->max_speed;
}

/* ProgPy's four limits on A and the temperatures (Tt, Tr, To); | not ||,
 * so that a loop over particles has no branch. */
static inline int failed_at(const pump_t *p, double area, double tt, double tr, double to) {
  return (area <= p->area_limit) | (tt >= p->limit_k[0]) | (tr >= p->limit_k[1]) |
         (to >= p->limit_k[2]);
}

static inline int failed_of(const pump_t *p, const double *x) {
  return failed_at(p, x[S_AREA], x[S_THRUST_K], x[S_RADIAL_K], x[S_OIL_K]);
}

/* The largest delivered flow (m^3/s) of a pump that has not failed: at the
 * speed limit w (given), with A as it is. */
static inline double flow_at_limit(const pump_t *p, double area, double w) {
  const double q = flow_at(p, area, w);
  return q > 0.0 ? q - p->leak_m3s : 0.0; /* no lift, no flow (not even the leak's) */
}

/* The largest delivered flow (m^3/s): at the speed limit, with A as it is. */
static inline double capacity_m3s(const pump_t *p, const double *x) {
  if (failed_of(p, x)) {
    return 0.0;
  }
  return flow_at_limit(p, x[S_AREA], speed_limit(p, x[S_RADIAL], x[S_THRUST]));
}

/* How a running pump spends a step: the time it runs (the step, or until
 * the impeller reaches its limit), the integral of w^2 over it, where A
 * ends, the speed at the end and the flow it delivered (m^3/s). */
typedef struct {
  double seconds, w2_dt, area, speed, out;
} run_t;

/* The flow held through the step: at Q constant, dA/dt = -wA Q^2 is linear
 * in time, and w follows A (speed_at); the integral of w^2 is the
 * trapezoid between the two ends. The caller has the speed w0 at the start
 * and the speed w_end at A = end_area (its test whether the flow can be
 * held), which is the end's speed whenever the step ends there: then it is
 * not taken again. */
static inline run_t held_flow(const pump_t *p, double area0, double q, double out, double wa,
                              const flow_terms_t *f, double w0, double end_area, double w_end) {
  const double seconds = p->step_s, fall = wa * q * q, margin = area0 - p->area_limit;
  run_t r = {.seconds = seconds, .area = area0 - fall * seconds, .out = out};
  if (fall * seconds >= margin) { /* then fall > 0: margin > 0 for a pump that runs */
    r.seconds = margin / fall;
    r.area = p->area_limit;
  }
  r.speed = r.area == end_area ? w_end : speed_at(f, r.area);
  r.w2_dt = 0.5 * (w0 * w0 + r.speed * r.speed) * r.seconds;
  return r;
}

/* Flat out, at the speed limit w the whole step: Q falls with A, and
 * dA/dt = -wA Q(A)^2 is taken by Heun's scheme (Q at the start and at the
 * Euler-predicted end). */
static inline run_t flat_out(const pump_t *p, double area0, double w, double wa) {
  const double seconds = p->step_s;
  const double margin = area0 - p->area_limit, q0 = flow_at(p, area0, w);
  const double predicted = area0 - wa * q0 * q0 * seconds;
  const double q1 = flow_at(p, predicted > 0.0 ? predicted : 0.0, w);
  const double fall = 0.5 * wa * (q0 * q0 + q1 * q1), out = 0.5 * (q0 + q1) - p->leak_m3s;
  run_t r = {.seconds = seconds, .area = area0 - fall * seconds, .speed = w,
             .out = out > 0.0 ? out : 0.0};
  if (fall * seconds >= margin) {
    r.seconds = margin / fall;
    r.area = p->area_limit;
  }
  r.w2_dt = w * w * r.seconds;
  return r;
}

/* One mission step of one unit at the load (m^3/h) the chain gives it. A
 * unit that is off, failed, or can deliver nothing keeps its wear and its
 * temperatures (those of its last running step, which also keeps a thermal
 * failure for good) and stands still. A running one delivers its load, up
 * to its capacity: it holds that flow through the step when it can do so
 * within its speed limit, and otherwise runs flat out (a conservative
 * choice: it wears at least as much as a pump that holds the flow until its
 * speed reaches the limit). An off unit or a load of at most 0 needs no
 * capacity (the delivered flow, at most the load, is not positive): it is
 * not worked out for them. */
static inline int pump_run(const pump_t *p, const double *x, double wa, double load, run_t *r) {
  double out = load / SECONDS_PER_HOUR;
  if (out <= 0.0 || failed_of(p, x)) { /* a failed pump's capacity is 0 */
    return 0;
  }
  const double wlim = speed_limit(p, x[S_RADIAL], x[S_THRUST]);
  const double area0 = x[S_AREA];
  /* Most running pumps carry less than their capacity. The speed at which
   * the load's flow passes now, w0, is needed anyway when it is held; when
   * it is below the limit by far more than rounding (and its root is taken
   * without cancellation), the flow at the limit exceeds the load, so
   * min(load, capacity) is the load and the capacity, a square root, is not
   * worked out: the same values as through it. */
  double q = out + p->leak_m3s > 0.0 ? out + p->leak_m3s : 0.0; /* Q = Qout + QLeak */
  flow_terms_t f = flow_terms(p, q);
  double w0 = speed_at(&f, area0);
  if (!(w0 < wlim * HOLD_MARGIN && f.bq2 <= 4.0 * area0 * f.head)) {
    const double cap = flow_at_limit(p, area0, wlim);
    if (!(out < cap)) {
      out = cap;
      if (!(out > 0.0)) {
        return 0;
      }
      q = out + p->leak_m3s > 0.0 ? out + p->leak_m3s : 0.0;
      f = flow_terms(p, q);
      w0 = NAN; /* the capacity's flow: its start speed only if it is held */
    }
  }
  const double end = area0 - wa * q * q * p->step_s;
  const double end_area = end > p->area_limit ? end : p->area_limit;
  const double w_end = speed_at(&f, end_area);
  if (w_end <= wlim) {
    w0 = isnan(w0) ? speed_at(&f, area0) : w0;
    *r = held_flow(p, area0, q, out, wa, &f, w0, end_area, w_end);
  } else {
    *r = flat_out(p, area0, wlim, wa);
  }
  return 1;
}

/* The end of a running pump's step r: A, the bearings' frictions grown by
 * the integral of w^2, the steady temperatures at the end's speed. */
static inline void pump_wear(const pump_t *p, const run_t *r, double w_radial, double w_thrust,
                             double *x) {
  const double gr = w_radial * r->w2_dt, gt = w_thrust * r->w2_dt;
  x[S_AREA] = r->area;
  x[S_RADIAL] *= exp(gr < MAX_GROWTH_EXPONENT ? gr : MAX_GROWTH_EXPONENT);
  x[S_THRUST] *= exp(gt < MAX_GROWTH_EXPONENT ? gt : MAX_GROWTH_EXPONENT);
  temperatures(&p->th, x[S_RADIAL], x[S_THRUST], r->speed, x + S_THRUST_K);
  x[S_SPEED] = r->speed;
  x[S_FLOW] = r->out * SECONDS_PER_HOUR;
}

static inline void pump_step(const pump_t *p, double *x, const double *theta, double load,
                             int running) {
  run_t r;
  if (!running || !pump_run(p, x, theta[P_WA], load, &r)) {
    x[S_SPEED] = 0.0;
    x[S_FLOW] = 0.0;
    return;
  }
  pump_wear(p, &r, theta[P_WRADIAL], theta[P_WTHRUST], x);
}

/* A new pump: the block's state at step 0. */
static void initial_state(const rc_centrifugal_pump_t *u, double *x) {
  x[S_AREA] = u->area;
  x[S_RADIAL] = u->r_radial;
  x[S_THRUST] = u->r_thrust;
  x[S_THRUST_K] = u->thrust_k;
  x[S_RADIAL_K] = u->radial_k;
  x[S_OIL_K] = u->oil_k;
  x[S_SPEED] = u->speed0;
  x[S_FLOW] = u->flow0;
}

/* Across keys: a pump that lifts, an impeller limit below the new
 * impeller, limits above ambient, and a new pump that can turn at its speed
 * limit below every temperature limit and deliver there. */
static const char *check_keys(const rc_kind_block_t *b, const char **why) {
  const pump_t p = pump_of(b);
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(b);
  if (!(u.discharge_pa > u.suction_pa)) {
    *why = "the discharge pressure must exceed the suction pressure (a pump lifts)";
    return "discharge_pressure_pa";
  }
  if (!(u.area_limit < u.area)) {
    *why = "the impeller's limit must be below the new impeller's A";
    return "impeller_area_limit";
  }
  static const char *const limit_key[3] = {"thrust_limit_k", "radial_limit_k", "oil_limit_k"};
  for (int j = 0; j < 3; j++) {
    if (!(p.th.rise[j] > 0.0)) {
      *why = "a temperature limit must be above the ambient temperature";
      return limit_key[j];
    }
  }
  double x[RC_KIND_MAX_STATES];
  initial_state(&u, x);
  if (speed_limit(&p, u.r_radial, u.r_thrust) < u.max_speed_rad_s) {
    *why = "a new pump at its maximum speed overheats a bearing or the oil";
    return "max_speed_rad_s";
  }
  x[S_THRUST_K] = x[S_RADIAL_K] = x[S_OIL_K] = u.ambient_k;
  if (!(capacity_m3s(&p, x) > 0.0)) {
    *why = "a new pump at its maximum speed cannot lift the discharge pressure";
    return "max_speed_rad_s";
  }
  return NULL;
}

#define WORST_SD 4.0 /* priors are checked up to mean + 4 sd */

/* The mission with high draws of the wear rates at the largest load (the
 * unit's capacity caps it): every state stays finite or the pump fails. */
static int check(const rc_kind_block_t *b, size_t steps, double max_load, const char **why) {
  const pump_t p = pump_of(b);
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(b);
  const double theta[3] = {u.w_a_mean + WORST_SD * u.w_a_sd,
                           u.w_radial_mean + WORST_SD * u.w_radial_sd,
                           u.w_thrust_mean + WORST_SD * u.w_thrust_sd};
  double x[RC_KIND_MAX_STATES];
  initial_state(&u, x);
  const double load = max_load > 0.0 ? max_load : capacity_m3s(&p, x) * SECONDS_PER_HOUR;
  for (size_t t = 0; t < steps && !failed_of(&p, x); t++) {
    pump_step(&p, x, theta, load, 1);
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      if (!isfinite(x[d])) {
        *why = "the pump's states overflow within the mission";
        return 0;
      }
    }
  }
  return 1;
}

/* The point forms are called per unit and particle (rollouts, the point
 * estimate's wear): each reads only the keys it needs. */
static int failed(const rc_kind_block_t *b, const double *x) {
  return x[S_AREA] <= key(b, AT(area_limit)) || x[S_THRUST_K] >= key(b, AT(thrust_limit_k)) ||
         x[S_RADIAL_K] >= key(b, AT(radial_limit_k)) || x[S_OIL_K] >= key(b, AT(oil_limit_k));
}

static double capacity(const rc_kind_block_t *b, const double *x) {
  if (failed(b, x)) {
    return 0.0;
  }
  const pump_t p = pump_of(b);
  return capacity_m3s(&p, x) * SECONDS_PER_HOUR;
}

/* The vectorised forms: the unit's constants once, then one plain loop over
 * the particles' rows (struct of arrays), no call through a pointer in it. */
static void capacity_add(const rc_kind_block_t *b, const double *const *x, size_t n,
                         double *acc) {
  const pump_t p = pump_of(b);
  const double *area = x[S_AREA], *rr = x[S_RADIAL], *rt = x[S_THRUST];
  const double *tt = x[S_THRUST_K], *tr = x[S_RADIAL_K], *to = x[S_OIL_K];
  for (size_t i = 0; i < n; i++) {
    const double q = failed_at(&p, area[i], tt[i], tr[i], to[i])
                         ? 0.0
                         : flow_at_limit(&p, area[i], speed_limit(&p, rr[i], rt[i]));
    acc[i] += q * SECONDS_PER_HOUR;
  }
}

static void running_set(const rc_kind_block_t *b, const double *const *x, size_t n, unsigned bit,
                        unsigned *mask) {
  const pump_t p = pump_of(b);
  const double *area = x[S_AREA], *tt = x[S_THRUST_K], *tr = x[S_RADIAL_K], *to = x[S_OIL_K];
  const unsigned on = 1u << bit;
  for (size_t i = 0; i < n; i++) {
    mask[i] |= failed_at(&p, area[i], tt[i], tr[i], to[i]) ? 0u : on;
  }
}

/* A new pump delivers its capacity; the shares follow it. */
static double new_capacity(const rc_kind_block_t *b) {
  const pump_t p = pump_of(b);
  const double area = key(b, AT(area));
  if (failed_at(&p, area, p.th.ambient_k, p.th.ambient_k, p.th.ambient_k)) {
    return 0.0;
  }
  const double w = speed_limit(&p, key(b, AT(r_radial)), key(b, AT(r_thrust)));
  return flow_at_limit(&p, area, w) * SECONDS_PER_HOUR;
}

/* At worst every pump has failed. */
static double worst_capacity(const rc_kind_block_t *b) {
  (void)b;
  return 0.0;
}

/* Wear: A from new to its limit; a bearing's friction from new to the value
 * at which, the other bearing new, the first temperature reaches its limit
 * at the speed limit (the pump can no longer run flat out). The
 * temperatures, the speed and the flow measure no wear (answered before any
 * constant is worked out: a unit's wear asks every dimension). */
static int wear_range(const rc_kind_block_t *b, size_t d, double *new_value,
                      double *failed_value) {
  if (d == S_AREA) {
    *new_value = key(b, AT(area));
    *failed_value = key(b, AT(area_limit));
    return 1;
  }
  if (d != S_RADIAL && d != S_THRUST) {
    return 0;
  }
  const thermal_t th = thermal_of(b);
  const int own = d == S_THRUST ? 0 : 1; /* the column of k this friction heats */
  const double r_radial = key(b, AT(r_radial)), r_thrust = key(b, AT(r_thrust));
  const double other = d == S_THRUST ? r_radial : r_thrust;
  const double max_speed = key(b, AT(max_speed_rad_s));
  const double w2 = max_speed * max_speed;
  double worst = HUGE_VAL;
  for (int j = 0; j < 3; j++) {
    const double r = (th.rise[j] / w2 - th.k[j][1 - own] * other) / th.k[j][own];
    worst = r < worst ? r : worst;
  }
  *new_value = d == S_THRUST ? r_thrust : r_radial;
  *failed_value = worst;
  return 1;
}

/* One unit over every particle: the unit's constants once; an off unit
 * only stands still (its speed and flow rows 0), as do the particles with
 * no load; the others go through the point arithmetic, their states read
 * from and written to the rows. In blocks of CHUNK particles, two passes:
 * first every particle's run (its square roots and divisions, no call, so
 * the processor overlaps one particle's with the next's), then the wear
 * (two calls of exp each) of those that ran: the same operations on the
 * same values as pump_step. */
#define CHUNK 32

static void step_unit(const pump_t *p, double *const *state, const double *const *param,
                      const double *load, size_t n, int running) {
  double *speed = state[S_SPEED], *flow = state[S_FLOW];
  for (size_t i = 0; !running && i < n; i++) {
    speed[i] = 0.0;
    flow[i] = 0.0;
  }
  for (size_t c = 0; running && c < n; c += CHUNK) {
    const size_t end = n - c < CHUNK ? n : c + CHUNK;
    run_t r[CHUNK];
    unsigned char ran[CHUNK];
    for (size_t i = c; i < end; i++) {
      double x[RC_KIND_MAX_STATES];
      for (size_t d = 0; d <= S_OIL_K; d++) {
        x[d] = state[d][i];
      }
      ran[i - c] = (unsigned char)(!(load[i] <= 0.0) &&
                                   pump_run(p, x, param[P_WA][i], load[i], &r[i - c]));
    }
    for (size_t i = c; i < end; i++) {
      if (!ran[i - c]) {
        speed[i] = 0.0;
        flow[i] = 0.0;
        continue;
      }
      double x[RC_KIND_MAX_STATES];
      x[S_RADIAL] = state[S_RADIAL][i];
      x[S_THRUST] = state[S_THRUST][i];
      pump_wear(p, &r[i - c], param[P_WRADIAL][i], param[P_WTHRUST][i], x);
      for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
        state[d][i] = x[d];
      }
    }
  }
}

static rc_status_t step(void *self, const rc_kind_block_t *const *blocks, rc_kind_step_t *s) {
  (void)self;
  for (size_t k = 0; k < s->units; k++) {
    const pump_t p = pump_of(blocks[k]);
    step_unit(&p, s->state[k], s->param[k], s->load[k], s->count, s->running[k]);
  }
  return RC_OK;
}

static void point_step(const rc_kind_block_t *b, double *x, const double *theta, double load,
                       double fraction, int running) {
  (void)fraction;
  if (!running || load <= 0.0 || failed(b, x)) { /* pump_step's stand-still, without constants */
    x[S_SPEED] = 0.0;
    x[S_FLOW] = 0.0;
    return;
  }
  const pump_t p = pump_of(b);
  pump_step(&p, x, theta, load, running);
}

static double rating(const rc_kind_block_t *b) { return new_capacity(b); }

const rc_kind_t rc_kind_centrifugal_pump = {
    .name = "centrifugal_pump",
    .summary = "centrifugal pump with impeller and bearing wear (ProgPy CentrifugalPumpWithWear, "
               "quasi-steady): delivers flow up to its speed and temperature limits",
    .capacity_unit = "m^3/h",
    .delivers = "flow",
    .block_bytes = sizeof(rc_centrifugal_pump_t),
    .states = sizeof states / sizeof states[0],
    .state = states,
    .params = sizeof params / sizeof params[0],
    .param = params,
    .keys = sizeof keys / sizeof keys[0],
    .key = keys,
    .defaults = defaults,
    .check = check,
    .check_keys = check_keys,
    .rating = rating,
    .capacity = capacity,
    .capacity_add = capacity_add,
    .running_set = running_set,
    .failed = failed,
    .wear_range = wear_range,
    .new_capacity = new_capacity,
    .worst_capacity = worst_capacity,
    .bounded = NULL,
    .create = NULL,
    .destroy = NULL,
    .step = step,
    .point_step = point_step,
};
