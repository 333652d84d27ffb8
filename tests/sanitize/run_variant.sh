#!/usr/bin/env bash
# Builds the industrial PC's components (protocol, safety_mcu, fieldbus, kuka_sim) with a
# sanitizer in their own build folder and runs their unit and integration suites there.
# Usage: run_variant.sh SOURCE_DIR BUILD_DIR asan|tsan
set -euo pipefail
src=$1 build=$2 kind=$3
# Under TSan (5-15x slower) the end-to-end run cannot hold safety_mcu's 4 ms cycle and 1.5 ms
# fieldbus deadline, so every attempt latches FAULT on a late answer: a timing bound, not a race.
# The threads it exercises (kuka_sim's servers, the links) run in the other suites.
skip='^$'
case "$kind" in
  asan) flag=-DHC_SANITIZE=ON ;;
  tsan) flag=-DHC_SANITIZE_THREAD=ON skip='^test_e2e_safety_mcu$'
        export HC_TIMING_SLACK=${HC_TIMING_SLACK:-5} ;;  # wall-clock bounds, as in the qemu VM
  *) echo "run_variant: unknown sanitizer '$kind'" >&2; exit 2 ;;
esac
export CCACHE_BASEDIR="$src" CCACHE_NOHASHDIR=1
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHC_SAFETY_ONLY=ON \
      -DHC_SANITIZER_TESTS=OFF "$flag" >/dev/null
cmake --build "$build" --parallel 2 >"$build/build.log" 2>&1 || { tail -n 40 "$build/build.log"; exit 1; }
# Any sanitizer report fails the test: halt_on_error and a non-zero exit code.
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$src/tests/sanitize/tsan.supp"
cd "$build"
ctest --output-on-failure -L "unit|integration" -LE "vm|slow|fuzz|sanitize" -E "$skip" -j 2 --timeout 600
