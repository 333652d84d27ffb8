#!/usr/bin/env bash
# Builds the project with a sanitizer in its own build folder and runs suites there.
# Usage: run_variant.sh SOURCE_DIR BUILD_DIR asan|tsan [safety|host|integration]
#   safety (default): the industrial PC's components (-DHC_SAFETY_ONLY=ON: protocol, safety_mcu,
#                     fieldbus, kuka_sim, impairment proxy) and their unit and integration suites.
#   host:             the full tree (planner_host with PCL, OMPL, FCL, Boost) and the `unit` suites
#                     the safety scope does not run: planning, tracking, parts, motion, world, cell,
#                     display, verify. docs/static-analysis.md "Sanitizers" lists the exclusions.
#   integration:      the full tree and the planner_host side's `integration` suites, which start
#                     real processes (planner_host, sim_world, track_humans, kuka_sim, safety_mcu)
#                     over loopback: planning, tracking end to end, parts pipeline, world, display
#                     in a browser, verify, the safety chain against the truth and the cell's
#                     scenarios. The safety scope runs the rest of that label.
set -euo pipefail
src=$(cd "$1" && pwd) build=$2 kind=$3 scope=${4:-safety}
# Under TSan (5-15x slower) the end-to-end run cannot hold safety_mcu's 4 ms cycle and 1.5 ms
# fieldbus deadline, so every attempt latches FAULT on a late answer: a timing bound, not a race.
# The threads it exercises (kuka_sim's servers, the links) run in the other suites.
skip='^$'
case "$kind" in
  # ASan runs about 2x slower: the test threads that stand in for safety_mcu's 4 ms cycle miss
  # kuka_sim's 8 ms heartbeat watchdog on a loaded machine (CI, 2026-12-24: the watchdog dropped
  # the drives in ModbusConformance's stop-2 check), so wall-clock bounds get twice the time.
  asan) flag=-DHC_SANITIZE=ON
        export HC_TIMING_SLACK=${HC_TIMING_SLACK:-2} ;;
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
  # The cell's scenarios and the safety chain against the truth are timing-bound under ASan
  # (and more so under TSan):
  # the sanitized host's data arrives older than safety_mcu's bounds, so the robot never moves
  # and the scenario never finishes (measured: docs/static-analysis.md). Their processes still run
  # sanitized, in the process runs at the end of this script.
  integration)
        only=OFF labels='integration' unwind=':fast_unwind_on_malloc=0'
        skip="$skip|^(protocol_.*|impairment_tests|test_modbus_.*|test_motion_channel|test_kuka_sim_mbpoll|test_e2e_safety_mcu|test_can_vcan|cell_scenario_tests|test_safety_chain_truth)\$"
        export HC_TIMING_SLACK=${HC_TIMING_SLACK:-3} ;;
  *) echo "run_variant: unknown scope '$scope' (safety, host or integration)" >&2; exit 2 ;;
esac
export CCACHE_BASEDIR="$src" CCACHE_NOHASHDIR=1
mkdir -p "$build"
cmake -S "$src" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DHC_SAFETY_ONLY=$only \
      -DHC_SANITIZER_TESTS=OFF "$flag" >/dev/null
exclude='vm|slow|fuzz|sanitize'
[ "$scope" = integration ] || exclude="$exclude|scenario"
cd "$build"
targets=()  # empty: everything
if [ "$scope" != safety ]; then
  targets+=(sanitizer_canary)
  # Only the selected suites' executables (and what they depend on): the full tree also holds
  # fuzzers, benches and tools, a third more PCL-heavy compiles that no suite here runs.
  while read -r name; do
    exe=$(grep -h "^add_test(\[=\[$name\]=\] " $(find . -name CTestTestfile.cmake) |
          sed -E 's/^add_test\(\[=\[[^]]*\]=\] "([^"]*)".*/\1/' || true)
    case "$exe" in "$PWD"/bin/*) targets+=("$(basename "$exe")") ;; esac
  done < <(ctest -N -L "$labels" -LE "$exclude" -E "$skip" | sed -n 's/^ *Test *#[0-9]*: //p')
  if [ "$scope" = integration ]; then
    # Integration suites start the project's programs by path: every executable in bin/ but the
    # benchmarks.
    while read -r out; do
      name=${out#bin/}
      case "$name" in bench_*|*_bench) ;; *) targets+=("$name") ;; esac
    done < <(ninja -t targets all | sed -n 's/^\(bin\/[^/:]*\): .*/\1/p')
  fi
fi
cmake --build . --parallel 2 ${targets[@]:+--target "${targets[@]}"} >build.log 2>&1 || { tail -n 40 build.log; exit 1; }
# Any sanitizer report fails the test: halt_on_error and a non-zero exit code. Suppressions hold
# only findings inside Debian's libraries, one reason per entry (tests/sanitize/*.supp).
supp=$src/tests/sanitize
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0$unwind
export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp"
# A clean run below only counts if this build, under these options, reports a planted fault of
# each kind it is trusted with (sanitizer_canary.cpp).
case "$kind" in
  asan) planted='heap-overflow:AddressSanitizer: heap-buffer-overflow
use-after-free:AddressSanitizer: heap-use-after-free
undefined:runtime error: signed integer overflow
leak:LeakSanitizer: detected memory leaks' ;;
  tsan) planted='race:ThreadSanitizer: data race' ;;
esac
while IFS=: read -r fault expected; do
  if out=$("$build/bin/sanitizer_canary" "$fault" </dev/null 2>&1); then
    echo "run_variant: the $kind build ran a planted $fault without a report: its clean runs prove nothing"
    exit 1
  elif ! grep -qF "$expected" <<<"$out"; then
    echo "run_variant: the planted $fault failed without the report '$expected':"; head -n 20 <<<"$out"
    exit 1
  fi
  echo "run_variant: the $kind build reports a planted $fault ($expected)"
done <<<"$planted"
status=0
ctest --output-on-failure -L "$labels" -LE "$exclude" -E "$skip" -j 2 --timeout 600 || status=$?
if [ "$scope" = integration ]; then
  # The whole cell (planner_host, sim_world, safety_mcu, kuka_sim) and the safety chain
  # (sim_kinects, track_humans, safety_mcu, kuka_sim) as sanitized processes with real traffic.
  # How far they get is timing; what counts is that no process reports anything. Each ends on
  # SIGTERM and exits normally, so LeakSanitizer runs in each.
  report='ERROR: (Address|Leak)Sanitizer|runtime error:|SUMMARY: (Address|Leak|UndefinedBehavior|Thread)Sanitizer|WARNING: ThreadSanitizer'
  runs=$build/sanitized-processes
  rm -rf "$runs"; mkdir -p "$runs/cell" "$runs/chain"
  "$src/scripts/demo_full_cell.sh" --build "$build" --headless --scenario 4 --start-after SHELL \
    --timeout 120 --work "$runs/cell" >"$runs/cell/demo.out" 2>&1 || true
  "$src/scripts/soak.sh" --build "$build" --seconds 30 --keep --work "$runs/chain" \
    >"$runs/chain/soak.out" 2>&1 || true
  for run in cell chain; do
    procs=$(ls "$runs/$run" | tr '\n' ' ')
    if grep -lE "$report" "$runs/$run"/* >/dev/null 2>&1; then
      echo "run_variant: sanitizer report in the $run run:"; grep -nE -A 20 "$report" "$runs/$run"/* | head -n 60
      status=1
    elif [ "$run" = cell ] && ! grep -q "^summary " "$runs/cell/planner_host.out" 2>/dev/null; then
      echo "run_variant: the cell run ended without planner_host's summary (files in $runs/cell)"; status=1
    elif [ "$run" = chain ] && ! grep -q "^soak check=logs" "$runs/chain/soak.out"; then
      echo "run_variant: the chain run did not reach its checks (files in $runs/chain)"; status=1
    else
      echo "run_variant: $run run under the sanitizer: no report in $procs"
    fi
  done
fi
exit $status
