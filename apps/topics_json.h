/* The reconf channels as JSON topics (docs/deployment.md, "Watching a run
 * in Foxglove"): one topic per channel the daemon uses, named
 * "/reconf/<name>", on the channel "RECONF_<NAME>" by default, with the
 * JSON Schema python/reconf/topics/<name>.json, which the build embeds
 * here and the live bridge (python/reconf/foxglove_bridge.py) reads: the
 * schemas are written once.
 *
 * A message becomes one JSON object whose keys are its LCM fields (the
 * schema's properties), numbers with 17 significant digits (equal doubles
 * print equal), NaN and infinities as null, strings escaped; the system
 * fingerprint as 16 hex digits (a JSON number loses bits above 2^53). A
 * health estimate is not written particle by particle: its key
 * "state_quartiles" holds, for every state dimension, the weighted 25th,
 * 50th and 75th percentiles over the particles (topics_weighted_quartiles). */
#ifndef RECONF_TOPICS_JSON_H
#define RECONF_TOPICS_JSON_H

#include <stddef.h>
#include <stdint.h>

#include "reconf/system.h"

typedef enum {
  TOPIC_MISSION,
  TOPIC_HEALTH,
  TOPIC_DECISION,
  TOPIC_STATUS,
  TOPIC_ADVICE,
  TOPIC_COUNT
} topic_t;

/* The topic's short name ("decision"), its MCAP topic ("/reconf/decision")
 * and its JSON Schema text (size bytes). */
const char *topics_name(topic_t t);
const char *topics_topic(topic_t t);
const char *topics_schema(topic_t t, size_t *size);

/* The topic of an LCM channel: "RECONF_<NAME>", except the decision's,
 * which is `decision_channel`; -1 for another channel. */
int topics_of_channel(const char *channel, const char *decision_channel);

/* A JSON text under construction, bounded by its capacity. */
typedef struct {
  char *b;
  size_t n, cap;
  int overflow; /* set once something did not fit */
} json_t;

/* Room for converting messages: the JSON text (cap bytes) and a health
 * estimate's (value, weight) pairs (pairs_cap of them). */
typedef struct {
  json_t json;
  double *pairs; /* 2 * pairs_cap doubles */
  size_t pairs_cap;
} topics_scratch_t;

/* Decode one LCM message of topic `t` with the bounded decoders
 * (reconf/messages.h; estimates of at most scratch->pairs_cap particles)
 * and write it as JSON into scratch->json (NUL-terminated). `sys` (or
 * NULL) labels an estimate's dimensions when its fingerprint is the
 * system's. 0, or -1 with `why`. */
int topics_to_json(topic_t t, const void *data, size_t size, const rc_system_t *sys,
                   topics_scratch_t *scratch, char *why, size_t why_size);

/* The weighted quartiles of n >= 1 (value, weight) pairs (pairs[2i],
 * pairs[2i+1]), sorted in place by value then weight: with w_i the weights
 * over their total and S_i their running sum in that order, particle i
 * stands at p_i = (S_i - w_i/2 - w_0/2) / (1 - w_0/2 - w_last/2), and
 * out[k] interpolates linearly between the two particles around q = 0.25,
 * 0.5, 0.75 (equal weights: p_i = i/(n-1), rc_particles_state_quantile's
 * quartiles, reconf-sim's columns; one particle, or all weight at the two
 * ends: the last value). Every out[k] is NAN (the JSON's null) when a value
 * or a weight is not finite, a weight is negative, or the total is not
 * positive. */
void topics_weighted_quartiles(double *pairs, size_t n, double out[3]);

#endif
