#!/usr/bin/env bash
# The main job (issue 8): the whole simulated hybrid cell on one machine.
#   kuka_sim (KR 6 R900 sixx controller) <-Modbus- safety_mcu <-HumanSpheres/RobotPlan- planner_host
#   planner_host -motion jobs-> kuka_sim;  sim_world (the worker who reads the display, the parts,
#   the skeleton Kinects, the control points' depth sensors) <-> planner_host
# runs the jet-engine assembly with the scenarios of issue 8, prints the timeline and a summary,
# then checks the ground truth (verify_safety) and replays the event log.
#
# Usage: scripts/demo_full_cell.sh [--build DIR] [--scenario all|1|2|3|4|none] [--start-after PART]
#                                  [--headless] [--timeout S] [--link-errors N] [--work DIR] [--hw]
#                                  [--safety KEY=VALUE]... [--seed N] [--mcap FILE] [--dds]
#   --headless  do not open a browser (the display is served either way; its URL is printed)
#   --work DIR  keep the work files (logs, traces, event log) in DIR instead of a new /tmp folder;
#               DIR/result then holds "host=RC verify=RC replay=RC" (tests/integration read it)
#   --safety KEY=VALUE  sets one key of safety_mcu's configuration for this run (e.g. mode=bimodal;
#               keys and values: docs/safety.md "Configuration"); may be given more than once
#   --seed N    the simulated world's seed (default 1: the worker's timing, the scans' noise)
#   --mcap FILE planner_host also records the session as MCAP (docs/recording.md)
#   --dds       every skeleton Kinect gets its own sensor PC: one sensor_node per Kinect takes that
#               Kinect's frames from sim_world and publishes them over Cyclone DDS, and planner_host
#               subscribes (--dds-domain, a domain of this run's own) and publishes the cell's state
#               there; each control point's depth sensors answer the host's scan requests through
#               a scan_node (--dds-scans) (docs/distributed.md). The safety channel stays the UDP
#               protocol.
#   --hw        real hardware: only planner_host, with config/cell/jet_engine_hw.json (OpenNI2
#               depth sensors, the KR C4's motion channel, the real safety_mcu); no simulators.
#   --hw-sim    the hardware cell's configuration (config/cell/jet_engine_hw.json: no confirmation
#               timer, the KR C4 profile) with kuka_sim and sim_world standing in for the robot and
#               the room: the simulated worker does the work but does not tap the screen; every
#               "Done" must be tapped on the display (by you, or by tests/integration's Chromium).
#               The worker's taps are listed in WORK/taps as they fall due (hc_hw_sim_config).
# Exit status: 0 assembly complete, ground truth held and the replay matched; 1 otherwise.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build scenario=all start_after="" headless=0 timeout=600 hw=0 hw_sim=0 work=
# Every process shares one 2-core machine here, where runs of up to 6 failed 4 ms fieldbus
# cycles were measured under load; safety_mcu judges up to 7 from the last good state and adds
# the 28 ms to its reaction time (docs/safety.md, "Tolerated link errors").
link_errors=8
safety_set=()
seed=1
mcap=()
dds=0
while (($#)); do
  case $1 in
    --build) build=$2; shift ;;
    --scenario) scenario=$2; shift ;;
    --start-after) start_after=$2; shift ;;
    --headless) headless=1 ;;
    --timeout) timeout=$2; shift ;;
    --link-errors) link_errors=$2; shift ;;
    --work) work=$2; shift ;;
    --safety) safety_set+=("$2"); shift ;;
    --seed) seed=$2; shift ;;
    --mcap) mcap=(--mcap "$2"); shift ;;
    --dds) dds=1 ;;
    --hw) hw=1 ;;
    --hw-sim) hw_sim=1 ;;
    *) echo "demo_full_cell: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
bin=$build/bin
. "$root/scripts/lib.sh"
if ((hw)); then
  hc_require demo_full_cell 1 "$bin" planner_host
  echo "== hybridcell on real hardware: planner_host with config/cell/jet_engine_hw.json (see docs/operation.md)"
  exec "$bin/planner_host" --config "$root/config/cell/jet_engine_hw.json" --log "cell-$(date +%Y%m%d-%H%M%S).jsonl"
fi
hc_require demo_full_cell 1 "$bin" kuka_sim safety_mcu planner_host sim_world verify_safety
((dds)) && hc_require demo_full_cell 1 "$bin" sensor_node scan_node
if [[ -n "$work" ]]; then mkdir -p "$work"; else work=$(mktemp -d /tmp/hybridcell-cell.XXXXXX); fi
pids=()
trap hc_end_pids EXIT

# With --dds, up to 8 more: one per sensor_node.
base=$(free_port_base $((dds ? 15 : 7))) || exit 1
modbus=$base motion=$((base + 1)) mcu=$((base + 2)) host=$((base + 3)) skel=$((base + 4)) scan=$((base + 5))
display=$((base + 6))
hc_safety_mcu_conf "$work" "$mcu" "$host" "$modbus" "1.9 0 0.8" \
  "max_consecutive_link_errors=$link_errors" "${safety_set[@]}"
config=$root/config/cell/jet_engine_sim.json
taps=()
if ((hw_sim)); then
  config=$work/cell_hw_sim.json
  hc_hw_sim_config "$config"
  : >"$work/taps"
  taps=(--taps "$work/taps")
fi
after=()
[[ -n "$start_after" ]] && after=(--start-after "$start_after")

# The controller powers on with the arm in the cell's home posture, where planner_host's first
# transfer starts.
home_q=$(tr -d ' \n' <"$config" | sed -n 's/.*"home_q_rad":\[\([^]]*\)\].*/\1/p')
[[ -n "$home_q" ]] || { echo "demo_full_cell: no robot.home_q_rad in $config" >&2; exit 1; }

# safety_mcu's core runs safety_mcu alone, as an isolated core would: planner_host and sim_world,
# the cell's heavy non-real-time processes, run on the other cores (docs/reliability.md, "Soak":
# on the 2-core VM, 3 overruns in a full run instead of 37 to 173). Not where taskset refuses.
host_cpus=$("$root/scripts/quiet_cpu.sh" --others)
confine=()
if [[ -n $host_cpus ]] && taskset -c "$host_cpus" true 2>/dev/null; then confine=(taskset -c "$host_cpus"); fi
echo "== hybridcell: the simulated jet-engine cell, scenario $scenario, work files in $work"
"$bin/kuka_sim" --robot "$root/config/robots/kr6r900sixx.robot" --modbus-port "$modbus" \
  --initial-q "$home_q" \
  --motion-port "$motion" --rt-priority 70 --log "$work/kuka_sim.log" --trace "$work/kuka_trace.log" \
  >"$work/kuka_sim.out" 2>&1 &
sim_pid=$!
pids+=($sim_pid)
sleep 0.5
# A process that could not start (a port taken meanwhile, a bad file) ends the run at once, with
# its message, instead of a cell that waits for a robot that is not there.
alive() {  # alive PID NAME LOG
  kill -0 "$1" 2>/dev/null && return 0
  echo "demo_full_cell: $2 exited at start-up:" >&2
  tail -n 5 "$3" >&2
  exit 1
}
alive "$sim_pid" kuka_sim "$work/kuka_sim.out"
"$bin/safety_mcu" --config "$work/safety_mcu.conf" >"$work/safety_mcu.out" 2>"$work/safety_mcu.err" &
mcu_pid=$!
pids+=($mcu_pid)
# --dds: the sensor PCs, one sensor_node per Kinect of the cell's skeleton-sensor file, each
# listening for its own Kinect's frames (sim_world --sensor-to) on a port of this run.
dds_host=() sensor_to=()
if ((dds)); then
  # Below 101: Cyclone's ports (7400 + 250 x domain + ...) then stay under Linux's ephemeral
  # range (32768 on), where any socket of the machine may hold one.
  domain=$((1 + $$ % 100))
  sensors_file=$root/config/cell/$(tr -d '\n' <"$root/config/cell/jet_engine_sim.json" |
    sed -n 's/.*"skeleton_sensors": *"\([^"]*\)".*/\1/p')
  ids=$(grep -o '"id": *[0-9]*' "$sensors_file" | grep -o '[0-9]*$')
  [[ -n "$ids" ]] || { echo "demo_full_cell: no sensor ids in $sensors_file" >&2; exit 1; }
  k=7
  for id in $ids; do
    ((k < 15)) || { echo "demo_full_cell: --dds runs at most 8 sensor nodes" >&2; exit 1; }
    "${confine[@]}" "$bin/sensor_node" --sensor "$id" --listen "127.0.0.1:$((base + k))" \
      --domain "$domain" >"$work/sensor_node_$id.out" 2>&1 &
    pids+=($!)
    sensor_to+=(--sensor-to "$id=127.0.0.1:$((base + k))")
    k=$((k + 1))
  done
  # The control points' depth PCs: a scan_node each, answering over DDS from sim_world's scans.
  for cp in cp1 cp2; do
    "${confine[@]}" "$bin/scan_node" --control-point "$cp" --scan-server "127.0.0.1:$scan" \
      --domain "$domain" >"$work/scan_node_$cp.out" 2>&1 &
    pids+=($!)
  done
  dds_host=(--dds-domain "$domain" --dds-scans)
  echo "-- sensor PCs over DDS: domain $domain, sensor_node for sensors $(echo $ids), scan_node for cp1 cp2"
fi
"${confine[@]}" "$bin/planner_host" --config "$config" --key "$work/key" --log "$work/cell.jsonl" --scenario "$scenario" \
  --endpoint "safety_mcu=127.0.0.1:$mcu" --endpoint "host_bind=127.0.0.1:$host" \
  --endpoint "motion=127.0.0.1:$motion" --endpoint "scan=127.0.0.1:$scan" \
  --endpoint "skeleton_listen=127.0.0.1:$skel" --endpoint "display_bind=127.0.0.1:$display" \
  "${after[@]}" "${mcap[@]}" "${dds_host[@]}" $( ((headless)) && echo --headless) >"$work/planner_host.out" 2>"$work/planner_host.err" &
host_pid=$!
pids+=($host_pid)
for _ in $(seq 1 600); do
  grep -q "display=" "$work/planner_host.out" 2>/dev/null && break
  kill -0 "$host_pid" 2>/dev/null || { cat "$work/planner_host.err" >&2; exit 1; }
  sleep 0.1
done
alive "$mcu_pid" safety_mcu "$work/safety_mcu.err"
url=$(sed -n 's/^planner_host: display=\([^ ]*\).*/\1/p' "$work/planner_host.out")
echo "-- operator display: $url"
((hw_sim)) && echo "-- hardware configuration: every human step waits for \"Done\" on that page (due taps: $work/taps)"
if ((!headless)) && command -v xdg-open >/dev/null && [[ -n "${DISPLAY:-}" ]]; then xdg-open "$url" >/dev/null 2>&1 || true; fi
"${confine[@]}" "$bin/sim_world" --config "$config" --scenario "$scenario" --seed "$seed" --skeleton-to "127.0.0.1:$skel" \
  --scan-port "$scan" --display-url "ws://127.0.0.1:$display/ws" --truth "$work/truth.log" \
  --log "$work/world.log" "${after[@]}" "${taps[@]}" "${sensor_to[@]}" >"$work/sim_world.out" 2>&1 &
world_pid=$!
pids+=($world_pid)
sleep 0.5
alive "$world_pid" sim_world "$work/sim_world.out"

# Timeline as it happens; a latched safety FAULT is acknowledged after a second with
# safety_mcu's local reset input, as the person at the cell would.
tail -n +1 -f "$work/planner_host.out" --pid "$host_pid" 2>/dev/null | grep --line-buffered "^cell t=" &
tailer=$!
deadline=$((SECONDS + timeout))
while kill -0 "$host_pid" 2>/dev/null && ((SECONDS < deadline)); do
  sleep 1
  last=$(hc_last_mode "$work/safety_mcu.out")
  if [[ "$last" == *"mode=FAULT"* ]]; then
    echo "operator reset at $(date +%T)" >>"$work/operator.log"
    hc_operator_reset "$bin" "$work"
  fi
done
kill -TERM "$host_pid" 2>/dev/null || true
wait "$host_pid" 2>/dev/null && host_rc=0 || host_rc=$?
kill "$tailer" 2>/dev/null || true
kill -TERM "${pids[0]}" 2>/dev/null || true  # kuka_sim closes its trace
sleep 0.5

status=0
summary=$(sed -n 's/^summary //p' "$work/planner_host.out")
echo "-- summary: $summary"
[[ -f "$work/operator.log" ]] && echo "   operator resets of safety_mcu: $(wc -l <"$work/operator.log")"
((host_rc == 0)) || { echo "   the assembly did not complete (planner_host exit $host_rc)"; status=1; }
echo "-- ground truth (verify_safety: braking whenever the true body is within the separation, at rest before contact)"
verify_rc=0
"$bin/verify_safety" --truth "$work/truth.log" --kuka "$work/kuka_trace.log" \
  --robot "$root/config/robots/kr6r900sixx.robot" --base "1.9 0 0.8 0 0 180" \
  >"$work/verify.out" 2>&1 || verify_rc=$?
sed 's/^/   /' "$work/verify.out"
((verify_rc == 0)) || { echo "   verify_safety found a violation"; status=1; }
echo "-- replay of the event log"
replay_rc=0
"$bin/planner_host" --replay "$work/cell.jsonl" >"$work/replay.out" 2>&1 || replay_rc=$?
sed 's/^/   /' "$work/replay.out"
((replay_rc == 0)) || status=1
echo "host=$host_rc verify=$verify_rc replay=$replay_rc" >"$work/result"
exit $status
