#!/usr/bin/env bash
# A bounded flood of valid health estimates at reconfd (RATE a second for
# SECONDS; ctest: 1000/s for 5 s) inside a private network namespace: the
# status counts every estimate exactly once (decisions + superseded + stale
# + rejected = sent), every decision answers an estimate younger than the
# age limit plus the longest plan (plus a 5 s safety net for the transport
# on a loaded machine), and the daemon's RSS stays flat.
#
# usage: bash daemon_flood.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR [RATE SECONDS]
set -euo pipefail

rate="${3:-1000}"
seconds="${4:-5}"
set -- "$1" "$2"
source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
flooder="$(dirname "$sim")/../tests/test_daemon"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"
[ -x "$flooder" ] || fail "no tests/test_daemon (the flood client) in the build"
max_age=500

cat >run.sh <<EOS
set -euo pipefail
"$daemon" --particles 100 --iterations 2000 --max-age-ms $max_age >d.out 2>d.err &
pid=\$!
( while kill -0 \$pid 2>/dev/null; do
    awk '/VmRSS/ {print \$2}' /proc/\$pid/status 2>/dev/null || true
    sleep 0.5
  done ) >rss.txt &
status=0
"$flooder" --flood "udpm://239.255.76.67:7667?ttl=0" $rate $seconds $max_age >flood.out \
  2>flood.err || status=\$?
kill -TERM \$pid
wait \$pid || status=\$?
exit \$status
EOS
"$src/tools/netns" bash run.sh || fail "the flood failed: $(cat flood.out flood.err d.err 2>/dev/null)"
cat flood.out
first=$(sed -n 3p rss.txt)
peak=$(sort -n rss.txt | tail -1)
echo "RSS after start ${first} KiB, peak ${peak} KiB (samples: $(wc -l <rss.txt))"
# (ldd's output first, then grep: with pipefail, `ldd | grep -q` fails when grep
# exits at its match before ldd has written everything)
libs=$(ldd "$daemon" 2>/dev/null || true)
if grep -q 'lib[at]san' <<<"$libs"; then
  # a sanitizer's quarantine keeps freed blocks (lcm-gen's decoder allocates per message)
  echo "RSS check skipped: reconfd is built with a sanitizer"
else
  [ -n "$first" ] && [ "$peak" -le $((first + 4096)) ] || fail "RSS grew: $(tr '\n' ' ' <rss.txt)"
fi
echo "daemon_flood: all checks passed"
