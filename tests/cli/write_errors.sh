#!/usr/bin/env bash
# A write to a full or closed stdout is an error: reconf-sim and reconf-bench
# exit 1 with one line on stderr saying so (not 0 with the output lost).
# reconf-bench refuses bad lists with status 2 and one line, as reconf-sim
# does (bad_input.sh).
#
# usage: bash write_errors.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
bench="$(dirname "$sim")/reconf-bench"
[ -x "$bench" ] || fail "no reconf-bench next to reconf-sim"

# expect_write_error WHAT REDIRECT CMD...: status 1, one line naming stdout.
expect_write_error() {
  local what="$1" redirect="$2"
  shift 2
  echo "check: $what: $* $redirect"
  local status=0
  if [ "$redirect" = ">/dev/full" ]; then
    "$@" >/dev/full 2>err.txt || status=$?
  else
    "$@" >&- 2>err.txt || status=$?
  fi
  [ "$status" -eq 1 ] || fail "$what: exit status $status, expected 1; stderr: $(cat err.txt)"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$what: expected one line on stderr: $(cat err.txt)"
  grep -q 'standard output' err.txt || fail "$what: the message does not name stdout: $(cat err.txt)"
  echo "  ok: $(cat err.txt)"
}

if [ -w /dev/full ]; then
  expect_write_error "a mission to a full disk" ">/dev/full" "$sim" --particles 20
  expect_write_error "the scenario dump to a full disk" ">/dev/full" "$sim" --dump-scenario
  expect_write_error "--help to a full disk" ">/dev/full" "$sim" --help
  expect_write_error "a benchmark to a full disk" ">/dev/full" \
    "$bench" --particles 10 --mission-particles 0 --iterations 10 --repeats 1
  expect_write_error "reconf-bench --help to a full disk" ">/dev/full" "$bench" --help
else
  echo "check: /dev/full: skipped, not writable here"
fi
expect_write_error "a mission to a closed stdout" ">&-" "$sim" --particles 20
expect_write_error "a benchmark to a closed stdout" ">&-" \
  "$bench" --particles 10 --mission-particles 0 --iterations 10 --repeats 1

# expect_bench_bad WHAT NEEDLE -- ARG...: status 2, one line, nothing on stdout.
expect_bench_bad() {
  local what="$1" needle="$2"
  shift 3
  echo "check: $what: reconf-bench $*"
  local status=0
  "$bench" "$@" >out.txt 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "$what: exit status $status, expected 2; stderr: $(cat err.txt)"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$what: expected one line on stderr: $(cat err.txt)"
  grep -qF -- "$needle" err.txt || fail "$what: message lacks '$needle': $(cat err.txt)"
  [ ! -s out.txt ] || fail "$what: output on stdout: $(head -c 200 out.txt)"
  echo "  ok: $(cat err.txt)"
}
expect_bench_bad "an empty entry in --particles" "empty entry" -- --particles 10,,100
expect_bench_bad "a trailing comma in --particles" "empty entry" -- --particles 10,
expect_bench_bad "a leading comma in --particles" "empty entry" -- --particles ,10
expect_bench_bad "an arena too small" "--memory-mib" -- --memory-mib 0.001 --particles 10
mkfifo fifo.ini
expect_bench_bad "a FIFO as --scenario" "not a regular file" -- --scenario fifo.ini

echo "write_errors: all checks passed"
