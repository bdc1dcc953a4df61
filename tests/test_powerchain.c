/* The power chain (reconf/powerchain.h): the electrical demand, shortfall
 * per group and per configuration (Eq. 3), the "cannot be short" bound,
 * risk (Eq. 9), wear, and the transition over a particle set (Eqs. 7-8):
 * running units share their group's demand in proportion to their rated
 * power, a failed motor carries nothing, the transition is the groups'
 * steps put together, and the reference splits exactly in halves as today. */
#include "unit.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/powerchain.h"
#include "reconf/scenario.h"
#include "system_fixture.h"

#define STEP_S (3.5 * 3600.0)

static rc_system_t reference(void) {
  rc_system_t sys;
  rc_system_reference(&sys);
  return sys;
}

static rc_system_t three_gensets(void) {
  rc_system_t sys;
  fixture_three_gensets(&sys);
  return sys;
}

static rc_system_t three_motors(void) {
  rc_system_t sys;
  fixture_three_motors(&sys);
  return sys;
}

static int is_leak(const rc_system_t *sys, size_t u) {
  return sys->group[sys->unit[u].group].kind == &rc_kind_boost_leak;
}

/* P_max(A) from the page for an engine rated `rated` kW:
 * rated (0.25 + 0.75 / (1 + A / 0.002)). */
static double ref_pmax(double a, double rated) {
  return rated * (0.25 + 0.75 / (1.0 + a / 0.002));
}

/* Independent leak ODE right-hand side for the reference engine rated
 * `rated` kW; f_N on the 1000..1800 rpm segment of Table 3 is 0.3 - 0.2 u. */
static double ref_rate(double a, double share_kw, double c_p, double c_n, double rated) {
  if (a >= 0.01) {
    return 0.0;
  }
  const double p_amb = 1.01325e5;
  const double g = 1.0 / (1.0 + a / 0.002);
  double u = share_kw / ref_pmax(a, rated);
  u = u < 1.0 ? u : 1.0;
  const double p_int = p_amb + 1.0e5 * u * g;
  return c_p * (p_int * p_int - p_amb * p_amb) / p_amb + c_n * (0.3 - 0.2 * u);
}

static double ref_leak(double a, double share_kw, double c_p, double c_n, double rated) {
  const long steps = 200000;
  const double h = STEP_S / (double)steps;
  for (long i = 0; i < steps; i++) {
    double k1 = ref_rate(a, share_kw, c_p, c_n, rated);
    double k2 = ref_rate(a + 0.5 * h * k1, share_kw, c_p, c_n, rated);
    double k3 = ref_rate(a + 0.5 * h * k2, share_kw, c_p, c_n, rated);
    double k4 = ref_rate(a + h * k3, share_kw, c_p, c_n, rated);
    a += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    a = a < 0.01 ? a : 0.01;
  }
  return a;
}

/* A set of n particles of `sys` with different parameters and states and
 * non-uniform weights. */
static void varied_set(fixture_set_t *o, const rc_system_t *sys, size_t n) {
  fixture_set(o, sys, n, n);
  for (size_t i = 0; i < n; i++) {
    const double x = (double)i / (double)n;
    for (size_t u = 0; u < sys->units; u++) {
      const rc_unit_t *unit = &sys->unit[u];
      const double y = fmod(x + 0.37 * (double)u, 1.0);
      double *s = &o->set.state[unit->state_dim][i];
      if (is_leak(sys, u)) {
        *s = 0.004 * y;
        o->set.param[unit->param_dim][i] = 1.4e-12 * (0.8 + 0.4 * y);
        o->set.param[unit->param_dim + 1][i] = 1.2e-8 * (1.2 - 0.4 * y);
      } else {
        *s = 2e-3 * (1.0 + y) / (double)(u + 1);
        o->set.param[unit->param_dim][i] = 0.1 + 0.003 * (y - 0.5);
      }
    }
    o->set.weight[i] = (1.0 + x) / (1.5 * (double)n); /* non-uniform */
  }
}

/* --- Electrical chain --- */

static void demand_is_power_over_efficiency_plus_hotel_load(void **state) {
  (void)state;
  rc_system_t sys = reference();
  assert_true(sys.stage[1].efficiency == 0.85);
  assert_true(sys.stage[1].load == 6.0);
  const double powers[] = {0.0, 19.6, 33.1, 60.2, 91.0};
  for (size_t i = 0; i < sizeof powers / sizeof powers[0]; i++) {
    rc_demand_t d = rc_chain_demand(&sys, powers[i]);
    assert_true(d.stage[0] == powers[i]);
    assert_true(d.stage[1] == powers[i] / 0.85 + 6.0);
  }
  sys.stage[1].efficiency = 0.5;
  sys.stage[1].load = 10.0;
  assert_close(rc_chain_demand(&sys, 20.0).stage[1], 50.0, 1e-15, 0.0);
}

static void generators_must_supply_d_and_motors_deliver_p(void **state) {
  (void)state;
  const rc_system_t systems[2] = {reference(), three_gensets()};
  for (size_t k = 0; k < 2; k++) {
    const rc_system_t *sys = &systems[k];
    const rc_demand_t d = rc_chain_demand(sys, 40.0);
    for (size_t g = 0; g < sys->groups; g++) {
      const double want = sys->group[g].kind == &rc_kind_boost_leak ? d.stage[1]
                                                                   : d.stage[0];
      assert_true(rc_powerchain_group_demand(sys, g, &d) == want);
    }
  }
}

/* --- Shortfall --- */

static void generator_shortfall_with_one_engine_degraded(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  fixture_set_t o;
  fixture_set(&o, &sys, 1, 1);
  o.set.state[0][0] = 0.0;   /* E1: P_max 108 kW */
  o.set.state[1][0] = 0.006; /* E2: g = 0.25, P_max = 108 (0.25 + 0.1875) = 47.25 kW */
  assert_close(ref_pmax(0.006, 108.0), 47.25, 1e-14, 0.0);
  o.set.state[2][0] = 1e-3;
  o.set.state[3][0] = 1e-3;
  /* D = 50 kW: engine 2 alone is short, engine 1 alone and both are not. */
  rc_demand_t d = {.stage = {30.0, 50.0}};
  assert_false(rc_powerchain_group_short(&sys, &o.set, 0, 0, 0x1, &d));
  assert_true(rc_powerchain_group_short(&sys, &o.set, 0, 0, 0x2, &d));
  assert_false(rc_powerchain_group_short(&sys, &o.set, 0, 0, 0x3, &d));
  const size_t e1 = fixture_config(&sys, "E1/M1+M2"), e2 = fixture_config(&sys, "E2/M1+M2"),
               e12 = fixture_config(&sys, "E1+E2/M1+M2");
  assert_int_equal(e12, 8);
  assert_int_equal(rc_system_standard(&sys), 8);
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, e1, &d));
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, e2, &d));
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, e12, &d));
  /* D = 120 kW: only the pair (155.25 kW) copes. */
  d.stage[1] = 120.0;
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, e1, &d));
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, e2, &d));
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, e12, &d));
  /* Just above and exactly at the pair's sum: short only when above. */
  d.stage[1] = 155.25 + 1e-9;
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, e12, &d));
  d.stage[1] = 155.25;
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, e12, &d));
  fixture_set_free(&o);
}

static void motor_shortfall_with_one_failed_motor(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  fixture_set_t o;
  fixture_set(&o, &sys, 1, 1);
  o.set.state[2][0] = 10.0; /* M1 failed */
  o.set.state[3][0] = 1e-5;
  const size_t m1 = fixture_config(&sys, "E1+E2/M1"), m2 = fixture_config(&sys, "E1+E2/M2"),
               m12 = fixture_config(&sys, "E1+E2/M1+M2");
  /* 40 kW needs both 35 kW motors; one has failed. */
  rc_demand_t d = rc_chain_demand(&sys, 40.0);
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, m12, &d));
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, m2, &d));
  assert_true(rc_powerchain_group_short(&sys, &o.set, 0, 1, 0x3, &d));
  /* 30 kW: motor 2 alone suffices; motor 1 alone delivers nothing. */
  d = rc_chain_demand(&sys, 30.0);
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, m12, &d));
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, m2, &d));
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, m1, &d));
  /* Healthy again: 40 kW with both is fine, with one is short. */
  o.set.state[2][0] = 9.99;
  d = rc_chain_demand(&sys, 40.0);
  assert_false(rc_powerchain_is_short(&sys, &o.set, 0, m12, &d));
  assert_true(rc_powerchain_is_short(&sys, &o.set, 0, m1, &d));
  fixture_set_free(&o);
}

/* Units of different ratings: the running units' summed capability. */
static void shortfall_sums_the_running_units_own_ratings(void **state) {
  (void)state;
  const rc_system_t gens = three_gensets(); /* G1, G2 108 kW, G3 60 kW */
  assert_true(BOOST(gens.unit[2]).engine.rated_power_kw == 60.0);
  assert_true(BOOST(gens.unit[0]).engine.rated_power_kw == 108.0);
  fixture_set_t o;
  fixture_set(&o, &gens, 1, 1); /* no leaks: P_max = rated */
  rc_demand_t d = {.stage = {0.0, 168.0}};
  assert_false(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x5, &d)); /* G1+G3: 168 */
  assert_false(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x3, &d)); /* G1+G2: 216 */
  assert_true(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x4, &d));  /* G3: 60 */
  d.stage[1] = 168.0 + 1e-9;
  assert_true(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x5, &d));
  assert_true(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x6, &d));
  assert_false(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x7, &d));
  /* G3 worn out: 60 (0.25 + 0.125) = 22.5 kW left. */
  o.set.state[2][0] = 0.01;
  d.stage[1] = 108.0 + 22.0;
  assert_false(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x5, &d));
  d.stage[1] = 108.0 + 23.0;
  assert_true(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x5, &d));
  fixture_set_free(&o);

  const rc_system_t motors = three_motors(); /* M1, M2 35 kW, M3 20 kW */
  fixture_set(&o, &motors, 1, 1);
  o.set.state[2][0] = o.set.state[3][0] = o.set.state[4][0] = 1e-3;
  d = rc_chain_demand(&motors, 55.0);
  assert_false(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x5, &d)); /* M1+M3: 55 */
  assert_false(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x6, &d)); /* M2+M3: 55 */
  assert_true(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x4, &d));  /* M3: 20 */
  o.set.state[2][0] = 10.0;                                                /* M1 fails */
  assert_true(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x5, &d));  /* M3: 20 */
  assert_false(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x7, &d)); /* M2+M3: 55 */
  assert_true(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x3, &d));  /* M2: 35 */
  d = rc_chain_demand(&motors, 20.0);
  assert_false(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x5, &d)); /* M3 alone copes */
  assert_true(rc_powerchain_group_short(&motors, &o.set, 0, 1, 0x1, &d));
  fixture_set_free(&o);
}

/* A particle is short under a configuration exactly when one of its groups
 * is short with that configuration's subset. */
static void is_short_is_some_group_short(void **state) {
  (void)state;
  const rc_system_t systems[3] = {reference(), three_gensets(), three_motors()};
  for (size_t k = 0; k < 3; k++) {
    const rc_system_t *sys = &systems[k];
    fixture_set_t o;
    fixture_set(&o, sys, 5, 5);
    for (size_t i = 0; i < 5; i++) {
      for (size_t u = 0; u < sys->units; u++) {
        const double y = fmod(0.29 * (double)(i + 1) + 0.41 * (double)u, 1.0);
        o.set.state[u][i] = is_leak(sys, u) ? 0.011 * y : 12.0 * y; /* some failed, some worn */
      }
    }
    size_t short_count = 0;
    for (double p = 0.0; p <= 90.0; p += 7.5) {
      const rc_demand_t d = rc_chain_demand(sys, p);
      for (size_t c = 0; c < sys->configurations; c++) {
        for (size_t i = 0; i < 5; i++) {
          int any = 0;
          for (size_t g = 0; g < sys->groups; g++) {
            any |= rc_powerchain_group_short(sys, &o.set, i, g, sys->configuration[c].subset[g],
                                             &d) != 0;
          }
          assert_int_equal(rc_powerchain_is_short(sys, &o.set, i, c, &d) != 0, any);
          short_count += any;
        }
      }
    }
    assert_true(short_count > 0);
    fixture_set_free(&o);
  }
}

/* A step is lost whatever the plan exactly when no allowed configuration
 * could carry it with every unit new: 70 kW of motors, 216 kW of engines. */
static void step_can_be_met_up_to_the_new_units_ratings(void **state) {
  (void)state;
  rc_system_t sys = reference();
  rc_demand_t d = {.stage = {70.0, 216.0}};
  assert_true(rc_powerchain_step_can_be_met(&sys, 0, &d));
  d.stage[0] = 70.0 + 1e-9;
  assert_false(rc_powerchain_step_can_be_met(&sys, 0, &d));
  d = (rc_demand_t){.stage = {10.0, 216.0 + 1e-9}};
  assert_false(rc_powerchain_step_can_be_met(&sys, 0, &d));
  /* With M2 in maintenance on step 3, M1 alone carries at most 35 kW there. */
  sys.maintenance[3] = UINT64_C(1) << 2;
  d = (rc_demand_t){.stage = {40.0, 60.0}};
  assert_true(rc_powerchain_step_can_be_met(&sys, 1, &d));
  assert_false(rc_powerchain_step_can_be_met(&sys, 2, &d));
}

/* The generator bound holds exactly up to the group's worst power, every
 * running unit at A_L,max: P_max(0.01) = rated (0.25 + 0.75 / 6), 40.5 kW
 * for 108 kW and 22.5 kW for 60 kW. Motors: only a zero demand is safe. */
static void group_always_meets_exactly_up_to_its_worst_power(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  assert_close(ref_pmax(0.01, 108.0), 40.5, 1e-14, 0.0);
  rc_demand_t d = {.stage = {0.0, 40.5}};
  assert_true(rc_powerchain_group_always_meets(&sys, 0, 0x1, &d));
  assert_true(rc_powerchain_group_always_meets(&sys, 0, 0x2, &d));
  d.stage[1] = 40.5 + 1e-9;
  assert_false(rc_powerchain_group_always_meets(&sys, 0, 0x1, &d));
  assert_true(rc_powerchain_group_always_meets(&sys, 0, 0x3, &d));
  d.stage[1] = 81.0 + 1e-9;
  assert_false(rc_powerchain_group_always_meets(&sys, 0, 0x3, &d));
  /* Where it holds, no leak up to A_L,max makes the group short. */
  fixture_set_t o;
  fixture_set(&o, &sys, 1, 1);
  d.stage[1] = 81.0;
  assert_true(rc_powerchain_group_always_meets(&sys, 0, 0x3, &d));
  o.set.state[0][0] = o.set.state[1][0] = 0.01;
  assert_false(rc_powerchain_group_short(&sys, &o.set, 0, 0, 0x3, &d));
  fixture_set_free(&o);
  /* Motors may all have failed: safe only when nothing is asked. */
  d = rc_chain_demand(&sys, 0.0);
  assert_true(rc_powerchain_group_always_meets(&sys, 1, 0x3, &d));
  d = rc_chain_demand(&sys, 1e-9);
  assert_false(rc_powerchain_group_always_meets(&sys, 1, 0x3, &d));
  assert_false(rc_powerchain_group_always_meets(&sys, 1, 0x1, &d));

  const rc_system_t gens = three_gensets();
  assert_close(ref_pmax(0.01, 60.0), 22.5, 1e-14, 0.0);
  d = (rc_demand_t){.stage = {0.0, 22.5 - 1e-9}};
  assert_true(rc_powerchain_group_always_meets(&gens, 0, 0x4, &d));
  d.stage[1] = 22.5 + 1e-9;
  assert_false(rc_powerchain_group_always_meets(&gens, 0, 0x4, &d));
  assert_true(rc_powerchain_group_always_meets(&gens, 0, 0x1, &d));
  d.stage[1] = 63.0 - 1e-9; /* G1 + G3 */
  assert_true(rc_powerchain_group_always_meets(&gens, 0, 0x5, &d));
  d.stage[1] = 63.0 + 1e-9;
  assert_false(rc_powerchain_group_always_meets(&gens, 0, 0x5, &d));
  assert_true(rc_powerchain_group_always_meets(&gens, 0, 0x3, &d));
  d.stage[1] = 103.5 - 1e-9; /* all three */
  assert_true(rc_powerchain_group_always_meets(&gens, 0, 0x7, &d));
  d.stage[1] = 103.5 + 1e-9;
  assert_false(rc_powerchain_group_always_meets(&gens, 0, 0x7, &d));
  /* Where it holds, every running unit at A_L,max copes. */
  fixture_set(&o, &gens, 1, 1);
  o.set.state[0][0] = o.set.state[1][0] = o.set.state[2][0] = 0.01;
  d.stage[1] = 103.5 - 1e-9;
  assert_false(rc_powerchain_group_short(&gens, &o.set, 0, 0, 0x7, &d));
  fixture_set_free(&o);
}

/* --- Risk and wear --- */

static void risk_is_the_weighted_fraction_of_short_particles(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  fixture_set_t o;
  fixture_set(&o, &sys, 4, 4);
  const double w[] = {0.1, 0.2, 0.3, 0.4};
  for (size_t i = 0; i < 4; i++) {
    o.set.weight[i] = w[i];
    o.set.state[2][i] = 1e-3;
    o.set.state[3][i] = 1e-3;
  }
  /* Particle 1: engine 2 worn out (P_max 40.5); particle 3: motor 1 failed. */
  o.set.state[1][1] = 0.01;
  o.set.state[2][3] = 11.0;
  const size_t std_cfg = 8, e2 = fixture_config(&sys, "E2/M1+M2"),
               m1 = fixture_config(&sys, "E1+E2/M1");
  rc_demand_t d = rc_chain_demand(&sys, 40.0); /* D = 53.06 kW */
  /* Standard configuration: only particle 3 (motors 35 < 40) is short. */
  assert_close(rc_powerchain_risk(&sys, &o.set, std_cfg, &d), 0.4, 1e-15, 0.0);
  /* Engine 2 alone: particle 1 (40.5 < 53.06) and particle 3 (motors). */
  assert_close(rc_powerchain_risk(&sys, &o.set, e2, &d), 0.2 + 0.4, 1e-15, 0.0);
  /* A light step: 30 kW; motor 2 alone copes, so only engine 2 matters. */
  d = rc_chain_demand(&sys, 30.0); /* D = 41.29 kW > 40.5 */
  assert_close(rc_powerchain_risk(&sys, &o.set, e2, &d), 0.2, 1e-15, 0.0);
  /* Motor 1 alone: particle 3 has nothing left. */
  assert_close(rc_powerchain_risk(&sys, &o.set, m1, &d), 0.4, 1e-15, 0.0);
  fixture_set_free(&o);
}

static void risk_is_zero_when_every_particle_copes_and_one_when_none_does(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  const size_t all = (size_t)rc_system_standard(&sys);
  assert_string_equal(sys.unit[2].name, "G3");
  fixture_set_t o;
  fixture_set(&o, &sys, 3, 3);
  for (size_t i = 0; i < 3; i++) {
    o.set.state[0][i] = 0.001 * (double)i;
    o.set.state[1][i] = 0.002 * (double)i;
    o.set.state[2][i] = 0.003 * (double)i;
    o.set.state[3][i] = 2e-3;
    o.set.state[4][i] = 1e-5;
  }
  rc_demand_t d = rc_chain_demand(&sys, 60.2);
  assert_true(rc_powerchain_risk(&sys, &o.set, all, &d) == 0.0);
  /* Every particle short: risk 1. */
  d = rc_chain_demand(&sys, 71.0); /* more than two motors' 70 kW */
  assert_close(rc_powerchain_risk(&sys, &o.set, all, &d), 1.0, 1e-15, 0.0);
  /* G3 alone at 60.2 kW: D = 76.8 > 60. */
  d = rc_chain_demand(&sys, 60.2);
  assert_close(rc_powerchain_risk(&sys, &o.set, fixture_config(&sys, "G3/M1+M2"), &d), 1.0,
               1e-15, 0.0);
  /* An empty set carries no risk. */
  o.set.count = 0;
  assert_true(rc_powerchain_risk(&sys, &o.set, all, &d) == 0.0);
  fixture_set_free(&o);
}

static void wear_is_the_state_over_the_units_own_failure_level(void **state) {
  (void)state;
  rc_system_t sys = three_gensets();
  BOOST(sys.unit[2]).engine.max_leak_area_m2 = 0.02;
  ECC(sys.unit[4]).motor.failure_eccentricity = 5.0;
  assert_close(rc_powerchain_unit_wear(&sys, 0, (const double[]){0.0}), 0.0, 0.0, 0.0);
  assert_close(rc_powerchain_unit_wear(&sys, 0, (const double[]){0.005}), 0.5, 1e-15, 0.0);
  assert_close(rc_powerchain_unit_wear(&sys, 2, (const double[]){0.005}), 0.25, 1e-15, 0.0);
  assert_close(rc_powerchain_unit_wear(&sys, 3, (const double[]){2.5}), 0.25, 1e-15, 0.0);
  assert_close(rc_powerchain_unit_wear(&sys, 4, (const double[]){2.5}), 0.5, 1e-15, 0.0);
  assert_close(rc_powerchain_unit_wear(&sys, 4, (const double[]){5.0}), 1.0, 1e-15, 0.0);
}

/* --- Transition --- */

static void transition_copies_parameters_and_weights_unchanged(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  fixture_set_t in, out;
  varied_set(&in, &sys, 6);
  fixture_set(&out, &sys, 8, 0);
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 6);
  assert_non_null(pc);
  assert_int_equal(rc_powerchain_particle_count(pc), 6);
  const rc_system_t *copy = rc_powerchain_system(pc);
  assert_ptr_not_equal(copy, &sys);
  assert_int_equal(copy->configurations, 21);
  assert_string_equal(copy->unit[2].name, "G3");
  assert_true(BOOST(copy->unit[2]).engine.rated_power_kw == 60.0);
  const rc_demand_t d = rc_chain_demand(&sys, 40.0);
  for (size_t c = 0; c < sys.configurations; c++) {
    assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, c, &d), RC_OK);
    assert_int_equal(out.set.count, 6);
    for (size_t k = 0; k < sys.param_dim; k++) { /* Eq. 8 */
      assert_memory_equal(out.set.param[k], in.set.param[k], 6 * sizeof(double));
    }
    assert_memory_equal(out.set.weight, in.set.weight, 6 * sizeof(double));
    for (size_t i = 0; i < 6; i++) { /* degradation never heals; units off do not change */
      for (size_t u = 0; u < sys.units; u++) {
        assert_true(out.set.state[u][i] >= in.set.state[u][i]);
        if (!rc_system_runs(&sys, c, u)) {
          assert_true(out.set.state[u][i] == in.set.state[u][i]);
        }
      }
    }
  }
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);
}

/* Three gensets of 108, 108 and 60 kW: the running ones share D in
 * proportion to their ratings, checked against an independent RK4. */
static void running_generators_share_demand_in_proportion_to_rating(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  fixture_set_t in, out;
  varied_set(&in, &sys, 2);
  fixture_set(&out, &sys, 2, 0);
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 2);
  assert_non_null(pc);
  const rc_demand_t d = rc_chain_demand(&sys, 50.0); /* D = 64.82 kW */
  const struct {
    const char *name;
    double share[3]; /* of D, per genset */
  } cases[] = {
      {"G1+G2+G3/M1+M2", {108.0 / 276.0, 108.0 / 276.0, 60.0 / 276.0}},
      {"G1+G3/M1+M2", {108.0 / 168.0, 0.0, 60.0 / 168.0}},
      {"G3/M1+M2", {0.0, 0.0, 1.0}},
      {"G1+G2/M1+M2", {0.5, 0.5, 0.0}},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    const size_t c = fixture_config(&sys, cases[k].name);
    assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, c, &d), RC_OK);
    for (size_t u = 0; u < 3; u++) {
      for (size_t i = 0; i < 2; i++) {
        const double a0 = in.set.state[u][i];
        if (cases[k].share[u] == 0.0) {
          assert_true(out.set.state[u][i] == a0);
          continue;
        }
        const size_t p = sys.unit[u].param_dim;
        const double want = ref_leak(a0, d.stage[1] * cases[k].share[u],
                                     in.set.param[p][i], in.set.param[p + 1][i],
                                     BOOST(sys.unit[u]).engine.rated_power_kw);
        assert_true(want > a0);
        assert_close(out.set.state[u][i], want, 0.0, 1e-5 * (want - a0) + 1e-10);
      }
    }
  }
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);
}

/* The reference's equal ratings give exactly today's halves: the engines'
 * leak areas are one CVODE integration of both engines' particles as one
 * vector with D / 2 each (D for an engine alone), and the motors follow
 * Eq. 17 with P / 2 and phi = 1/2. */
static void reference_splits_exactly_in_halves_as_today(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  const size_t n = 5;
  fixture_set_t in, out;
  varied_set(&in, &sys, n);
  fixture_set(&out, &sys, n, 0);
  rc_powerchain_t *pc = rc_powerchain_create(&sys, n);
  assert_non_null(pc);
  const rc_engine_params_t engines_params[2] = {BOOST(sys.unit[0]).engine, BOOST(sys.unit[1]).engine};
  rc_engine_integrator_t *integ = rc_engine_integrator_create(engines_params, 2, n);
  assert_non_null(integ);
  const rc_demand_t d = rc_chain_demand(&sys, 50.0);
  const char *names[] = {"E1+E2/M1+M2", "E1/M1+M2", "E2/M2"};
  for (size_t k = 0; k < 3; k++) {
    const size_t c = fixture_config(&sys, names[k]);
    const unsigned engines = sys.configuration[c].subset[0];
    const unsigned motors = sys.configuration[c].subset[1];
    double leak[10], c_p[10], c_n[10], share[10];
    unsigned char running[10];
    const double engine_share = d.stage[1] / (double)((engines & 1u) + (engines >> 1));
    for (size_t u = 0; u < 2; u++) {
      for (size_t i = 0; i < n; i++) {
        leak[u * n + i] = in.set.state[u][i];
        c_p[u * n + i] = in.set.param[2 * u][i];
        c_n[u * n + i] = in.set.param[2 * u + 1][i];
        share[u * n + i] = engine_share;
        running[u * n + i] = (unsigned char)((engines >> u) & 1u);
      }
    }
    assert_int_equal(rc_engine_integrate(integ, leak, c_p, c_n, share, running,
                                         BOOST(sys.unit[0]).engine.operating_hours * 3600.0, NULL),
                     RC_OK);
    assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, c, &d), RC_OK);
    for (size_t u = 0; u < 2; u++) {
      assert_memory_equal(out.set.state[u], leak + u * n, n * sizeof(double));
    }
    const rc_motor_params_t *mp = &ECC(sys.unit[2]).motor;
    const int both = motors == 0x3;
    for (size_t i = 0; i < n; i++) {
      for (size_t m = 0; m < 2; m++) {
        const double e = in.set.state[2 + m][i];
        const double alpha = in.set.param[4 + m][i];
        const int on = (motors >> m) & 1u;
        const double want = rc_motor_next_eccentricity(
            mp, e, alpha, on ? (both ? d.stage[0] / 2 : d.stage[0]) : 0.0,
            on ? (both ? 0.5 : 1.0) : 0.0);
        assert_true(out.set.state[2 + m][i] == want);
      }
    }
  }
  rc_engine_integrator_destroy(integ);
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);
}

/* A failed motor carries nothing and does not change; the motors left
 * share P in proportion to their ratings. */
static void a_failed_motor_carries_nothing(void **state) {
  (void)state;
  const rc_system_t ref = reference();
  fixture_set_t in, out;
  varied_set(&in, &ref, 3);
  fixture_set(&out, &ref, 3, 0);
  for (size_t i = 0; i < 3; i++) {
    in.set.state[2][i] = 10.0 + (double)i; /* M1 failed */
  }
  rc_powerchain_t *pc = rc_powerchain_create(&ref, 3);
  assert_non_null(pc);
  const rc_demand_t d = rc_chain_demand(&ref, 30.0);
  assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, 8, &d), RC_OK);
  for (size_t i = 0; i < 3; i++) {
    assert_true(out.set.state[2][i] == in.set.state[2][i]);
    const double want = rc_motor_next_eccentricity(&ECC(ref.unit[3]).motor, in.set.state[3][i],
                                                   in.set.param[5][i], 30.0, 1.0);
    assert_true(out.set.state[3][i] == want); /* M2 carries all of P alone */
  }
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);

  /* Three motors of 35, 35 and 20 kW. */
  const rc_system_t sys = three_motors();
  varied_set(&in, &sys, 3);
  fixture_set(&out, &sys, 3, 0);
  pc = rc_powerchain_create(&sys, 3);
  assert_non_null(pc);
  const rc_demand_t p = rc_chain_demand(&sys, 45.0);
  const size_t all = fixture_config(&sys, "E1+E2/M1+M2+M3");
  assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, all, &p), RC_OK);
  const double rated[3] = {35.0, 35.0, 20.0};
  for (size_t i = 0; i < 3; i++) {
    for (size_t m = 0; m < 3; m++) {
      const rc_unit_t *unit = &sys.unit[2 + m];
      const double phi = rated[m] / 90.0;
      const double want = rc_motor_next_eccentricity(&ECC(*unit).motor, in.set.state[2 + m][i],
                                                     in.set.param[unit->param_dim][i],
                                                     45.0 * phi, phi);
      assert_close(out.set.state[2 + m][i], want, 1e-14, 0.0);
    }
  }
  /* M1 fails: M2 and M3 share by 35 : 20. */
  for (size_t i = 0; i < 3; i++) {
    in.set.state[2][i] = 10.0;
  }
  assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, all, &p), RC_OK);
  for (size_t i = 0; i < 3; i++) {
    assert_true(out.set.state[2][i] == 10.0);
    for (size_t m = 1; m < 3; m++) {
      const rc_unit_t *unit = &sys.unit[2 + m];
      const double phi = rated[m] / 55.0;
      const double want = rc_motor_next_eccentricity(&ECC(*unit).motor, in.set.state[2 + m][i],
                                                     in.set.param[unit->param_dim][i],
                                                     45.0 * phi, phi);
      assert_close(out.set.state[2 + m][i], want, 1e-14, 0.0);
    }
  }
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);
}

/* The transition is its groups' steps put together, bit for bit, on every
 * configuration. */
static void transition_equals_step_group_for_every_group(void **state) {
  (void)state;
  const rc_system_t systems[3] = {reference(), three_gensets(), three_motors()};
  for (size_t k = 0; k < 3; k++) {
    const rc_system_t *sys = &systems[k];
    const size_t n = 4;
    rc_powerchain_t *pc = rc_powerchain_create(sys, n);
    assert_non_null(pc);
    fixture_set_t in, out, by_group;
    varied_set(&in, sys, n);
    fixture_set(&out, sys, n, 0);
    fixture_set(&by_group, sys, n, 0);
    const rc_demand_t d = rc_chain_demand(sys, 45.0);
    for (size_t c = 0; c < sys->configurations; c++) {
      assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, c, &d), RC_OK);
      assert_int_equal(rc_particles_copy(&by_group.set, &in.set), RC_OK);
      for (size_t g = 0; g < sys->groups; g++) {
        assert_int_equal(rc_powerchain_step_group(pc, &by_group.set, g,
                                                  sys->configuration[c].subset[g], &d),
                         RC_OK);
      }
      for (size_t s = 0; s < sys->state_dim; s++) {
        assert_memory_equal(by_group.set.state[s], out.set.state[s], n * sizeof(double));
      }
    }
    /* One group's step leaves the other groups alone. */
    assert_int_equal(rc_particles_copy(&by_group.set, &in.set), RC_OK);
    assert_int_equal(rc_powerchain_step_group(pc, &by_group.set, 1, 0x1, &d), RC_OK);
    for (size_t u = sys->group[0].first_unit; u < sys->group[0].first_unit + sys->group[0].units;
         u++) {
      assert_memory_equal(by_group.set.state[u], in.set.state[u], n * sizeof(double));
    }
    /* A bad group is refused and changes nothing. */
    assert_int_not_equal(rc_powerchain_step_group(pc, &by_group.set, sys->groups, 0x1, &d),
                         RC_OK);
    rc_powerchain_destroy(pc);
    fixture_set_free(&in);
    fixture_set_free(&out);
    fixture_set_free(&by_group);
  }
}

static void transition_with_fine_rk4_agrees_with_cvode(void **state) {
  (void)state;
  const rc_system_t systems[2] = {reference(), three_gensets()};
  const char *alone[2] = {"E1/M1+M2", "G1+G3/M1+M2"};
  for (size_t k = 0; k < 2; k++) {
    const rc_system_t *sys = &systems[k];
    fixture_set_t in, by_cvode, by_rk4;
    varied_set(&in, sys, 4);
    fixture_set(&by_cvode, sys, 4, 0);
    fixture_set(&by_rk4, sys, 4, 0);
    rc_powerchain_t *pc = rc_powerchain_create(sys, 4);
    assert_non_null(pc);
    const rc_demand_t d = rc_chain_demand(sys, 50.0);
    const size_t c = fixture_config(sys, alone[k]);
    assert_int_equal(rc_powerchain_transition(pc, &in.set, &by_cvode.set, c, &d), RC_OK);
    assert_int_equal(rc_powerchain_set_integrator(pc, RC_INTEGRATOR_RK4, 1024), RC_OK);
    assert_int_equal(rc_powerchain_transition(pc, &in.set, &by_rk4.set, c, &d), RC_OK);
    for (size_t i = 0; i < 4; i++) {
      for (size_t u = 0; u < sys->units; u++) {
        if (!is_leak(sys, u) || !rc_system_runs(sys, c, u)) {
          /* Units off and motors do not depend on the integrator. */
          assert_true(by_rk4.set.state[u][i] == by_cvode.set.state[u][i]);
          continue;
        }
        const double growth = by_cvode.set.state[u][i] - in.set.state[u][i];
        assert_true(growth > 0.0);
        assert_close(by_rk4.set.state[u][i], by_cvode.set.state[u][i], 0.0,
                     1e-5 * growth + 1e-10);
      }
    }
    assert_int_equal(rc_powerchain_set_integrator(pc, RC_INTEGRATOR_RK4, 0), RC_E_INVALID_ARG);
    assert_int_equal(rc_powerchain_set_integrator(NULL, RC_INTEGRATOR_CVODE, 8),
                     RC_E_INVALID_ARG);
    rc_powerchain_destroy(pc);
    fixture_set_free(&in);
    fixture_set_free(&by_cvode);
    fixture_set_free(&by_rk4);
  }
}

static void transition_in_place_equals_out_of_place(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 7);
  assert_non_null(pc);
  const rc_demand_t d = rc_chain_demand(&sys, 45.0);
  for (size_t c = 0; c < sys.configurations; c++) {
    fixture_set_t a, out;
    varied_set(&a, &sys, 7);
    fixture_set(&out, &sys, 7, 0);
    assert_int_equal(rc_powerchain_transition(pc, &a.set, &out.set, c, &d), RC_OK);
    assert_int_equal(rc_powerchain_transition(pc, &a.set, &a.set, c, &d), RC_OK);
    assert_int_equal(a.set.count, out.set.count);
    for (size_t s = 0; s < sys.state_dim; s++) {
      assert_memory_equal(a.set.state[s], out.set.state[s], 7 * sizeof(double));
    }
    for (size_t s = 0; s < sys.param_dim; s++) {
      assert_memory_equal(a.set.param[s], out.set.param[s], 7 * sizeof(double));
    }
    assert_memory_equal(a.set.weight, out.set.weight, 7 * sizeof(double));
    fixture_set_free(&a);
    fixture_set_free(&out);
  }
  rc_powerchain_destroy(pc);
}

static void transition_rejects_wrong_particle_count(void **state) {
  (void)state;
  const rc_system_t sys = reference();
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 4);
  assert_non_null(pc);
  const rc_demand_t d = rc_chain_demand(&sys, 40.0);
  fixture_set_t three, four, small_out, out, big;
  varied_set(&three, &sys, 3);
  varied_set(&four, &sys, 4);
  fixture_set(&small_out, &sys, 3, 0);
  fixture_set(&out, &sys, 10, 0);
  assert_int_equal(rc_powerchain_transition(pc, &three.set, &out.set, 8, &d), RC_E_SIZE_MISMATCH);
  assert_int_equal(out.set.count, 0);
  assert_int_equal(rc_powerchain_transition(pc, &four.set, &small_out.set, 8, &d),
                   RC_E_SIZE_MISMATCH);
  assert_int_equal(small_out.set.count, 0);
  /* A larger set trimmed to the right count, into a larger output, works. */
  varied_set(&big, &sys, 6);
  big.set.count = 4;
  assert_int_equal(rc_powerchain_transition(pc, &big.set, &out.set, 8, &d), RC_OK);
  assert_int_equal(out.set.count, 4);
  rc_powerchain_destroy(pc);
  fixture_set_free(&three);
  fixture_set_free(&four);
  fixture_set_free(&small_out);
  fixture_set_free(&out);
  fixture_set_free(&big);
}

static void transition_rejects_invalid_configuration_and_demand(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 2);
  assert_non_null(pc);
  fixture_set_t in, out;
  varied_set(&in, &sys, 2);
  fixture_set(&out, &sys, 2, 0);
  const rc_demand_t ok = rc_chain_demand(&sys, 40.0);
  assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, sys.configurations, &ok),
                   RC_E_INVALID_ARG);
  const rc_demand_t bad[] = {{{-1.0, 10.0}}, {{10.0, -1.0}}, {{NAN, 10.0}}, {{10.0, INFINITY}}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
    assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, 0, &bad[i]),
                     RC_E_INVALID_ARG);
  }
  assert_int_equal(rc_powerchain_transition(pc, &in.set, &out.set, 0, NULL), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_transition(NULL, &in.set, &out.set, 0, &ok), RC_E_INVALID_ARG);
  assert_int_equal(out.set.count, 0);
  assert_null(rc_powerchain_create(&sys, 0));
  assert_null(rc_powerchain_create(NULL, 3));
  rc_powerchain_destroy(NULL);
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);
}

/* The refusals the other test leaves out: more particles or groups than a
 * workspace takes, an integrator that does not exist, a group step outside
 * the system, transitions between sets of other shapes, a drawn transition
 * past the mission. */
static void workspaces_refuse_other_shapes_and_out_of_range_calls(void **state) {
  (void)state;
  const rc_system_t sys = three_gensets();
  assert_null(rc_powerchain_create(&sys, RC_MAX_PARTICLES + 1));
  rc_system_t no_groups = sys;
  no_groups.groups = 0;
  assert_null(rc_powerchain_create(&no_groups, 2));
  no_groups.groups = RC_MAX_GROUPS + 1;
  assert_null(rc_powerchain_create(&no_groups, 2));
  rc_powerchain_t *pc = rc_powerchain_create(&sys, 2);
  assert_non_null(pc);
  assert_int_equal(rc_powerchain_set_integrator(NULL, RC_INTEGRATOR_RK4, 4), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_set_integrator(pc, (rc_integrator_kind_t)(RC_INTEGRATOR_RK4 + 1),
                                                4),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_set_integrator(pc, RC_INTEGRATOR_RK4, 0), RC_E_INVALID_ARG);
  fixture_set_t in, out, small;
  varied_set(&in, &sys, 2);
  fixture_set(&out, &sys, 2, 0);
  fixture_set(&small, &sys, 1, 0);
  const rc_demand_t ok = rc_chain_demand(&sys, 40.0);
  assert_int_equal(rc_powerchain_step_group(NULL, &in.set, 0, 1, &ok), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, NULL, 0, 1, &ok), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &in.set, sys.groups, 1, &ok), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &in.set, 0, 0, &ok), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &in.set, 0, 1u << sys.group[0].units, &ok),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_step_group(pc, &small.set, 0, 1, &ok), RC_E_SIZE_MISMATCH);
  assert_int_equal(rc_powerchain_transition(pc, NULL, &out.set, 0, &ok), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_transition(pc, &in.set, NULL, 0, &ok), RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_transition(pc, &in.set, &small.set, 0, &ok),
                   RC_E_SIZE_MISMATCH); /* no room for the result */
  rc_mission_t m;
  rc_scenario_t sc;
  rc_scenario_default(&sc);
  sc.system = sys;
  assert_int_equal(rc_scenario_mission(&sc, &m), RC_OK);
  assert_int_equal(rc_powerchain_transition_drawn(pc, &in.set, &out.set, 0, NULL, 0),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_transition_drawn(pc, &in.set, &out.set, 0, &m, m.steps),
                   RC_E_INVALID_ARG);
  assert_int_equal(rc_powerchain_transition_drawn(pc, &in.set, &small.set, 0, &m, 0),
                   RC_E_SIZE_MISMATCH);
  assert_int_equal(out.set.count, 0); /* nothing was written */
  rc_powerchain_destroy(pc);
  fixture_set_free(&in);
  fixture_set_free(&out);
  fixture_set_free(&small);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(demand_is_power_over_efficiency_plus_hotel_load),
      cmocka_unit_test(generators_must_supply_d_and_motors_deliver_p),
      cmocka_unit_test(generator_shortfall_with_one_engine_degraded),
      cmocka_unit_test(motor_shortfall_with_one_failed_motor),
      cmocka_unit_test(shortfall_sums_the_running_units_own_ratings),
      cmocka_unit_test(is_short_is_some_group_short),
      cmocka_unit_test(group_always_meets_exactly_up_to_its_worst_power),
      cmocka_unit_test(risk_is_the_weighted_fraction_of_short_particles),
      cmocka_unit_test(risk_is_zero_when_every_particle_copes_and_one_when_none_does),
      cmocka_unit_test(wear_is_the_state_over_the_units_own_failure_level),
      cmocka_unit_test(transition_copies_parameters_and_weights_unchanged),
      cmocka_unit_test(running_generators_share_demand_in_proportion_to_rating),
      cmocka_unit_test(reference_splits_exactly_in_halves_as_today),
      cmocka_unit_test(a_failed_motor_carries_nothing),
      cmocka_unit_test(transition_equals_step_group_for_every_group),
      cmocka_unit_test(transition_with_fine_rk4_agrees_with_cvode),
      cmocka_unit_test(step_can_be_met_up_to_the_new_units_ratings),
      cmocka_unit_test(transition_in_place_equals_out_of_place),
      cmocka_unit_test(transition_rejects_wrong_particle_count),
      cmocka_unit_test(transition_rejects_invalid_configuration_and_demand),
      cmocka_unit_test(workspaces_refuse_other_shapes_and_out_of_range_calls),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
