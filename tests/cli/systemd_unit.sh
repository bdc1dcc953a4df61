#!/usr/bin/env bash
# The shipped unit tools/deploy/reconfd.service is hardened: `systemd-analyze
# security` scores it at most 2.0 (docs/deployment.md, "Install as a
# service"). Skipped (passes with a note) when systemd-analyze is missing or
# has no --offline (systemd before 250).
#
# usage: bash systemd_unit.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"

unit="$src/tools/deploy/reconfd.service"
limit=2.0
[ -f "$unit" ] || fail "no unit at $unit"
grep -q '^ExecStart=/usr/local/bin/reconfd .*--state-dir /var/lib/reconf' "$unit" ||
  fail "ExecStart does not run reconfd with --state-dir /var/lib/reconf"
grep -q '^StateDirectory=reconf$' "$unit" || fail "no StateDirectory=reconf"
grep -q '^Type=notify$' "$unit" || fail "not Type=notify"

if ! command -v systemd-analyze >/dev/null; then
  echo "systemd_unit: skipped the score, no systemd-analyze (tools/setup installs systemd)"
  exit 0
fi
analyze_help=$(systemd-analyze security --help 2>/dev/null || true) # not `| grep -q`: pipefail
if ! grep -q -- '--offline' <<<"$analyze_help"; then
  echo "systemd_unit: skipped the score, this systemd-analyze has no --offline"
  exit 0
fi
# The unit's own name, as systemd would see it.
cp "$unit" reconfd.service
status=0
systemd-analyze security --offline=yes --no-pager reconfd.service >analysis.txt 2>&1 || status=$?
score="$(sed -n 's/.*Overall exposure level for reconfd.service: \([0-9.]*\).*/\1/p' analysis.txt)"
[ -n "$score" ] || fail "no score from systemd-analyze (status $status): $(tail -5 analysis.txt)"
echo "check: systemd-analyze security score $score, at most $limit"
awk -v s="$score" -v l="$limit" 'BEGIN { exit !(s <= l) }' ||
  fail "the unit scores $score, above $limit:"$'\n'"$(grep '✗' analysis.txt)"
# systemd-analyze warns about unknown or misspelt directives on stderr.
if grep -qiE 'unknown (key|lvalue)|failed to parse' analysis.txt; then
  fail "systemd-analyze does not understand the unit: $(grep -iE 'unknown|failed' analysis.txt)"
fi
echo "systemd_unit: score $score (<= $limit)"
