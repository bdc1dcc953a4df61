#!/usr/bin/env bash
# reconf-sim --particle-set random|sobol (docs/propagation.md): sobol is the
# default and changes nothing; random draws another prior estimate,
# reproducibly; the header and an evaluation's settings line name the kind;
# bad names exit 2. reconf-propagation (the tool behind the error table)
# prints one error row per plan, size and kind, and refuses bad input.
#
# usage: bash particle_set.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
prop="$(dirname "$sim")/reconf-propagation"
[ -x "$prop" ] || fail "no executable reconf-propagation next to reconf-sim"

echo "check: sobol is the default, random is another, reproducible estimate"
common=(--policy standard --monitor none --particles 64)
for seed in 1 2 3; do
  sim_ok default "${common[@]}" --seed "$seed"
  sim_ok sobol "${common[@]}" --seed "$seed" --particle-set sobol
  sim_ok random "${common[@]}" --seed "$seed" --particle-set random
  sim_ok random2 "${common[@]}" --seed "$seed" --particle-set random
  cmp -s default.out sobol.out || fail "seed $seed: --particle-set sobol changed the run"
  cmp -s random.out random2.out || fail "seed $seed: two random runs differ"
  for kind in sobol random; do
    grep -q "^reconf-sim: 16 steps, 64 particles ($kind), seed $seed" $kind.out ||
      fail "seed $seed: the header does not name the $kind set: $(head -1 $kind.out)"
  done
  # The step rows (risk and quartiles) differ: another set of particles.
  ! cmp -s <(tail -n +2 default.out) <(tail -n +2 random.out) ||
    fail "seed $seed: random gave the sobol run"
done

echo "check: the evaluation's settings line names the kind"
# (an evaluation reports its progress on stderr)
"$sim" --runs 2 --monitor none --particles 20 --csv s.csv >/dev/null 2>&1 ||
  fail "the default (sobol) evaluation failed"
"$sim" --runs 2 --monitor none --particles 20 --particle-set random --csv r.csv >/dev/null 2>&1 ||
  fail "the random evaluation failed"
head -1 s.csv | grep -q " particle_set=sobol$" || fail "sobol settings: $(head -1 s.csv)"
head -1 r.csv | grep -q " particle_set=random$" || fail "random settings: $(head -1 r.csv)"

echo "check: bad names exit 2 with one line naming the option"
for bad in halton SOBOL "" 1; do
  status=0
  "$sim" --particle-set "$bad" >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "--particle-set '$bad' exited $status"
  [ "$(wc -l <err.txt)" -eq 1 ] && grep -q -- "--particle-set" err.txt ||
    fail "--particle-set '$bad': $(cat err.txt)"
done
"$sim" --help >help.txt || fail "--help failed"
grep -q -- "--particle-set NAME" help.txt || fail "--help does not list --particle-set"

echo "check: reconf-propagation prints an error row per plan, size and kind"
"$prop" --seeds 3 --reference 400 >prop.out 2>prop.err || fail "reconf-propagation: $(cat prop.err)"
[ "$(grep -c '^error reference standard ' prop.out)" -eq 10 ] || fail "rows: $(cat prop.out)"
awk '$1 == "error" && !($8 >= 0 && $8 < 16 && $9 >= 0 && $9 <= 1) {exit 1}' prop.out ||
  fail "an RMSE out of range: $(cat prop.out)"
for bad in "--seeds 1" "--reference 10" "--plan nonsense" "--seeds x"; do
  status=0
  # shellcheck disable=SC2086
  "$prop" $bad >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "reconf-propagation $bad exited $status: $(cat err.txt)"
done
echo "ok"
