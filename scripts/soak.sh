#!/usr/bin/env bash
# Soak of the simulated cell's safety chain at full rate (30 Hz skeletons per Kinect -> spheres,
# 250 Hz safety cycle, 250 Hz controller), then the checks of issue 9's "Soak":
#   - no missed deadline beyond the configured tolerance (no overrun FAULT; overruns counted),
#   - no unsafe decision (verify_safety on kuka_sim's trace and the simulated human's truth),
#   - no leak, bounded memory (RSS of every process sampled from /proc each second),
#   - every line of every log accounted for (scripts/soak_logs.awk; an unknown line fails).
#
# Usage: scripts/soak.sh [--build DIR] [--seconds N] [--work DIR] [--host CMD] [--keep]
#                        [--host-patterns FILE] [--rss-growth-kb N] [--scenario NAME]
#                        [--link-errors N]
#   --host CMD: the process between sim_kinects and safety_mcu; default track_humans. CMD is
#     run by bash with these variables set: BIN, WORK, SKEL_PORT (skeletons in), MCU_PORT
#     (safety_mcu's port), HOST_PORT (this process's port), KEY (key file), SECONDS_TOTAL.
#     So planner_host can replace track_humans without editing this script; --host-patterns
#     names a file of regexes (one a line) for the replacement's output lines.
#   --link-errors N: safety_mcu's max_consecutive_link_errors (shipped: 1, the first late Modbus
#     answer latches FAULT). A larger value turns short runs into STOP, so that on a loaded
#     machine the robot moves enough for the ground-truth check to see motion near the worker.
#   --rss-growth-kb: the memory bound, per process, from 10 s into the run to its end.
# Prints one "soak ..." summary line per check and "soak result=pass|FAIL"; exit 0 on pass.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build seconds=60 work="" keep=0 rss_growth_kb=2048 scenario=worker host_cmd="" host_patterns="" link_errors=""
while (($#)); do
  case $1 in
    --build) build=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --host) host_cmd=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --host-patterns) host_patterns=$2; shift 2 ;;
    --link-errors) link_errors=$2; shift 2 ;;
    --rss-growth-kb) rss_growth_kb=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    *) echo "soak: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ $seconds =~ ^[0-9]+$ ]] && ((seconds >= 5 && seconds <= 86400)) ||
  { echo "soak: --seconds must be an integer in 5..86400" >&2; exit 2; }
bin=$build/bin
. "$root/scripts/lib.sh"
hc_require soak 2 "$bin" kuka_sim safety_mcu track_humans sim_kinects verify_safety
[[ -n $work ]] || work=$(mktemp -d /tmp/hybridcell-soak.XXXXXX)
mkdir -p "$work"
# A reused folder starts clean (kuka_sim appends to its log).
rm -f "$work"/{kuka_sim.log,kuka_sim.out,kuka_trace.log,safety_mcu.out,safety_mcu.err,host.out} \
      "$work"/{sim_kinects.out,sim_kinects_calib.out,truth.log,rss.log,operator.log} \
      "$work"/{motion_status.log,verify.out,lines.out}
pids=()
cleanup() {
  hc_end_pids
  ((keep)) || [[ ${SOAK_FAILED:-0} == 1 ]] || rm -rf "$work"
}
trap cleanup EXIT

base=$(free_port_base 5) || exit 1
modbus=$base motion=$((base + 1)) mcu=$((base + 2)) host=$((base + 3)) skel=$((base + 4))
robot_file=$root/config/robots/kr6r900sixx.robot
conf_extra=(report_every_s=5)
[[ -z $link_errors ]] || conf_extra+=("max_consecutive_link_errors=$link_errors")
hc_safety_mcu_conf "$work" "$mcu" "$host" "$modbus" "1.9 0 0" "${conf_extra[@]}"

echo "soak: ${seconds} s, work files in $work"
sync  # earlier work's dirty pages written back before, not during, the 250 Hz loop
"$bin/kuka_sim" --robot "$robot_file" --modbus-port "$modbus" --motion-port "$motion" \
  --rt-priority 70 --log "$work/kuka_sim.log" --trace "$work/kuka_trace.log" \
  >"$work/kuka_sim.out" 2>&1 &
pids+=($!); kuka_pid=$!
sleep 0.5
"$bin/safety_mcu" --config "$work/safety_mcu.conf" --run-for "$((seconds + 5))" \
  >"$work/safety_mcu.out" 2>"$work/safety_mcu.err" &
pids+=($!); mcu_pid=$!
"$bin/sim_kinects" --scenario "$scenario" --sensors 4 --seconds 0.1 --record "$work/calib-only.rec" \
  --calibration-out "$work/sensors.json" >"$work/sim_kinects_calib.out"
export BIN=$bin WORK=$work SKEL_PORT=$skel MCU_PORT=$mcu HOST_PORT=$host KEY=$work/key \
       SECONDS_TOTAL=$((seconds + 3))
if [[ -z $host_cmd ]]; then
  host_cmd='exec "$BIN/track_humans" --calibration "$WORK/sensors.json" --listen "127.0.0.1:$SKEL_PORT"
    --publish "127.0.0.1:$MCU_PORT" --bind "127.0.0.1:$HOST_PORT" --key "$KEY" --duration "$SECONDS_TOTAL"'
  host_cmd=${host_cmd//$'\n'/ }
fi
bash -c "$host_cmd" >"$work/host.out" 2>&1 &
pids+=($!); host_pid=$!
sleep 1
"$bin/sim_kinects" --scenario "$scenario" --sensors 4 --seconds "$seconds" --send "127.0.0.1:$skel" \
  --truth "$work/truth.log" >"$work/sim_kinects.out" 2>&1 &
pids+=($!); kinects=$!

# The robot's work: swing between the intermediate location and the fixture, one job a second
# or so, for the whole run. Status lines come back on the same socket (read into a file).
exec 3<>"/dev/tcp/127.0.0.1/$motion"
cat <&3 >"$work/motion_status.log" &
pids+=($!)
for i in $(seq 1 $((seconds + 20))); do
  if ((i % 2)); then q="0.7 -1.0 1.2 0 0.6 0"; else q="-0.7 -1.3 1.5 0 0.4 0"; fi
  printf '<Job id="%d" type="move" part="" n="1"><Point q="%s" speed="0.6"/></Job>\n' "$i" "$q" >&3
done

# RSS of each process every second; the operator's reset of a latched FAULT, as demo_cell.sh.
t0=$(date +%s.%N)
since_start() { awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN { printf "%.1f", a - b }'; }
: >"$work/rss.log"
sample_rss() {
  local now; now=$(since_start)
  for pair in "kuka_sim:$kuka_pid" "safety_mcu:$mcu_pid" "host:$host_pid" "sim_kinects:$kinects"; do
    local name=${pair%%:*} pid=${pair##*:} kb
    kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
    [[ -n $kb ]] && printf 'rss t=%s proc=%s kb=%s\n' "$now" "$name" "$kb" >>"$work/rss.log"
  done
  return 0
}
: >"$work/operator.log"
while kill -0 "$kinects" 2>/dev/null; do
  sample_rss
  sleep 1
  last=$(hc_last_mode "$work/safety_mcu.out")
  if [[ "$last" == *"mode=FAULT"* && "$last" != *"reasons=0x"*"faults=0x0 "* ]]; then
    echo "operator reset t=$(since_start)" >>"$work/operator.log"
    hc_operator_reset "$bin" "$work"
  fi
done
sleep 1
exec 3>&-
# Orderly ends so every log is complete: SIGTERM lets kuka_sim close its trace.
kill -TERM "$kuka_pid" "$mcu_pid" "$host_pid" 2>/dev/null || true
for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
pids=()

fail=0
echo "-- checks"
# Unsafe decisions: the ground truth against what the robot did.
set +e
"$bin/verify_safety" --truth "$work/truth.log" --kuka "$work/kuka_trace.log" --robot "$robot_file" \
  --base "1.9 0 0 0 0 180" >"$work/verify.out" 2>&1
vrc=$?
set -e
sed 's/^/  /' "$work/verify.out" | head -n 20
if ((vrc != 0)); then echo "soak check=unsafe FAIL verify_safety exit $vrc"; fail=1
else echo "soak check=unsafe ok"; fi

# Deadlines: safety_mcu's own loop statistics (last line) and its mode log.
stats=$(tail -n 1 "$work/safety_mcu.out")
cycles=$(sed -nE 's/.*"cycles": ([0-9]+).*/\1/p' <<<"$stats")
overruns=$(sed -nE 's/.*"overruns": ([0-9]+).*/\1/p' <<<"$stats")
late_max=$(sed -nE 's/.*"lateness_max_us": ([0-9]+).*/\1/p' <<<"$stats")
# Overrun FAULTs (scripts/overrun_faults.awk): one that follows a stall the loop measured is
# the required reaction to a stall beyond the reaction-time budget (counted, reported); one
# without such a stall fails the soak.
read -r overrun_faults stall_faults link_faults < <(awk -f "$root/scripts/overrun_faults.awk" "$work/safety_mcu.out")
expect=$((seconds * 250))
if [[ -z $cycles ]] || ((cycles < expect * 95 / 100)) || ((overrun_faults > 0)); then
  echo "soak check=deadlines FAIL cycles=${cycles:-?} (>= $((expect * 95 / 100)) expected) overruns=${overruns:-?} overrun_faults=$overrun_faults stall_faults=$stall_faults"
  fail=1
else
  echo "soak check=deadlines ok cycles=$cycles overruns=$overruns lateness_max_us=$late_max overrun_faults=0 stall_faults=$stall_faults fieldbus_fault_lines=$link_faults (tolerance: max_consecutive_overruns=$(sed -nE 's/^max_consecutive_overruns = ([0-9]+).*/\1/p' "$work/safety_mcu.conf") in a row)"
fi

# Memory: RSS growth of each process from 10 s into the run to its end.
rss_report=$(awk -v lim="$rss_growth_kb" '
  { split($2, t, "="); split($3, p, "="); split($4, k, "="); n = p[2]
    if (t[2] >= 10 && !(n in first)) first[n] = k[2]
    if (t[2] >= 10) last[n] = k[2]
    if (k[2] > peak[n]) peak[n] = k[2] }
  END { bad = 0
    for (n in first) { g = last[n] - first[n]; if (g > lim) bad = 1
      printf "%s:peak=%dkB,growth=%dkB ", n, peak[n], g }
    printf "%s\n", bad ? "FAIL" : "ok" }' "$work/rss.log")
if [[ $rss_report == *FAIL ]]; then echo "soak check=memory FAIL bound=${rss_growth_kb}kB ${rss_report% FAIL}"; fail=1
else echo "soak check=memory ok bound=${rss_growth_kb}kB ${rss_report% ok}"; fi

# Every line of every log, and the expected number of the periodic ones.
logs=(kuka_sim.log kuka_sim.out kuka_trace.log safety_mcu.out safety_mcu.err host.out sim_kinects.out
      sim_kinects_calib.out truth.log rss.log operator.log motion_status.log verify.out)
if awk -v host_patterns="$host_patterns" -f "$root/scripts/soak_logs.awk" "${logs[@]/#/$work/}" \
     >"$work/lines.out"; then
  lines_ok=1
else
  lines_ok=0
fi
count_of() { sed -nE "s/^file=$1 lines=([0-9]+)$/\1/p" "$work/lines.out"; }
trace_lines=$(count_of kuka_trace.log) truth_lines=$(count_of truth.log)
reports=$(grep -c "event=report" "$work/safety_mcu.out" || true)
# kuka_sim ran ~seconds + 2.5 s at 250 Hz; the truth is 60 Hz for `seconds`; reports every 5 s.
if ((lines_ok)) && ((${trace_lines:-0} >= seconds * 250 * 95 / 100)) &&
   ((${truth_lines:-0} >= seconds * 60)) && ((reports >= seconds / 5)); then
  echo "soak check=logs ok $(tail -n 1 "$work/lines.out") trace_lines=$trace_lines truth_lines=$truth_lines reports=$reports"
else
  echo "soak check=logs FAIL trace_lines=${trace_lines:-0} (>= $((seconds * 250 * 95 / 100))) truth_lines=${truth_lines:-0} (>= $((seconds * 60))) reports=$reports (>= $((seconds / 5)))"
  grep -v '^file=' "$work/lines.out" | head -n 20
  fail=1
fi
echo "soak operator_resets=$(wc -l <"$work/operator.log") modes=\"$(awk '/event=mode/ {split($3, m, "="); if (m[2] != l) {c[m[2]]++; l = m[2]}} END {for (k in c) printf "%s:%d ", k, c[k]}' "$work/safety_mcu.out")\""
if ((fail)); then SOAK_FAILED=1; echo "soak result=FAIL (logs kept in $work)"; exit 1; fi
echo "soak result=pass"
