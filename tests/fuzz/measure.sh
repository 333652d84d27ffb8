#!/usr/bin/env bash
# Runs already-built fuzz targets (BUILD_DIR/fuzz/<name>, built by the *_fuzz ctests) for
# SECONDS each, one after the other on one core, and prints a Markdown table row per target
# for docs/reliability.md "Fuzzing": seconds, executions, executions/s, edges covered, corpus.
# A finding does not end the run: its row says "FINDING", the crash input is kept in
# BUILD_DIR/fuzz/measure_<name>/ with libFuzzer's log, and the script exits 1 at the end.
# Usage: tests/fuzz/measure.sh BUILD_DIR SECONDS NAME...
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$1 seconds=$2
shift 2
found=0
for name in "$@"; do
  bin="$build/fuzz/$name"
  [[ -x "$bin" ]] || { echo "measure: $bin not built (run ctest -R ${name}_fuzz first)" >&2; exit 1; }
  work=$(mktemp -d)
  cp "$root/fuzz/corpus/$name"/* "$work/" 2>/dev/null || true
  keep="$build/fuzz/measure_$name"
  rm -rf "$keep" && mkdir -p "$keep"
  flags=$(ctest --test-dir "$build" -R "^${name}_fuzz\$" --show-only=json-v1 |
          python3 -c 'import json,sys
t=json.load(sys.stdin)["tests"][0]
env=[p["value"] for p in t.get("properties",[]) if p["name"]=="ENVIRONMENT"]
print(next((e[len("FUZZ_FLAGS="):] for e in (env[0] if env else []) if e.startswith("FUZZ_FLAGS=")), ""))')
  status=0
  # shellcheck disable=SC2086  # flags is a list
  "$bin" $flags -error_exitcode=1 -timeout_exitcode=1 -max_total_time="$seconds" -timeout=10 \
      -print_final_stats=1 -artifact_prefix="$keep/" "$work" >"$keep/log" 2>&1 || status=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$keep/log")
  cov=$(grep -o 'cov: [0-9]*' "$keep/log" | tail -n 1 | cut -d' ' -f2)
  corp=$(grep -o 'corp: [0-9]*' "$keep/log" | tail -n 1 | cut -d' ' -f2)
  if [[ $status -ne 0 ]]; then
    found=1
    echo "| $name | FINDING (exit $status), see $keep | ${execs:-?} | — | ${cov:-?} | ${corp:-?} |"
    tail -n 30 "$keep/log" >&2
  else
    echo "| $name | $seconds | $execs | $((execs / seconds)) | $cov | $corp |"
  fi
  rm -rf "$work"
done
exit $found
