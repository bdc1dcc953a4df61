/* The systemd notification protocol (apps/sd_notify.h): a notifier sends
 * its lines to the socket $NOTIFY_SOCKET names, reads WatchdogSec from
 * $WATCHDOG_USEC, does nothing without a socket, and ignores malformed
 * variables. */
#define _POSIX_C_SOURCE 200809L /* setenv, mkdtemp */
#include "unit.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "sd_notify.h"

static void clear_env(void) {
  unsetenv("NOTIFY_SOCKET");
  unsetenv("WATCHDOG_USEC");
  unsetenv("WATCHDOG_PID");
}

static void sends_to_the_socket_systemd_names(void **state) {
  (void)state;
  clear_env();
  char dir[] = "/tmp/reconf-notify-XXXXXX";
  assert_non_null(mkdtemp(dir));
  char path[100]; /* shorter than sun_path (108) */
  snprintf(path, sizeof path, "%s/notify", dir);
  int server = socket(AF_UNIX, SOCK_DGRAM, 0);
  assert_true(server >= 0);
  struct sockaddr_un addr = {.sun_family = AF_UNIX};
  snprintf(addr.sun_path, sizeof addr.sun_path, "%s", path);
  assert_int_equal(bind(server, (struct sockaddr *)&addr, sizeof addr), 0);
  setenv("NOTIFY_SOCKET", path, 1);
  setenv("WATCHDOG_USEC", "5000000", 1);
  sd_notifier_t n;
  assert_int_equal(sd_notifier_open(&n), 1);
  assert_true(n.watchdog_s == 5.0);
  assert_int_equal(sd_notifier_send(&n, "READY=1\nSTATUS=planning"), 0);
  char buf[64] = {0};
  assert_int_equal(recv(server, buf, sizeof buf - 1, 0), 23);
  assert_string_equal(buf, "READY=1\nSTATUS=planning");
  sd_notifier_close(&n);
  close(server);
  unlink(path);
  rmdir(dir);
  clear_env();
}

static void without_a_socket_sending_is_a_no_op(void **state) {
  (void)state;
  clear_env();
  sd_notifier_t n;
  assert_int_equal(sd_notifier_open(&n), 0);
  assert_int_equal(n.fd, -1);
  assert_true(n.watchdog_s == 0.0);
  assert_int_equal(sd_notifier_send(&n, "WATCHDOG=1"), 0);
  /* a watchdog meant for another process is not ours */
  setenv("WATCHDOG_USEC", "1000000", 1);
  setenv("WATCHDOG_PID", "1", 1);
  assert_int_equal(sd_notifier_open(&n), 0);
  assert_true(n.watchdog_s == 0.0);
  clear_env();
}

static void malformed_variables_are_ignored(void **state) {
  (void)state;
  const char *bad_sockets[] = {"relative/path", "/", "", "x"};
  for (size_t i = 0; i < sizeof bad_sockets / sizeof bad_sockets[0]; i++) {
    clear_env();
    setenv("NOTIFY_SOCKET", bad_sockets[i], 1);
    sd_notifier_t n;
    assert_int_equal(sd_notifier_open(&n), -1);
    assert_int_equal(n.fd, -1);
    assert_int_equal(sd_notifier_send(&n, "READY=1"), 0);
  }
  char long_path[300];
  memset(long_path, 'a', sizeof long_path - 1);
  long_path[0] = '/';
  long_path[sizeof long_path - 1] = '\0';
  clear_env();
  setenv("NOTIFY_SOCKET", long_path, 1);
  sd_notifier_t n;
  assert_int_equal(sd_notifier_open(&n), -1);
  const char *bad_usec[] = {"", "-5", "5s", "0", "123456789012345678901"};
  for (size_t i = 0; i < sizeof bad_usec / sizeof bad_usec[0]; i++) {
    clear_env();
    setenv("WATCHDOG_USEC", bad_usec[i], 1);
    assert_int_equal(sd_notifier_open(&n), -1);
    assert_true(n.watchdog_s == 0.0);
  }
  clear_env();
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(sends_to_the_socket_systemd_names),
      cmocka_unit_test(without_a_socket_sending_is_a_no_op),
      cmocka_unit_test(malformed_variables_are_ignored),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
