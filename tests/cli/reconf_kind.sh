#!/usr/bin/env bash
# reconf-kind (docs/kinds.md, "Tracing one unit"): bad flags, keys and
# loads exit 2 with one line naming what is wrong; a good run prints the
# header and one row per step, the vectorised step over several particles
# equals the point step here (eccentricity's two are one formula), a loads
# file gives what --loads gives, and a failed unit carries nothing.
#
# usage: bash reconf_kind.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
kind="$(dirname "$sim")/reconf-kind"
[ -x "$kind" ] || fail "no reconf-kind next to reconf-sim"

# refused ARGS... -- PATTERN: exit 2, nothing on stdout, PATTERN on stderr.
refused() {
  local args=() pattern status=0
  while [ "$1" != "--" ]; do args+=("$1"); shift; done
  pattern="$2"
  "$kind" "${args[@]}" >out.txt 2>err.txt || status=$?
  [ "$status" -eq 2 ] || fail "reconf-kind ${args[*]} exited with $status, not 2"
  [ ! -s out.txt ] || fail "reconf-kind ${args[*]} wrote on stdout"
  grep -q -- "$pattern" err.txt || fail "reconf-kind ${args[*]}: no '$pattern' in: $(cat err.txt)"
  [ "$(wc -l <err.txt)" -eq 1 ] || fail "reconf-kind ${args[*]}: more than one line on stderr"
  echo "check: refused ${args[*]}: $(cat err.txt)"
}

refused --loads 1 -- "--kind NAME is required"
refused --kind nosuch --loads 1 -- "--kind 'nosuch': no kind of that name"
refused --kind eccentricity -- "exactly one of --loads and --loads-file"
refused --kind eccentricity --loads 1 --loads-file x -- "exactly one of --loads and --loads-file"
refused --kind eccentricity --loads 1,,2 -- "empty entry"
refused --kind eccentricity --loads 1, -- "empty entry"
refused --kind eccentricity --loads -1 -- "load 1"
refused --kind eccentricity --loads 1,inf -- "load 2"
refused --kind eccentricity --loads-file /nonexistent/loads -- "--loads-file '/nonexistent/loads'"
refused --kind eccentricity --loads 1 --set nosuch=1 -- "\[eccentricity\] nosuch: unknown key"
refused --kind eccentricity --loads 1 --set alpha_mean=-1 -- "alpha_mean: value -1 must be >= 0"
refused --kind eccentricity --loads 1 --set alpha_mean=1e9 -- "alpha_mean: value 1e+09 outside"
refused --kind eccentricity --loads 1 --set alpha_mean -- "--set 'alpha_mean': expected NAME=VALUE"
refused --kind eccentricity --loads 1 --set alpha_mean=1,2 -- "alpha_mean: more than 1 value"
refused --kind eccentricity --loads 1 --param beta=1 -- "--param 'beta=1': no parameter"
refused --kind eccentricity --loads 1 --param alpha=-2 -- "--param 'alpha=-2'"
refused --kind eccentricity --loads 1 --fraction 2 -- "--fraction '2'"
refused --kind eccentricity --loads 1 --particles 0 -- "--particles '0'"
refused --kind eccentricity --loads 1 --bogus -- "bogus"

# A good run with keys set, a parameter given, a fraction and 7 particles.
"$kind" --kind eccentricity --set eccentricity=0.01 --set failure_eccentricity=0.05 \
  --param alpha=0.1 --loads 10,0,40,40 --fraction 0.5 --particles 7 >vector.csv
"$kind" --kind eccentricity --set eccentricity=0.01 --set failure_eccentricity=0.05 \
  --param alpha=0.1 --loads 10,0,40,40 --fraction 0.5 --point >point.csv
cat vector.csv
[ "$(head -1 vector.csv)" = "step,load,eccentricity,capacity,failed,wear" ] ||
  fail "header: $(head -1 vector.csv)"
[ "$(wc -l <vector.csv)" -eq 6 ] || fail "not 1 + 5 rows"
cmp -s vector.csv point.csv || fail "the vectorised step and point_step differ"
printf '10,0,40,40\n' >loads.txt
"$kind" --kind eccentricity --set eccentricity=0.01 --set failure_eccentricity=0.05 \
  --param alpha=0.1 --loads-file loads.txt --fraction 0.5 >file.csv
cmp -s vector.csv file.csv || fail "--loads-file differs from --loads"
# Row 0 is the initial state; a failed motor carries nothing afterwards.
awk -F, 'NR == 2 && ($2 != "" || $3 != 0.01) { exit 1 }' vector.csv || fail "row 0"
awk -F, 'NR > 2 { if ($5 == 1) down = 1; else if (down) exit 1 }
         NR > 2 && prev_down && $2 != 0 { exit 1 } { prev_down = ($5 == 1) }
         END { if (!down) exit 1 }' vector.csv || fail "the motor fails and then carries nothing"
echo "reconf_kind: refusals and a good run check out"
