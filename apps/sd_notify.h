/* The systemd notification protocol (sd_notify(3)), written out so reconfd
 * needs no libsystemd: a datagram to the AF_UNIX socket named by
 * $NOTIFY_SOCKET ("/path" or "@abstract"), with lines such as READY=1,
 * WATCHDOG=1, STOPPING=1 and STATUS=text. Both variables are untrusted
 * input: bad values are ignored as if absent (and said so by the return). */
#ifndef RECONF_SD_NOTIFY_H
#define RECONF_SD_NOTIFY_H

#include <stddef.h>

typedef struct {
  int fd;             /* -1 when systemd is not listening */
  char path[108];     /* the socket's address (sun_path); '\0' first for abstract */
  size_t path_len;
  double watchdog_s;  /* WatchdogSec from $WATCHDOG_USEC, 0 = none */
} sd_notifier_t;

/* Read $NOTIFY_SOCKET and $WATCHDOG_USEC (and $WATCHDOG_PID, which must be
 * ours if set). Returns 0 when there is no socket (then every send is a
 * no-op), 1 when notifications will be sent, -1 when the variables are
 * malformed (and none will be). */
int sd_notifier_open(sd_notifier_t *n);

/* Send `state` (e.g. "READY=1", "WATCHDOG=1\nSTATUS=planning"). 0 on success
 * or when there is no socket, -1 on a send error. */
int sd_notifier_send(const sd_notifier_t *n, const char *state);

void sd_notifier_close(sd_notifier_t *n);

#endif
