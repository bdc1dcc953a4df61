/* What reconf-sim and reconfd share about mission advice (docs/advice.md):
 * the distance bound given as a fraction of the mission's distance or in
 * metres, and the one-line summary of an advice. */
#ifndef RECONF_APP_ADVICE_H
#define RECONF_APP_ADVICE_H

#include <stdio.h>

#include "reconf/reconf.h"

/* A distance bound: "X" (a fraction of the mission's distance, 0..1) or
 * "Xm" (metres, 0..1e12). 0 with *fraction (1: a fraction, 0: metres) and
 * *value set; -1 with *why set on anything else. */
int app_advice_parse_loss(const char *text, int *fraction, double *value, const char **why);

/* The bound in metres for `mission` (its whole distance at `step_s` per
 * step, for a fraction). */
double app_advice_loss_m(int fraction, double value, const rc_mission_t *mission, double step_s);

/* "advice step N: ..." and the advised speeds from the advice's step, one
 * line (docs/advice.md reads it). */
void app_advice_print(FILE *f, const rc_advice_t *a, int accepted, rc_mission_form_t form);

#endif
