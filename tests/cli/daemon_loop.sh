#!/usr/bin/env bash
# The closed loop over LCM's udpm:// inside a private network namespace
# (tools/netns): reconfd and reconf-sim --policy daemon make, for the same
# seed, exactly the decisions of the in-process planner (--policy mctsup),
# every step answered with status 0, a mission update mid-mission included.
#
# usage: bash daemon_loop.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

seed=3
# --deadline-ms 0 on both sides: the decisions are compared, and the apps'
# default deadline (5000 ms) can bind on a slow or busy machine, where it ends
# the two searches at different points (docs/deployment.md, "Memory and time").
common=(--particles 40 --iterations 1500 --deadline-ms 0 --seed "$seed"
        --mission-update 12:6.1,4.2,6.1,4.2,6.1)

echo "check: in-process planner"
"$sim" --policy mctsup "${common[@]}" --csv inproc.csv >inproc.out 2>inproc.err \
  || fail "reconf-sim --policy mctsup failed: $(cat inproc.err)"

echo "check: reconfd and reconf-sim over udpm:// in a private network namespace"
cat >loop.sh <<EOS
set -euo pipefail
"$daemon" --particles 40 --iterations 1500 --deadline-ms 0 --seed $seed --max-age-ms $loop_age_ms >daemon.out 2>daemon.err &
pid=\$!
status=0
"$sim" --policy daemon ${common[*]} --daemon-timeout-ms $loop_silence_ms --csv daemon.csv \
  >sim.out 2>sim.err || status=\$?
kill -TERM \$pid
wait \$pid || status=\$?
exit \$status
EOS
"$src/tools/netns" bash loop.sh || fail "the namespaced loop failed: $(cat sim.err daemon.err 2>/dev/null)"

echo "check: every step answered by the daemon, no fallback"
if grep -q "warning" sim.err; then
  fail "the simulator warned: $(cat sim.err)"
fi
grep -qF "(0 fallbacks)" daemon.err || fail "daemon fell back: $(cat daemon.err)"

echo "check: the mission update reached the daemon and changed the mission"
grep -q "mission update: from step 12" sim.out || fail "no mission update in: $(cat sim.out)"
grep -q "^12,6.1," daemon.csv || fail "step 12 is not at 6.1 m/s: $(sed -n 13p daemon.csv)"
# mission, update and 16 estimates at least (a client re-sends mission and
# estimate when a status shows the daemon without its mission), none refused
accepted=$(sed -n 's/.*stopping: \([0-9]*\) accepted, 0 rejected.*/\1/p' daemon.err)
[ -n "$accepted" ] && [ "$accepted" -ge 18 ] \
  || fail "daemon did not accept mission, update and 16 estimates: $(cat daemon.err)"

echo "check: the same configurations and risks as in-process"
cut -d, -f1-6 inproc.csv >inproc.cols
cut -d, -f1-6 daemon.csv >daemon.cols
[ "$(wc -l <daemon.cols)" -eq 17 ] || fail "expected 16 steps, got: $(cat daemon.cols)"
cmp -s inproc.cols daemon.cols || fail "decisions differ: $(diff inproc.cols daemon.cols)"
echo "daemon_loop: all checks passed"
