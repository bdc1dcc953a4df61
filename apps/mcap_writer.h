/* A small MCAP writer (https://mcap.dev/spec, version 0 of the format):
 * an unchunked, uncompressed file of Schema, Channel and Message records,
 * then Data End, a summary section (the Schemas, the Channels, one
 * Statistics record), its Summary Offset records and the Footer, so that a
 * reader (the `mcap` Python library, Foxglove) lists the topics and their
 * message counts without reading the data. The data section's and the
 * summary's CRC32 are computed. docs/deployment.md, "Watching a run in
 * Foxglove", says what reconf-decisions writes with it.
 *
 * The writer keeps no pointer into the caller's strings after a call; it
 * holds at most MCAP_MAX_CHANNELS channels and schemas (their records are
 * written again in the summary, so it keeps copies of them). Every call
 * returns 0, or -1 with errno from the failed write; after a failure the
 * file is incomplete and only mcap_writer_abort is left to call. */
#ifndef RECONF_MCAP_WRITER_H
#define RECONF_MCAP_WRITER_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#define MCAP_MAX_CHANNELS 16
#define MCAP_NAME_MAX 256 /* topic and schema names, NUL included */

typedef struct {
  uint16_t id;
  char name[MCAP_NAME_MAX];
  const char *data; /* the schema text: static storage (the embedded schemas) */
  size_t size;
} mcap_schema_t;

typedef struct {
  uint16_t id;
  uint16_t schema_id;
  char topic[MCAP_NAME_MAX];
  uint64_t messages;
} mcap_channel_t;

typedef struct {
  FILE *f;
  uint64_t offset;   /* bytes written so far */
  uint32_t crc;      /* CRC32 of the data section so far */
  int in_summary;    /* after Data End: bytes go to summary_crc instead */
  uint32_t summary_crc;
  size_t schemas;
  mcap_schema_t schema[MCAP_MAX_CHANNELS];
  size_t channels;
  mcap_channel_t channel[MCAP_MAX_CHANNELS];
  uint64_t messages;
  uint64_t start_time, end_time; /* log times, ns */
} mcap_writer_t;

/* Start a file on `f` (opened for writing by the caller): magic, Header
 * with the library string `library`. */
int mcap_writer_start(mcap_writer_t *w, FILE *f, const char *library);

/* A Schema of encoding "jsonschema"; `data` (size bytes, static storage)
 * is the JSON Schema text. Its id is returned in *id (1, 2, ...). -1 with
 * errno EOVERFLOW when MCAP_MAX_CHANNELS are there or a name is too long. */
int mcap_writer_schema(mcap_writer_t *w, const char *name, const char *data, size_t size,
                       uint16_t *id);

/* A Channel of message encoding "json" on `topic` with that schema; its id
 * in *id (0, 1, ...). */
int mcap_writer_channel(mcap_writer_t *w, const char *topic, uint16_t schema_id, uint16_t *id);

/* A Message on a channel: log_time and publish_time both `log_time_ns`
 * (the LCM log keeps one time stamp), sequence the channel's count. */
int mcap_writer_message(mcap_writer_t *w, uint16_t channel_id, uint64_t log_time_ns,
                        const void *data, size_t size);

/* Data End, the summary, Footer and magic; then fflush. The caller closes
 * the file. */
int mcap_writer_finish(mcap_writer_t *w);

/* CRC32 (IEEE 802.3, reflected, polynomial 0xEDB88320) of `size` bytes
 * continued from `crc` (0 to start): the check value of "123456789" is
 * 0xCBF43926. */
uint32_t mcap_crc32(uint32_t crc, const void *data, size_t size);

#endif
