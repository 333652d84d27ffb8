#!/usr/bin/env bash
# clang-tidy (the root .clang-tidy) and cppcheck over protocol/, safety_mcu/ and hw_adapters/,
# as compiled in BUILD_DIR (its compile_commands.json). Any finding fails (exit 1) and is
# printed as a compiler-style line. Suppressions: tests/static/cppcheck-suppressions.txt and
# NOLINT comments, each with its reason (docs/sanitizers.md, "Static analysis").
#
# A file's clang-tidy result is cached under BUILD_DIR/static-analysis/, keyed by the contents
# of the file and its non-system headers, its compile command and .clang-tidy: a warm run only
# re-checks what changed. cppcheck is fast enough to run whole every time.
# Usage: scripts/static-analysis.sh BUILD_DIR [JOBS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:?usage: static-analysis.sh BUILD_DIR [JOBS]}" && pwd)
jobs=${2:-2}
db="$build/compile_commands.json"
cache="$build/static-analysis"
tidy=$(command -v clang-tidy-14 || command -v clang-tidy || true)
if [[ -z "$tidy" ]] || ! command -v cppcheck >/dev/null; then
  echo "static-analysis: clang-tidy-14 and cppcheck are required (scripts/setup.sh installs them)" >&2
  exit 1
fi
[[ -f "$db" ]] || { echo "static-analysis: no $db (configure the build first)" >&2; exit 1; }
mkdir -p "$cache"

# Every translation unit of the three components (their suites live under tests/, out of
# scope): file, folder, and the same compiler call asked for the headers it reads (-MM).
python3 "$root/tests/static/list_units.py" "$db" "$root" >"$cache/files.tsv"
count=$(wc -l <"$cache/files.tsv")

check_one() {
  local file=$1 dir=$2 depcmd=$3 cache=$4 tidy=$5 root=$6 build=$7
  local deps key
  deps=$(cd "$dir" && eval "$depcmd" 2>/dev/null | tr -d '\\' | tr ' ' '\n' | grep -v '^x:$' |
         grep . | sort -u) || deps=$file
  key=$( { echo "$depcmd"; cat "$root/.clang-tidy"; echo "$deps" | xargs cat; } |
         sha256sum | cut -c1-32)
  if [[ ! -f "$cache/$key.out" ]]; then
    "$tidy" -p "$build" --quiet "$file" >"$cache/$key.tmp" 2>/dev/null || true
    mv "$cache/$key.tmp" "$cache/$key.out"
  fi
  grep -E ': (warning|error): ' "$cache/$key.out" || true
}
export -f check_one

start=$(date +%s)
tidy_out="$cache/clang-tidy.txt"
tr '\t\n' '\0\0' <"$cache/files.tsv" |
  xargs -0 -n 3 -P "$jobs" bash -c 'check_one "$4" "$5" "$6" "$0" "$1" "$2" "$3"' \
    "$cache" "$tidy" "$root" "$build" | sed 's/\x1b\[[0-9;]*m//g' | sort -u >"$tidy_out" || true
tidy_s=$(($(date +%s) - start))

start=$(date +%s)
cppcheck_out="$cache/cppcheck.txt"
cppcheck --project="$db" --file-filter="$root/protocol/*" --file-filter="$root/safety_mcu/*" \
         --file-filter="$root/hw_adapters/*" --enable=warning,performance,portability \
         --std=c++20 --inline-suppr --quiet -j "$jobs" \
         --suppressions-list="$root/tests/static/cppcheck-suppressions.txt" \
         --template='{file}:{line}:{column}: {severity}: {message} [{id}]' \
         2>"$cppcheck_out" >/dev/null || true
cppcheck_s=$(($(date +%s) - start))

tidy_n=$(wc -l <"$tidy_out")
cppcheck_n=$(grep -c ': ' "$cppcheck_out" || true)
cat "$tidy_out" "$cppcheck_out"
echo "static-analysis: $count files; clang-tidy $tidy_n findings (${tidy_s} s)," \
     "cppcheck $cppcheck_n findings (${cppcheck_s} s)"
[[ "$tidy_n" -eq 0 && "$cppcheck_n" -eq 0 ]]
