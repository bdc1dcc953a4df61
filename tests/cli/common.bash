# Shared by the command-line tests: sourced, not run (ctest runs only *.sh).
# Sets $sim (the reconf-sim binary) and $src (the project source dir), moves
# into a temporary work dir removed on exit, and defines fail and sim_ok.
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
# this: 1 natively; ctest sets it for builds whose programs run under an
# emulator (tools/cross, docs/cross.md).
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
