#!/usr/bin/env bash
# tools/compare (tools/run's side-by-side): the same true vehicle under two
# policies, one row per step with each run's configuration and short flag
# taken from its table, and a last-line verdict from the summaries; a run
# without a true vehicle or a missing file is refused with status 2.
#
# usage: bash compare.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
compare="$src/tools/compare"

echo "check: seed 2, standard against greedy (the standard configuration loses it)"
sim_ok std --policy standard --seed 2 --particles 50
sim_ok greedy --policy greedy --seed 2 --particles 50
bash "$compare" standard std.out greedy greedy.out >cmp.txt 2>cmp.err ||
  fail "tools/compare failed: $(cat cmp.err)"
[ "$(grep -c '^ *[0-9]* .* | .* | ' cmp.txt)" -eq 16 ] || fail "expected 16 step rows: $(cat cmp.txt)"
want_std=$(sed -n 's/^true vehicle: short on .* first on step \([0-9]*\)$/\1/p' std.out)
[ -n "$want_std" ] || fail "the standard configuration brought seed 2 home: $(tail -n 2 std.out)"
verdict=$(tail -n 1 cmp.txt)
case "$verdict" in
  "verdict: standard: lost at step $want_std "*) ;;
  *) fail "verdict does not say standard was lost at step $want_std: $verdict" ;;
esac
if grep -q "never short" greedy.out; then
  grep -q "; greedy: mission accomplished;" <<<"$verdict" || fail "greedy verdict: $verdict"
else
  grep -q "; greedy: lost at step" <<<"$verdict" || fail "greedy verdict: $verdict"
fi
std_sum=$(sed -n 's/^summary: summed risk \([0-9.]*\),.*/\1/p' std.out)
grep -q "standard $(printf '%.2f' "$std_sum")," <<<"$verdict" || fail "summed risk not $std_sum: $verdict"
# a step's row carries that step's configuration and short flag from each table
row16=$(awk '$1 == 16 && $4 == "|"' cmp.txt)
[ "$(awk '{print $7}' <<<"$row16")" = "$(awk '$1 == 16 && $2 ~ /^[0-9.]+$/ {print $(NF-1)}' std.out)" ] ||
  fail "step 16's short flag differs from the table: $row16"

echo "check: a run without a true vehicle, or a missing file, exits 2"
sim_ok none --policy standard --monitor none --particles 20
status=0
bash "$compare" standard std.out none none.out >/dev/null 2>err.txt || status=$?
[ "$status" -eq 2 ] || fail "a run without a true vehicle: status $status"
grep -q "true vehicle" err.txt || fail "no reason given: $(cat err.txt)"
status=0
bash "$compare" standard std.out greedy missing.out >/dev/null 2>err.txt || status=$?
[ "$status" -eq 2 ] || fail "a missing file: status $status"
echo "compare: all checks passed"
