#!/usr/bin/env bash
# Format check of changed code: every C++ line added or changed since the commit named in
# tests/static/format_base must be as clang-format (the root .clang-format, Google style at
# 100 columns) writes it. Older lines are left alone until they are touched, so the check
# never forces a whole-tree reformat. Prints clang-format's diff and fails (exit 1) when a
# changed line is not formatted; exit 77 (skipped) when the base commit is not in this clone's
# history (a shallow clone).
# Fix: scripts/format-check.sh --fix (rewrites the changed lines in place).
# Usage: scripts/format-check.sh [--fix]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
base=$(tr -d ' \n' <tests/static/format_base)
tool=$(command -v clang-format-diff-14 || command -v clang-format-diff || true)
[[ -n "$tool" ]] || { echo "format-check: clang-format-diff-14 is required (scripts/setup.sh installs clang-format-14)" >&2; exit 1; }
if ! git cat-file -e "$base^{commit}" 2>/dev/null; then
  echo "format-check: base commit $base is not in this clone's history; skipped" >&2
  exit 77
fi
# Committed changes since the base plus the working tree's, renames followed (a moved file
# whose lines did not change is not "changed").
diff=$(git diff -U0 -M --no-color "$base" -- '*.cpp' '*.hpp' '*.h' '*.cc')
if [[ "${1:-}" == "--fix" ]]; then
  printf '%s\n' "$diff" | "$tool" -p1 -i
  echo "format-check: changed lines reformatted"
  exit 0
fi
out=$(printf '%s\n' "$diff" | "$tool" -p1 || true)
files=$(printf '%s\n' "$diff" | grep -c '^+++ ' || true)
if [[ -n "$out" ]]; then
  printf '%s\n' "$out"
  echo "format-check: changed lines since $base are not clang-formatted (scripts/format-check.sh --fix)" >&2
  exit 1
fi
echo "format-check: $files changed C++ files since ${base:0:10}, all changed lines formatted"
