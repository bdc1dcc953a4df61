/* A small MCAP writer (mcap_writer.h). Every record is
 * <opcode uint8><content length uint64><content>, integers little-endian,
 * strings as a uint32 byte length and the bytes (https://mcap.dev/spec).
 * A record's content is built in a small buffer when it is short (Header,
 * Schema heads, Channel, Statistics...) and written straight after its
 * head when it is a message's data, so that no message is copied. */
#include "mcap_writer.h"

#include <errno.h>
#include <string.h>

static const unsigned char magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum {
  OP_HEADER = 0x01,
  OP_FOOTER = 0x02,
  OP_SCHEMA = 0x03,
  OP_CHANNEL = 0x04,
  OP_MESSAGE = 0x05,
  OP_STATISTICS = 0x0B,
  OP_SUMMARY_OFFSET = 0x0E,
  OP_DATA_END = 0x0F,
};

uint32_t mcap_crc32(uint32_t crc, const void *data, size_t size) {
  const unsigned char *p = data;
  crc = ~crc;
  for (size_t i = 0; i < size; i++) {
    crc ^= p[i];
    for (int b = 0; b < 8; b++) {
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
  }
  return ~crc;
}

/* Write bytes, counting them into the offset and the CRC of the section
 * being written. */
static int put(mcap_writer_t *w, const void *data, size_t size) {
  errno = 0;
  if (size > 0 && fwrite(data, 1, size, w->f) != size) {
    if (errno == 0) {
      errno = EIO;
    }
    return -1;
  }
  w->offset += size;
  if (w->in_summary) {
    w->summary_crc = mcap_crc32(w->summary_crc, data, size);
  } else {
    w->crc = mcap_crc32(w->crc, data, size);
  }
  return 0;
}

/* A record's content under construction: short records only. */
typedef struct {
  unsigned char b[1024];
  size_t n;
  int overflow;
} buf_t;

static void buf_bytes(buf_t *b, const void *data, size_t size) {
  if (size > sizeof b->b - b->n) {
    b->overflow = 1;
    return;
  }
  memcpy(b->b + b->n, data, size);
  b->n += size;
}

static void buf_le(buf_t *b, uint64_t v, int bytes) {
  unsigned char le[8];
  for (int i = 0; i < bytes; i++) {
    le[i] = (unsigned char)(v >> (8 * i));
  }
  buf_bytes(b, le, (size_t)bytes);
}

static void buf_string(buf_t *b, const char *s) {
  const size_t n = strlen(s);
  buf_le(b, n, 4);
  buf_bytes(b, s, n);
}

/* The head of a record: opcode and content length. */
static int put_head(mcap_writer_t *w, int opcode, uint64_t length) {
  buf_t h = {.n = 0};
  buf_le(&h, (uint64_t)opcode, 1);
  buf_le(&h, length, 8);
  return put(w, h.b, h.n);
}

/* A whole short record, `tail` (tail_size bytes) after the buffer's content. */
static int put_record(mcap_writer_t *w, int opcode, const buf_t *b, const void *tail,
                      size_t tail_size) {
  if (b->overflow) {
    errno = EOVERFLOW;
    return -1;
  }
  if (put_head(w, opcode, b->n + tail_size) != 0 || put(w, b->b, b->n) != 0) {
    return -1;
  }
  return put(w, tail, tail_size);
}

int mcap_writer_start(mcap_writer_t *w, FILE *f, const char *library) {
  memset(w, 0, sizeof *w);
  w->f = f;
  buf_t b = {.n = 0};
  buf_string(&b, ""); /* profile: none of the well-known ones */
  buf_string(&b, library);
  if (put(w, magic, sizeof magic) != 0) {
    return -1;
  }
  return put_record(w, OP_HEADER, &b, NULL, 0);
}

static int write_schema(mcap_writer_t *w, const mcap_schema_t *s) {
  buf_t b = {.n = 0};
  buf_le(&b, s->id, 2);
  buf_string(&b, s->name);
  buf_string(&b, "jsonschema");
  buf_le(&b, s->size, 4);
  return put_record(w, OP_SCHEMA, &b, s->data, s->size);
}

static int write_channel(mcap_writer_t *w, const mcap_channel_t *c) {
  buf_t b = {.n = 0};
  buf_le(&b, c->id, 2);
  buf_le(&b, c->schema_id, 2);
  buf_string(&b, c->topic);
  buf_string(&b, "json");
  buf_le(&b, 0, 4); /* metadata: an empty map */
  return put_record(w, OP_CHANNEL, &b, NULL, 0);
}

int mcap_writer_schema(mcap_writer_t *w, const char *name, const char *data, size_t size,
                       uint16_t *id) {
  if (w->schemas >= MCAP_MAX_CHANNELS || strlen(name) >= MCAP_NAME_MAX || size > UINT32_MAX) {
    errno = EOVERFLOW;
    return -1;
  }
  mcap_schema_t *s = &w->schema[w->schemas];
  s->id = (uint16_t)(w->schemas + 1); /* 0 means "no schema" */
  strcpy(s->name, name);
  s->data = data;
  s->size = size;
  if (write_schema(w, s) != 0) {
    return -1;
  }
  w->schemas++;
  *id = s->id;
  return 0;
}

int mcap_writer_channel(mcap_writer_t *w, const char *topic, uint16_t schema_id, uint16_t *id) {
  if (w->channels >= MCAP_MAX_CHANNELS || strlen(topic) >= MCAP_NAME_MAX) {
    errno = EOVERFLOW;
    return -1;
  }
  mcap_channel_t *c = &w->channel[w->channels];
  c->id = (uint16_t)w->channels;
  c->schema_id = schema_id;
  strcpy(c->topic, topic);
  c->messages = 0;
  if (write_channel(w, c) != 0) {
    return -1;
  }
  w->channels++;
  *id = c->id;
  return 0;
}

int mcap_writer_message(mcap_writer_t *w, uint16_t channel_id, uint64_t log_time_ns,
                        const void *data, size_t size) {
  if (channel_id >= w->channels) {
    errno = EINVAL;
    return -1;
  }
  mcap_channel_t *c = &w->channel[channel_id];
  buf_t b = {.n = 0};
  buf_le(&b, channel_id, 2);
  buf_le(&b, (uint32_t)c->messages, 4); /* sequence: wraps after 2^32, as the spec's field */
  buf_le(&b, log_time_ns, 8);
  buf_le(&b, log_time_ns, 8); /* publish time: not known apart from the log time */
  if (put_record(w, OP_MESSAGE, &b, data, size) != 0) {
    return -1;
  }
  if (w->messages == 0 || log_time_ns < w->start_time) {
    w->start_time = log_time_ns;
  }
  if (w->messages == 0 || log_time_ns > w->end_time) {
    w->end_time = log_time_ns;
  }
  c->messages++;
  w->messages++;
  return 0;
}

static int write_statistics(mcap_writer_t *w) {
  buf_t b = {.n = 0};
  buf_le(&b, w->messages, 8);
  buf_le(&b, w->schemas, 2);
  buf_le(&b, w->channels, 4);
  buf_le(&b, 0, 4); /* attachments */
  buf_le(&b, 0, 4); /* metadata */
  buf_le(&b, 0, 4); /* chunks */
  buf_le(&b, w->start_time, 8);
  buf_le(&b, w->end_time, 8);
  buf_le(&b, w->channels * (2 + 8), 4); /* channel_message_counts: Map<uint16, uint64> */
  for (size_t i = 0; i < w->channels; i++) {
    buf_le(&b, w->channel[i].id, 2);
    buf_le(&b, w->channel[i].messages, 8);
  }
  return put_record(w, OP_STATISTICS, &b, NULL, 0);
}

/* One group of the summary: its opcode, start and length, for its Summary
 * Offset record. */
typedef struct {
  int opcode;
  uint64_t start, length;
} group_t;

int mcap_writer_finish(mcap_writer_t *w) {
  buf_t end = {.n = 0};
  buf_le(&end, w->crc, 4); /* data_section_crc: every byte before Data End */
  if (put_record(w, OP_DATA_END, &end, NULL, 0) != 0) {
    return -1;
  }
  w->in_summary = 1;
  const uint64_t summary_start = w->offset;
  group_t group[3] = {{.opcode = OP_SCHEMA}, {.opcode = OP_CHANNEL}, {.opcode = OP_STATISTICS}};
  int rc = 0;
  group[0].start = w->offset;
  for (size_t i = 0; rc == 0 && i < w->schemas; i++) {
    rc = write_schema(w, &w->schema[i]);
  }
  group[1].start = w->offset;
  for (size_t i = 0; rc == 0 && i < w->channels; i++) {
    rc = write_channel(w, &w->channel[i]);
  }
  group[2].start = w->offset; /* the channels come before Statistics, as the spec asks */
  rc = rc != 0 ? rc : write_statistics(w);
  const uint64_t offsets_start = w->offset;
  for (int g = 0; rc == 0 && g < 3; g++) {
    group[g].length = (g < 2 ? group[g + 1].start : offsets_start) - group[g].start;
    buf_t b = {.n = 0};
    buf_le(&b, (uint64_t)group[g].opcode, 1);
    buf_le(&b, group[g].start, 8);
    buf_le(&b, group[g].length, 8);
    rc = put_record(w, OP_SUMMARY_OFFSET, &b, NULL, 0);
  }
  if (rc != 0) {
    return -1;
  }
  /* Footer: summary_crc covers the summary up to and including the
   * footer's summary_offset_start field. */
  buf_t foot = {.n = 0};
  buf_le(&foot, summary_start, 8);
  buf_le(&foot, offsets_start, 8);
  if (put_head(w, OP_FOOTER, foot.n + 4) != 0 || put(w, foot.b, foot.n) != 0) {
    return -1;
  }
  buf_t crc = {.n = 0};
  buf_le(&crc, w->summary_crc, 4);
  if (put(w, crc.b, crc.n) != 0 || put(w, magic, sizeof magic) != 0) {
    return -1;
  }
  return fflush(w->f) == 0 ? 0 : -1;
}
