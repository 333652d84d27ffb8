#!/usr/bin/env bash
# clang-tidy (the root .clang-tidy) over planner_host's translation units changed since the
# commit in tests/static/format_base, as compiled in BUILD_DIR. A finding counts as new unless
# tests/static/clang-tidy-host-baseline.txt lists it ("path: message [check]", no line numbers,
# so that edits elsewhere in a file keep it matched); any new finding fails (exit 1). The
# baseline holds what planner_host had when the check was extended to it (issue 20) and only
# shrinks: --update-baseline rewrites it from this run, and a review of its diff should only see
# lines go. Only changed units are parsed: planner_host's PCL and OMPL headers make a unit cost
# 10-25 s, too much for all of them in every test run. Exit 77 (skipped) without the git history.
# Usage: scripts/static-analysis-host.sh BUILD_DIR [JOBS] [--update-baseline]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:?usage: static-analysis-host.sh BUILD_DIR [JOBS] [--update-baseline]}" && pwd)
jobs=${2:-2}
update=${3:-}
baseline="$root/tests/static/clang-tidy-host-baseline.txt"
db="$build/compile_commands.json"
tidy=$(command -v clang-tidy-14 || command -v clang-tidy || true)
[[ -n "$tidy" ]] || { echo "static-analysis-host: clang-tidy-14 is required" >&2; exit 1; }
[[ -f "$db" ]] || { echo "static-analysis-host: no $db (configure the build first)" >&2; exit 1; }
base=$(tr -d ' \n' <"$root/tests/static/format_base")
cd "$root"
if ! git cat-file -e "$base^{commit}" 2>/dev/null; then
  echo "static-analysis-host: base commit $base is not in this clone's history; skipped" >&2
  exit 77
fi
work="$build/static-analysis-host"
mkdir -p "$work"
git diff --name-only -M "$base" -- 'planner_host/*.cpp' | sed "s#^#$root/#" | sort >"$work/changed.txt"
python3 "$root/tests/static/list_units.py" "$db" "$root" planner_host | cut -f1 | sort >"$work/units.txt"
comm -12 "$work/changed.txt" "$work/units.txt" >"$work/files.txt"
count=$(wc -l <"$work/files.txt")
start=$(date +%s)
# One line per finding: path relative to the root, message and check, no line or column.
xargs -r -P "$jobs" -n 1 "$tidy" -p "$build" --quiet <"$work/files.txt" 2>/dev/null |
  sed 's/\x1b\[[0-9;]*m//g' | grep -E '^/.*: (warning|error): ' |
  sed -E "s#^$root/##; s#^([^:]+):[0-9]+:[0-9]+: (warning|error): #\1: #" | sort -u >"$work/findings.txt" || true
secs=$(($(date +%s) - start))
if [[ "$update" == "--update-baseline" ]]; then
  { [[ -f "$baseline" ]] && grep -v -F -f <(sed "s#^$root/##" "$work/files.txt" | sed 's/$/: /') "$baseline" || true
    cat "$work/findings.txt"; } | grep . | sort -u >"$baseline.new" || true
  mv "$baseline.new" "$baseline"
  echo "static-analysis-host: baseline rewritten from $count units ($(wc -l <"$baseline") lines)"
  exit 0
fi
touch "$baseline"
new=$(comm -23 "$work/findings.txt" <(sort -u "$baseline") || true)
known=$(comm -12 "$work/findings.txt" <(sort -u "$baseline") | wc -l)
if [[ -n "$new" ]]; then
  printf '%s\n' "$new"
fi
n=$(printf '%s' "$new" | grep -c . || true)
echo "static-analysis-host: $count changed planner_host units; $n new clang-tidy findings, $known in the baseline (${secs} s)"
[[ "$n" -eq 0 ]]
