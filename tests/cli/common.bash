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

# Wall-clock allowances (answer timeouts, estimate ages) are multiplied by
# this: 1 natively; ctest sets it for builds whose programs run slower, under
# an emulator (tools/cross, docs/cross.md) or the sanitizers (tests/CMakeLists.txt).
time_scale=${RECONF_TEST_TIME_SCALE:-1}
case "$time_scale" in
  [1-9] | [1-9][0-9]) ;;
  *) fail "RECONF_TEST_TIME_SCALE must be a whole number from 1 to 99, not '$time_scale'" ;;
esac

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

# daemon_loop NAME AGE_MS ARG...: reconfd ARG... (estimates at most AGE_MS
# old) and reconf-sim ARG... --policy daemon over LCM udpm:// inside a
# private network namespace (tools/netns); both must exit 0 and reconfd must
# never fall back. Writes NAME.loop.sh, NAME.daemon.{out,err}, NAME.sim.{out,err}
# and the simulator's NAME.daemon.csv.
daemon_loop() {
  local name="$1" age_ms="$2"
  shift 2
  local daemon
  daemon="$(dirname "$sim")/reconfd"
  [ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"
  {
    echo 'set -euo pipefail'
    printf '%q ' "$daemon" "$@" --max-age-ms $((age_ms * time_scale))
    printf '>%q 2>%q &\n' "$name.daemon.out" "$name.daemon.err"
    echo 'pid=$!'
    echo 'status=0'
    printf '%q ' "$sim" "$@" --policy daemon --daemon-timeout-ms $((20000 * time_scale)) \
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
