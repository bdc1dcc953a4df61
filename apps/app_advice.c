/* Mission advice for the applications (app_advice.h): the distance bound's
 * two spellings and the summary line. */
#include "app_advice.h"

#include <string.h>

#include "app_common.h"

int app_advice_parse_loss(const char *text, int *fraction, double *value, const char **why) {
  char buf[64];
  const size_t len = strlen(text);
  if (len == 0 || len >= sizeof buf) {
    *why = "expected a fraction 0..1 or metres (e.g. 0.05 or 20000m)";
    return -1;
  }
  memcpy(buf, text, len + 1);
  const int metres = buf[len - 1] == 'm';
  if (metres) {
    buf[len - 1] = '\0';
  }
  if (app_parse_double(buf, 0.0, metres ? 1e12 : 1.0, value, why) != 0) {
    return -1;
  }
  *fraction = !metres;
  return 0;
}

double app_advice_loss_m(int fraction, double value, const rc_mission_t *mission, double step_s) {
  return fraction ? value * rc_advice_distance_m(mission, 0, step_s) : value;
}

void app_advice_print(FILE *f, const rc_advice_t *a, int accepted, rc_mission_form_t form) {
  /* a demand mission's "distance" is its demand times the step's seconds */
  const int demands = form == RC_MISSION_DEMANDS;
  const char *amount = demands ? " (demand x s)" : " m";
  fprintf(f,
          "advice step %zu: success %.3f -> %.3f (%s), %.0f%s lowered on %u step%s, %.0f%s "
          "given up, %u step%s added, %.3f s; %s; %s",
          a->step + 1, a->success_before, a->success, a->reached ? "reached" : "not reached",
          a->lowered_m, amount, a->changed_steps, a->changed_steps == 1 ? "" : "s", a->given_up_m,
          amount, a->added_steps, a->added_steps == 1 ? "" : "s", a->seconds,
          accepted ? "accepted" : "not applied", demands ? "demands" : "speeds");
  for (size_t t = a->step; t < a->steps; t++) {
    fprintf(f, "%s%.2f", t == a->step ? " " : ",", a->speed_mps[t]);
  }
  fputc('\n', f);
}
