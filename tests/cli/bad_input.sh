#!/usr/bin/env bash
# Bad input to reconf-sim (flags, scenario files, values) is refused with exit
# status 2 and exactly one line on stderr that names the flag or the file, the
# line and the key where there is one; nothing is printed on stdout and
# nothing crashes.
#
# usage: bash bad_input.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

# expect_bad WHAT NEEDLE... -- ARG...
# Runs reconf-sim with ARG... and checks status 2, one stderr line containing
# every NEEDLE (fixed strings), and an empty stdout.
expect_bad() {
  local what="$1"
  shift
  local needles=()
  while [ "$1" != "--" ]; do
    needles+=("$1")
    shift
  done
  shift
  echo "check: $what: reconf-sim $*"
  local status=0
  "$sim" "$@" >out.txt 2>err.txt || status=$?
  if [ "$status" -ge 128 ]; then
    fail "$what: reconf-sim crashed (status $status, signal $((status - 128)))"
  fi
  [ "$status" -eq 2 ] || fail "$what: exit status $status, expected 2; stderr: $(cat err.txt)"
  local lines
  lines="$(wc -l <err.txt)"
  if [ "$lines" -ne 1 ] || [ "$(wc -c <err.txt)" -le 1 ]; then
    fail "$what: expected exactly one line on stderr, got $lines:"$'\n'"$(cat err.txt)"
  fi
  grep -q '^reconf-sim: ' err.txt || fail "$what: message does not start with 'reconf-sim: ': $(cat err.txt)"
  local n
  for n in "${needles[@]}"; do
    grep -qF -- "$n" err.txt || fail "$what: message lacks '$n': $(cat err.txt)"
  done
  [ ! -s out.txt ] || fail "$what: unexpected output on stdout: $(head -c 300 out.txt)"
  echo "  ok: $(cat err.txt)"
}

# --- Flags ---
expect_bad "unknown flag" "'--bogus'" "unknown option" -- --bogus
expect_bad "unknown short flag" "'-x'" "unknown option" -- -x
expect_bad "flag missing its value" "'--particles'" "needs a value" -- --particles
expect_bad "flag missing its value" "'--scenario'" "needs a value" -- --dump-scenario --scenario
expect_bad "value given to a flag that takes none" "'--dump-scenario'" "takes no value" \
  -- --dump-scenario=yes
expect_bad "unexpected positional argument" "'extra.ini'" "unexpected argument" -- extra.ini

max="$("$sim" --help | sed -n 's/.*--particles N.* 1\.\.\([0-9][0-9]*\).*/\1/p')"
[ -n "$max" ] || fail "cannot read the particle maximum from --help"
echo "check: --help gives the compiled particle maximum: $max"
[ "$max" -eq 100000 ] || fail "--help says at most $max particles, expected 100000"
expect_bad "--particles above the maximum" "--particles" "'$((max + 1))'" "1..$max" \
  -- --particles "$((max + 1))"
expect_bad "--particles 0" "--particles" "'0'" -- --particles 0
expect_bad "--threads 0" "--threads" "'0'" -- --threads 0
expect_bad "negative --exact-margin" "--exact-margin" "'-0.1'" -- --exact-margin -0.1
expect_bad "NaN --exact-margin" "--exact-margin" "'nan'" -- --exact-margin nan
expect_bad "negative --improve-kick-share" "--improve-kick-share" "'-0.5'" \
  -- --improve-kick-share -0.5
expect_bad "--improve-kick-share above 1000" "--improve-kick-share" "'1001'" "out of range" \
  -- --improve-kick-share 1001
expect_bad "--threads above the maximum" "--threads" "'17'" "out of range" -- --threads 17
expect_bad "--particles not a number" "--particles" "'many'" -- --particles many
expect_bad "--seed negative" "--seed" "'-1'" -- --seed -1
expect_bad "--policy unknown" "--policy" "'nosuch'" "unknown policy" -- --policy nosuch
expect_bad "--monitor unknown" "--monitor" "'nosuch'" "unknown monitor" -- --monitor nosuch
expect_bad "--rollout unknown" "--rollout" "'nosuch'" "known: uniform, feasible, standard, balanced" \
  -- --rollout nosuch
expect_bad "--objective unknown" "--objective" "'best'" "summed-risk, mission-success, time-to-shortfall, success-then-time, success-then-steps" \
  -- --objective best
expect_bad "--rk4-substeps 0" "--rk4-substeps" "'0'" "1..1000" -- --rk4-substeps 0
expect_bad "--leak-integrator unknown" "--leak-integrator" "'rk45'" "known: default, cvode, dp54" \
  -- --leak-integrator rk45
expect_bad "a value given with '='" "--particles" "'0'" "1..100000" -- --particles=0
expect_bad "--shard malformed" "--shard" "'3'" "K/M" -- --shard 3
expect_bad "--daemon-timeout-ms 0" "--daemon-timeout-ms" "'0'" -- --daemon-timeout-ms 0
expect_bad "--pace-ms above a minute" "--pace-ms" "'60001'" "0..60000" -- --pace-ms 60001
expect_bad "--csv into a missing directory" "--csv" "no_such_dir/out.csv" \
  -- --particles 5 --csv no_such_dir/out.csv
[ ! -e no_such_dir ] || fail "--csv into a missing directory: the directory was created"

expect_bad "an empty entry in --mission-update" "--mission-update" "'3:1,,2'" "empty entry" \
  -- --mission-update 3:1,,2
expect_bad "a trailing comma in --mission-update" "--mission-update" "empty entry" \
  -- --mission-update 15:1,2,
expect_bad "an absurd speed in --mission-update" "--mission-update '15:1e6,2'" "speed 1e+06" "out of range" \
  -- --mission-update 15:1e6,2
expect_bad "an empty entry in --policy" "--policy" "empty entry" -- --policy standard,,greedy

# --- Scenario files that cannot be read ---
expect_bad "missing scenario file" "missing.ini" "cannot read" -- --scenario missing.ini
mkdir a_directory.ini
expect_bad "scenario is a directory" "a_directory.ini" "cannot read" -- --scenario a_directory.ini
printf '[vessel]\nmass_kg = 1\0\n' >nul_byte.ini
expect_bad "scenario file with a NUL byte" "nul_byte.ini" "NUL" -- --scenario nul_byte.ini
printf '[vessel]\nmass_kg = 1\n' >mode_000.ini
chmod 000 mode_000.ini
if [ -r mode_000.ini ]; then
  echo "check: unreadable (mode 000) scenario file: skipped, mode 000 is readable (root)"
else
  expect_bad "unreadable (mode 000) scenario file" "mode_000.ini" "cannot read" \
    -- --scenario mode_000.ini
fi
chmod 600 mode_000.ini

# Not regular files: refused at once, never read (a FIFO without a writer
# would block a plain open).
mkfifo a_fifo.ini
start=$SECONDS
expect_bad "scenario is a FIFO" "a_fifo.ini" "not a regular file" -- --scenario a_fifo.ini
# a safety net: refused at once, a read would block until the test's time-out
[ $((SECONDS - start)) -lt 60 ] || fail "a FIFO as --scenario took $((SECONDS - start)) s"
expect_bad "scenario is a character device" "/dev/null" "not a regular file" \
  -- --scenario /dev/null
head -c $((1024 * 1024 + 1)) /dev/zero | tr '\0' ';' >too_large.ini
expect_bad "scenario over 1 MiB" "too_large.ini" "too large" -- --scenario too_large.ini

# --- Scenario files with bad content ---
# scenario NAME TEXT: write NAME.ini (TEXT through printf %b).
scenario() {
  printf '%b' "$2" >"$1.ini"
}

scenario unknown_section '; a comment\n[vessel]\nmass_kg = 145000\n[nosuch]\nx = 1\n'
expect_bad "unknown section" "unknown_section.ini:5" "[nosuch] x" "unknown section" \
  -- --scenario unknown_section.ini

scenario unknown_key '[vessel]\nmass_kg = 145000\nno_such_key = 1\n'
expect_bad "unknown key" "unknown_key.ini:3" "[vessel] no_such_key" "unknown key" \
  -- --scenario unknown_key.ini

scenario malformed '[vessel]\n\nmass_kg = 14x5\n'
expect_bad "malformed number" "malformed.ini:3" "[vessel] mass_kg" "not a number" \
  -- --scenario malformed.ini

scenario not_a_number '[engine]\nrated_power_kw = nan\n'
expect_bad "NaN" "not_a_number.ini:2" "[engine] rated_power_kw" "NaN" \
  -- --scenario not_a_number.ini

scenario infinite '[engine]\nrated_power_kw = inf\n'
expect_bad "inf" "infinite.ini:2" "[engine] rated_power_kw" "infinity" \
  -- --scenario infinite.ini

scenario negative '[vessel]\nwetted_area_m2 = -1\n'
expect_bad "negative physical quantity" "negative.ini:2" "[vessel] wetted_area_m2" ">= 0" \
  -- --scenario negative.ini

scenario too_many '[engine]\nc_p_mean = 1e-12, 2e-12\n'
expect_bad "a list for a single value in a group section" "too_many.ini:2" "[engine] c_p_mean" \
  -- --scenario too_many.ini

# --- Sections of the old format, and inconsistent system descriptions ---
scenario old_initial '[initial]\nleak_area_m2 = 0, 0\n'
expect_bad "old [initial] section" "old_initial.ini" "[initial]" -- --scenario old_initial.ini

scenario old_priors '[priors]\nc_p_mean = 1.4e-12\n'
expect_bad "old [priors] section" "old_priors.ini" "[priors]" -- --scenario old_priors.ini

scenario unknown_unit '[engine]\nrated_power_kw = 108\n[engine.E3]\nrated_power_kw = 60\n'
expect_bad "a unit section for a unit that does not exist" "unknown_unit.ini:" "[engine.E3]" "E3" \
  -- --scenario unknown_unit.ini

scenario unknown_cfg_unit '[configurations]\nforbidden = E3/M1\n'
expect_bad "a configuration naming an unknown unit" "unknown_cfg_unit.ini:2" \
  "[configurations] forbidden" "E3" -- --scenario unknown_cfg_unit.ini

scenario too_many_units '[engine]\nunits = A1, A2, A3, A4, A5, A6, A7, A8, A9\n'
expect_bad "a group with more than 8 units" "too_many_units.ini:2" "[engine] units" \
  -- --scenario too_many_units.ini

scenario no_kind '[system]\ngroups = gen, motor\n[gen]\nunits = G1, G2\n[motor]\nkind = eccentricity\nunits = M1\n'
expect_bad "a group section without kind after [system] groups" "no_kind.ini" "gen" \
  -- --scenario no_kind.ini

scenario no_allowed '[configurations]\nallowed = E1/M2\n[maintenance]\nM2 = 3\n'
expect_bad "no allowed configuration left on a step" "no_allowed.ini" \
  -- --scenario no_allowed.ini

scenario window_past '[maintenance]\nM2 = 16-17\n'
expect_bad "a maintenance window past the mission" "window_past.ini:2" "[maintenance] M2" \
  -- --scenario window_past.ini

scenario window_zero '[maintenance]\nM2 = 0\n'
expect_bad "a maintenance window at step 0" "window_zero.ini:2" "[maintenance] M2" \
  -- --scenario window_zero.ini

scenario both_lists '[configurations]\nallowed = E1/M1\nforbidden = E2/M1\n'
expect_bad "allowed and forbidden both given" "both_lists.ini" "[configurations]" \
  -- --scenario both_lists.ini

scenario vibration_length '[engine]\nvibration_factor = 0, 0.5, 1\n'
expect_bad "vibration_factor longer than vibration_speed_rpm" "vibration_length.ini" \
  "[engine] vibration_factor" "vibration_speed_rpm" "same length" \
  -- --scenario vibration_length.ini

scenario vibration_both '[engine]\nvibration_speed_rpm = 0, 1000, 2000\nvibration_factor = 0, 1\n'
expect_bad "vibration lists of different lengths" "vibration_both.ini" "vibration_speed_rpm" \
  "vibration_factor" "same length" -- --scenario vibration_both.ini

scenario twice '[vessel]\nmass_kg = 145000\nkt_slope = 0.364\nmass_kg = 145000\n'
expect_bad "key given twice" "twice.ini:4" "[vessel] mass_kg" "twice" -- --scenario twice.ini

scenario twice_sections '[vessel]\nmass_kg = 1\n[motor]\ngrowth_base = 0.6\n[vessel]\nmass_kg = 2\n'
expect_bad "key given twice in a repeated section" "twice_sections.ini:6" "[vessel] mass_kg" \
  "twice" -- --scenario twice_sections.ini

scenario scalar_list '[vessel]\nmass_kg = 1, 2\n'
expect_bad "a list for a single value" "scalar_list.ini:2" "[vessel] mass_kg" "more than 1" \
  -- --scenario scalar_list.ini

long_line="speeds_mps = 4.4$(printf ', 4.4%.0s' $(seq 1 40))"
scenario long_line "[mission]\n$long_line\n"
expect_bad "line over the length limit" "long_line.ini:2" "longer than" \
  -- --scenario long_line.ini

scenario syntax '[vessel]\nmass_kg = 1\nthis line has no equals sign\n'
expect_bad "syntax error" "syntax.ini:3" "syntax error" -- --scenario syntax.ini

# In-range values the models cannot take: refused at load with the key named
# (docs/scenario.md, Limits), never an "ODE solver failure" while running.
scenario huge_boost '[engine]\nboost_pressure_pa = 1e300\n'
expect_bad "a boost pressure the leak ODE cannot take" "huge_boost.ini:2" \
  "[engine] boost_pressure_pa" "limits" -- --scenario huge_boost.ini
scenario huge_hours '[engine]\noperating_hours = 1e300\n'
expect_bad "a step of 1e300 operating hours" "huge_hours.ini:2" "[engine] operating_hours" \
  -- --scenario huge_hours.ini
scenario tiny_hours '[engine]\noperating_hours = 1e-300\n'
expect_bad "a step of 1e-300 operating hours" "tiny_hours.ini:2" "[engine] operating_hours" \
  -- --scenario tiny_hours.ini
scenario huge_cp '[engine.E2]\nc_p_mean = 1e30\n'
expect_bad "a prior far beyond the model" "huge_cp.ini:2" "[engine.E2] c_p_mean" \
  -- --scenario huge_cp.ini
scenario huge_growth '[motor]\ngrowth_base = 1e30\n'
expect_bad "an eccentricity growth that overflows" "huge_growth.ini:2" "[motor] growth_base" \
  -- --scenario huge_growth.ini
scenario huge_air '[vessel]\nair_resistance_coeff = 1e300\n'
expect_bad "a resistance the vessel model cannot take" "huge_air.ini:2" \
  "[vessel] air_resistance_coeff" -- --scenario huge_air.ini
scenario negative_power '[vessel]\nkt_slope = 1e-7\n'
expect_bad "a vessel whose propeller power comes out negative" "negative_power.ini:2" \
  "[vessel] kt_slope" "vessel model" -- --scenario negative_power.ini
scenario fast '[mission]\nspeeds_mps = 4, 1e6\n'
expect_bad "a mission speed of 1e6 m/s" "fast.ini:2" "[mission] speeds_mps" \
  -- --scenario fast.ini

echo "bad_input: all checks passed"
