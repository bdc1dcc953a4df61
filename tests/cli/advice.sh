#!/usr/bin/env bash
# Mission advice (docs/advice.md): reconf-sim --min-success P prints an
# advice whenever mctsup's plan finishes the mission with a probability
# below P, within --max-distance-loss; --accept-advice sails the advised
# speeds from then on; --max-added-steps sails the distance later instead;
# off by default; bad values of every advice flag, of reconfd's and of its
# config keys exit 2 naming the setting. About 15 s.
#
# usage: bash advice.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
reconfd="$(dirname "$sim")/reconfd"
# --deadline-ms 0: what is checked (an advice that reaches 0.99, the distance it
# lowers) depends on the plans, which the default deadline may cut short on a
# slow or busy machine (docs/deployment.md, "Memory and time").
base=(--policy mctsup --monitor none --particles 40 --iterations 300 --deadline-ms 0)

echo "check: off by default, and sought below the threshold"
sim_ok plain "${base[@]}"
! grep -q "advice" plain.out || fail "advice printed without --min-success"
sim_ok sought "${base[@]}" --min-success 0.99
grep -q "^advice step 1: success 0\.[0-9]* -> [01]\.[0-9]* (reached)" sought.out ||
  fail "no advice reaching 0.99 at step 1: $(grep advice sought.out || true)"
grep -q "not applied" sought.out || fail "the advice was applied without --accept-advice"
# without --accept-advice the mission's speeds are the scenario's
cmp <(awk '$1 ~ /^[0-9]+$/ {print $2}' plain.out) <(awk '$1 ~ /^[0-9]+$/ {print $2}' sought.out) ||
  fail "the speeds changed without --accept-advice"

echo "check: --accept-advice sails the advised speeds, within the bound"
sim_ok accepted "${base[@]}" --min-success 0.99 --accept-advice --max-distance-loss 20000m
line=$(grep -m1 "^advice step 1:" accepted.out) || fail "no advice at step 1"
grep -q "accepted" <<<"$line" || fail "advice not accepted: $line"
advised=$(sed 's/.*speeds //' <<<"$line" | tr ',' '\n')
sailed=$(awk '$1 ~ /^[0-9]+$/ {print $2}' accepted.out)
[ "$advised" = "$sailed" ] || fail "sailed speeds are not the advised ones"
lowered=$(sed 's/.*, \([0-9]*\) m lowered.*/\1/' <<<"$line")
[ "$lowered" -gt 0 ] && [ "$lowered" -le 20000 ] || fail "lowered $lowered m, bound 20000 m"
# the distance the table's speeds lost is the one reported (3.5 h per step)
awk -v l="$lowered" 'NR==FNR {if ($1 ~ /^[0-9]+$/) a += $2; next} $1 ~ /^[0-9]+$/ {b += $2}
  END {d = (a - b) * 12600; if (d - l > 1 || l - d > 1) exit 1}' plain.out accepted.out ||
  fail "the sailed distance does not drop by $lowered m"
grep -q "^true vehicle\|^summary:" accepted.out || fail "no summary"

echo "check: a bound of 0 m lowers nothing and applies nothing"
sim_ok zero "${base[@]}" --min-success 0.99 --accept-advice --max-distance-loss 0
grep -q "^advice step 1: .* 0 m lowered on 0 steps.*not applied" zero.out ||
  fail "bound 0: $(grep -m1 advice zero.out || true)"

echo "check: --max-added-steps sails the distance in appended steps"
sim_ok delay "${base[@]}" --min-success 0.99 --accept-advice --max-added-steps 2
line=$(grep -m1 "^advice step" delay.out) || fail "no advice with a delay"
grep -q " 0 m given up, [12] steps\? added" <<<"$line" || fail "delay: $line"
rows=$(awk '$1 ~ /^[0-9]+$/' delay.out | wc -l)
[ "$rows" -gt 16 ] && [ "$rows" -le 18 ] || fail "the delayed mission has $rows steps"
awk 'NR==FNR {if ($1 ~ /^[0-9]+$/) a += $2; next} $1 ~ /^[0-9]+$/ {b += $2}
  END {if (a - b > 1e-6 || b - a > 1e-6) exit 1}' plain.out delay.out ||
  fail "the delayed mission does not sail the whole distance"

echo "check: the evaluation CSV gets the advice columns"
"$sim" "${base[@]}" --runs 2 --min-success 0.99 --accept-advice --csv eval.csv >eval.out 2>eval.err ||
  fail "evaluation: $(cat eval.err)"
grep -q "^run,seed,policy,success,first_short_step,summed_risk,decision_s_mean,advices,lowered_m,given_up_m,added_steps,advice_s$" eval.csv ||
  fail "no advice columns: $(grep ^run eval.csv)"
grep -q "min_success=0.98999999999999999 .*accept_advice=1" eval.csv || fail "settings lack the advice"
[ "$(grep -c '^[12],' eval.csv)" -eq 2 ] || fail "expected 2 runs"

echo "check: bad values exit 2 naming the setting"
bad() { # FLAG VALUE [more args]: exit 2, the flag named
  local status=0
  "$sim" "${base[@]}" "$@" >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "$* exited $status"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "$*: not one line: $(cat err.txt)"
}
for v in 1.5 -0.1 x "" nan; do bad --min-success "$v"; done
for v in 2 -0.5 5km -1m m "" 1e13m x0.1; do bad --min-success 0.9 --max-distance-loss "$v"; done
for v in 65 -1 x; do bad --min-success 0.9 --max-added-steps "$v"; done
bad --accept-advice
grep -q -- "--accept-advice needs --min-success" err.txt || fail "$(cat err.txt)"
status=0
"$sim" --policy standard --min-success 0.9 >/dev/null 2>err.txt || status=$?
[ "$status" -eq 2 ] && grep -q -- "--min-success needs" err.txt || fail "standard: $(cat err.txt)"

echo "check: reconfd's advice settings, as flags and config keys"
if [ -x "$reconfd" ]; then
  for args in "--min-success 2" "--max-distance-loss 3" "--max-distance-loss xm" \
              "--max-added-steps 65" "--advice-channel ''"; do
    status=0
    eval "\"$reconfd\" --lcm-url memq:// --run-seconds 0.1 $args" >/dev/null 2>err.txt || status=$?
    [ "$status" -eq 2 ] || fail "reconfd $args exited $status: $(cat err.txt)"
  done
  for key in "min_success = -1" "max_distance_loss = 1.5" "max_added_steps = x"; do
    printf '[reconfd]\n%s\n' "$key" >bad.ini
    status=0
    "$reconfd" --config bad.ini --lcm-url memq:// --run-seconds 0.1 >/dev/null 2>err.txt ||
      status=$?
    [ "$status" -eq 2 ] || fail "reconfd config '$key' exited $status: $(cat err.txt)"
    k=${key%% *}
    grep -q -e "$k" -e "${k//_/-}" err.txt || fail "config '$key': $(cat err.txt)"
  done
  printf '[reconfd]\nmin_success = 0.9\nmax_distance_loss = 20000m\nadvice_channel = A\n' >good.ini
  "$reconfd" --config good.ini --lcm-url memq:// --run-seconds 0.2 >/dev/null 2>err.txt ||
    fail "reconfd with the advice keys: $(cat err.txt)"
fi
echo "advice: all checks passed"
