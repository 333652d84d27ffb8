#!/usr/bin/env bash
# The simulated cell's safety chain, end to end, on one machine:
#   sim_kinects (4 virtual Kinects watching the scripted assembly worker, real mocap timing)
#     -> track_humans (fusion, sphere model; authenticated HumanSpheres over UDP)
#     -> safety_mcu (4 ms stop-go loop) -> Modbus TCP -> kuka_sim (KR 6 R900 sixx)
# while the robot runs motion jobs. Prints a timeline of safety decisions and of what the
# simulated robot does, then a summary. Usage: scripts/demo_cell.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build}/bin
seconds=${2:-30}
. "$root/scripts/lib.sh"
hc_require demo_cell 1 "$bin" kuka_sim safety_mcu track_humans sim_kinects
work=$(mktemp -d /tmp/hybridcell-demo.XXXXXX)
pids=()
trap hc_end_pids EXIT

base=$(free_port_base 5) || exit 1
modbus=$base motion=$((base + 1)) mcu=$((base + 2)) host=$((base + 3)) skel=$((base + 4))
hc_safety_mcu_conf "$work" "$mcu" "$host" "$modbus" "1.9 0 0"

echo "== hybridcell demo: safety chain of the simulated cell, ${seconds} s, work files in $work"
"$bin/kuka_sim" --robot "$root/config/robots/kr6r900sixx.robot" --modbus-port "$modbus" \
  --motion-port "$motion" --rt-priority 70 --log "$work/kuka_sim.log" --trace "$work/kuka_trace.log" \
  >"$work/kuka_sim.out" 2>&1 &
pids+=($!)
sleep 0.5
"$bin/safety_mcu" --config "$work/safety_mcu.conf" --run-for "$((seconds + 5))" \
  >"$work/safety_mcu.out" 2>"$work/safety_mcu.err" &
pids+=($!)
"$bin/sim_kinects" --scenario worker --sensors 4 --seconds 0.1 --record "$work/calib-only.rec" \
  --calibration-out "$work/sensors.json" >/dev/null
"$bin/track_humans" --calibration "$work/sensors.json" --listen "127.0.0.1:$skel" \
  --publish "127.0.0.1:$mcu" --bind "127.0.0.1:$host" --key "$work/key" \
  --duration "$((seconds + 3))" >"$work/track_humans.out" 2>&1 &
pids+=($!)
sleep 1
"$bin/sim_kinects" --scenario worker --sensors 4 --seconds "$seconds" --send "127.0.0.1:$skel" \
  --truth "$work/truth.log" >"$work/sim_kinects.out" 2>&1 &
kinects=$!
pids+=($kinects)

# The robot stands 1.9 m along x facing the worker's table (0.6 m) and the bins behind it
# (sim/humans cell_script.hpp): while the worker picks at the bins it may run; when they place
# a part on its table or reach into its area it must stop. Its work: swing between the
# intermediate location and the assembly fixture.
exec 3<>"/dev/tcp/127.0.0.1/$motion"
for i in $(seq 1 40); do
  if ((i % 2)); then q="0.7 -1.0 1.2 0 0.6 0"; else q="-0.7 -1.3 1.5 0 0.4 0"; fi
  printf '<Job id="%d" type="move" part="" n="1"><Point q="%s" speed="0.6"/></Job>\n' "$i" "$q" >&3
done

# The operator: a latched FAULT (on a loaded machine one late Modbus answer is enough) is
# acknowledged with safety_mcu's local reset input after a second, as a person at the cell would.
mcu_pid=${pids[1]}
while kill -0 "$kinects" 2>/dev/null; do
  sleep 1
  last=$(hc_last_mode "$work/safety_mcu.out")
  if [[ "$last" == *"mode=FAULT"* && "$last" != *"reasons=0x"*"faults=0x0 "* ]]; then
    echo "operator reset at $(date +%T.%N | cut -c1-12)" >>"$work/operator.log"
    hc_operator_reset "$bin" "$work"
  fi
done
sleep 1
exec 3>&-

echo "-- what the simulated robot did (kuka_sim log; t in s since kuka_sim started)"
grep -h "event=stop_state" "$work/kuka_sim.log" |
  sed -E 's/^kuka_sim t=([0-9.]+) event=stop_state stop=([a-z0-9_]+) drives=([a-z]+).* q=(.*)$/  t=\1  \2, drives \3, q=\4/'
echo "-- safety_mcu's mode changes (t in s since safety_mcu started)"
awk '/event=mode/ {
  for (i = 1; i <= NF; ++i) { split($i, kv, "="); v[kv[1]] = kv[2] }
  if (v["mode"] == last) next
  last = v["mode"]; h = tolower(substr(v["reasons"], 3)); r = 0; why = ""
  for (i = 1; i <= length(h); ++i) r = r * 16 + index("0123456789abcdef", substr(h, i, 1)) - 1
  split("separation,no-human-data,human-data-stale,tracking-lost,rejected-frames,fieldbus,overrun,robot-state,hold-time,reset-required,startup", n, ",")
  for (b = 0; b < 11; ++b) if (int(r / 2 ^ b) % 2) why = why (why == "" ? "" : "+") n[b + 1]
  printf "  t=%7.3f  %-5s  %s  gap=%s m required=%s m\n", v["cycle"] * 0.004, v["mode"], why, v["gap_m"], v["required_m"]
}' "$work/safety_mcu.out"
[[ -f "$work/operator.log" ]] && echo "-- operator resets: $(wc -l <"$work/operator.log")"
declare -A count
for m in RUN STOP FAULT; do
  count[$m]=$(awk -v m="$m" '/event=mode/ { split($3, kv, "="); if (kv[2] != last) { if (kv[2] == m) ++c; last = kv[2] } } END { print c + 0 }' "$work/safety_mcu.out")
done
echo "-- summary: entered RUN ${count[RUN]}x, STOP ${count[STOP]}x, FAULT ${count[FAULT]}x;" \
     "loop: $(tail -n 1 "$work/safety_mcu.out")"
echo "   tracker: $(tail -n 1 "$work/track_humans.out")"
# The ground-truth check of issue 8: kuka_sim's trace against the worker's true body.
if [[ -x "$bin/verify_safety" ]]; then
  kill -TERM "${pids[0]}" 2>/dev/null || true  # kuka_sim closes its trace
  wait "${pids[0]}" 2>/dev/null || true
  echo "-- ground truth (verify_safety: robot braking whenever the true body is within the separation)"
  "$bin/verify_safety" --truth "$work/truth.log" --kuka "$work/kuka_trace.log" \
    --robot "$root/config/robots/kr6r900sixx.robot" --base "1.9 0 0 0 0 180" \
    | sed 's/^/   /' || echo "   verify_safety found a violation"
fi
