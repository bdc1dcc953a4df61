#!/usr/bin/env bash
# docs/kinds.md shows the example kind that tools/check_install compiles in an
# outside project: the code between its markers is tests/consumer/
# linear_wear_kind.c, byte for byte.
#
# usage: bash docs_kinds.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
doc="$src/docs/kinds.md"
code="$src/tests/consumer/linear_wear_kind.c"
[ -f "$doc" ] && [ -f "$code" ] || fail "$doc or $code does not exist"

echo "check: docs/kinds.md shows tests/consumer/linear_wear_kind.c as it is"
awk '/^<!-- end of linear_wear_kind.c -->/ { inside = 0 }
     inside && !/^```/ { print }
     /^<!-- linear_wear_kind.c:/ { inside = 1 }' "$doc" >shown.c
[ -s shown.c ] || fail "no example between the markers of $doc"
diff -u "$code" shown.c >kinds.diff || fail "docs/kinds.md's example differs:"$'\n'"$(cat kinds.diff)"
echo "docs_kinds: the example is the compiled file"
