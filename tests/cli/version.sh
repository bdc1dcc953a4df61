#!/usr/bin/env bash
# Every application prints the project version (project(VERSION) in the
# top-level CMakeLists.txt) with --version: "NAME VERSION" on stdout, status
# 0, nothing on stderr; --help lists --version; a --version that cannot be
# written (a full disk) exits 1.
#
# usage: bash version.sh DIR_WITH_RECONF_SIM PROJECT_SOURCE_DIR
set -euo pipefail

source "$(dirname "$0")/common.bash" "$@"
bin="$(dirname "$sim")"
version=$(sed -n 's/^project(reconf VERSION \([0-9][0-9.]*\) .*/\1/p' "$src/CMakeLists.txt")
[ -n "$version" ] || fail "no project(reconf VERSION ...) in $src/CMakeLists.txt"
for app in reconf-sim reconfd reconf-bench reconf-reference reconf-decisions reconf-flood reconf-kind; do
  [ -x "$bin/$app" ] || fail "no $app in $bin"
  status=0
  "$bin/$app" --version >out.txt 2>err.txt || status=$?
  echo "check: $app --version: $(cat out.txt)"
  [ "$status" -eq 0 ] || fail "$app --version exited with $status"
  [ "$(cat out.txt)" = "$app $version" ] || fail "$app --version printed '$(cat out.txt)'"
  [ ! -s err.txt ] || fail "$app --version wrote on stderr: $(cat err.txt)"
  if [ -w /dev/full ]; then
    status=0
    "$bin/$app" --version >/dev/full 2>err.txt || status=$?
    [ "$status" -eq 1 ] || fail "$app --version to a full disk exited with $status, not 1"
  fi
done
for app in reconf-sim reconfd reconf-bench reconf-reference reconf-decisions reconf-kind; do
  "$bin/$app" --help >help.txt
  grep -q -- '--version' help.txt || fail "$app --help does not list --version"
done
echo "version: every application says $version"
