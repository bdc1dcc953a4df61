#!/usr/bin/env bash
# reconfd killed with SIGKILL at a random point of a daemon mission and
# restarted on its --state-dir: reconf-sim --policy daemon notices the
# restart (the status's instance), sends the estimate again (and the
# mission, if the daemon lacked it), and every trial finishes all 16 steps
# with no fallback and the decisions of an undisturbed run. Inside a private
# network namespace (tools/netns).
#
# With SCENARIO (cli.daemon_restart_constrained: scenarios/reference_constrained.ini)
# both run that system, whose reconfiguration constraints make a decision depend
# on the history of decisions before it, which the state file keeps. With
# scenarios/reference_uncertain.ini (cli.daemon_restart_uncertain) the mission's
# speeds are uncertain: the state file keeps their standard deviations (a
# speed_sds line), without which the restarted daemon would plan the mission as
# known and decide otherwise.
#
# usage: bash daemon_restart.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR [TRIALS [SCENARIO]]
set -euo pipefail

trials="${3:-3}"
scenario=(${4:+--scenario "$4"})
set -- "$1" "$2"
source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

seed=5
# (under the sanitizers and qemu, RECONF_TEST_SMALL, a smaller budget and no restarts of the local search:
# tests/cli/daemon_scenarios.sh says why; --deadline-ms 0: the decisions after
# the restart are compared with the undisturbed run's, and the default deadline
# binds on a slow or busy machine)
dflags=(--particles 40 --iterations "$(small_or 3000 300)" --deadline-ms 0 $(small_or "" "--improve-kicks 0")
        --seed "$seed" --max-age-ms $loop_age_ms
        "${scenario[@]}")
sflags=(--policy daemon --particles 40 --seed "$seed" --daemon-timeout-ms $loop_silence_ms
        "${scenario[@]}")

cat >run.sh <<EOS
set -euo pipefail
trials=$trials
# undisturbed
mkdir -p state0
"$daemon" ${dflags[*]} --state-dir state0 >d0.out 2>d0.err &
pid=\$!
"$sim" ${sflags[*]} --csv undisturbed.csv >s0.out 2>s0.err
kill -TERM \$pid; wait \$pid
for k in \$(seq 1 \$trials); do
  mkdir -p state\$k
  "$daemon" ${dflags[*]} --state-dir state\$k >d\$k.a.err 2>&1 &
  pid=\$!
  "$sim" ${sflags[*]} --csv trial\$k.csv >s\$k.out 2>s\$k.err &
  spid=\$!
  # a random step of the mission: the daemon's state file says which it decided
  at=\$(( RANDOM % 12 ))
  for _ in \$(seq 1 30000); do # a safety net of 5 minutes
    decided=\$(sed -n 's/^decided_step //p' state\$k/reconfd.state 2>/dev/null || true)
    [ -n "\$decided" ] && [ "\$decided" -ge "\$at" ] && break
    sleep 0.01
  done
  sleep "0.00\$(( RANDOM % 10 ))" # somewhere in the next plan, or between plans
  kill -KILL \$pid; wait \$pid 2>/dev/null || true
  echo "trial \$k: SIGKILL after step \$(( \${decided:--1} + 1 )) of 16 was decided" >>kills.txt
  sleep 0.2
  "$daemon" ${dflags[*]} --state-dir state\$k >d\$k.b.out 2>d\$k.b.err &
  pid=\$!
  # listening (its SIGTERM handler installed) even if the simulator is done
  for _ in \$(seq 3000); do grep -q "listening on" d\$k.b.err && break; sleep 0.1; done
  status=0
  wait \$spid || status=\$?
  kill -TERM \$pid; wait \$pid || status=\$?
  [ \$status -eq 0 ] || exit \$status
done
EOS
"$src/tools/netns" bash run.sh || fail "the namespaced trials failed: $(cat s*.err d*.err 2>/dev/null)"
cat kills.txt
cut -d, -f1-6 undisturbed.csv >u.cols
[ "$(wc -l <u.cols)" -eq 17 ] || fail "the undisturbed run has not 16 steps"
for k in $(seq 1 "$trials"); do
  echo "check: trial $k: all steps, no fallback, the undisturbed decisions"
  grep -q "warning" "s$k.err" && fail "trial $k: the simulator warned: $(cat "s$k.err")"
  grep -q "restored mission\|no state yet" "d$k.b.err" || fail "trial $k: no restore: $(cat "d$k.b.err")"
  grep -qF "(0 fallbacks)" "d$k.b.err" || fail "trial $k: fallbacks after the restart: $(cat "d$k.b.err")"
  cut -d, -f1-6 "trial$k.csv" >t.cols
  cmp -s u.cols t.cols || fail "trial $k: decisions differ: $(diff u.cols t.cols)"
done
echo "daemon_restart: all $trials trials passed"
