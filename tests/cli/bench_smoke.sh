#!/usr/bin/env bash
# reconf-bench runs end to end with tiny settings: the table and the JSON
# carry every case and field the benchmark promises, with plausible values,
# "-" where a figure does not apply, the paper's ratio for the reference
# only (--scenario FILE for another system), and bad flags are refused with
# status 2.
#
# usage: bash bench_smoke.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
bench="$(dirname "$sim")/reconf-bench"
[ -x "$bench" ] || fail "no executable reconf-bench next to reconf-sim"

tiny=(--particles 5,20 --iterations 30 --repeats 2 --warmup 1 --mission-particles 5)

echo "check: the table names both first-step cases and the mission"
"$bench" "${tiny[@]}" >table.out 2>table.err || fail "reconf-bench failed: $(cat table.err)"
for want in "first_step         5" "first_step        20" "parallel           5" \
            "parallel          20" "2 threads: " "mission            5" "summed risk"; do
  grep -q "$want" table.out || fail "table lacks '$want': $(cat table.out)"
done

echo "check: the table names the system and its configurations, and '-' where nothing applies"
grep -q '^reconf-bench: reference scenario, system E1+E2/M1+M2 (9 configurations), 30 iterations' \
  table.out || fail "header: $(head -1 table.out)"
awk '$1 == "mission" { if ($5 != "-" || $NF != "-") exit 1; seen = 1 } END { exit !seen }' \
  table.out || fail "the mission row does not print '-' for x_paper and vs_100p: $(grep '^mission' table.out)"
awk '$1 == "first_step" { if ($5 == "-" || $5 + 0 <= 0) exit 1 }' table.out ||
  fail "a first_step row has no x_paper: $(grep '^first_step' table.out)"
awk '$1 == "first_step" && $NF != "-" { exit 1 }' table.out ||
  fail "vs_100p without a 100-particle case: $(grep '^first_step' table.out)"
grep -qE ' group steps \(engine [0-9]+, motor [0-9]+\), [0-9]+ reused, [0-9]+ group sets' table.out || fail "no group statistics: $(cat table.out)"

echo "check: --json is one array with one object per case and every field"
"$bench" "${tiny[@]}" --json >bench.json 2>json.err || fail "--json failed: $(cat json.err)"
[ "$(head -c1 bench.json)" = "[" ] || fail "JSON does not start with ["
[ "$(tail -n1 bench.json)" = "]" ] || fail "JSON does not end with ]"
objects=$(grep -c '^  {' bench.json)
[ "$objects" -eq 5 ] || fail "expected 5 case objects (2 first steps, 2 parallel, mission), got $objects"
for field in particles threads iterations repeats decision_s_median decision_s_min \
             iterations_per_s particle_steps_per_s arena_bytes peak_rss_bytes; do
  n=$(grep -c "\"$field\": " bench.json)
  [ "$n" -eq 5 ] || fail "field $field in $n of 5 objects"
done
for field in paper_s speedup_vs_paper plan_summed_risk; do
  n=$(grep -c "\"$field\": " bench.json)
  [ "$n" -eq 4 ] || fail "field $field in $n of the 4 first-step objects"
done
n=$(grep -c '"case": "parallel", "particles": [0-9]*, "threads": 2,.*"speedup_vs_1_thread": ' bench.json)
[ "$n" -eq 2 ] || fail "speedup_vs_1_thread with threads 2 in $n of the 2 parallel objects"
echo "check: --threads 1 leaves the parallel cases out"
"$bench" "${tiny[@]}" --threads 1 --json >one.json 2>one.err || fail "--threads 1 failed"
[ "$(grep -c '^  {' one.json)" -eq 3 ] || fail "--threads 1 still has parallel cases"
grep -q '"paper_s": 1303.4' bench.json || fail "paper_s is not 1303.4"

echo "check: values are positive where they must be"
awk -F'"decision_s_median": ' 'NF > 1 { split($2, a, ","); if (!(a[1] > 0)) bad = 1 }
  END { exit bad }' bench.json || fail "a decision time is not positive"
awk -F'"iterations": ' 'NF > 1 { split($2, a, ","); if (a[1] != 30) bad = 1 } END { exit bad }' \
  bench.json || fail "iterations is not 30 in every object"

echo "check: --scenario with the reference written out is the reference"
ref="$src/scenarios/reference.ini"
if [ -f "$ref" ]; then
  "$bench" "${tiny[@]}" --threads 1 --json --scenario "$ref" >ref.json 2>ref.err ||
    fail "--scenario reference.ini failed: $(cat ref.err)"
  [ "$(grep -c '"paper_s": 1303.4' ref.json)" -eq 2 ] || fail "reference.ini: no paper ratio: $(cat ref.json)"
  for field in nodes stored_sets group_steps reused_group_steps group_sets; do
    a="$(grep -o "\"$field\": [0-9]*" one.json)"
    b="$(grep -o "\"$field\": [0-9]*" ref.json)"
    [ "$a" = "$b" ] || fail "reference.ini: $field differs from the built-in: $a against $b"
  done
else
  echo "  skipped: no $ref"
fi

echo "check: --scenario with another system: its configurations, no paper ratio"
gensets="$src/scenarios/three_gensets.ini"
if [ -f "$gensets" ]; then
  "$bench" --particles 5 --iterations 30 --repeats 1 --warmup 0 --mission-particles 5 \
    --threads 1 --scenario "$gensets" >g.out 2>g.err || fail "--scenario three_gensets.ini failed: $(cat g.err)"
  grep -q "^reconf-bench: scenario $gensets, system .* (21 configurations)" g.out ||
    fail "header: $(head -1 g.out)"
  awk '$1 == "first_step" || $1 == "mission" { if ($5 != "-") exit 1; n++ } END { exit n != 2 }' g.out ||
    fail "x_paper is not '-' for another system: $(cat g.out)"
  "$bench" --particles 5 --iterations 30 --repeats 1 --warmup 0 --mission-particles 0 \
    --threads 1 --scenario "$gensets" --json >g.json 2>g.err || fail "--json: $(cat g.err)"
  grep -q '"paper_s": null, "speedup_vs_paper": null' g.json ||
    fail "paper_s is not null for another system: $(cat g.json)"
  ! grep -Eq '"(paper_s|speedup_vs_paper)": 0[,}]' g.json || fail "a 0 where null belongs: $(cat g.json)"
  grep -q '"configurations": 21' g.json || fail "no configurations field: $(cat g.json)"
else
  echo "  skipped: no $gensets"
fi

echo "check: bad flags are refused with status 2"
for args in "--particles 0" "--repeats 0" "--iterations x" "--threads 0" "--threads 17" "--bogus" \
            "--scenario no_such.ini" "--particles 1,2,3,4,5,6,7,8,9"; do
  status=0
  # shellcheck disable=SC2086
  "$bench" $args >/dev/null 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "reconf-bench $args exited $status, not 2"
  [ -s err.txt ] || fail "reconf-bench $args said nothing on stderr"
done
echo "bench_smoke: all checks passed"
