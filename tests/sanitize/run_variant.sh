#!/usr/bin/env bash
# Builds the project with a sanitizer in its own build folder and runs suites there.
# Usage: run_variant.sh SOURCE_DIR BUILD_DIR asan|tsan [safety|host]
#   safety (default): the industrial PC's components (-DHC_SAFETY_ONLY=ON: protocol, safety_mcu,
#                     fieldbus, kuka_sim, impairment proxy) and their unit and integration suites.
#   host:             the full tree (planner_host with PCL, OMPL, FCL, Boost) and the `unit` suites
#                     the safety scope does not run: planning, tracking, parts, motion, world, cell,
#                     display, verify. docs/static-analysis.md "Sanitizers" lists the exclusions.
set -euo pipefail
src=$(cd "$1" && pwd) build=$2 kind=$3 scope=${4:-safety}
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
case "$scope" in
  safety) only=ON labels='unit|integration' unwind='' ;;
  # The safety scope's unit suites (protocol, safety_mcu, fieldbus map, controller model) are
  # left to it; everything else labelled unit is the planner_host side.
  # Debian's PCL, OpenNI2 and OMPL have no frame pointers: the slow unwinder gives leak reports a
  # stack the suppressions can match (lsan.supp).
  host) only=OFF labels='unit' unwind=':fast_unwind_on_malloc=0'
        skip="$skip|^(protocol_.*|safety_.*|test_fieldbus_map|test_controller_model)\$" ;;
  *) echo "run_variant: unknown scope '$scope' (safety or host)" >&2; exit 2 ;;
esac
export CCACHE_BASEDIR="$src" CCACHE_NOHASHDIR=1
mkdir -p "$build"
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DHC_SAFETY_ONLY=$only \
      -DHC_SANITIZER_TESTS=OFF "$flag" >/dev/null
exclude='vm|slow|fuzz|sanitize|scenario'
cd "$build"
targets=()  # empty: everything
if [ "$scope" = host ]; then
  # Only the selected suites' executables (and what they depend on): the full tree also holds
  # fuzzers, benches and tools, a third more PCL-heavy compiles that no suite here runs.
  while read -r name; do
    exe=$(grep -h "^add_test(\[=\[$name\]=\] " $(find . -name CTestTestfile.cmake) |
          sed -E 's/^add_test\(\[=\[[^]]*\]=\] "([^"]*)".*/\1/' || true)
    case "$exe" in "$PWD"/bin/*) targets+=("$(basename "$exe")") ;; esac
  done < <(ctest -N -L "$labels" -LE "$exclude" -E "$skip" | sed -n 's/^ *Test *#[0-9]*: //p')
fi
cmake --build . --parallel 2 ${targets[@]:+--target "${targets[@]}"} >build.log 2>&1 || { tail -n 40 build.log; exit 1; }
# Any sanitizer report fails the test: halt_on_error and a non-zero exit code. Suppressions hold
# only findings inside Debian's libraries, one reason per entry (tests/sanitize/*.supp).
supp=$src/tests/sanitize
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0$unwind
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
ctest --output-on-failure -L "$labels" -LE "$exclude" -E "$skip" -j 2 --timeout 600
