#!/usr/bin/env bash
# Builds one libFuzzer target with clang (ASan + UBSan), replays its regression inputs, then runs
# it for a bounded time over a working copy of its seed corpus. Exit 77 (ctest: skipped) when
# clang's fuzzer runtime is missing. SECONDS = 0 replays the seeds and regressions only.
# The binary is rebuilt only when the arguments or a non-system source or header changed (a
# stamp of their contents), so a warm ctest run spends its time fuzzing, not compiling.
# Usage: run_fuzz.sh NAME SECONDS WORKDIR CORPUS_DIR [REGRESSION_DIR] -- clang-args (sources, -I, -l)...
# Extra libFuzzer flags (e.g. -max_len=4096) come from the environment variable FUZZ_FLAGS.
# libFuzzer's own exit code for a finding is 77, ctest's "skipped": findings must exit 1.
set -euo pipefail
name=$1 seconds=$2 work=$3 corpus=$4
shift 4
regressions=""
if [[ "${1:-}" != "--" && $# -gt 0 ]]; then regressions=$1; shift; fi
[[ "${1:-}" == "--" ]] && shift
if ! command -v clang++ >/dev/null; then
  echo "run_fuzz: clang++ not found; skipping $name"
  exit 77
fi
# Leaks inside third-party libraries (documented one by one in the file) are not findings here.
export LSAN_OPTIONS="suppressions=$(cd "$(dirname "$0")/../.." && pwd)/fuzz/lsan_third_party.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
mkdir -p "$work/corpus_$name" "$work/artifacts_$name"
cp -n "$corpus"/* "$work/corpus_$name"/ 2>/dev/null || true
bin="$work/$name"
stamp="$work/$name.stamp"

want=$( { printf '%s\n' "$@"; clang++ -std=c++20 -MM "$@" 2>/dev/null | tr -d '\\' | tr ' ' '\n' |
          grep -v ':$' | grep . | sort -u | xargs cat; } | sha256sum | cut -d' ' -f1)
if [[ ! -x "$bin" || ! -f "$stamp" || "$(cat "$stamp")" != "$want" ]]; then
  if ! clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined \
       -fno-sanitize-recover=undefined "$@" -o "$bin" 2>"$work/build_$name.log"; then
    if grep -q -- "libclang_rt.fuzzer" "$work/build_$name.log"; then
      echo "run_fuzz: clang's fuzzer runtime is missing (libclang-rt-14-dev); skipping $name"
      exit 77
    fi
    cat "$work/build_$name.log"
    exit 1
  fi
  echo "$want" >"$stamp"
fi

# Every input that once broke the target must keep passing (libFuzzer runs file arguments once).
replay=()
if [[ -n "$regressions" && -d "$regressions" ]]; then
  while IFS= read -r -d '' f; do replay+=("$f"); done < <(find "$regressions" -type f -print0)
fi
while IFS= read -r -d '' f; do replay+=("$f"); done < <(find "$corpus" -type f -print0)
if [[ ${#replay[@]} -gt 0 ]]; then
  # shellcheck disable=SC2086  # FUZZ_FLAGS is a list of flags
  if ! "$bin" ${FUZZ_FLAGS:-} -error_exitcode=1 -timeout_exitcode=1 "${replay[@]}" >"$work/replay_$name.log" 2>&1; then
    tail -n 40 "$work/replay_$name.log"
    echo "run_fuzz: $name failed on a seed or regression input"
    exit 1
  fi
  echo "run_fuzz: $name replayed ${#replay[@]} seed and regression inputs"
fi
[[ "$seconds" == 0 ]] && exit 0

# The seed is printed so that a finding can be replayed (FUZZ_SEED=N repeats a run).
seed=${FUZZ_SEED:-$(( (RANDOM << 15 | RANDOM) + 1 ))}
echo "run_fuzz: $name seed $seed"
# shellcheck disable=SC2086  # FUZZ_FLAGS is a list of flags
"$bin" ${FUZZ_FLAGS:-} -seed="$seed" -error_exitcode=1 -timeout_exitcode=1 -max_total_time="$seconds" \
       -timeout=10 -print_final_stats=1 \
       -artifact_prefix="$work/artifacts_$name/" "$work/corpus_$name" 2>&1 | tail -n 25
