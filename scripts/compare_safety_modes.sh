#!/usr/bin/env bash
# Issue 21's side-by-side: the full simulated assembly (all four scenarios) with safety_mcu in
# the paper's bi-modal stop-go and in speed scaling, one after the other for each seed, on the
# same build. Prints one markdown row per run and keeps every run's work files.
#   scripts/compare_safety_modes.sh [--build DIR] [--seeds "1 2 3"] [--modes "bimodal scaling"]
#                                   [--out DIR] [-- DEMO_ARGS...]
# Columns: the cell summary's assembly time, STOPs (all, and those that began while a robot job
# was pending), the robot's time blocked (a job pending,
# safety_mcu in STOP or FAULT), time at reduced speed and the mean override there, operator
# resets, and verify_safety's verdict with the closest true distance while the robot moved.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build seeds="1 2 3" modes="bimodal scaling" out=
while (($#)); do
  case $1 in
    --build) build=$2; shift ;;
    --seeds) seeds=$2; shift ;;
    --modes) modes=$2; shift ;;
    --out) out=$2; shift ;;
    --) shift; break ;;
    *) echo "compare_safety_modes: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
[[ -n $out ]] || out=$(mktemp -d /tmp/hybridcell-compare.XXXXXX)
mkdir -p "$out"
echo "| seed | mode | complete | assembly s | STOPs | STOPs with a robot job pending | robot blocked s | reduced s | mean override | resets | verify | min moving distance m |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for seed in $seeds; do
  for mode in $modes; do
    work=$out/seed$seed-$mode
    "$root/scripts/demo_full_cell.sh" --build "$build" --headless --seed "$seed" --safety "mode=$mode" \
      --work "$work" "$@" >"$out/seed$seed-$mode.log" 2>&1 || true
    summary=$(sed -n 's/^summary //p' "$work/planner_host.out" 2>/dev/null || true)
    [[ -n $summary ]] || summary='{}'
    python3 - "$seed" "$mode" "$summary" "$out/seed$seed-$mode.log" <<'PY'
import json, re, sys
seed, mode, summary, log = sys.argv[1:5]
s = json.loads(summary)
text = open(log, errors="replace").read()
r = s.get("robot", {})
resets = re.search(r"operator resets of safety_mcu: (\d+)", text)
verdict = re.search(r"verify_safety result=(\w+)", text)
moving = re.search(r"min_distance_moving_m=([0-9.inf]+)", text)
def f(v, d=1):
    return ("%." + str(d) + "f") % v if isinstance(v, (int, float)) else "-"
print("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
    seed, mode, "yes" if s.get("complete") else "no", f(s.get("elapsed_s")), s.get("safety_stops", "-"),
    s.get("safety_stops_robot_pending", "-"),
    f(r.get("blocked_s")), f(r.get("reduced_s")), f(r.get("mean_reduced_fraction"), 2),
    resets.group(1) if resets else "-", verdict.group(1) if verdict else "-",
    moving.group(1) if moving else "-"))
PY
  done
done
echo "work files: $out"
