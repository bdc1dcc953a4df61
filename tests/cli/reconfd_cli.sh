#!/usr/bin/env bash
# reconfd's command line and life cycle, without any network (LCM's memq://
# provider is in-process): --help, bad flags and bad config files exit 2 with
# a message naming the setting; it runs and stops by itself after
# --run-seconds; SIGTERM and SIGINT end it cleanly and promptly.
#
# usage: bash reconfd_cli.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
daemon="$(dirname "$sim")/reconfd"
[ -x "$daemon" ] || fail "no executable reconfd next to reconf-sim"

echo "check: --help lists every setting"
"$daemon" --help >help.txt || fail "--help failed"
for flag in --config --lcm-url --health-channel --mission-channel --decision-channel \
            --status-channel --scenario --particles --max-particles --iterations --deadline-ms \
            --memory-mib --seed --threads --objective --improve-kicks --run-seconds --mission-id \
            --max-age-ms --state-dir; do
  grep -q -- "$flag" help.txt || fail "--help does not mention $flag"
done

expect_status2() { # NEEDLE ARG...: exit 2 with one line on stderr holding NEEDLE
  local needle="$1"
  shift
  local status=0
  "$daemon" "$@" >out.txt 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "reconfd $* exited $status, not 2"
  grep -qF -- "$needle" err.txt || fail "reconfd $*: stderr lacks '$needle': $(cat err.txt)"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "reconfd $*: not one line on stderr: $(cat err.txt)"
  [ ! -s out.txt ] || fail "reconfd $*: wrote on stdout: $(cat out.txt)"
}

echo "check: bad flags and files exit 2 naming the setting"
expect_status2 "unknown option" --bogus
expect_status2 "--particles" --particles 0
expect_status2 "--max-particles" --max-particles 100001
expect_status2 "--deadline-ms" --deadline-ms nan
expect_status2 "above --max-particles" --particles 500 --max-particles 100
expect_status2 "needs a --deadline-ms above 0" --iterations 0 --deadline-ms 0
printf '[reconfd]\niterations = 0\ndeadline_ms = 0\n' >no_budget.ini
expect_status2 "needs a --deadline-ms above 0" --config no_budget.ini
expect_status2 "needs a value" --seed
expect_status2 "--threads" --threads 0
expect_status2 "--threads" --threads 17
expect_status2 "nosuch.ini" --config nosuch.ini
printf '[reconfd]\nparticles = 50\nbogus_key = 1\n' >bad_key.ini
expect_status2 "bad_key.ini: [reconfd] bogus_key" --config bad_key.ini
printf '[other]\nparticles = 50\n' >bad_section.ini
expect_status2 "unknown section" --config bad_section.ini
printf '[reconfd]\nseed = -3\n' >bad_value.ini
expect_status2 "seed = '-3'" --config bad_value.ini
printf '[vessel]\nwetted_area_m2 = -1\n' >bad_scenario.ini
expect_status2 "wetted_area_m2" --scenario bad_scenario.ini

echo "check: a bad value of each numeric (or choice) setting exits 2 with one line, as a flag and in a file"
# flag=value pairs: below or above the range, not a number, not finite, trailing text
for case in particles=0 particles=100001 particles=abc max-particles=0 max-particles=100001 \
            iterations=-1 iterations=4294967296 iterations=1e3 deadline-ms=-1 deadline-ms=nan \
            deadline-ms=1e10 memory-mib=0 memory-mib=inf memory-mib=2x seed=-3 \
            seed=18446744073709551616 seed=1.5 threads=0 threads=17 threads=two run-seconds=-1 \
            improve-kicks=-1 improve-kicks=100001 \
            run-seconds=nan run-seconds=1e10 max-age-ms=-1 max-age-ms=nan max-age-ms=1e10 \
            demand-model=bogus demand-model=1; do
  flag=${case%%=*}
  value=${case#*=}
  expect_status2 "--$flag '$value'" "--$flag" "$value"
  key=${flag//-/_}
  printf '[reconfd]\n%s = %s\n' "$key" "$value" >bad_$key.ini
  expect_status2 "bad_$key.ini: [reconfd] $key = '$value'" --config "bad_$key.ini"
done
printf '[reconfd]\nparticles = 20\nparticles = 30\n' >dup.ini
expect_status2 "particles: key given twice" --config dup.ini
printf '[reconfd]\nmax_particles = 40\n' >max40.ini
expect_status2 "--particles 50 is above --max-particles 40" --config max40.ini --particles 50
printf '[reconfd]\nparticles = 0\n' >zero.ini
expect_status2 "zero.ini: [reconfd] particles = '0'" --config zero.ini --particles 10

echo "check: the scenario can come from the config file"
printf '[reconfd]\nscenario = bad_scenario.ini\n' >scenario_bad.ini
expect_status2 "wetted_area_m2" --config scenario_bad.ini
printf '[reconfd]\nscenario = %s\nlcm_url = memq://\niterations = 50\n' \
  "$src/scenarios/three_gensets.ini" >scenario_good.ini
"$daemon" --config scenario_good.ini --run-seconds 0.3 >scn.out 2>scn.err \
  || fail "reconfd with a scenario in the file failed: $(cat scn.err)"
grep -q "21 configurations" scn.err || fail "the file's scenario not used: $(cat scn.err)"
"$daemon" --config scenario_good.ini --scenario "$src/scenarios/reference.ini" --run-seconds 0.3 \
  >scn.out 2>scn.err || fail "reconfd --scenario over the file failed: $(cat scn.err)"
grep -q " 9 configurations" scn.err || fail "--scenario does not win over the file: $(cat scn.err)"

echo "check: the default deadline is 5000 ms, --deadline-ms 0 switches it off"
# (docs/deployment.md, "Memory and time"; the freshness bound, --max-age-ms, is 1000)
grep -qE -- "^  --deadline-ms MS +planner wall-clock budget, 0 = none +\[5000\]$" help.txt ||
  fail "--help does not show the default deadline 5000: $(grep -- --deadline-ms help.txt)"
grep -A1 -- "^  --max-age-ms MS" help.txt | grep -qF "no limit   [1000]" ||
  fail "--help does not show the freshness bound 1000: $(grep -A1 -- --max-age-ms help.txt)"
"$daemon" --lcm-url memq:// --iterations 50 --run-seconds 0.2 >dl.out 2>dl.err ||
  fail "reconfd without --deadline-ms failed: $(cat dl.err)"
grep -q " 50 iterations, deadline 5000 ms; " dl.err || fail "not the default deadline: $(cat dl.err)"
"$daemon" --lcm-url memq:// --iterations 50 --deadline-ms 0 --run-seconds 0.2 >dl.out 2>dl.err ||
  fail "reconfd --deadline-ms 0 failed: $(cat dl.err)"
grep -q " 50 iterations, no deadline; " dl.err || fail "--deadline-ms 0 kept a deadline: $(cat dl.err)"
# the default deadline alone is a budget: --iterations 0 needs no flag more
"$daemon" --lcm-url memq:// --iterations 0 --run-seconds 0.2 >dl.out 2>dl.err ||
  fail "reconfd --iterations 0 with the default deadline failed: $(cat dl.err)"
grep -q " 0 iterations, deadline 5000 ms; " dl.err || fail "--iterations 0: $(cat dl.err)"
printf '[reconfd]\nlcm_url = memq://\niterations = 50\ndeadline_ms = 0\n' >no_deadline.ini
"$daemon" --config no_deadline.ini --run-seconds 0.2 >dl.out 2>dl.err ||
  fail "deadline_ms = 0 in a file failed: $(cat dl.err)"
grep -q " 50 iterations, no deadline; " dl.err || fail "deadline_ms = 0 from a file: $(cat dl.err)"

echo "check: a config file is read and flags win over it"
printf '[reconfd]\nparticles = 20\nmax_particles = 40\niterations = 50\nlcm_url = memq://\n' \
  >good.ini
"$daemon" --config good.ini --iterations 60 --run-seconds 0.5 >run.out 2>run.err \
  || fail "reconfd with good.ini failed: $(cat run.err)"
grep -q "20 particles, 60 iterations" run.err || fail "settings not applied: $(cat run.err)"
grep -q "listening on memq://" run.err || fail "lcm_url from the file not used: $(cat run.err)"
grep -q "stopping:" run.err || fail "no clean stop after --run-seconds: $(cat run.err)"

echo "check: the shipped example config is valid"
"$daemon" --config "$src/tools/deploy/reconfd.ini" --lcm-url memq:// --run-seconds 0.3 \
  >example.out 2>example.err || fail "tools/deploy/reconfd.ini rejected: $(cat example.err)"

echo "check: a --state-dir that is not a writable directory fails at start"
status=0
"$daemon" --lcm-url memq:// --state-dir ./nosuchdir --run-seconds 0.2 >sd.out 2>sd.err || status=$?
[ "$status" -eq 1 ] || fail "--state-dir ./nosuchdir exited $status"
grep -qF -- "--state-dir ./nosuchdir" sd.err || fail "no reason: $(cat sd.err)"
mkdir statedir
printf '[reconfd]\nstate_dir = statedir\nlcm_url = memq://\niterations = 50\n' >state.ini
"$daemon" --config state.ini --run-seconds 0.3 >sd.out 2>sd.err || fail "state_dir in a file: $(cat sd.err)"
grep -q "no state yet in statedir" sd.err || fail "state_dir not used: $(cat sd.err)"
printf 'garbage\n' >statedir/reconfd.state
"$daemon" --config state.ini --run-seconds 0.3 >sd.out 2>sd.err || fail "a bad state file stopped it: $(cat sd.err)"
grep -q "reconfd.state ignored: not a reconfd state file" sd.err || fail "bad state not said: $(cat sd.err)"

for sig in TERM INT; do
  echo "check: SIG$sig ends it cleanly and promptly"
  "$daemon" --lcm-url memq:// --iterations 50 >sig.out 2>sig.err &
  pid=$!
  # once it listens (its handlers installed); then at most a minute, a
  # safety net: it takes milliseconds, printed below
  for _ in $(seq 3000); do grep -q "listening on" sig.err && break; sleep 0.1; done
  t0=$(date +%s%N)
  kill -s "$sig" "$pid"
  status=0
  for _ in $(seq 600); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && { kill -9 "$pid"; fail "still running a minute after SIG$sig"; }
  echo "  stopped $(( ($(date +%s%N) - t0) / 1000000 )) ms after SIG$sig"
  wait "$pid" || status=$?
  [ "$status" -eq 0 ] || fail "exit status $status after SIG$sig"
  grep -q "stopping:" sig.err || fail "no stop message after SIG$sig: $(cat sig.err)"
done
echo "reconfd_cli: all checks passed"
