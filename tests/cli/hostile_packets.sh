#!/usr/bin/env bash
# Hostile packets on every input channel of a running reconfd, over udpm://
# inside a private network namespace (tools/netns): reconf-flood sends
# PACKETS (default 20,000; RECONF_FLOOD_PACKETS overrides, issue 10 asks for
# 10^6 once by hand; RECONF_FLOOD_RATE paces it) random bodies behind valid type hashes, hostile counts
# at every offset, truncations, trailing bytes and messages of other types.
# reconfd must stay alive with its heartbeat coming throughout (no gap of
# 10 s, a safety net: the longest gap is printed, about 1 s), and a closed
# loop afterwards must make the in-process planner's decisions.
#
# usage: bash hostile_packets.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
bin="$(dirname "$sim")"
daemon="$bin/reconfd"
flood="$bin/reconf-flood"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"
[ -x "$flood" ] || fail "no executable reconf-flood next to reconf-sim"
packets="${RECONF_FLOOD_PACKETS:-20000}"
rate="${RECONF_FLOOD_RATE:-0}" # packets/s, 0: as fast as the sender can

seed=5
# --deadline-ms 0 on both sides: the decisions are compared, and the default
# deadline binds on a slow or busy machine (docs/deployment.md).
common=(--particles 40 --iterations 800 --deadline-ms 0 --seed "$seed")

echo "check: in-process planner"
"$sim" --policy mctsup "${common[@]}" --csv inproc.csv >inproc.out 2>inproc.err \
  || fail "reconf-sim --policy mctsup failed: $(cat inproc.err)"

echo "check: $packets hostile packets to reconfd, then the closed loop (private network namespace)"
cat >flood.sh <<EOS
set -euo pipefail
"$daemon" --particles 40 --iterations 800 --deadline-ms 0 --seed $seed --max-age-ms $loop_age_ms >daemon.out 2>daemon.err &
pid=\$!
# until reconfd listens (a safety net of 5 minutes)
for _ in \$(seq 3000); do grep -q "listening on" daemon.err && break; sleep 0.1; done
status=0
"$flood" --packets $packets --rate $rate --seed $seed --max-gap-s 10 >flood.out 2>flood.err \
  || status=\$?
if ! kill -0 \$pid 2>/dev/null; then
  echo "reconfd died under the flood" >flood.err
  exit 1
fi
[ \$status -eq 0 ] || { kill -TERM \$pid; exit \$status; }
"$sim" --policy daemon ${common[*]} --daemon-timeout-ms $loop_silence_ms --csv daemon.csv \
  >sim.out 2>sim.err || status=\$?
kill -TERM \$pid
wait \$pid || status=\$?
exit \$status
EOS
"$src/tools/netns" bash flood.sh \
  || fail "the namespaced flood failed: $(cat flood.out flood.err sim.err daemon.err 2>/dev/null | tail -20)"
cat flood.out

echo "check: reconfd refused the hostile packets and stayed alive"
grep -q "^heartbeat: .*alive 1" flood.out || fail "no live heartbeat: $(cat flood.out)"
grep -qE "stopping: " daemon.err || fail "reconfd did not stop cleanly: $(tail -5 daemon.err)"

echo "check: the closed loop afterwards: every step planned, the in-process decisions"
if grep -q "warning" sim.err; then
  fail "the simulator warned: $(cat sim.err)"
fi
cut -d, -f1-6 inproc.csv >inproc.cols
cut -d, -f1-6 daemon.csv >daemon.cols
[ "$(wc -l <daemon.cols)" -eq 17 ] || fail "expected 16 steps, got: $(cat daemon.cols)"
cmp -s inproc.cols daemon.cols || fail "decisions differ: $(diff inproc.cols daemon.cols)"
echo "hostile_packets: all checks passed"
