#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the simulated hybrid cell end to end
# (scripts/demo_full_cell.sh): kuka_sim, safety_mcu, planner_host and sim_world assemble the jet
# engine with issue 8's four scenarios, print the timeline, the summary, the ground-truth check
# and the replay of the event log.
# Usage: run-demo.sh [--scenario all|1|2|3|4] [--headless] [--hw] [--start-after PART]
#        run-demo.sh --safety-chain [SECONDS]   (the safety chain and protocol demos)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
scripts/setup.sh
scripts/build.sh
if [[ "${1:-}" == "--safety-chain" ]]; then
  scripts/demo_cell.sh build "${2:-30}"
  echo
  echo "== the host <-> safety_mcu protocol with every black-channel fault injected once"
  exec scripts/demo_protocol.sh build
fi
exec scripts/demo_full_cell.sh --build build "$@"
