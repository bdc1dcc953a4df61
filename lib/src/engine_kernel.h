/* The leak ODE's right-hand side (Eq. 16) over vectors of entries, shared by
 * the engine module's integrators (library-internal): CVODE's right-hand
 * side in engine.c and the embedded Runge-Kutta pair in engine_rk.c. */
#ifndef RECONF_ENGINE_KERNEL_H
#define RECONF_ENGINE_KERNEL_H

#include <math.h>
#include <stddef.h>

#include "reconf/engine.h"

/* The leak ODE's right-hand side runs for every particle and engine dozens of
 * times a step, so its constants are derived once (per integrator, or per
 * call of the public functions that use them) and it divides only once per
 * entry. Table 3 is kept as the pieces that matter: the speed only moves
 * between N_idle (u = 0) and N_idle + N_range (u = 1), so f_N there is its
 * value at the low end plus, for each row interval that overlaps that range,
 * the interval's slope times the part of it below the speed. That sum has no
 * search and no branch, which lets the compiler vectorise the loop over the
 * particles (docs/performance.md, "The leak right-hand side"). */
typedef struct {
  double low_rpm;   /* where the piece starts */
  double width_rpm; /* how long it is */
  double slope;     /* f_N per rpm along it */
} vibration_piece_t;

typedef struct {
  const rc_engine_params_t *p;
  /* p's numbers the right-hand side reads, copied: read through p, GCC no
   * longer vectorises the pass over the entries (it cannot rule out that
   * the stores change them). */
  double min_fraction, rated_kw, boost_pa, ambient_pa, idle_rpm, range_rpm;
  double inv_critical_leak_m2;
  double inv_ambient_pa;
  double vibration_low; /* f_N at the lowest speed the engine runs at */
  vibration_piece_t piece[RC_MAX_VIBRATION_POINTS - 1];
  size_t pieces;
} leak_kernel_t;

/* Table 3's slope between rows i - 1 and i. */
static inline double row_slope(const rc_engine_params_t *p, size_t i) {
  return (p->vibration_factor[i] - p->vibration_factor[i - 1]) /
         (p->vibration_speed_rpm[i] - p->vibration_speed_rpm[i - 1]);
}

/* f_N by Table 3 at any speed: the rows' linear interpolation, held at the
 * first and last rows. Each interval is read from its own first row, so at
 * a row the value is that row's exactly. */
static inline double table_vibration(const rc_engine_params_t *p, double speed_rpm) {
  const size_t last = p->vibration_points - 1;
  const double *x = p->vibration_speed_rpm;
  const double *f = p->vibration_factor;
  if (speed_rpm <= x[0]) {
    return f[0];
  }
  if (speed_rpm >= x[last]) {
    return f[last];
  }
  size_t i = 1;
  while (i < last && speed_rpm >= x[i]) {
    i++;
  }
  return f[i - 1] + (speed_rpm - x[i - 1]) * row_slope(p, i);
}

static inline void leak_kernel_init(leak_kernel_t *k, const rc_engine_params_t *p) {
  *k = (leak_kernel_t){
      .p = p,
      .min_fraction = p->min_power_fraction,
      .rated_kw = p->rated_power_kw,
      .boost_pa = p->boost_pressure_pa,
      .ambient_pa = p->ambient_pressure_pa,
      .idle_rpm = p->idle_speed_rpm,
      .range_rpm = p->speed_range_rpm,
      .inv_critical_leak_m2 = 1.0 / p->critical_leak_area_m2,
      .inv_ambient_pa = 1.0 / p->ambient_pressure_pa,
  };
  const double low = fmin(p->idle_speed_rpm, p->idle_speed_rpm + p->speed_range_rpm);
  const double high = fmax(p->idle_speed_rpm, p->idle_speed_rpm + p->speed_range_rpm);
  k->vibration_low = table_vibration(p, low);
  const double *x = p->vibration_speed_rpm;
  for (size_t i = 1; i < p->vibration_points; i++) {
    const double from = fmax(x[i - 1], low), to = fmin(x[i], high);
    if (to > from) {
      k->piece[k->pieces++] = (vibration_piece_t){from, to - from, row_slope(p, i)};
    }
  }
}

/* The part of a piece below `speed_rpm`, times its slope. */
static inline double piece_rise(const vibration_piece_t *piece, double speed_rpm) {
  double along = speed_rpm - piece->low_rpm;
  along = along > 0.0 ? along : 0.0;
  along = along < piece->width_rpm ? along : piece->width_rpm;
  return piece->slope * along;
}

/* Eq. 16's pressure term (p_int^2 - p_amb^2) / p_amb, never negative, and the
 * speed N, without the hold at A_L,max. With s = 1 + A / A_c = 1 / g(A) and
 * w = P_rated (f s + 1 - f) = P_max(A) s, one reciprocal 1 / (s w) gives
 * u = P_e / P_max = P_e s^2 / (s w), g = w / (s w) and u g = P_e s / (s w). */
static inline double kernel_pressure(const leak_kernel_t *k, double leak_m2, double share_kw,
                                     double *speed_rpm) {
  const double s = 1.0 + leak_m2 * k->inv_critical_leak_m2;
  const double w = k->rated_kw * (k->min_fraction * s + (1.0 - k->min_fraction));
  const double inv = 1.0 / (s * w);
  /* Every product before the choices: they are then selects, not branches. */
  const double u_free = share_kw * s * s * inv;
  const double u_g_free = share_kw * s * inv, u_g_saturated = w * inv;
  const double u = u_free < 1.0 ? u_free : 1.0;
  const double u_g = u_free < 1.0 ? u_g_free : u_g_saturated;
  const double boost_pa = k->boost_pa * u_g; /* p_int - p_amb */
  const double term = boost_pa * (2.0 * k->ambient_pa + boost_pa) * k->inv_ambient_pa;
  *speed_rpm = k->idle_rpm + k->range_rpm * u;
  return term > 0.0 ? term : 0.0;
}

/* Eq. 16's integrand for n entries, without the hold at A_L,max, in passes
 * the compiler can vectorise: the pressure term and speed of every entry,
 * f_N piece by piece, then the sum. `speed_rpm` and `vibration` are scratch
 * of n doubles. */
static inline void kernel_free_rates(const leak_kernel_t *k, size_t n,
                                     const double *restrict leak_m2,
                                     const double *restrict share_kw, const double *restrict c_p,
                                     const double *restrict c_n, double *restrict speed_rpm,
                                     double *restrict vibration, double *restrict rate) {
  for (size_t j = 0; j < n; j++) {
    rate[j] = c_p[j] * kernel_pressure(k, leak_m2[j], share_kw[j], &speed_rpm[j]);
    vibration[j] = k->vibration_low;
  }
  for (size_t i = 0; i < k->pieces; i++) {
    const vibration_piece_t piece = k->piece[i];
    for (size_t j = 0; j < n; j++) {
      vibration[j] += piece_rise(&piece, speed_rpm[j]);
    }
  }
  for (size_t j = 0; j < n; j++) {
    rate[j] += c_n[j] * vibration[j];
  }
}

/* The same for one entry (RK4 and the public rate). */
static inline double kernel_free_rate(const leak_kernel_t *k, double leak_m2, double share_kw,
                                      double c_p, double c_n) {
  double speed_rpm, vibration, rate;
  kernel_free_rates(k, 1, &leak_m2, &share_kw, &c_p, &c_n, &speed_rpm, &vibration, &rate);
  return rate;
}

/* The leak area where the load saturates for a share P_e: u = P_e s / w
 * reaches 1 at s = P_rated (1 - f) / (P_e - f P_rated), A = A_c (s - 1). The
 * rate's derivative in A jumps there (the pressure term follows u g below
 * and g above). +inf where it never saturates (P_e <= f P_rated); at or
 * below 0 where it already has (P_e >= P_rated). */
static inline double kernel_saturation_leak(const leak_kernel_t *k, double share_kw) {
  const double excess_kw = share_kw - k->min_fraction * k->rated_kw;
  const double s = k->rated_kw * (1.0 - k->min_fraction) / excess_kw;
  const double leak_m2 = (s - 1.0) / k->inv_critical_leak_m2;
  /* Computed whatever the case, then chosen: a select the pass over the
   * entries vectorises (no trap is read: the build does not trap). */
  return excess_kw > 0.0 ? leak_m2 : INFINITY;
}

#endif
