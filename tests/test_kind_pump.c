/* The centrifugal_pump kind (lib/src/kinds/centrifugal_pump.c,
 * docs/kind_centrifugal_pump.md): its table is sound but for its stage
 * ("flow", which the stage names do not hold yet), its functions agree with
 * each other (vectorised step == point_step, capacity_add == capacity,
 * running_set == failed), its fast paths are its equations point by point
 * over a block of varied units and particles, its four limits fail it, its closed forms are
 * what the docs say, and its keys refuse values out of range by name. */
#include "unit.h"

#include <math.h>
#include <string.h>

#include "reconf/reconf.h"
#include "reconf/kinds_builtin.h"

static const rc_kind_t *const K = &rc_kind_centrifugal_pump;

static void fresh(rc_kind_block_t *b, double *x) {
  K->defaults(b);
  for (size_t d = 0; d < K->states; d++) {
    x[d] = rc_kind_value(b, K->state[d].initial_offset);
  }
}

static void the_table_is_sound(void **state) {
  (void)state;
  const char *why = NULL;
  if (!rc_kind_valid(K, &why)) {
    fail_msg("%s", why);
  }
  assert_int_equal(K->states, 8);
  assert_int_equal(K->params, 3);
  assert_string_equal(K->capacity_unit, "m^3/h");
  assert_string_equal(K->delivers, "flow");
  rc_kinds_t kinds;
  rc_kinds_builtin(&kinds);
  assert_ptr_equal(rc_kinds_find(&kinds, "centrifugal_pump"), K);
  rc_kind_block_t b;
  K->defaults(&b);
  assert_null(K->check_keys(&b, &why));
  assert_true(K->check(&b, 40, 1e4, &why));
}

static void a_new_pump_delivers_its_rating_and_wears_with_flow(void **state) {
  (void)state;
  rc_kind_block_t b;
  double x[RC_KIND_MAX_STATES];
  fresh(&b, x);
  const double cap = K->capacity(&b, x);
  assert_true(cap > 380.0 && cap < 420.0); /* ProgPy's pump: about 0.11 m^3/s */
  assert_true(K->rating(&b) == K->new_capacity(&b));
  assert_true(K->worst_capacity(&b) == 0.0);
  assert_false(K->failed(&b, x));
  const double theta[3] = {7e-5, 6e-13, 8e-13};
  double y[RC_KIND_MAX_STATES];
  memcpy(y, x, sizeof y);
  K->point_step(&b, y, theta, 300.0, 1.0, 1);
  /* A falls linearly: wA Q^2 over the step, Q = Qout + QLeak. */
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(&b);
  const double q = 300.0 / 3600.0 - u.leak_c * sqrt(u.discharge_pa - u.suction_pa);
  assert_close(y[0], x[0] - theta[0] * q * q * u.step_hours * 3600.0, 1e-12, 0.0);
  assert_close(y[7], 300.0, 1e-12, 0.0);
  assert_true(y[1] > x[1] && y[2] > x[2]); /* bearings wear */
  /* r grows as exp(wr * trapezoid of w^2): log ratios in proportion to the rates */
  assert_close(log(y[1] / x[1]) / log(y[2] / x[2]), theta[1] / theta[2], 1e-9, 0.0);
  assert_true(y[3] > u.ambient_k && y[4] > u.ambient_k && y[5] > u.ambient_k);
  assert_true(y[6] > 0.0 && y[6] < u.max_speed_rad_s);
  /* Off, or no load: nothing wears, it stands still. */
  double z[RC_KIND_MAX_STATES];
  memcpy(z, y, sizeof z);
  K->point_step(&b, z, theta, 300.0, 1.0, 0);
  assert_memory_equal(z, y, 6 * sizeof(double));
  assert_true(z[6] == 0.0 && z[7] == 0.0);
  memcpy(z, y, sizeof z);
  K->point_step(&b, z, theta, 0.0, 0.0, 1);
  assert_memory_equal(z, y, 6 * sizeof(double));
  /* More than its capacity: flat out at the speed limit, delivering less. */
  memcpy(z, x, sizeof z);
  K->point_step(&b, z, theta, 1e4, 1.0, 1);
  assert_close(z[6], u.max_speed_rad_s, 1e-12, 0.0);
  assert_true(z[7] <= cap && z[7] > 0.9 * cap);
  /* Wear: A's and the bearings' ranges. */
  double lo = 0, hi = 0;
  assert_true(K->wear_range(&b, 0, &lo, &hi) && lo == u.area && hi == u.area_limit);
  assert_true(K->wear_range(&b, 2, &lo, &hi) && lo == u.r_thrust && hi > lo);
  assert_true(K->wear_range(&b, 1, &lo, &hi) && lo == u.r_radial && hi > lo);
  assert_false(K->wear_range(&b, 3, &lo, &hi));
  assert_true(rc_kind_unit_wear(K, &b, y) > 0.0 && rc_kind_unit_wear(K, &b, x) == 0.0);
}

static void each_limit_fails_the_pump(void **state) {
  (void)state;
  rc_kind_block_t b;
  double x[RC_KIND_MAX_STATES];
  fresh(&b, x);
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(&b);
  const size_t dim[4] = {0, 3, 4, 5};
  const double at[4] = {u.area_limit, u.thrust_limit_k, u.radial_limit_k, u.oil_limit_k};
  const double near[4] = {u.area_limit * 1.0001, u.thrust_limit_k - 0.01,
                          u.radial_limit_k - 0.01, u.oil_limit_k - 0.01};
  for (int i = 0; i < 4; i++) {
    double y[RC_KIND_MAX_STATES];
    memcpy(y, x, sizeof y);
    y[dim[i]] = near[i];
    assert_false(K->failed(&b, y));
    y[dim[i]] = at[i];
    assert_true(K->failed(&b, y));
    assert_true(K->capacity(&b, y) == 0.0);
  }
  /* The impeller reaches its limit within a step: it stops there. */
  double y[RC_KIND_MAX_STATES];
  memcpy(y, x, sizeof y);
  const double fast[3] = {1.0, 0.0, 0.0};
  K->point_step(&b, y, fast, 300.0, 1.0, 1);
  assert_true(y[0] == u.area_limit && K->failed(&b, y));
  memcpy(y, x, sizeof y);
  K->point_step(&b, y, fast, 1e4, 1.0, 1); /* the same, flat out */
  assert_true(y[0] == u.area_limit && K->failed(&b, y));
  /* A hot bearing limits the speed, hence the capacity, before it fails. */
  memcpy(y, x, sizeof y);
  y[2] = 4e-6;
  assert_true(K->capacity(&b, y) < K->capacity(&b, x));
  memcpy(y, x, sizeof y);
  const double hot[3] = {0.0, 0.0, 1e-9};
  K->point_step(&b, y, hot, 300.0, 1.0, 1);
  assert_true(K->failed(&b, y) && y[3] >= u.thrust_limit_k);
  const double before = y[3];
  K->point_step(&b, y, hot, 0.0, 0.0, 0); /* stays failed */
  assert_true(K->failed(&b, y) && y[3] == before);
}

/* Unit k's slot of a block step: its n particles' state rows and parameter
 * rows, loads and load fractions, and whether it runs. */
static void set_unit(rc_kind_step_t *s, size_t k, size_t n, double rows[][n], double th[][n],
                     double *load, double *frac, unsigned char running) {
  for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
    s->state[k][d] = rows[d];
  }
  for (size_t d = 0; d < 3; d++) {
    s->param[k][d] = th[d];
  }
  s->load[k] = load;
  s->fraction[k] = frac;
  s->running[k] = running;
}

enum { N = 7 };

static void the_vectorised_forms_are_the_point_forms(void **state) {
  (void)state;
  rc_kind_block_t b;
  double x0[RC_KIND_MAX_STATES];
  fresh(&b, x0);
  const rc_kind_block_t *blocks[1] = {&b};
  double rows[RC_KIND_MAX_STATES][N], th[3][N], load[N], frac[N];
  const double loads[N] = {0.0, 150.0, 300.0, 380.0, 1e4, 300.0, 300.0};
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      rows[d][i] = x0[d];
    }
    rows[0][i] -= 0.4 * (double)i; /* worn impellers */
    th[0][i] = 1e-5 * (double)(i + 1);
    th[1][i] = 1e-13 * (double)(i + 1);
    th[2][i] = 2e-13 * (double)(i + 1);
    load[i] = loads[i];
    frac[i] = 1.0;
  }
  rows[3][6] = 400.0; /* failed hot */
  double expect[N][RC_KIND_MAX_STATES];
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      expect[i][d] = rows[d][i];
    }
    const double theta[3] = {th[0][i], th[1][i], th[2][i]};
    K->point_step(&b, expect[i], theta, load[i], 1.0, 1);
  }
  double acc[N] = {0}, point_cap[N];
  unsigned mask[N] = {0};
  const double *cx[RC_KIND_MAX_STATES];
  for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
    cx[d] = rows[d];
  }
  K->capacity_add(&b, cx, N, acc);
  K->running_set(&b, cx, N, 2u, mask);
  for (size_t i = 0; i < N; i++) {
    double xi[RC_KIND_MAX_STATES];
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      xi[d] = rows[d][i];
    }
    point_cap[i] = K->capacity(&b, xi);
    assert_true(acc[i] == point_cap[i]);
    assert_int_equal(mask[i], K->failed(&b, xi) ? 0u : 4u);
  }
  rc_kind_step_t s = {.count = N, .units = 1};
  set_unit(&s, 0, N, rows, th, load, frac, 1);
  assert_int_equal(K->step(NULL, blocks, &s), RC_OK);
  for (size_t i = 0; i < N; i++) {
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      assert_true(rows[d][i] == expect[i][d]);
    }
  }
}

/* The kind's equations point by point, as docs/kind_centrifugal_pump.md
 * writes them and in the order it writes them, every constant taken from
 * the keys at each use: the definition the kind's fast paths (constants
 * once per block, the held flow's end speed reused, off units skipped)
 * must reproduce. */
typedef struct {
  rc_centrifugal_pump_t u;
  double lift, leak, k[3][2], rise[3];
} ref_pump_t;

static ref_pump_t ref_pump(const rc_kind_block_t *b) {
  ref_pump_t p;
  p.u = rc_centrifugal_pump_get(b);
  const rc_centrifugal_pump_t *u = &p.u;
  p.lift = u->discharge_pa - u->suction_pa;
  p.leak = -u->leak_c * sqrt(fabs(p.lift)); /* QLeak: negative */
  const double gt = u->h_thrust_amb + u->h_thrust_oil, gr = u->h_radial_amb + u->h_radial_oil;
  const double geff = u->h_oil_amb + u->h_oil_thrust * u->h_thrust_amb / gt +
                      u->h_oil_radial * u->h_radial_amb / gr;
  const double oil_t = u->h_oil_thrust / (gt * geff), oil_r = u->h_oil_radial / (gr * geff);
  p.k[0][0] = (1.0 + u->h_thrust_oil * oil_t) / gt; /* theta_t per watt of qt */
  p.k[0][1] = u->h_thrust_oil * oil_r / gt;
  p.k[1][0] = u->h_radial_oil * oil_t / gr;
  p.k[1][1] = (1.0 + u->h_radial_oil * oil_r) / gr;
  p.k[2][0] = oil_t;
  p.k[2][1] = oil_r;
  p.rise[0] = u->thrust_limit_k - u->ambient_k;
  p.rise[1] = u->radial_limit_k - u->ambient_k;
  p.rise[2] = u->oil_limit_k - u->ambient_k;
  return p;
}

/* Q = (c^2 b w + sqrt(c^4 b^2 w^2 + 4 c^2 (A w^2 - lift))) / 2, none below 0. */
static double ref_flow(const ref_pump_t *p, double area, double w) {
  const double c2 = p->u.flow_c * p->u.flow_c, bw = p->u.head_b * w;
  const double disc = c2 * c2 * bw * bw + 4.0 * c2 * (area * w * w - p->lift);
  return disc < 0.0 ? 0.0 : 0.5 * (c2 * bw + sqrt(disc));
}

/* w = (-b Q + sqrt(b^2 Q^2 + 4 A (Q^2 / c^2 + lift))) / (2 A). */
static double ref_speed(const ref_pump_t *p, double area, double q) {
  const double c = p->u.flow_c, bq = p->u.head_b * q;
  return (-bq + sqrt(bq * bq + 4.0 * area * (q * q / (c * c) + p->lift))) / (2.0 * area);
}

/* w_cap^2 = min(wmax^2, min over the three of rise / theta per w^2). */
static double ref_speed_limit(const ref_pump_t *p, double rr, double rt) {
  double w2 = p->u.max_speed_rad_s * p->u.max_speed_rad_s;
  for (int j = 0; j < 3; j++) {
    const double per_w2 = p->k[j][0] * rt + p->k[j][1] * rr;
    if (per_w2 > 0.0 && p->rise[j] < w2 * per_w2) {
      w2 = p->rise[j] / per_w2;
    }
  }
  return sqrt(w2 > 0.0 ? w2 : 0.0);
}

static int ref_failed(const ref_pump_t *p, const double *x) {
  return x[0] <= p->u.area_limit || x[3] >= p->u.thrust_limit_k ||
         x[4] >= p->u.radial_limit_k || x[5] >= p->u.oil_limit_k;
}

/* m^3/s: Q(w_cap, A) - QLeak, 0 when failed or unable to lift. */
static double ref_capacity(const ref_pump_t *p, const double *x) {
  if (ref_failed(p, x)) {
    return 0.0;
  }
  const double q = ref_flow(p, x[0], ref_speed_limit(p, x[1], x[2]));
  return q > 0.0 ? q - p->leak : 0.0;
}

/* One step: the flow held (A linear in time, the trapezoid of w^2) when
 * the speed at the step's end is within the limit, else flat out (Heun on
 * A at w_cap); a step ends early when A reaches its limit. */
static void ref_step(const ref_pump_t *p, double *x, const double *th, double load, int on) {
  const double cap = ref_capacity(p, x);
  double out = load / 3600.0;
  out = out < cap ? out : cap;
  if (!on || !(out > 0.0)) {
    x[6] = x[7] = 0.0;
    return;
  }
  const double h = p->u.step_hours * 3600.0, a0 = x[0], lim = p->u.area_limit;
  const double q = out + p->leak > 0.0 ? out + p->leak : 0.0;
  const double wlim = ref_speed_limit(p, x[1], x[2]);
  const double end = a0 - th[0] * q * q * h;
  double secs = h, area, speed, w2dt, qout;
  if (ref_speed(p, end > lim ? end : lim, q) <= wlim) {
    const double fall = th[0] * q * q;
    area = a0 - fall * h;
    if (fall * h >= a0 - lim) {
      secs = (a0 - lim) / fall;
      area = lim;
    }
    const double w0 = ref_speed(p, a0, q);
    speed = ref_speed(p, area, q);
    w2dt = 0.5 * (w0 * w0 + speed * speed) * secs;
    qout = out;
  } else {
    const double q0 = ref_flow(p, a0, wlim), pred = a0 - th[0] * q0 * q0 * h;
    const double q1 = ref_flow(p, pred > 0.0 ? pred : 0.0, wlim);
    const double fall = 0.5 * th[0] * (q0 * q0 + q1 * q1);
    qout = 0.5 * (q0 + q1) - p->leak;
    qout = qout > 0.0 ? qout : 0.0;
    area = a0 - fall * h;
    if (fall * h >= a0 - lim) {
      secs = (a0 - lim) / fall;
      area = lim;
    }
    speed = wlim;
    w2dt = wlim * wlim * secs;
  }
  const double gr = th[1] * w2dt, gt = th[2] * w2dt;
  x[0] = area;
  x[1] *= exp(gr < 700.0 ? gr : 700.0);
  x[2] *= exp(gt < 700.0 ? gt : 700.0);
  const double qt = x[2] * speed * speed, qr = x[1] * speed * speed;
  for (int j = 0; j < 3; j++) {
    x[3 + j] = p->u.ambient_k + p->k[j][0] * qt + p->k[j][1] * qr;
  }
  x[6] = speed;
  x[7] = qout * 3600.0;
}

/* Same arithmetic, so the same bits where the compiler evaluates it as
 * written (GCC in ISO C mode does not contract a * b + c into an FMA). A
 * compiler that contracts may fuse differently in the two: at most an ulp
 * per fused operation, no worse than tenfold through the speed's
 * -b Q + sqrt(...), so well within 1e-12 relative; an error in an
 * equation (a coefficient 0.1 % off) is 1e9 times larger. */
#define SAME_REL 1e-12
#define SAME_ABS 1e-300

static void same(double got, double want, size_t unit, size_t i, size_t d, size_t *exact) {
  if (!(fabs(got - want) <= SAME_ABS + SAME_REL * fabs(want))) {
    fail_msg("unit %zu particle %zu state %zu: %.17g, the equations give %.17g", unit, i, d, got,
             want);
  }
  *exact += got == want;
}

enum { BLOCK_UNITS = 5, BLOCK_N = 40 };

/* Five units whose keys differ (a new pump, P2's slow drive and hot thrust
 * bearing, a high lift that a worn impeller cannot reach, a short hot step
 * with other conductances, and one that is off) and forty particles
 * spanning the states the branches turn on: worn impellers, some within a
 * step of their limit, hot bearings that bring the speed limit below the
 * drive's, each failure, loads from none to more than the capacity. */
static void block_units(rc_kind_block_t *b) {
  static const char *const keys[BLOCK_UNITS][4][2] = {
      {{NULL, NULL}},
      {{"max_speed_rad_s", "314.159265359"}, {"r_thrust", "3.8e-6"}, {NULL, NULL}},
      {{"suction_pressure_pa", "0"}, {"discharge_pressure_pa", "1.5e6"}, {"impeller_area", "12"},
       {NULL, NULL}},
      {{"step_hours", "2"}, {"ambient_temperature_k", "305"}, {"h_oil_radial", "2.2"},
       {"head_coefficient", "15000"}},
      {{"impeller_area", "10.25"}, {NULL, NULL}},
  };
  for (size_t k = 0; k < BLOCK_UNITS; k++) {
    K->defaults(&b[k]);
    for (size_t j = 0; j < 4 && keys[k][j][0] != NULL; j++) {
      if (keys[k][j][1] == NULL) {
        continue;
      }
      rc_scenario_error_t err;
      assert_int_equal(rc_scenario_set_kind_key(K, &b[k], keys[k][j][0], keys[k][j][1], &err),
                       RC_OK);
    }
    const char *why = NULL;
    assert_null(K->check_keys(&b[k], &why));
  }
}

static void block_particles(const rc_kind_block_t *b, double rows[][BLOCK_N],
                            double th[][BLOCK_N], double *load) {
  const rc_centrifugal_pump_t u = rc_centrifugal_pump_get(b);
  for (size_t i = 0; i < BLOCK_N; i++) {
    const double f = (double)i / (double)(BLOCK_N - 1); /* 0 .. 1 */
    rows[0][i] = u.area - (u.area - u.area_limit) * (0.999 * f);
    rows[1][i] = u.r_radial * (1.0 + 3.0 * f * f);
    rows[2][i] = u.r_thrust * (1.0 + 2.5 * (double)(i % 5) / 4.0);
    rows[3][i] = u.ambient_k + 30.0 * f;
    rows[4][i] = u.ambient_k + 20.0 * (1.0 - f);
    rows[5][i] = u.ambient_k + 15.0 * f;
    rows[6][i] = 100.0 * f;
    rows[7][i] = 200.0 * (1.0 - f);
    th[0][i] = 7e-5 * (0.5 + (double)(i % 7) / 3.0) * (i % 9 == 4 ? 60.0 : 1.0);
    th[1][i] = 6e-13 * (0.5 + (double)(i % 3));
    th[2][i] = 8e-13 * (0.5 + (double)(i % 4)) * (i % 11 == 7 ? 300.0 : 1.0);
    static const double loads[8] = {0.0, 120.0, 250.0, 330.0, 400.0, 1e4, -5.0, 290.0};
    load[i] = loads[i % 8];
  }
  rows[0][3] = u.area_limit;         /* failed: impeller */
  rows[3][11] = u.thrust_limit_k;    /* failed: thrust bearing */
  rows[4][19] = u.radial_limit_k + 1.0; /* failed: radial bearing */
  rows[5][27] = u.oil_limit_k;       /* failed: oil */
}

static void the_fast_paths_are_the_equations_over_a_block(void **state) {
  (void)state;
  rc_kind_block_t b[BLOCK_UNITS];
  block_units(b);
  static double rows[BLOCK_UNITS][RC_KIND_MAX_STATES][BLOCK_N], th[BLOCK_UNITS][3][BLOCK_N],
      load[BLOCK_UNITS][BLOCK_N], frac[BLOCK_N];
  double want[BLOCK_UNITS][BLOCK_N][RC_KIND_MAX_STATES];
  double want_cap[BLOCK_UNITS][BLOCK_N];
  rc_kind_step_t s = {.count = BLOCK_N, .units = BLOCK_UNITS};
  const rc_kind_block_t *blocks[BLOCK_UNITS];
  size_t exact = 0, values = 0, held = 0, flat = 0, ended = 0, limited = 0, none = 0;
  for (size_t k = 0; k < BLOCK_UNITS; k++) {
    block_particles(&b[k], rows[k], th[k], load[k]);
    const ref_pump_t p = ref_pump(&b[k]);
    const int on = k != 4;
    for (size_t i = 0; i < BLOCK_N; i++) {
      double x[RC_KIND_MAX_STATES];
      for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
        x[d] = want[k][i][d] = rows[k][d][i];
      }
      want_cap[k][i] = ref_capacity(&p, x) * 3600.0;
      limited += ref_speed_limit(&p, x[1], x[2]) < p.u.max_speed_rad_s;
      none += !ref_failed(&p, x) && want_cap[k][i] == 0.0;
      const double theta[3] = {th[k][0][i], th[k][1][i], th[k][2][i]};
      ref_step(&p, want[k][i], theta, load[k][i], on);
      if (want[k][i][6] > 0.0) {
        held += want[k][i][6] < ref_speed_limit(&p, x[1], x[2]);
        flat += want[k][i][6] == ref_speed_limit(&p, x[1], x[2]);
        ended += want[k][i][0] == p.u.area_limit;
      }
    }
    blocks[k] = &b[k];
    set_unit(&s, k, BLOCK_N, rows[k], th[k], load[k], frac, (unsigned char)on);
  }
  /* The block spans the branches: held and flat out, ended at the impeller
   * limit, a temperature below the drive's limit, no lift. */
  assert_true(held > 10 && flat > 3 && ended > 1 && limited > 3 && none > 0);
  for (size_t k = 0; k < BLOCK_UNITS; k++) {
    const double *cx[RC_KIND_MAX_STATES];
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      cx[d] = rows[k][d];
    }
    double acc[BLOCK_N] = {0};
    unsigned mask[BLOCK_N] = {0};
    K->capacity_add(&b[k], cx, BLOCK_N, acc);
    K->running_set(&b[k], cx, BLOCK_N, 1u, mask);
    const ref_pump_t p = ref_pump(&b[k]);
    for (size_t i = 0; i < BLOCK_N; i++) {
      double x[RC_KIND_MAX_STATES];
      for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
        x[d] = rows[k][d][i];
      }
      same(acc[i], want_cap[k][i], k, i, 8, &exact);
      same(K->capacity(&b[k], x), want_cap[k][i], k, i, 8, &exact);
      assert_int_equal(mask[i], ref_failed(&p, x) ? 0u : 2u);
      assert_int_equal(K->failed(&b[k], x) != 0, ref_failed(&p, x));
      const double theta[3] = {th[k][0][i], th[k][1][i], th[k][2][i]};
      K->point_step(&b[k], x, theta, load[k][i], 1.0, s.running[k]);
      for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
        same(x[d], want[k][i][d], k, i, d, &exact);
      }
      values += 2 + RC_KIND_MAX_STATES;
    }
    double x0[RC_KIND_MAX_STATES];
    for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
      x0[d] = rc_kind_value(&b[k], K->state[d].initial_offset);
    }
    x0[3] = x0[4] = x0[5] = p.u.ambient_k; /* a new pump at rest: its rating */
    same(K->new_capacity(&b[k]), ref_capacity(&p, x0) * 3600.0, k, 0, 8, &exact);
    values++;
  }
  assert_int_equal(K->step(NULL, blocks, &s), RC_OK);
  for (size_t k = 0; k < BLOCK_UNITS; k++) {
    for (size_t i = 0; i < BLOCK_N; i++) {
      for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
        same(rows[k][d][i], want[k][i][d], k, i, d, &exact);
      }
      values += RC_KIND_MAX_STATES;
    }
  }
  print_message("%zu of %zu values bit for bit the equations' (the rest within %.0e)\n", exact,
                values, SAME_REL);
}

/* The step skips a running pump's capacity when the load's speed now is
 * below (1 - 2e-7) of the speed limit (docs/kind_centrifugal_pump.md,
 * "Speed"): loads on either side of that margin and of the capacity itself
 * (1e-9 apart, a thousand times the tolerance of same()) give the
 * equations' values, point by point and over a block, and never more than
 * the capacity. */
enum { EDGE_FACTORS = 9 };

static void loads_at_the_capacitys_edge_are_the_equations(void **state) {
  (void)state;
  static const double factor[EDGE_FACTORS] = {1.0 - 1e-6, 1.0 - 4e-7, 1.0 - 2e-7, 1.0 - 1e-7,
                                              1.0 - 1e-9, 1.0,        1.0 + 1e-9, 1.0 + 1e-7,
                                              1.0 + 1e-6};
  rc_kind_block_t b[BLOCK_UNITS];
  block_units(b);
  size_t exact = 0, ran = 0;
  for (size_t k = 0; k < BLOCK_UNITS; k++) {
    static double rows[RC_KIND_MAX_STATES][BLOCK_N], th[3][BLOCK_N], load[BLOCK_N];
    block_particles(&b[k], rows, th, load);
    const ref_pump_t p = ref_pump(&b[k]);
    for (size_t i = 0; i < BLOCK_N; i++) {
      double x0[RC_KIND_MAX_STATES];
      for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
        x0[d] = rows[d][i];
      }
      const double cap = ref_capacity(&p, x0) * 3600.0;
      if (!(cap > 0.0)) {
        continue;
      }
      const double theta[3] = {th[0][i], th[1][i], th[2][i]};
      double rows_k[RC_KIND_MAX_STATES][EDGE_FACTORS], th_k[3][EDGE_FACTORS];
      double load_k[EDGE_FACTORS], frac[EDGE_FACTORS] = {0};
      double want[EDGE_FACTORS][RC_KIND_MAX_STATES];
      for (size_t e = 0; e < EDGE_FACTORS; e++) {
        load_k[e] = cap * factor[e];
        memcpy(want[e], x0, sizeof x0);
        ref_step(&p, want[e], theta, load_k[e], 1);
        double x[RC_KIND_MAX_STATES];
        memcpy(x, x0, sizeof x);
        K->point_step(&b[k], x, theta, load_k[e], 1.0, 1);
        for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
          same(x[d], want[e][d], k, i, d, &exact);
          rows_k[d][e] = x0[d];
        }
        for (size_t d = 0; d < 3; d++) {
          th_k[d][e] = theta[d];
        }
        assert_true(want[e][7] <= cap * (1.0 + 1e-12)); /* never more than the capacity */
        ran += want[e][6] > 0.0;
      }
      rc_kind_step_t s = {.count = EDGE_FACTORS, .units = 1};
      const rc_kind_block_t *blocks[1] = {&b[k]};
      set_unit(&s, 0, EDGE_FACTORS, rows_k, th_k, load_k, frac, 1);
      assert_int_equal(K->step(NULL, blocks, &s), RC_OK);
      for (size_t e = 0; e < EDGE_FACTORS; e++) {
        for (size_t d = 0; d < RC_KIND_MAX_STATES; d++) {
          same(rows_k[d][e], want[e][d], k, i, d, &exact);
        }
      }
    }
  }
  print_message("%zu values bit for bit the equations'; %zu steps ran\n", exact, ran);
  assert_true(ran > 500);
}

static void keys_out_of_range_are_refused_by_name(void **state) {
  (void)state;
  static const char *const bad[][2] = {
      {"step_hours", "0"},           {"step_hours", "1e5"},
      {"flow_coefficient", "-1"},    {"impeller_area", "0"},
      {"thrust_limit_k", "5000"},    {"w_a_mean", "-1e-5"},
      {"w_thrust_sd", "1"},          {"temperature_reading_sd_k", "0"},
      {"discharge_pressure_pa", "nan"}, {"max_speed_rad_s", "1e9"},
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    rc_kind_block_t b;
    K->defaults(&b);
    rc_scenario_error_t err;
    memset(&err, 0, sizeof err);
    assert_int_not_equal(rc_scenario_set_kind_key(K, &b, bad[i][0], bad[i][1], &err), RC_OK);
    if (strstr(err.key, bad[i][0]) == NULL && strstr(err.message, bad[i][0]) == NULL) {
      fail_msg("%s = %s: the error names '%s' / '%s'", bad[i][0], bad[i][1], err.key,
               err.message);
    }
  }
  /* Across keys: the key at fault is named. */
  static const char *const cross[][3] = {
      {"suction_pressure_pa", "1e6", "discharge_pressure_pa"},
      {"impeller_area_limit", "13", "impeller_area_limit"},
      {"oil_limit_k", "280", "oil_limit_k"},
      {"r_thrust", "1e-4", "max_speed_rad_s"},
      {"impeller_area", "1", "impeller_area_limit"},
  };
  for (size_t i = 0; i < sizeof cross / sizeof cross[0]; i++) {
    rc_kind_block_t b;
    K->defaults(&b);
    rc_scenario_error_t err;
    assert_int_equal(rc_scenario_set_kind_key(K, &b, cross[i][0], cross[i][1], &err), RC_OK);
    const char *why = NULL;
    const char *key = K->check_keys(&b, &why);
    assert_non_null(key);
    assert_string_equal(key, cross[i][2]);
    assert_int_equal(rc_scenario_check_kind_unit(K, &b, 10, 400.0, &err), RC_E_INVALID_ARG);
    assert_non_null(strstr(err.key, cross[i][2]));
  }
  /* A pump that cannot lift the head at its speed limit. */
  rc_kind_block_t b;
  K->defaults(&b);
  rc_scenario_error_t err;
  assert_int_equal(rc_scenario_set_kind_key(K, &b, "max_speed_rad_s", "100", &err), RC_OK);
  const char *why = NULL;
  assert_string_equal(K->check_keys(&b, &why), "max_speed_rad_s");
  assert_non_null(strstr(why, "cannot lift"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(the_table_is_sound),
      cmocka_unit_test(a_new_pump_delivers_its_rating_and_wears_with_flow),
      cmocka_unit_test(each_limit_fails_the_pump),
      cmocka_unit_test(the_vectorised_forms_are_the_point_forms),
      cmocka_unit_test(the_fast_paths_are_the_equations_over_a_block),
      cmocka_unit_test(loads_at_the_capacitys_edge_are_the_equations),
      cmocka_unit_test(keys_out_of_range_are_refused_by_name),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
