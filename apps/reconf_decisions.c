/* reconf-decisions: print the decisions recorded in an LCM log file (from
 * lcm-logger) as CSV, one line per decision in log order, so that two runs
 * can be compared with cut and cmp (tests/cli/lcm_replay.sh, and
 * docs/deployment.md "Recording and replaying").
 *
 * 1. The log is read by this file's own bounded reader, not LCM's: the log
 *    comes from outside, and LCM's reader allocates whatever length a record
 *    claims. Each record is the LCM log format's: sync word 0xEDA1DA01,
 *    event number, time stamp (us), channel length, data length (all
 *    big-endian), the channel name, the data. Channel names are 1..255
 *    bytes, data at most RECORD_DATA_MAX bytes, at most --max-events
 *    records; anything else is bad input with the record's offset.
 * 2. Records of other channels are skipped. Every record on the decision
 *    channel must pass the bounded decoder (rc_message_decision_decode) and,
 *    with --scenario, the checks a client makes (rc_message_decision_read:
 *    fingerprint, configuration allowed at the step, name and unit_on).
 *    With --list, every record is listed instead (event, time stamp,
 *    channel), to compare the order of two logs.
 * 3. The columns: what identifies and decides first, wall-clock figures
 *    last (decision_s, timestamp_us), so `cut -d, -f1-13` is the part that
 *    is the same for the same inputs and seed.
 * 4. With --mcap OUT, every record of a reconf channel (mission, health,
 *    decision, status, advice: topics_json.h) is decoded by its bounded
 *    decoder and written to OUT as an MCAP file (mcap_writer.h), one JSON
 *    topic per channel present in the log, each message at its record's
 *    log time (the LCM time stamp, us, times 1000: ns); decisions are
 *    checked as for the CSV. Other channels are skipped and counted.
 *    docs/deployment.md, "Watching a run in Foxglove". */
#define _POSIX_C_SOURCE 200809L /* fdopen */

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "app_common.h"
#include "app_options.h"
#include "mcap_writer.h"
#include "reconf/messages.h"
#include "reconf/version.h"
#include "topics_json.h"

static const char *prog = "reconf-decisions";

#define LOG_SYNC 0xEDA1DA01u
#define CHANNEL_MAX 255
/* Largest record data read: LCM's own UDP fragmenting limit is far above a
 * decision (about 2 KiB for 64 steps), but an estimate of 100,000 particles
 * of a large system is near 10 MB; 64 MiB leaves room and bounds memory. */
#define RECORD_DATA_MAX (64u << 20)
/* Longest JSON message: a health estimate's quartiles take about 100 bytes
 * a dimension, a decision's alternatives about 100 bytes each. */
#define JSON_MAX (1u << 20)

typedef struct {
  app_shared_options_t shared; /* first: --scenario */
  const char *log_path;
  const char *channel;
  uint64_t max_events;
  int list; /* --list: every record's channel instead of the decisions */
  const char *mcap_path; /* --mcap: every reconf channel to this MCAP file */
  uint64_t max_particles;
} options_t;

#define OPT(field) offsetof(options_t, field)

static const app_option_t option_table[] = {
    {.name = "log", .metavar = "FILE", .kind = APP_OPT_STRING, .offset = OPT(log_path),
     .help = "the LCM log file (lcm-logger's output)   [required]"},
    {.name = "channel", .metavar = "NAME", .kind = APP_OPT_STRING, .offset = OPT(channel),
     .def = "RECONF_DECISION", .help = "the decision channel"},
    APP_OPTION_SCENARIO,
    {.name = "max-events", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(max_events),
     .umin = 1, .umax = 100000000, .def = "10000000", .help = "most records read, %R"},
    {.name = "list", .kind = APP_OPT_FLAG, .offset = OPT(list),
     .help = "list every record (event,timestamp_us,channel) instead"},
    {.name = "mcap", .metavar = "OUT", .kind = APP_OPT_STRING, .offset = OPT(mcap_path),
     .help = "write every reconf channel to OUT as an MCAP file (JSON topics) instead"},
    {.name = "max-particles", .metavar = "N", .kind = APP_OPT_U64, .offset = OPT(max_particles),
     .umin = 1, .umax = RC_MAX_PARTICLES, .def = "100000",
     .help = "most particles of a health estimate with --mcap, %R"},
};
#define OPTION_COUNT (sizeof option_table / sizeof option_table[0])

static const app_options_spec_t options_spec = {
    .prog = "reconf-decisions",
    .synopsis = "--log FILE [--channel NAME] [--scenario FILE] [--max-events N]\n"
                "                [--list | --mcap OUT [--max-particles N]]",
    .description = "Print every decision recorded in an LCM log as CSV (docs/deployment.md).\n"
                   "With --scenario each is also checked against that system.\n"
                   "With --mcap, write every reconf channel to an MCAP file for Foxglove.",
    .table = option_table,
    .count = OPTION_COUNT,
    .options_size = sizeof(options_t),
};

/* A big-endian integer of `bytes` bytes. */
static uint64_t be_read(const unsigned char *p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; i++) {
    v = (v << 8) | p[i];
  }
  return v;
}

typedef struct {
  FILE *f;
  long offset; /* of the record being read, for messages */
  int64_t timestamp_us;
  char channel[CHANNEL_MAX + 1];
  unsigned char *data; /* RECORD_DATA_MAX bytes */
  size_t size;
} log_reader_t;

/* Read the next record: 1 read, 0 at the end of the file, -1 with `why` on a
 * malformed or truncated record. */
static int log_next(log_reader_t *r, char *why, size_t why_size) {
  unsigned char head[28];
  r->offset = ftell(r->f);
  size_t got = fread(head, 1, sizeof head, r->f);
  if (got == 0 && feof(r->f)) {
    return 0;
  }
  if (got != sizeof head) {
    snprintf(why, why_size, "truncated record header");
    return -1;
  }
  if (be_read(head, 4) != LOG_SYNC) {
    snprintf(why, why_size, "no LCM log sync word");
    return -1;
  }
  const uint64_t channel_len = be_read(head + 20, 4);
  const uint64_t data_len = be_read(head + 24, 4);
  if (channel_len < 1 || channel_len > CHANNEL_MAX) {
    snprintf(why, why_size, "channel length %" PRIu64 " not in 1..%d", channel_len, CHANNEL_MAX);
    return -1;
  }
  if (data_len > RECORD_DATA_MAX) {
    snprintf(why, why_size, "data length %" PRIu64 " above %u", data_len, RECORD_DATA_MAX);
    return -1;
  }
  if (fread(r->channel, 1, channel_len, r->f) != channel_len ||
      fread(r->data, 1, data_len, r->f) != data_len) {
    snprintf(why, why_size, "truncated record");
    return -1;
  }
  r->channel[channel_len] = '\0';
  r->timestamp_us = (int64_t)be_read(head + 12, 8);
  r->size = (size_t)data_len;
  return 1;
}

/* A text field for CSV: a comma, quote or line break would split the line,
 * so the text is refused instead (the daemon never sends one). */
static int csv_safe(const char *text) { return strpbrk(text, ",\"\r\n") == NULL; }

static void print_header(void) {
  printf("health_sequence,mission_id,step,system_fingerprint,configuration,configuration_name,"
         "unit_on,predicted_risk,plan_configuration,plan_risk,iterations,nodes,status_code,"
         "status_text,arena_bytes,decision_s,timestamp_us\n");
}

/* One CSV line; lists (unit_on, the plan) are space-separated, risks with
 * 17 significant digits so that equal doubles print equal. */
static void print_decision(const reconf_decision_t *d) {
  printf("%" PRId64 ",%s,%d,%016" PRIx64 ",%d,%s,", d->health_sequence, d->mission_id, d->step,
         (uint64_t)d->system_fingerprint, d->configuration, d->configuration_name);
  for (int u = 0; u < d->unit_count; u++) {
    printf("%s%d", u ? " " : "", d->unit_on[u]);
  }
  printf(",%.17g,", d->predicted_risk);
  for (int s = 0; s < d->plan_steps; s++) {
    printf("%s%d", s ? " " : "", d->plan_configuration[s]);
  }
  printf(",");
  for (int s = 0; s < d->plan_steps; s++) {
    printf("%s%.17g", s ? " " : "", d->plan_risk[s]);
  }
  printf(",%" PRId64 ",%" PRId64 ",%d,%s,%" PRId64 ",%.6f,%" PRId64 "\n", d->iterations,
         d->nodes, d->status_code, d->status_text, d->arena_bytes, d->decision_s,
         d->timestamp_us);
}

/* Open a regular file for reading; a FIFO or device is refused without
 * blocking (O_NONBLOCK, then fstat). NULL with `why` on failure. */
static FILE *open_regular(const char *path, const char **why) {
  const int fd = open(path, O_RDONLY | O_NONBLOCK);
  struct stat st;
  if (fd < 0 || fstat(fd, &st) != 0) {
    *why = strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    *why = "not a regular file";
  } else {
    FILE *f = fdopen(fd, "rb");
    if (f != NULL) {
      return f;
    }
    *why = strerror(errno);
  }
  if (fd >= 0) {
    close(fd);
  }
  return NULL;
}

/* Decode, check and (print non-zero) print one decision record. 0, or -1
 * with `why`. */
static int handle_decision(const log_reader_t *r, const rc_system_t *sys, int print, char *why,
                           size_t why_size) {
  reconf_decision_t d;
  if (rc_message_decision_decode(r->data, r->size, &d, why, why_size) != RC_OK) {
    return -1;
  }
  int rc = 0;
  if (!csv_safe(d.mission_id) || !csv_safe(d.configuration_name) || !csv_safe(d.status_text)) {
    snprintf(why, why_size, "a text field holds a comma, quote or line break");
    rc = -1;
  }
  int configuration = 0;
  if (rc == 0 && sys != NULL &&
      (d.step < 0 || rc_message_decision_read(&d, sys, (size_t)d.step, &configuration, why,
                                              why_size) != RC_OK)) {
    if (d.step < 0) {
      snprintf(why, why_size, "step %d", d.step);
    }
    rc = -1;
  }
  if (rc == 0 && print) {
    print_decision(&d);
  }
  reconf_decision_t_decode_cleanup(&d);
  return rc;
}

/* The MCAP output: the writer, each topic's channel id once created (-1
 * before its first message), the JSON room, the records skipped. */
typedef struct {
  mcap_writer_t w;
  int channel[TOPIC_COUNT];
  topics_scratch_t scratch;
  uint64_t skipped;
} mcap_out_t;

/* One record to the MCAP file: its topic's Schema and Channel first when
 * it is the topic's first message. 0; -1 with `why` on bad data, with
 * *write_failed set when the write failed (errno). */
static int mcap_record(mcap_out_t *m, const log_reader_t *r, const options_t *o,
                       const rc_system_t *sys, int *write_failed, char *why, size_t why_size) {
  const int t = topics_of_channel(r->channel, o->channel);
  if (t < 0) {
    m->skipped++;
    return 0;
  }
  if (r->timestamp_us < 0 || (uint64_t)r->timestamp_us > UINT64_MAX / 1000) {
    snprintf(why, why_size, "time stamp %" PRId64 " us out of range", r->timestamp_us);
    return -1;
  }
  if (t == TOPIC_DECISION && handle_decision(r, sys, 0, why, why_size) != 0) {
    return -1;
  }
  if (topics_to_json((topic_t)t, r->data, r->size, sys, &m->scratch, why, why_size) != 0) {
    return -1;
  }
  *write_failed = 1;
  if (m->channel[t] < 0) {
    size_t size = 0;
    const char *schema = topics_schema((topic_t)t, &size);
    char name[64];
    snprintf(name, sizeof name, "reconf.%s", topics_name((topic_t)t));
    uint16_t schema_id = 0, channel_id = 0;
    if (mcap_writer_schema(&m->w, name, schema, size, &schema_id) != 0 ||
        mcap_writer_channel(&m->w, topics_topic((topic_t)t), schema_id, &channel_id) != 0) {
      return -1;
    }
    m->channel[t] = channel_id;
  }
  if (mcap_writer_message(&m->w, (uint16_t)m->channel[t], (uint64_t)r->timestamp_us * 1000u,
                          m->scratch.json.b, m->scratch.json.n) != 0) {
    return -1;
  }
  *write_failed = 0;
  return 0;
}

/* Read the whole log. 0 done, APP_EXIT_USAGE on a bad log, APP_EXIT_FAILURE
 * when the MCAP file could not be written. */
static int read_log(log_reader_t *r, const options_t *o, const rc_system_t *sys,
                    mcap_out_t *mcap) {
  char why[256];
  for (uint64_t events = 0;; events++) {
    const int got = log_next(r, why, sizeof why);
    if (got == 0) {
      return 0;
    }
    if (got < 0 || events >= o->max_events) {
      if (got > 0) {
        snprintf(why, sizeof why, "more than %" PRIu64 " records (--max-events)", o->max_events);
      }
      fprintf(stderr, "%s: %s: record at byte %ld: %s\n", prog, o->log_path, r->offset, why);
      return APP_EXIT_USAGE;
    }
    if (o->list) {
      if (!csv_safe(r->channel)) {
        fprintf(stderr, "%s: %s: record at byte %ld: a comma, quote or line break in the "
                        "channel name\n", prog, o->log_path, r->offset);
        return APP_EXIT_USAGE;
      }
      printf("%" PRIu64 ",%" PRId64 ",%s\n", events, r->timestamp_us, r->channel);
      continue;
    }
    if (mcap != NULL) {
      int write_failed = 0;
      if (mcap_record(mcap, r, o, sys, &write_failed, why, sizeof why) != 0) {
        if (write_failed) {
          fprintf(stderr, "%s: --mcap %s: %s (the file is incomplete)\n", prog, o->mcap_path,
                  strerror(errno));
          return APP_EXIT_FAILURE;
        }
        fprintf(stderr, "%s: %s: %s at byte %ld: %s\n", prog, o->log_path, r->channel,
                r->offset, why);
        return APP_EXIT_USAGE;
      }
      continue;
    }
    if (strcmp(r->channel, o->channel) != 0) {
      continue;
    }
    if (handle_decision(r, sys, 1, why, sizeof why) != 0) {
      fprintf(stderr, "%s: %s: decision at byte %ld: %s\n", prog, o->log_path, r->offset, why);
      return APP_EXIT_USAGE;
    }
  }
}

/* Open the MCAP output and its room. 0, or an exit status with the
 * message written. */
static int mcap_open(mcap_out_t *m, FILE **f, const options_t *o) {
  *f = fopen(o->mcap_path, "wb");
  if (*f == NULL) {
    fprintf(stderr, "%s: --mcap %s: %s\n", prog, o->mcap_path, strerror(errno));
    return APP_EXIT_USAGE;
  }
  for (int t = 0; t < TOPIC_COUNT; t++) {
    m->channel[t] = -1;
  }
  m->scratch.json = (json_t){.b = malloc(JSON_MAX), .cap = JSON_MAX};
  m->scratch.pairs_cap = (size_t)o->max_particles;
  m->scratch.pairs = malloc(2 * sizeof(double) * m->scratch.pairs_cap);
  if (m->scratch.json.b == NULL || m->scratch.pairs == NULL) {
    fprintf(stderr, "%s: out of memory\n", prog);
    return APP_EXIT_FAILURE;
  }
  char library[64];
  snprintf(library, sizeof library, "reconf-decisions %s", rc_version_string());
  if (mcap_writer_start(&m->w, *f, library) != 0) {
    fprintf(stderr, "%s: --mcap %s: %s\n", prog, o->mcap_path, strerror(errno));
    return APP_EXIT_FAILURE;
  }
  return 0;
}

/* Finish and close the MCAP file after the log was read with status rc.
 * On any failure a regular file is removed, so that a partial file is never
 * taken for a whole run (a device such as /dev/full is left alone). */
static int mcap_close(mcap_out_t *m, FILE *f, const options_t *o, int rc) {
  if (rc == 0 && mcap_writer_finish(&m->w) != 0) {
    fprintf(stderr, "%s: --mcap %s: %s (the file is incomplete)\n", prog, o->mcap_path,
            strerror(errno));
    rc = APP_EXIT_FAILURE;
  }
  struct stat st;
  const int regular = f != NULL && fstat(fileno(f), &st) == 0 && S_ISREG(st.st_mode);
  if (f != NULL && fclose(f) != 0 && rc == 0) {
    fprintf(stderr, "%s: --mcap %s: %s\n", prog, o->mcap_path, strerror(errno));
    rc = APP_EXIT_FAILURE;
  }
  if (rc != 0 && regular) {
    (void)unlink(o->mcap_path);
  }
  if (rc == 0) {
    fprintf(stderr, "%s: %s: %" PRIu64 " messages on %zu topics (%" PRIu64
                    " records of other channels skipped)\n",
            prog, o->mcap_path, m->w.messages, m->w.channels, m->skipped);
  }
  free(m->scratch.json.b);
  free(m->scratch.pairs);
  return rc;
}

int main(int argc, char **argv) {
  static options_t o;
  int rc = app_options_parse(&options_spec, &o, argc, argv, NULL);
  if (rc >= 0) {
    return app_stdout_status(prog, rc); /* --help or --version may not have been written */
  }
  if (o.log_path == NULL) {
    return app_options_fail(&options_spec, "--log FILE is required");
  }
  if (o.mcap_path != NULL && o.list) {
    return app_options_fail(&options_spec, "--mcap and --list exclude each other");
  }
  static rc_scenario_t scenario;
  if (o.shared.scenario_path != NULL &&
      app_load_scenario(prog, o.shared.scenario_path, &scenario) != 0) {
    return APP_EXIT_USAGE;
  }
  const char *why = "out of memory";
  log_reader_t r = {.f = open_regular(o.log_path, &why), .data = malloc(RECORD_DATA_MAX)};
  static mcap_out_t mcap;
  FILE *mcap_file = NULL;
  if (r.f == NULL || r.data == NULL) {
    fprintf(stderr, "%s: %s: %s\n", prog, o.log_path, why);
    rc = r.f == NULL ? APP_EXIT_USAGE : APP_EXIT_FAILURE;
  } else if (o.mcap_path != NULL && (rc = mcap_open(&mcap, &mcap_file, &o)) != 0) {
    /* said */
  } else {
    if (o.list) {
      printf("event,timestamp_us,channel\n");
    } else if (o.mcap_path == NULL) {
      print_header();
    }
    rc = read_log(&r, &o, o.shared.scenario_path != NULL ? &scenario.system : NULL,
                  o.mcap_path != NULL ? &mcap : NULL);
    if (rc == 0 && ferror(r.f)) {
      fprintf(stderr, "%s: %s: read error\n", prog, o.log_path);
      rc = APP_EXIT_FAILURE;
    }
  }
  if (o.mcap_path != NULL && r.f != NULL && r.data != NULL) {
    rc = mcap_close(&mcap, mcap_file, &o, rc);
  }
  if (r.f != NULL) {
    fclose(r.f);
  }
  free(r.data);
  return app_stdout_status(prog, rc);
}
