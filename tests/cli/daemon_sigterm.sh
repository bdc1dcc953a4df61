#!/usr/bin/env bash
# SIGTERM while reconfd plans: the running plan is cancelled, a fallback
# decision (status 3) goes out for that step, and reconfd exits 0, long
# before the plan's own budget (4,000,000 iterations with no end at a
# stall and no deadline, --deadline-ms 0: many minutes; the default
# deadline would end it within a second, racing the signal) would have ended it. Inside a private network namespace (tools/netns). The
# signal goes once a status says reconfd plans (test_daemon --wait-busy),
# not after a guessed sleep. Prints the measured time from the signal to the
# exit; the bound checked (60 s) is a safety net: speed is measured, not
# asserted (docs/testing.md).
#
# usage: bash daemon_sigterm.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
watcher="$(dirname "$sim")/../tests/test_daemon"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"
[ -x "$watcher" ] || fail "no tests/test_daemon (the busy watcher) in the build"

cat >run.sh <<EOS
set -euo pipefail
"$daemon" --particles 100 --iterations 4000000 --stall-iterations 0 --deadline-ms 0 >d.out 2>d.err &
pid=\$!
"$sim" --policy daemon --particles 100 --daemon-timeout-ms 30000 --csv sim.csv \
  >s.out 2>s.err &
sim_pid=\$!
"$watcher" --wait-busy "udpm://239.255.76.67:7667?ttl=0" 600 # the first plan is running
t0=\$(date +%s%N)
kill -TERM \$pid
status=0
wait \$pid || status=\$?
t1=\$(date +%s%N)
echo "reconfd exited with \$status \$(( (t1 - t0) / 1000000 )) ms after SIGTERM" >timing.txt
# the fallback is on its way to the simulator: give it up to 5 minutes to
# print it before stopping it (a safety net; it takes milliseconds)
for _ in \$(seq 3000); do
  grep -q "status 3" s.err 2>/dev/null && break
  sleep 0.1
done
kill -TERM \$sim_pid 2>/dev/null || true
wait \$sim_pid 2>/dev/null || true
exit \$status
EOS
"$src/tools/netns" bash run.sh || fail "reconfd did not stop cleanly: $(cat timing.txt d.err 2>/dev/null)"
cat timing.txt
ms=$(sed -n 's/.* \([0-9]*\) ms after SIGTERM/\1/p' timing.txt)
[ -n "$ms" ] && [ "$ms" -lt 60000 ] || fail "reconfd took ${ms:-?} ms to stop"
grep -qE '1 decisions \(1 fallbacks\)' d.err || fail "no fallback for the cancelled plan: $(cat d.err)"
grep -q "status 3" s.err || fail "the simulator saw no cancelled-plan fallback: $(cat s.err)"
echo "daemon_sigterm: all checks passed"
