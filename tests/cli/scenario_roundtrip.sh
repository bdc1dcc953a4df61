#!/usr/bin/env bash
# Scenario files round-trip: a file that overrides one key changes the run and
# shows in the dump; a long mission written with continuation lines works; the
# --dump-scenario output read back with --scenario dumps identically and runs
# byte-identically to the built-in scenario; scenarios/reference.ini (the
# reference written out) is the built-in scenario, and the dump of every
# example in scenarios/ reads back to the same dump and the same run.
#
# usage: bash scenario_roundtrip.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

run_args=(--particles 200 --seed 3)


# speeds_of DUMP: the [mission] speeds_mps values of a dump, one per line
# (continuation lines joined, the unit comment dropped).
speeds_of() {
  awk '
    function take(text, n, v, i) {
      sub(/;.*/, "", text)
      gsub(/[ \t]/, "", text)
      n = split(text, v, ",")
      for (i = 1; i <= n; i++) if (v[i] != "") print v[i]
      in_key = (text ~ /,$/)
    }
    /^\[/ { section = $0; in_key = 0; next }
    section == "[mission]" && /^speeds_mps[ \t]*=/ { sub(/^[^=]*=/, ""); take($0); next }
    in_key && /^[ \t]/ { take($0); next }
    { in_key = 0 }
  ' "$1"
}

# rows_of CSV: data rows of a CSV file.
rows_of() {
  tail -n +2 "$1" | wc -l
}

echo "check: the built-in scenario runs (${run_args[*]})"
sim_ok default "${run_args[@]}" --csv default.csv
sim_ok default_dump --dump-scenario
[ "$(rows_of default.csv)" -eq 16 ] || fail "the built-in scenario gives $(rows_of default.csv) CSV rows, expected 16"

# --- One key overridden ---
echo "check: a file overriding [mission] speeds_mps changes the run"
cat >short.ini <<'EOF'
; a different mission
[mission]
speeds_mps = 4.4, 5.0, 6.1
EOF
sim_ok short "${run_args[@]}" --scenario short.ini --csv short.csv
[ "$(rows_of short.csv)" -eq 3 ] || fail "short.ini gives $(rows_of short.csv) CSV rows, expected 3"
grep -q '^reconf-sim: 3 steps,' short.out || fail "short.ini: stdout does not announce 3 steps: $(head -1 short.out)"
! cmp -s short.out default.out || fail "short.ini: stdout is the same as the built-in scenario's"
! cmp -s short.csv default.csv || fail "short.ini: the CSV is the same as the built-in scenario's"

echo "check: the dump of the overriding file contains the override, and only it"
sim_ok short_dump --scenario short.ini --dump-scenario
got="$(speeds_of short_dump.out | tr '\n' ' ')"
awk -v got="$got" 'BEGIN { n = split(got, g, " ");
  exit !(n == 3 && g[1] + 0 == 4.4 && g[2] + 0 == 5.0 && g[3] + 0 == 6.1) }' ||
  fail "the dump's speeds_mps is '$got', expected 4.4 5 6.1"
# Everything outside [mission] must be the reference scenario's.
outside_mission() {
  awk '/^\[/ { skip = ($0 == "[mission]") } !skip' "$1"
}
diff <(outside_mission default_dump.out) <(outside_mission short_dump.out) >short_dump.diff ||
  fail "overriding speeds_mps changed other keys of the dump:"$'\n'"$(cat short_dump.diff)"

# --- A 40-step mission on continuation lines ---
echo "check: a 40-step mission written with continuation lines"
speeds=()
for i in $(seq 0 39); do
  speeds+=("$(awk -v i="$i" 'BEGIN { printf "%.2f", 4.2 + (i % 9) * 0.2 }')")
done
{
  echo "[mission]"
  echo "; 40 days, 8 values a line; each line but the last ends with a comma"
  printf 'speeds_mps = %s, %s, %s, %s, %s, %s, %s, %s,\n' "${speeds[@]:0:8}"
  printf '    %s, %s, %s, %s, %s, %s, %s, %s,\n' "${speeds[@]:8:8}"
  echo "    ; a comment line between continuation lines"
  printf '    %s, %s, %s, %s, %s, %s, %s, %s,\n' "${speeds[@]:16:8}"
  echo
  printf '\t%s, %s, %s, %s, %s, %s, %s, %s,\n' "${speeds[@]:24:8}"
  printf '    %s, %s, %s, %s, %s, %s, %s, %s\n' "${speeds[@]:32:8}"
  echo "[vessel]"
  echo "mass_kg = 145000"
} >long.ini
sim_ok long "${run_args[@]}" --scenario long.ini --csv long.csv
[ "$(rows_of long.csv)" -eq 40 ] || fail "long.ini gives $(rows_of long.csv) CSV rows, expected 40"
grep -q '^reconf-sim: 40 steps,' long.out || fail "long.ini: stdout does not announce 40 steps: $(head -1 long.out)"
sim_ok long_dump --scenario long.ini --dump-scenario
got="$(speeds_of long_dump.out | tr '\n' ' ')"
awk -v got="$got" -v want="${speeds[*]}" 'BEGIN { n = split(got, g, " "); m = split(want, w, " ");
  if (n != m) exit 1; for (i = 1; i <= n; i++) if (g[i] + 0 != w[i] + 0) exit 1 }' ||
  fail "the dump of long.ini has speeds_mps '$got', expected '${speeds[*]}'"

# --- The dump read back ---
echo "check: --dump-scenario read back with --scenario dumps identically"
cp default_dump.out template.ini
sim_ok template_dump --scenario template.ini --dump-scenario
cmp -s template.ini template_dump.out ||
  fail "the second dump differs from the first:"$'\n'"$(diff template.ini template_dump.out || true)"

echo "check: the dump read back runs byte-identically to the built-in scenario (${run_args[*]})"
sim_ok template "${run_args[@]}" --scenario template.ini --csv template.csv
cmp -s default.out template.out ||
  fail "stdout differs:"$'\n'"$(diff default.out template.out || true)"
cmp -s default.csv template.csv ||
  fail "the --csv file differs:"$'\n'"$(diff default.csv template.csv || true)"

echo "check: the dump of the 40-step mission reads back identically"
sim_ok long_dump2 --scenario long_dump.out --dump-scenario
cmp -s long_dump.out long_dump2.out ||
  fail "the 40-step dump read back differs:"$'\n'"$(diff long_dump.out long_dump2.out || true)"

echo "check: the dump is in the system format ([system] groups, group sections with kind and units)"
grep -q '^\[system\]$' default_dump.out || fail "no [system] section in the dump"
grep -q '^groups = engine, motor' default_dump.out || fail "no 'groups = engine, motor' in the dump"
grep -q '^kind = boost_leak' default_dump.out || fail "no 'kind = boost_leak' in the dump"
grep -q '^units = E1, E2' default_dump.out || fail "no 'units = E1, E2' in the dump"
! grep -q '^\[\(priors\|initial\)\]' default_dump.out || fail "the dump has an old [priors] or [initial] section"

reference="$src/scenarios/reference.ini"
if [ -f "$reference" ]; then
  echo "check: scenarios/reference.ini runs byte-identically to the built-in scenario"
  sim_ok reference "${run_args[@]}" --scenario "$reference" --csv reference.csv
  cmp -s default.out reference.out ||
    fail "stdout differs:"$'\n'"$(diff default.out reference.out || true)"
  cmp -s default.csv reference.csv ||
    fail "the --csv file differs:"$'\n'"$(diff default.csv reference.csv || true)"
  sim_ok reference_dump --scenario "$reference" --dump-scenario
  cmp -s default_dump.out reference_dump.out ||
    fail "its dump differs from the built-in one:"$'\n'"$(diff default_dump.out reference_dump.out || true)"
else
  echo "check: scenarios/reference.ini: skipped, there is no $reference"
fi

for example in "$src"/scenarios/*.ini; do
  [ -f "$example" ] || continue
  name="$(basename "$example" .ini)"
  echo "check: scenarios/$name.ini: its dump reads back to the same dump and the same run"
  sim_ok "ex_$name" --particles 50 --seed 2 --scenario "$example" --csv "ex_$name.csv"
  sim_ok "ex_${name}_dump" --scenario "$example" --dump-scenario
  sim_ok "ex_${name}_dump2" --scenario "ex_${name}_dump.out" --dump-scenario
  cmp -s "ex_${name}_dump.out" "ex_${name}_dump2.out" ||
    fail "$name: the dump read back differs:"$'\n'"$(diff "ex_${name}_dump.out" "ex_${name}_dump2.out" || true)"
  sim_ok "ex_${name}_again" --particles 50 --seed 2 --scenario "ex_${name}_dump.out" \
    --csv "ex_${name}_again.csv"
  cmp -s "ex_$name.csv" "ex_${name}_again.csv" ||
    fail "$name: the run from its dump differs:"$'\n'"$(diff "ex_$name.csv" "ex_${name}_again.csv" || true)"
done

echo "scenario_roundtrip: all checks passed"
