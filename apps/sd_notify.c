/* sd_notify.h: the notification protocol over a datagram socket. */
#define _POSIX_C_SOURCE 200809L

#include "sd_notify.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

/* A decimal number of at most 19 digits, nothing else. */
static int parse_u64(const char *text, unsigned long long *out) {
  if (text == NULL || *text == '\0' || strlen(text) > 19) {
    return -1;
  }
  unsigned long long v = 0;
  for (const char *p = text; *p; p++) {
    if (*p < '0' || *p > '9') {
      return -1;
    }
    v = v * 10 + (unsigned long long)(*p - '0');
  }
  *out = v;
  return 0;
}

static int read_watchdog(sd_notifier_t *n) {
  const char *usec = getenv("WATCHDOG_USEC");
  const char *pid = getenv("WATCHDOG_PID");
  unsigned long long v = 0, p = 0;
  if (usec == NULL) {
    return 0;
  }
  if (parse_u64(usec, &v) != 0 || v == 0 || (pid != NULL && parse_u64(pid, &p) != 0)) {
    return -1;
  }
  if (pid == NULL || p == (unsigned long long)getpid()) { /* meant for us */
    n->watchdog_s = (double)v / 1e6;
  }
  return 0;
}

int sd_notifier_open(sd_notifier_t *n) {
  memset(n, 0, sizeof *n);
  n->fd = -1;
  const char *path = getenv("NOTIFY_SOCKET");
  if (path == NULL) {
    return read_watchdog(n) == 0 ? 0 : -1;
  }
  const size_t len = strlen(path);
  if (len < 2 || len >= sizeof n->path || (path[0] != '/' && path[0] != '@') ||
      read_watchdog(n) != 0) {
    return -1;
  }
  memcpy(n->path, path, len);
  if (path[0] == '@') {
    n->path[0] = '\0'; /* an abstract socket */
  }
  n->path_len = len;
  n->fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  return n->fd >= 0 ? 1 : -1;
}

int sd_notifier_send(const sd_notifier_t *n, const char *state) {
  if (n == NULL || n->fd < 0) {
    return 0;
  }
  struct sockaddr_un addr;
  memset(&addr, 0, sizeof addr);
  addr.sun_family = AF_UNIX;
  memcpy(addr.sun_path, n->path, n->path_len);
  const socklen_t addr_len = (socklen_t)(offsetof(struct sockaddr_un, sun_path) + n->path_len);
  ssize_t sent;
  do {
    sent = sendto(n->fd, state, strlen(state), MSG_NOSIGNAL, (const struct sockaddr *)&addr,
                  addr_len);
  } while (sent < 0 && errno == EINTR);
  return sent == (ssize_t)strlen(state) ? 0 : -1;
}

void sd_notifier_close(sd_notifier_t *n) {
  if (n != NULL && n->fd >= 0) {
    close(n->fd);
    n->fd = -1;
  }
}
