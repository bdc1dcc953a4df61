#!/usr/bin/env bash
# Two reconf-sim --policy daemon runs, one after the other, against one
# reconfd: the second mission (the same id) starts a new session, so both
# finish with every step planned and the same decisions. Inside a private
# network namespace (tools/netns).
#
# usage: bash daemon_back_to_back.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

# --deadline-ms 0: the two runs' decisions are compared, and the default
# deadline binds on a slow or busy machine (docs/deployment.md).
cat >run.sh <<EOS
set -euo pipefail
"$daemon" --particles 40 --iterations 800 --deadline-ms 0 --seed 2 --max-age-ms $loop_age_ms >d.out 2>d.err &
pid=\$!
status=0
for k in 1 2; do
  "$sim" --policy daemon --particles 40 --seed 2 --daemon-timeout-ms $loop_silence_ms --csv run\$k.csv \
    >s\$k.out 2>s\$k.err || status=\$?
done
kill -TERM \$pid
wait \$pid || status=\$?
exit \$status
EOS
"$src/tools/netns" bash run.sh || fail "the namespaced runs failed: $(cat s*.err d.err 2>/dev/null)"
for k in 1 2; do
  echo "check: run $k: every step planned"
  grep -q "warning" "s$k.err" && fail "run $k: the simulator warned: $(cat "s$k.err")"
  [ "$(grep -c . "run$k.csv")" -eq 17 ] || fail "run $k: not 16 steps"
done
# 32 at least: a client that sees a status without its mission (a status sent
# just before the mission arrived) re-sends mission and estimate, and that
# estimate is answered too; never a fallback.
decisions=$(sed -n 's/.* \([0-9]*\) decisions (0 fallbacks).*/\1/p' d.err)
[ -n "$decisions" ] && [ "$decisions" -ge 32 ] || fail "daemon: $(cat d.err)"
echo "check: both runs decide alike"
cmp -s <(cut -d, -f1-6 run1.csv) <(cut -d, -f1-6 run2.csv) || fail "the runs differ"
echo "daemon_back_to_back: all checks passed"
