#!/usr/bin/env bash
# Mission advice over LCM (docs/advice.md), in a private network namespace
# (tools/netns): reconfd with min_success publishes advice on RECONF_ADVICE,
# reconf-sim --policy daemon --accept-advice prints it, sends the advised
# speeds back as a mission update and sails them; the advice and the
# decisions are those of the in-process planner with the same seed
# (--policy mctsup --min-success). About 20 s.
#
# usage: bash daemon_advice.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

seed=3
# --deadline-ms 0 on both sides: advice and decisions are compared, and the
# default deadline binds on a slow or busy machine (docs/deployment.md).
common=(--monitor none --particles 40 --iterations 300 --deadline-ms 0 --seed "$seed")

echo "check: in-process planner with advice"
sim_ok inproc --policy mctsup "${common[@]}" --min-success 0.99 --accept-advice --csv inproc.csv
grep -q "^advice step .*accepted" inproc.out || fail "no accepted advice in process"

echo "check: reconfd's advice over udpm:// in a private network namespace"
cat >loop.sh <<EOS
set -euo pipefail
"$daemon" --particles 40 --iterations 300 --deadline-ms 0 --seed $seed --min-success 0.99 \
  --max-age-ms $loop_age_ms >daemon.out 2>daemon.err &
pid=\$!
status=0
"$sim" --policy daemon ${common[*]} --accept-advice --daemon-timeout-ms $loop_silence_ms \
  --csv daemon.csv >sim.out 2>sim.err || status=\$?
kill -TERM \$pid
wait \$pid || status=\$?
exit \$status
EOS
"$src/tools/netns" bash loop.sh || fail "the namespaced loop failed: $(cat sim.err daemon.err 2>/dev/null)"
[ ! -s sim.err ] || fail "reconf-sim warned: $(cat sim.err)"

echo "check: the same advice, accepted, and the same decisions and speeds"
strip() { grep "^advice step" "$1" | sed 's/, [0-9.]* s;/;/'; }
[ -n "$(strip sim.out)" ] || fail "no advice from reconfd: $(cat sim.out)"
cmp -s <(strip inproc.out) <(strip sim.out) ||
  fail "advice differs: $(diff <(strip inproc.out) <(strip sim.out))"
cut -d, -f1-4 inproc.csv >inproc.cols
cut -d, -f1-4 daemon.csv >daemon.cols
[ "$(wc -l <daemon.cols)" -eq 17 ] || fail "expected 16 steps: $(cat daemon.cols)"
cmp -s inproc.cols daemon.cols || fail "decisions or speeds differ: $(diff inproc.cols daemon.cols)"
echo "daemon_advice: all checks passed"
