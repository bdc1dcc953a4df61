/* Uncertain demand: each particle's own draw of a step's speed, and so of
 * its power demand, from the mission's distribution (mission.h). The draws
 * are counter-based: particle i's standard normal at step t is a fixed
 * function of (the mission's demand_seed, i, t), computed when needed, so replays
 * of a sequence see the same demands, the draws do not depend on the order
 * or the thread they are made in, and nothing is allocated here (a power
 * chain keeps a step's draws under their key, rc_demand_step_key, because
 * it is a function of that key). Each step's
 * normal is independent of the others (docs/demand.md, "Independent
 * steps", says why); a mission's sea state (mission.h) is drawn once per
 * particle, keyed by (demand_seed, i) alone, and holds for every step. */
#ifndef RECONF_DEMAND_H
#define RECONF_DEMAND_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/mission.h"
#include "reconf/rng.h"
#include "reconf/status.h"

/* What a planner is told about an uncertain demand. */
typedef enum {
  RC_DEMAND_MODEL_DISTRIBUTION, /* the distribution: each particle draws its own (default) */
  RC_DEMAND_MODEL_MEAN,         /* the mean speed of every step, as if it were known */
  RC_DEMAND_MODELS              /* count, not a model */
} rc_demand_model_t;

/* "distribution", "mean"; NULL out of range. RC_E_NOT_FOUND for an unknown
 * name (*out unchanged). */
const char *rc_demand_model_name(rc_demand_model_t model);
rc_status_t rc_demand_model_parse(const char *name, rc_demand_model_t *out);

/* The standard normal deviate of particle `particle` at step `step` under
 * `seed` (Box-Muller on two hashed uniforms), clamped to
 * [-RC_DEMAND_Z_MAX, RC_DEMAND_Z_MAX]. */
double rc_demand_normal(uint64_t seed, size_t particle, size_t step);

/* Particle `particle`'s uniform in [0, 1) for its sea state under `seed`:
 * a function of (seed, particle) only, independent of the normals. */
double rc_demand_sea_uniform(uint64_t seed, size_t particle);

/* Particle `particle`'s sea state under the mission's key: the state whose
 * probability interval holds its uniform (0 when the mission has none). */
size_t rc_demand_sea_state(const rc_mission_t *mission, size_t particle);

/* Particle `particle`'s speed at `step` under the mission's key
 * (mission->demand_seed): f (its sea state's factor, 1 with none) times
 * the mean plus sd times its normal, clamped to [0, value_max];
 * exactly the mean when the step is known (rc_mission_step_uncertain). */
double rc_demand_speed(const rc_mission_t *mission, size_t particle, size_t step);

/* Particle `particle`'s demand at `step`: mission->demand[step] exactly when
 * the step is known, else rc_mission_demand_at its drawn speed. */
rc_demand_t rc_demand_draw(const rc_mission_t *mission, size_t particle, size_t step);

/* Everything the particles' draws at one step depend on (rc_demand_draw:
 * the key, the step, its mean and standard deviation, the sea states, the
 * value's law and the chain). Where two missions' keys at a step are equal
 * (rc_demand_key_equal) every particle draws the same demand there, so a
 * workspace may keep a step's draws and reuse them (powerchain.c). Every
 * field is 8 bytes and unused entries are 0, so the keys compare as bytes. */
typedef struct {
  uint64_t seed;
  uint64_t step;
  uint64_t uncertain;
  double mean;
  double sd;
  uint64_t sea_states;
  double sea_factor[RC_MAX_SEA_STATES];
  double sea_cdf[RC_MAX_SEA_STATES];
  uint64_t form;
  double value_coeff;
  double value_max;
  uint64_t stages;
  double stage_efficiency[RC_MAX_STAGES];
  double stage_load[RC_MAX_STAGES];
} rc_demand_key_t;

/* The key of `step`'s draws under the mission (step < mission->steps). */
void rc_demand_step_key(const rc_mission_t *mission, size_t step, rc_demand_key_t *key);

/* Non-zero when both keys are the same, bit for bit. */
int rc_demand_key_equal(const rc_demand_key_t *a, const rc_demand_key_t *b);

/* A real speed for the simulated vehicle in sea state `sea_state` (its own
 * draw, once per mission; ignored when the mission has none) from `rng`
 * (one normal deviate, drawn only when the step's sd is not 0, so that
 * known missions leave the stream as it was), and its demand. */
rc_demand_t rc_demand_sample(const rc_mission_t *mission, size_t step, size_t sea_state,
                             rc_rng_t *rng, double *speed_mps);

#endif
