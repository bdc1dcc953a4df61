#!/usr/bin/env bash
# docs/scenario.md documents every scenario key: each `key = value` of
# `reconf-sim --dump-scenario` has a row `key` in the table under its section's
# heading (### [section]; a group section's keys under its kind's heading,
# #### Kind `NAME`, as reconf-sim --kind-keys prints them, and that part of the
# page is exactly that output), and the row's Default column (the third) holds the
# same values (numbers compared as numbers, so 1e+02 and 100 agree; names such
# as `boost_leak` or `E1, E2` as text). A unit section of the dump
# ([motor.M2]) overrides keys of its group's section: those keys must be
# documented there, and their values are the unit's own, not defaults. The
# doc must not document keys the program does not know either (but for
# [configurations] and [maintenance], which the reference does not use, the
# keys of kinds the reference does not use, whose tables are checked as the
# --kind-keys output, and keys documented with the default `none`: empty
# lists, such as the sea states, which a dump leaves out;
# tests/cli/sea_states.sh dumps them).
#
# usage: bash docs_keys.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
doc="$src/docs/scenario.md"
[ -f "$doc" ] || fail "$doc does not exist"

echo "check: the kind tables of $doc are reconf-sim --kind-keys, unchanged"
"$sim" --kind-keys >kinds.md 2>kinds.err || fail "--kind-keys failed: $(cat kinds.err)"
awk '/^<!-- end of kind keys -->/ { inside = 0 } inside { print } /^<!-- kind keys: generated/ { inside = 1 }' \
  "$doc" | sed -e '1{/^$/d}' -e '${/^$/d}' >doc_kinds.md
diff -u kinds.md doc_kinds.md >kinds.diff ||
  fail "docs/scenario.md's kind tables differ from reconf-sim --kind-keys (paste its output between the markers):"$'\n'"$(cat kinds.diff)"

echo "check: reconf-sim --dump-scenario succeeds"
"$sim" --dump-scenario >dump.ini 2>dump.err || fail "--dump-scenario failed: $(cat dump.err)"

# The dump's group sections and their kinds ("engine boost_leak").
awk '/^\[/ { s = substr($0, 2, index($0, "]") - 2) } /^kind = / { print s, $3 }' dump.ini >groups.txt

# dump.ini -> "section.key<TAB>v1,v2,..." (continuation lines joined, unit
# comments dropped; a group section's keys as "kind:NAME.key").
awk -v kind_of_file=groups.txt '
  BEGIN { while ((getline line < kind_of_file) > 0) { split(line, f, " "); kind_of[f[1]] = f[2] } }
  function flush() { if (name != "") print name "\t" values; name = "" }
  function take(text) {
    sub(/;.*/, "", text); gsub(/[ \t]/, "", text); values = values text
    continuing = (text ~ /,$/)
  }
  /^[ \t]*[;#]/ || /^[ \t]*$/ { next }
  /^\[/ {
    flush(); section = substr($0, 2, index($0, "]") - 2); continuing = 0
    unit = (index(section, ".") > 0)
    if (unit) section = substr(section, 1, index(section, ".") - 1)
    if (section in kind_of) section = "kind:" kind_of[section]
    next
  }
  /^[ \t]/ && continuing { take($0); next }
  /=/ {
    flush(); key = $0; sub(/[ \t]*=.*/, "", key); name = (unit ? "unit:" : "") section "." key; values = ""
    text = $0; sub(/^[^=]*=/, "", text); take(text); next
  }
  { print "unparsed dump line: " $0 > "/dev/stderr"; bad = 1 }
  END { flush(); exit bad }
' dump.ini >dump.keys || fail "cannot parse the --dump-scenario output"
count="$(wc -l <dump.keys)"
[ "$count" -gt 0 ] || fail "no keys in the --dump-scenario output"

# scenario.md -> "section.key<TAB>default" from table rows under "### [section]".
awk '
  /^#+[ \t]+\[[A-Za-z0-9_.-]+\][ \t]*$/ { section = $0; sub(/^#+[ \t]+\[/, "", section); sub(/\].*/, "", section); next }
  /^#### Kind `[a-z0-9_]+`/ { section = $0; sub(/^#### Kind `/, "kind:", section); sub(/`.*/, "", section); next }
  /^#/ { section = ""; next }
  section != "" && /^\|[ \t]*`[^`]+`[ \t]*\|/ {
    n = split($0, cell, "|")
    key = cell[2]; gsub(/[ \t`]/, "", key)
    def = (n >= 4) ? cell[4] : ""; gsub(/[ \t`]/, "", def)
    print section "." key "\t" def
  }
' "$doc" >doc.keys

echo "check: each of the $count keys of --dump-scenario is in $doc with the same default"
awk -F'\t' '
  NR == FNR { doc[$1] = $2; seen[$1]++; next }
  function numeric(x) { return x ~ /^-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$/ }
  /^unit:/ {
    key = substr($1, 6)
    if (!(key in doc)) missing = missing "\n  " key " (set in a unit section)"
    dumped[key] = 1
    next
  }
  {
    dumped[$1] = 1
    if (!($1 in doc)) { missing = missing "\n  " $1 " (default " $2 ")"; next }
    if (seen[$1] > 1) { wrong = wrong "\n  " $1 ": documented " seen[$1] " times"; next }
    n = split($2, want, ","); m = split(doc[$1], got, ",")
    same = (n == m)
    for (i = 1; same && i <= n; i++) {
      if (numeric(want[i])) {
        if (!numeric(got[i]) || got[i] + 0 != want[i] + 0) same = 0
      } else if (got[i] != want[i]) {
        same = 0
      }
    }
    if (doc[$1] == "-") same = 1 # the units of a group: no default
    if (!same) wrong = wrong "\n  " $1 ": doc default \"" doc[$1] "\", --dump-scenario \"" $2 "\""
  }
  END {
    # [configurations] and [maintenance] appear in a dump only when the
    # system restricts its configurations, never in the reference.
    # A kind the reference does not use has no keys in the dump: its table
    # is the --kind-keys output, checked above.
    for (k in dumped) if (k ~ /^kind:/) { d = k; sub(/\..*/, "", d); used[d] = 1 }
    for (k in doc) {
      d = k; sub(/\..*/, "", d)
      if (d ~ /^kind:/ && !(d in used)) continue
      if (!(k in dumped) && k !~ /^(configurations|maintenance)\./ && doc[k] != "none") extra = extra "\n  " k
    }
    if (missing != "") printf "keys missing from the doc (section.key):%s\n", missing
    if (wrong != "") printf "keys whose documented default is wrong:%s\n", wrong
    if (extra != "") printf "keys in the doc that --dump-scenario does not know:%s\n", extra
    exit (missing != "" || wrong != "" || extra != "")
  }
' doc.keys dump.keys >report.txt || fail "docs/scenario.md is out of date:"$'\n'"$(cat report.txt)"

echo "docs_keys: all $count keys documented with their defaults"
