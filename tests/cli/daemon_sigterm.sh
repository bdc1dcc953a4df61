#!/usr/bin/env bash
# SIGTERM while reconfd plans: the running plan is cancelled, a fallback
# decision (status 3) goes out for that step, and reconfd exits 0, long
# before the plan's own budget would have ended it. Inside a private network
# namespace (tools/netns). Prints the measured time from the signal to the
# exit; the bound checked (2 s, against a plan of about a minute) is
# generous on purpose: speed is measured, not asserted.
#
# usage: bash daemon_sigterm.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

cat >run.sh <<EOS
set -euo pipefail
"$daemon" --particles 100 --iterations 4000000 >d.out 2>d.err &
pid=\$!
"$sim" --policy daemon --particles 100 --daemon-timeout-ms 30000 --csv sim.csv \
  >s.out 2>s.err &
sim_pid=\$!
sleep 2  # the first plan is running by now
t0=\$(date +%s%N)
kill -TERM \$pid
status=0
wait \$pid || status=\$?
t1=\$(date +%s%N)
echo "reconfd exited with \$status \$(( (t1 - t0) / 1000000 )) ms after SIGTERM" >timing.txt
# the fallback is on its way to the simulator: give it up to 10 s to print
# it before stopping it (a loaded machine may take a while)
for _ in \$(seq 100); do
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
[ -n "$ms" ] && [ "$ms" -lt 2000 ] || fail "reconfd took ${ms:-?} ms to stop"
grep -qE '1 decisions \(1 fallbacks\)' d.err || fail "no fallback for the cancelled plan: $(cat d.err)"
grep -q "status 3" s.err || fail "the simulator saw no cancelled-plan fallback: $(cat s.err)"
echo "daemon_sigterm: all checks passed"
