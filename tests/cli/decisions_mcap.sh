#!/usr/bin/env bash
# reconf-decisions --mcap OUT (docs/deployment.md, "Watching a run in
# Foxglove") on logs made here, without the bus: an empty log and one of
# another channel give MCAP files framed by the magic with their counts
# said on stderr; bad input is refused with one line and status 2 (bad log,
# bad flag, OUT not creatable) or 1 (a failed write). The content of a real
# run's file is checked with the mcap library by tests/python/test_mcap.py.
#
# usage: bash decisions_mcap.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
decisions="$(dirname "$sim")/reconf-decisions"
[ -x "$decisions" ] || fail "no executable reconf-decisions next to reconf-sim"

magic='89 4d 43 41 50 30 0d 0a'
framed() { # FILE: the MCAP magic at both ends
  [ "$(head -c 8 "$1" | od -An -tx1 | xargs)" = "$magic" ] &&
    [ "$(tail -c 8 "$1" | od -An -tx1 | xargs)" = "$magic" ]
}
# record CHANNEL DATA: one LCM log record (sync word, event 0, time stamp 1 us)
record() {
  printf '\xed\xa1\xda\x01\0\0\0\0\0\0\0\0\0\0\0\0\0\0\0\x01'
  printf "$(printf '\\x%02x\\x%02x\\x%02x\\x%02x' 0 0 0 "${#1}")"
  printf "$(printf '\\x%02x\\x%02x\\x%02x\\x%02x' 0 0 0 "$(printf '%s' "$2" | wc -c)")"
  printf '%s%s' "$1" "$2"
}

echo "check: an empty log is an MCAP file of no messages"
: >empty.lcmlog
"$decisions" --log empty.lcmlog --mcap empty.mcap >out.txt 2>err.txt || fail "$(cat err.txt)"
[ ! -s out.txt ] || fail "something on stdout: $(cat out.txt)"
grep -qF "0 messages on 0 topics (0 records of other channels skipped)" err.txt \
  || fail "$(cat err.txt)"
framed empty.mcap || fail "not framed by the MCAP magic: $(od -An -tx1 empty.mcap | head -2)"

echo "check: another channel is skipped and counted"
record SOMEONE_ELSE "hello" >other.lcmlog
"$decisions" --log other.lcmlog --mcap other.mcap 2>err.txt || fail "$(cat err.txt)"
grep -qF "0 messages on 0 topics (1 records of other channels skipped)" err.txt \
  || fail "$(cat err.txt)"
framed other.mcap || fail "other.mcap is not framed by the MCAP magic"

refuses() { # WHAT STATUS PATTERN ARGS...
  local what="$1" want="$2" pattern="$3" status=0
  shift 3
  "$decisions" "$@" >bad.out 2>bad.err || status=$?
  [ "$status" -eq "$want" ] || fail "$what: exit $status, expected $want: $(cat bad.err)"
  [ "$(wc -l <bad.err)" -eq 1 ] && grep -qF -- "$pattern" bad.err || fail "$what: $(cat bad.err)"
  echo "  ok: $(cat bad.err)"
}
echo "check: bad input"
refuses "OUT in a missing directory" 2 "--mcap no/such/dir.mcap: No such file" \
  --log empty.lcmlog --mcap no/such/dir.mcap
mkdir outdir
refuses "OUT a directory" 2 "--mcap outdir: Is a directory" --log empty.lcmlog --mcap outdir
refuses "a full disk" 1 "(the file is incomplete)" --log empty.lcmlog --mcap /dev/full
refuses "--mcap with --list" 2 "exclude each other" --log empty.lcmlog --mcap a.mcap --list
refuses "--max-particles 0" 2 "--max-particles" --log empty.lcmlog --mcap a.mcap --max-particles 0
refuses "--max-particles above the library's" 2 "--max-particles" --log empty.lcmlog \
  --mcap a.mcap --max-particles 100001
printf 'not an LCM log, just text that is long enough' >text.lcmlog
refuses "a text log" 2 "sync word" --log text.lcmlog --mcap a.mcap
# a good record of another channel (28 + 12 + 5 bytes), then a health record of garbage
{ record SOMEONE_ELSE "hello"; record RECONF_HEALTH "0123456789abcdef0123456789"; } >bad.lcmlog
refuses "an estimate that does not decode" 2 "RECONF_HEALTH at byte 45:" --log bad.lcmlog \
  --mcap a.mcap
[ ! -e a.mcap ] || fail "a partial MCAP file was left after bad input"
record RECONF_DECISION "x" >decision.lcmlog
refuses "a decision that does not decode" 2 "RECONF_DECISION at byte 0:" --log decision.lcmlog \
  --mcap a.mcap
echo "decisions_mcap: all checks passed"
