#!/usr/bin/env bash
# Every example system of scenarios/ through reconfd over LCM: reconfd
# --scenario FILE and reconf-sim --policy daemon --scenario FILE, over
# udpm:// inside a private network namespace (tools/netns), make exactly the
# in-process planner's decisions for the same seed (particle-filter monitor),
# every step planned by the daemon.
#
# usage: bash daemon_scenarios.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
# Under the sanitizers and qemu (RECONF_TEST_SMALL) smaller budgets, and no restarts of the local search
# on either side (reconfd --improve-kicks), which cost most of a
# small-budget decision: their paths are the unit tests' and the release
# run's; here what is checked is that the daemon decides as in-process.
# --deadline-ms 0 on both sides: the decisions are compared, and the default
# deadline binds on a slow or busy machine (docs/deployment.md, "Memory and time").
common=(--particles "$(small_or 40 20)" --iterations "$(small_or 600 100)" --deadline-ms 0 --seed 7
        $(small_or "" "--improve-kicks 0"))
for file in "$src"/scenarios/*.ini; do
  name=$(basename "$file" .ini)
  echo "check: $name in-process"
  "$sim" --policy mctsup --scenario "$file" "${common[@]}" --csv "$name.inproc.csv" \
    >"$name.inproc.out" 2>"$name.inproc.err" || fail "$name: in-process run failed: $(cat "$name.inproc.err")"
  echo "check: $name through reconfd in a private network namespace"
  daemon_loop "$name" --scenario "$file" "${common[@]}"
  steps=$(($(wc -l <"$name.inproc.csv") - 1))
  [ "$steps" -ge 1 ] || fail "$name: no steps"
  planned=$(awk -F, 'NR > 1 && $NF == "planned"' "$name.daemon.csv" | wc -l)
  [ "$planned" -eq "$steps" ] || fail "$name: $planned of $steps steps planned: $(cat "$name.daemon.csv")"
  same_decisions "$name.inproc.csv" "$name.daemon.csv"
done
echo "daemon_scenarios: all checks passed"
