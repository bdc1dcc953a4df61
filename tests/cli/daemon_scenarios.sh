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
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

common=(--particles 40 --iterations 600 --seed 7)
for file in "$src"/scenarios/*.ini; do
  name=$(basename "$file" .ini)
  echo "check: $name in-process"
  "$sim" --policy mctsup --scenario "$file" "${common[@]}" --csv "$name.inproc.csv" \
    >"$name.inproc.out" 2>"$name.inproc.err" || fail "$name: in-process run failed: $(cat "$name.inproc.err")"
  echo "check: $name through reconfd in a private network namespace"
  cat >"$name.loop.sh" <<EOS
set -euo pipefail
"$daemon" --scenario "$file" --particles 40 --iterations 600 --seed 7 \
  --max-age-ms $((1000 * time_scale)) >"$name.daemon.out" 2>"$name.daemon.err" &
pid=\$!
status=0
"$sim" --policy daemon --scenario "$file" ${common[*]} --daemon-timeout-ms $((20000 * time_scale)) \
  --csv "$name.daemon.csv" >"$name.sim.out" 2>"$name.sim.err" || status=\$?
kill -TERM \$pid
wait \$pid || status=\$?
exit \$status
EOS
  "$src/tools/netns" bash "$name.loop.sh" \
    || fail "$name: the namespaced loop failed: $(cat "$name.sim.err" "$name.daemon.err" 2>/dev/null)"
  grep -qF "(0 fallbacks)" "$name.daemon.err" || fail "$name: daemon fell back: $(cat "$name.daemon.err")"
  steps=$(($(wc -l <"$name.inproc.csv") - 1))
  [ "$steps" -ge 1 ] || fail "$name: no steps"
  planned=$(awk -F, 'NR > 1 && $NF == "planned"' "$name.daemon.csv" | wc -l)
  [ "$planned" -eq "$steps" ] || fail "$name: $planned of $steps steps planned: $(cat "$name.daemon.csv")"
  cut -d, -f1-5 "$name.inproc.csv" >"$name.inproc.cols"
  cut -d, -f1-5 "$name.daemon.csv" >"$name.daemon.cols"
  cmp -s "$name.inproc.cols" "$name.daemon.cols" \
    || fail "$name: decisions differ: $(diff "$name.inproc.cols" "$name.daemon.cols")"
done
echo "daemon_scenarios: all checks passed"
