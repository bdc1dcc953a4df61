#!/usr/bin/env bash
# Every example of scenarios/ runs with --policy standard, greedy and mctsup,
# with --monitor none and pf, and no step of any run uses a configuration the
# scenario does not allow: each row's configuration names one non-empty
# subset of every group's units (in the file's order), is in the scenario's
# allowed list when it has one, and runs no unit in maintenance on that step.
# The system is read from the scenario's --dump-scenario. The CSV has the
# quartile columns of the scenario's units. reference_restricted.ini is also
# checked against what it says: no E2/M1 anywhere, no M2 on steps 5-6.
#
# usage: bash all_scenarios.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

shopt -s nullglob
examples=("$src"/scenarios/*.ini)
[ "${#examples[@]}" -gt 0 ] || fail "no scenarios in $src/scenarios"
for want in reference three_gensets reference_restricted three_motors; do
  [ -f "$src/scenarios/$want.ini" ] || fail "scenarios/$want.ini is missing"
done

# system_of DUMP: one line per fact of the dumped system:
#   group NAME KIND U1,U2,...
#   allowed C1 C2 ...        (only when the dump restricts the configurations)
#   maintenance UNIT W1,W2,...  (windows N or N-M, 1-based steps)
system_of() {
  awk '
    function flush() {
      if (key == "") return
      if (section == "system" && key == "groups") groups = value
      else if (section == "configurations" && key == "allowed") allowed = value
      else if (section == "maintenance") maint[key] = value
      else if (index(section, ".") == 0 && key == "kind") kind[section] = value
      else if (index(section, ".") == 0 && key == "units") units[section] = value
      key = ""
    }
    function take(text) {
      sub(/;.*/, "", text); gsub(/[ \t]/, "", text); value = value text
      continuing = (text ~ /,$/)
    }
    /^[ \t]*[;#]/ || /^[ \t]*$/ { next }
    /^\[/ { flush(); section = substr($0, 2, index($0, "]") - 2); continuing = 0; next }
    /^[ \t]/ && continuing { take($0); next }
    /=/ {
      flush(); key = $0; sub(/[ \t]*=.*/, "", key); value = ""
      text = $0; sub(/^[^=]*=/, "", text); take(text); next
    }
    END {
      flush()
      n = split(groups, g, ",")
      for (i = 1; i <= n; i++) print "group", g[i], kind[g[i]], units[g[i]]
      if (allowed != "") { gsub(/,/, " ", allowed); print "allowed", allowed }
      for (u in maint) print "maintenance", u, maint[u]
    }
  ' "$1"
}

# header_of SYSTEM DUMP: the CSV header the system's runs must have: the
# mission's columns (a demand mission's are demand and stage0) and each
# unit's first state, as its kind labels it (the header of reconf-kind).
header_of() {
  local values="speed_mps,power_kw" kind
  grep -q '^demands = ' "$2" && values="demand,stage0"
  : >"$1.labels"
  for kind in $(awk '$1 == "group" { print $3 }' "$1" | sort -u); do
    echo "$kind $("$(dirname "$sim")/reconf-kind" --kind "$kind" --loads 0 | head -n 1 |
      cut -d, -f3)" >>"$1.labels"
  done
  awk -v values="$values" '
    FNR == NR { label[$1] = $2; next }
    $1 == "group" {
      state = label[$3]
      n = split($4, u, ",")
      for (i = 1; i <= n; i++)
        cols = cols "," u[i] "_" state "_q25," u[i] "_" state "_q50," u[i] "_" state "_q75"
    }
    END { print "step," values ",configuration,risk" cols ",decision_s,status" }
  ' "$1.labels" "$1"
}

# check_rows SYSTEM CSV POLICY: every row of CSV against the system.
check_rows() {
  awk -F, -v policy="$3" '
    function bad(why) { printf "%s, step %s: %s: %s\n", FILENAME, $1, why, $0; failed = 1; exit 1 }
    FNR == NR {
      if ($0 ~ /^group /) {
        split($0, f, " "); groups++; gname[groups] = f[2]
        gunits[groups] = split(f[4], list, ",")
        for (i = 1; i <= gunits[groups]; i++) { unit[groups, i] = list[i]; known[list[i]] = 1 }
      } else if ($0 ~ /^allowed /) {
        restricted = 1
        n = split($0, f, " ")
        for (i = 2; i <= n; i++) allow[f[i]] = 1
      } else if ($0 ~ /^maintenance /) {
        split($0, f, " ")
        n = split(f[3], w, ",")
        for (i = 1; i <= n; i++) {
          if (split(w[i], r, "-") == 1) r[2] = r[1]
          for (s = r[1] + 0; s <= r[2] + 0; s++) out[f[2], s] = 1
        }
      }
      next
    }
    FNR == 1 { next }
    {
      rows++
      if ($1 != rows) bad("step " $1 ", expected " rows)
      c = $4
      if (c == "none") bad("no configuration (the scenario allows one on every step)")
      if (restricted && !(c in allow)) bad("configuration " c " is not in the allowed list")
      if (split(c, part, "/") != groups) bad("configuration " c " does not name every group")
      for (g = 1; g <= groups; g++) {
        n = split(part[g], names, "+")
        if (n == 0 || part[g] == "") bad("configuration " c ": no unit of group " gname[g])
        last = 0
        for (i = 1; i <= n; i++) {
          found = 0
          for (k = 1; k <= gunits[g]; k++) if (unit[g, k] == names[i]) found = k
          if (!found) bad("configuration " c ": " names[i] " is not a unit of group " gname[g])
          if (found <= last) bad("configuration " c ": units of group " gname[g] " out of order")
          last = found
          if ((names[i], $1 + 0) in out) bad("configuration " c " runs " names[i] ", in maintenance")
        }
      }
      if ($5 + 0 < 0 || $5 + 0 > 1) bad("risk " $5 " not in [0,1]")
      status = $NF
      if (policy == "standard") {
        if (status != "planned" && status != "all-units configuration not allowed") bad("status " status)
      } else if (status != "planned") {
        bad("status " status ", expected planned")
      }
    }
    END { if (!failed && rows == 0) { print "no rows in " FILENAME; exit 1 } }
  ' "$1" "$2"
}

# Under the sanitizers and qemu (RECONF_TEST_SMALL) also without the local search's restarts, which cost
# most of a small-budget decision (8 s of 8.3 s for MCTSUP on the sea-state
# example at 20 particles and 60 iterations): the unit tests and the release
# runs take their paths; here what is checked is the configurations applied.
quick=(--particles "$(small_or 30 20)" --iterations "$(small_or 300 60)" --seed 1
       $(small_or "" "--improve-kicks 0"))

for example in "${examples[@]}"; do
  name="$(basename "$example" .ini)"
  sim_ok "$name.dump" --scenario "$example" --dump-scenario
  system_of "$name.dump.out" >"$name.system"
  grep -q '^group ' "$name.system" || fail "$name: no groups in the dump: $(cat "$name.dump.out")"
  header="$(header_of "$name.system" "$name.dump.out")"
  for policy in standard greedy mctsup; do
    for monitor in none pf; do
      run="$name.$policy.$monitor"
      echo "check: $name --policy $policy --monitor $monitor"
      sim_ok "$run" "${quick[@]}" --scenario "$example" --policy "$policy" --monitor "$monitor" \
        --csv "$run.csv"
      [ "$(head -n 1 "$run.csv")" = "$header" ] ||
        fail "$run: CSV header is '$(head -n 1 "$run.csv")', expected '$header'"
      check_rows "$name.system" "$run.csv" "$policy" >"$run.report" ||
        fail "$(cat "$run.report")"
      grep -q '^summary: summed risk ' "$run.out" || fail "$run: no summary line"
      if [ "$monitor" = pf ]; then
        grep -q '^true vehicle: ' "$run.out" || fail "$run: no true vehicle line"
      fi
      if [ "$policy" = standard ] && ! grep -q '^maintenance ' "$name.system"; then
        # the configuration running every unit, every step (when allowed)
        all="$(awk '$1 == "group" { n = split($4, u, ","); p = u[1]; for (i = 2; i <= n; i++) p = p "+" u[i]; s = s (s == "" ? "" : "/") p } END { print s }' "$name.system")"
        if ! grep -q '^allowed ' "$name.system" || grep -q "^allowed .* $all\( \|$\)" "$name.system"; then
          tail -n +2 "$run.csv" | awk -F, -v all="$all" '$4 != all { print; exit 1 }' >"$run.std" ||
            fail "$run: the standard policy left $all: $(cat "$run.std")"
        fi
      fi
    done
  done
done

echo "check: reference_restricted: no E2/M1 anywhere, no M2 on steps 5-6, in every run"
for csv in reference_restricted.*.csv; do
  awk -F, 'FNR > 1 && $4 == "E2/M1" { print FILENAME ": step " $1 " uses E2/M1"; exit 1 }
           FNR > 1 && ($1 == 5 || $1 == 6) && $4 ~ /(^|[\/+])M2($|[\/+])/ {
             print FILENAME ": step " $1 " runs M2 (" $4 ")"; exit 1 }' "$csv" >restricted.txt ||
    fail "$(cat restricted.txt)"
done
echo "check: reference_restricted: the standard policy leaves M2 out on steps 5-6 only"
awk -F, 'FNR > 1 { if (($1 == 5 || $1 == 6) != ($4 != "E1+E2/M1+M2")) { print "step " $1 ": " $4; exit 1 } }' \
  reference_restricted.standard.none.csv >std.txt || fail "$(cat std.txt)"

echo "all_scenarios: all checks passed"
