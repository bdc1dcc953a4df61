/* libFuzzer: any bytes as reconfd's --config file, through reconfd's own
 * parse_args (apps/reconfd.c is compiled in, its main renamed away), with and
 * without flags that override file settings. */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#define main reconfd_unused_main
#include "reconfd.c"
#undef main

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char path[64];

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (path[0] == '\0') {
    snprintf(path, sizeof path, "/tmp/reconf-fuzz-config.%ld.ini", (long)getpid());
  }
  FILE *f = fopen(path, "wb");
  if (f == NULL) {
    return 0;
  }
  fwrite(data, 1, size, f);
  fclose(f);
  static options_t o;
  static daemon_config_t cfg;
  char *plain[] = {"reconfd", "--config", path, NULL};
  (void)parse_args(3, plain, &o, &cfg);
  char *flags[] = {"reconfd", "--particles", "7", "--lcm-url", "memq://", "--config", path,
                   NULL};
  (void)parse_args(7, flags, &o, &cfg);
  return 0;
}
