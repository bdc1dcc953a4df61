/* libFuzzer: any bytes as a scenario file (rc_scenario_parse), and a
 * scenario it accepts written back (rc_scenario_dump) must parse again. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "reconf/reconf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char *text = malloc(size + 1);
  if (text == NULL) {
    return 0;
  }
  memcpy(text, data, size);
  text[size] = '\0';
  static rc_scenario_t scenario, again;
  rc_scenario_error_t err;
  if (rc_scenario_parse(&scenario, text, &err) == RC_OK) {
    static char dump[1 << 17];
    const size_t n = rc_scenario_dump(&scenario, dump, sizeof dump);
    if (n > 0 && n < sizeof dump && rc_scenario_parse(&again, dump, &err) != RC_OK) {
      fprintf(stderr, "a parsed scenario does not parse again when dumped:\n%s\n", dump);
      abort();
    }
  }
  free(text);
  return 0;
}
