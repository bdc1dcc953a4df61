# Shared by the command-line tests: sourced, not run (ctest runs only *.sh).
# Sets $sim (the reconf-sim binary) and $src (the project source dir), moves
# into a temporary work dir removed on exit, and defines fail, sim_ok,
# daemon_loop and same_decisions.
# usage from a test: source "$(dirname "$0")/common.bash" "$@"

if [ $# -ne 2 ]; then
  echo "usage: $0 DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR" >&2
  exit 2
fi
sim="$(cd "$1" && pwd)/reconf-sim"
src="$(cd "$2" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}

[ -x "$sim" ] || fail "no executable reconf-sim in $1"

# Time in the closed-loop tests (docs/testing.md, "Time in tests"): what is
# planned is decided by iteration budgets (with --deadline-ms 0 wherever runs
# are compared: the apps' default deadline binds on a slow or busy machine),
# and these two are safety nets,
# the same on every machine. reconf-sim waits for each answer for as long as
# reconfd's heartbeat says it plans, and loop_silence_ms past its last such
# word; reconfd takes estimates up to loop_age_ms old (the age limit itself
# is checked by unit.daemon, on an in-process transport).
loop_silence_ms=20000
loop_age_ms=60000

# In the sanitized build and under emulation (RECONF_TEST_SMALL=1,
# tests/CMakeLists.txt) the tests that replay many missions plan them with
# small budgets and without the local search's restarts: those builds need
# every code path, which small budgets still take (the tree, rollouts, the
# first plan, the local search; the restarts' paths are the unit tests'),
# not the release build's figures again. small_or FULL SMALL prints the one
# that applies.
small_or() {
  if [ "${RECONF_TEST_SMALL:-0}" = 1 ]; then echo "$2"; else echo "$1"; fi
}

# sim_ok WHAT ARG...: run reconf-sim, which must succeed without a word on
# stderr; stdout to WHAT.out, stderr to WHAT.err.
sim_ok() {
  local what="$1"
  shift
  local status=0
  "$sim" "$@" >"$what.out" 2>"$what.err" || status=$?
  [ "$status" -eq 0 ] || fail "$what: reconf-sim $* exited with $status: $(cat "$what.err")"
  [ ! -s "$what.err" ] || fail "$what: reconf-sim $* wrote on stderr: $(cat "$what.err")"
}

# daemon_loop NAME ARG...: reconfd ARG... and reconf-sim ARG... --policy daemon over LCM udpm:// inside a
# private network namespace (tools/netns); both must exit 0 and reconfd must
# never fall back. Writes NAME.loop.sh, NAME.daemon.{out,err}, NAME.sim.{out,err}
# and the simulator's NAME.daemon.csv. Its callers compare the decisions with an
# in-process run, so ARG... must switch the default deadline off (--deadline-ms 0).
daemon_loop() {
  local name="$1"
  shift
  [[ " $* " == *" --deadline-ms 0 "* ]] ||
    fail "$name: daemon_loop needs --deadline-ms 0 (its decisions are compared; docs/testing.md)"
  local daemon
  daemon="$(dirname "$sim")/reconfd"
  [ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"
  {
    echo 'set -euo pipefail'
    printf '%q ' "$daemon" "$@" --max-age-ms "$loop_age_ms"
    printf '>%q 2>%q &\n' "$name.daemon.out" "$name.daemon.err"
    echo 'pid=$!'
    echo 'status=0'
    printf '%q ' "$sim" "$@" --policy daemon --daemon-timeout-ms "$loop_silence_ms" \
      --csv "$name.daemon.csv"
    printf '>%q 2>%q || status=$?\n' "$name.sim.out" "$name.sim.err"
    echo 'kill -TERM $pid'
    echo 'wait $pid || status=$?'
    echo 'exit $status'
  } >"$name.loop.sh"
  "$src/tools/netns" bash "$name.loop.sh" ||
    fail "$name: the namespaced loop failed: $(cat "$name.sim.err" "$name.daemon.err" 2>/dev/null)"
  grep -qF "(0 fallbacks)" "$name.daemon.err" || fail "$name: daemon fell back: $(cat "$name.daemon.err")"
}

# same_decisions A.csv B.csv: the two runs' step, speed, power, configuration
# and risk columns are equal.
same_decisions() {
  cmp -s <(cut -d, -f1-5 "$1") <(cut -d, -f1-5 "$2") ||
    fail "$1 and $2: decisions differ: $(diff <(cut -d, -f1-5 "$1") <(cut -d, -f1-5 "$2"))"
}
