/* The propulsion system: two engines feeding two motors through the
 * electrical chain; its 9 configurations, the transition T(s, a, m; theta)
 * over a whole particle set (Eqs. 7-8), and capability and risk (Eqs. 3, 9). */
#ifndef RECONF_PROPULSION_H
#define RECONF_PROPULSION_H

#include <stddef.h>

#include "reconf/engine.h"
#include "reconf/motor.h"
#include "reconf/particles.h"
#include "reconf/status.h"

/* A set of units as a bit mask: bit 0 unit 1, bit 1 unit 2. */
#define RC_UNIT1 1u
#define RC_UNIT2 2u
#define RC_UNITS_BOTH 3u

/* One configuration: which engines and which motors run. */
typedef struct {
  unsigned engines; /* RC_UNIT1, RC_UNIT2 or RC_UNITS_BOTH */
  unsigned motors;
} rc_configuration_t;

#define RC_CONFIGURATIONS 9

/* Configuration number `index` in [0, 9): engines-major, so index 8 is the
 * standard configuration (E12, M12). */
rc_configuration_t rc_configuration_at(int index);

/* Inverse of rc_configuration_at; -1 for an invalid configuration. */
int rc_configuration_index(rc_configuration_t cfg);

/* (E12, M12). */
rc_configuration_t rc_configuration_standard(void);

/* "E1", "E2", "E12" and "M1", "M2", "M12"; "?" for an invalid mask. */
const char *rc_engines_name(unsigned engines);
const char *rc_motors_name(unsigned motors);

/* Parse "E12,M2" (spaces and surrounding parentheses allowed). */
rc_status_t rc_configuration_parse(const char *text, rc_configuration_t *out);

/* The electrical chain (not in the paper): engine-side demand is
 * P_m / efficiency + hotel load. */
typedef struct {
  double efficiency;    /* generator-to-motor efficiency eta, in (0, 1] */
  double hotel_load_kw; /* ship's own consumption, always drawn from the engines */
} rc_electrical_params_t;

typedef struct {
  rc_engine_params_t engine;
  rc_motor_params_t motor;
  rc_electrical_params_t electrical;
} rc_propulsion_params_t;

void rc_propulsion_params_default(rc_propulsion_params_t *params);

/* What one mission step asks of the system. */
typedef struct {
  double motor_power_kw;   /* P_m,t: the motors must deliver this */
  double engine_demand_kw; /* D_t: the running engines must supply this together */
} rc_demand_t;

/* D_t for a propulsion power P_m,t >= 0. */
rc_demand_t rc_propulsion_demand(const rc_propulsion_params_t *params, double motor_power_kw);

/* Non-zero when particle `i` of `set` cannot meet `demand` under `cfg` at its
 * current (end-of-step) state: the commanded engines' summed P_max(A) is
 * below D_t, or the commanded motors that have not failed have a combined
 * rating below P_m,t. */
int rc_propulsion_is_short(const rc_propulsion_params_t *params, const rc_particles_t *set,
                           size_t i, rc_configuration_t cfg, const rc_demand_t *demand);

/* Non-zero when the commanded `engines` meet D_t even with every leak at
 * A_L,max: P_max falls with A and A never exceeds A_L,max, so then no particle
 * can be short on the engine side and a caller may check only the motors. */
int rc_propulsion_engines_always_meet(const rc_propulsion_params_t *params, unsigned engines,
                                      const rc_demand_t *demand);

/* Non-zero when the commanded `motors` of particle `i` that have not failed
 * have a combined rating below P_m,t: the motor half of rc_propulsion_is_short. */
int rc_propulsion_motors_short(const rc_propulsion_params_t *params, const rc_particles_t *set,
                               size_t i, unsigned motors, const rc_demand_t *demand);

/* Step risk: weighted fraction of particles that are short (Eq. 9 with the
 * mean as point estimate); reward is its negative. 0 for an empty set. */
double rc_propulsion_risk(const rc_propulsion_params_t *params, const rc_particles_t *set,
                          rc_configuration_t cfg, const rc_demand_t *demand);

/* Opaque transition workspace: the CVODE integrator for one particle count
 * and the scratch vectors it needs, all allocated at create. */
typedef struct rc_propulsion rc_propulsion_t;

/* Create a workspace for sets of exactly `particle_count` particles. NULL on
 * allocation or solver set-up failure. `params` is copied. */
rc_propulsion_t *rc_propulsion_create(const rc_propulsion_params_t *params,
                                      size_t particle_count);

void rc_propulsion_destroy(rc_propulsion_t *prop);

/* Which integrator the workspace uses for the leak ODE. */
typedef enum {
  RC_INTEGRATOR_CVODE, /* adaptive, tolerances from the engine parameters (default) */
  RC_INTEGRATOR_RK4,   /* fixed-step Runge-Kutta, for cheap rollouts */
} rc_integrator_kind_t;

/* Switch the workspace's integrator; `rk4_substeps` >= 1 is used by RK4. */
rc_status_t rc_propulsion_set_integrator(rc_propulsion_t *prop, rc_integrator_kind_t kind,
                                         unsigned rk4_substeps);

/* Particle count fixed at create. */
size_t rc_propulsion_particle_count(const rc_propulsion_t *prop);

/* The parameters the workspace was created with. */
const rc_propulsion_params_t *rc_propulsion_params(const rc_propulsion_t *prop);

/* One step of every particle under `cfg` and `demand`: Eq. 7 for the states
 * (leak ODE by CVODE over all particles of both engines as one vector,
 * Eq. 17 for the motors), Eq. 8 for the parameters (copied unchanged).
 * `in` and `out` may be the same set. RC_E_SIZE_MISMATCH if in->count is not
 * the workspace's count or `out` is too small, RC_E_SOLVER if CVODE fails
 * (out is then unchanged unless out == in, in which case its states are
 * unchanged too). */
rc_status_t rc_propulsion_transition(rc_propulsion_t *prop, const rc_particles_t *in,
                                     rc_particles_t *out, rc_configuration_t cfg,
                                     const rc_demand_t *demand);

/* The engines' half of a transition, in place: the leak ODE over all
 * particles of the running engines as one vector, exactly the leak areas
 * rc_propulsion_transition would give. Motors are left alone. For callers
 * that stepped the motors earlier and find later that they need the leaks.
 * Errors as rc_propulsion_transition; on error `set` is unchanged. */
rc_status_t rc_propulsion_step_engines(rc_propulsion_t *prop, rc_particles_t *set,
                                       unsigned engines, const rc_demand_t *demand);

/* The motors' half of a transition, in place (Eq. 17 for every particle):
 * the commanded motors that have not failed share P_m,t equally, the others
 * do not degrade. Leak areas are left alone. For callers that already have
 * the step's leak areas (they depend on the engine set, not on the motors)
 * or that can show they do not need them. */
void rc_propulsion_step_motors(const rc_propulsion_params_t *params, rc_particles_t *set,
                               unsigned motors, const rc_demand_t *demand);

#endif
