#!/usr/bin/env bash
# Soak of the whole simulated cell (issue 9, "Soak"): planner_host, safety_mcu, kuka_sim and
# sim_world at full rate through complete assemblies (the main job, scripts/demo_full_cell.sh),
# then soak.sh's checks on what the run left behind:
#   - result:    the product is complete, verify_safety holds the ground truth, the replay matches
#                (demo_full_cell.sh's own verdict);
#   - deadlines: safety_mcu's loop statistics: at least 95 % of 250 Hz over its life, no FAULT
#                latched for overruns (max_consecutive_overruns in a row, the configured tolerance;
#                --overrun-faults N tolerates N of them, for a shared machine that cannot hold
#                4 ms, see docs/reliability.md);
#   - spheres:   HumanSpheres accepted by safety_mcu at >= 30 Hz in every report interval;
#   - memory:    the RSS of every process stops growing: the last sixth of the run after
#                warm-up against the highest of the sixths before it (medians) within
#                --rss-growth-kb (2048 kB),
#                and its peak under --rss-peak-mb (512 MB);
#   - logs:      every line of every file of the run matches a known format of that file
#                (scripts/soak_logs.awk); a file nobody knows fails too.
#
# Usage: scripts/soak_cell.sh [--build DIR] [--runs N] [--scenario all|1|2|3|4|none]
#                             [--start-after PART] [--timeout S] [--rss-growth-kb N] [--rss-peak-mb N]
#                             [--warmup-s S] [--overrun-faults N] [--work DIR] [--keep]
#        scripts/soak_cell.sh --check RUN_DIR [--rss-growth-kb N] [--rss-peak-mb N] [--warmup-s S]
#                             [--overrun-faults N]
#   --runs N        N assemblies one after another, each with fresh processes and all checks
#                   (the longer run; CI runs one)
#   --warmup-s S    memory is compared from S seconds after a process appeared (default 30:
#                   planner_host builds its part models and learns CP1's reference first)
#   --check RUN_DIR the checks alone, on the folder of a run kept with --keep (WORK/runN): how
#                   tests/soak/test_cell_soak.cpp shows that each check fails on its fault
# Prints one "soak ..." line per check and run, then "soak result=pass|FAIL"; exit 0 on pass.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build runs=1 scenario=all start_after="" timeout=900 rss_growth_kb=2048 rss_peak_mb=512 warmup_s=30 work="" keep=0
check_dir="" overrun_faults_ok=0
while (($#)); do
  case $1 in
    --build) build=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --start-after) start_after=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --rss-growth-kb) rss_growth_kb=$2; shift 2 ;;
    --rss-peak-mb) rss_peak_mb=$2; shift 2 ;;
    --warmup-s) warmup_s=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --check) check_dir=$2; shift 2 ;;
    --overrun-faults) overrun_faults_ok=$2; shift 2 ;;
    *) echo "soak_cell: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ $overrun_faults_ok =~ ^[0-9]+$ ]] || { echo "soak_cell: --overrun-faults must be an integer >= 0" >&2; exit 2; }
for v in runs timeout rss_growth_kb rss_peak_mb warmup_s; do
  [[ ${!v} =~ ^[0-9]+$ ]] && ((${!v} >= 1 && ${!v} <= 86400)) ||
    { echo "soak_cell: --${v//_/-} must be an integer in 1..86400" >&2; exit 2; }
done
if [[ -n $check_dir ]]; then
  [[ -f $check_dir/rss.log ]] || { echo "soak_cell: $check_dir holds no run (no rss.log)" >&2; exit 2; }
fi
failed=0
if [[ -z $check_dir ]]; then
  [[ -n $work ]] || work=$(mktemp -d /tmp/hybridcell-soak-cell.XXXXXX)
  mkdir -p "$work"
  cleanup() { ((keep)) || ((failed)) || rm -rf "$work"; }
  trap cleanup EXIT
fi
after=()
[[ -n $start_after ]] && after=(--start-after "$start_after")
names=(kuka_sim safety_mcu planner_host sim_world)

# One run: the demo in the background, RSS of its four processes every second.
soak_run() {  # soak_run DIR
  local dir=$1 t0 demo now pid comm kb
  rm -rf "$dir"; mkdir -p "$dir"
  # The build's and earlier tests' dirty pages are written back now, not as interrupt load
  # during the run's 250 Hz loop.
  sync
  t0=$(date +%s.%N)
  "$root/scripts/demo_full_cell.sh" --build "$build" --headless --scenario "$scenario" "${after[@]}" \
    --timeout "$timeout" --work "$dir" >"$dir/demo.out" 2>&1 &
  demo=$!
  : >"$dir/rss.log"
  while kill -0 "$demo" 2>/dev/null; do
    now=$(awk -v a="$(date +%s.%N)" -v b="$t0" 'BEGIN { printf "%.1f", a - b }')
    # The cell's processes are the ones whose arguments name this run's folder.
    for pid in $(pgrep -f -- "$dir/" || true); do
      comm=$(cat "/proc/$pid/comm" 2>/dev/null || true)
      [[ " ${names[*]} " == *" $comm "* ]] || continue
      kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
      [[ -n $kb ]] && printf 'rss t=%s proc=%s kb=%s\n' "$now" "$comm" "$kb" >>"$dir/rss.log"
    done
    sleep 1
  done
  wait "$demo" || true
}

# The checks of one run; prints its lines and returns 1 on any failure.
soak_check() {  # soak_check DIR RUN
  local dir=$1 run=$2 bad=0 line
  line=$(cat "$dir/result" 2>/dev/null || echo "missing")
  if [[ $line == "host=0 verify=0 replay=0" ]]; then
    echo "soak run=$run check=result ok $line $(sed -n 's/^-- summary: .*"elapsed_s":\([0-9.]*\).*/elapsed_s=\1/p' "$dir/demo.out")"
  else
    echo "soak run=$run check=result FAIL $line (host: 0 = product complete; verify: ground truth; replay)"
    bad=1
  fi

  # Deadlines: the loop's own statistics (safety_mcu's last line) against its life in rss.log.
  local stats cycles overruns late_max life overrun_faults=0 link_faults=0 hex
  stats=$(tail -n 1 "$dir/safety_mcu.out" 2>/dev/null || true)
  cycles=$(sed -nE 's/.*"cycles": ([0-9]+).*/\1/p' <<<"$stats")
  overruns=$(sed -nE 's/.*"overruns": ([0-9]+).*/\1/p' <<<"$stats")
  late_max=$(sed -nE 's/.*"lateness_max_us": ([0-9]+).*/\1/p' <<<"$stats")
  life=$(awk '$3 == "proc=safety_mcu" { split($2, t, "="); if (first == "") first = t[2]; last = t[2] }
              END { printf "%d", (last - first) }' "$dir/rss.log")
  # A latched FAULT writes a mode line each time its reasons change (a person's distance comes
  # and goes while it waits for the reset): an overrun FAULT is a mode line with the overrun
  # flag whose previous mode line lacked it, not every such line. Since the reaction-time
  # budget is enforced (issue 19 §4) a stall beyond it must end in FAULT: an overrun FAULT that
  # follows the loop's own overrun line (a stall it measured) within 100 ms is that required
  # reaction (`stall_faults`, reported); only one without such a stall counts against the
  # tolerance.
  local counts stall_faults=0
  counts=$(awk -f "$root/scripts/overrun_faults.awk" "$dir/safety_mcu.out")
  read -r overrun_faults stall_faults link_faults <<<"$counts"
  # rss.log brackets the life to a second either way; the first second is start-up.
  local expect=$(((life > 2 ? life - 2 : 0) * 250 * 95 / 100))
  if [[ -z $cycles ]] || ((cycles < expect)) || ((overrun_faults > overrun_faults_ok)); then
    echo "soak run=$run check=deadlines FAIL cycles=${cycles:-?} (>= $expect for ${life} s) overrun_faults=$overrun_faults (<= $overrun_faults_ok) stall_faults=$stall_faults"
    bad=1
  else
    echo "soak run=$run check=deadlines ok cycles=$cycles life_s=$life overruns=$overruns lateness_max_us=$late_max overrun_faults=$overrun_faults (<= $overrun_faults_ok) stall_faults=$stall_faults fieldbus_fault_lines=$link_faults"
  fi

  # HumanSpheres accepted in each report interval but the first (planner_host starting) and a
  # last one cut short by the end of the run.
  local rate
  rate=$(awk '/event=report/ {
      c = $0; sub(/.*cycles=/, "", c); sub(/ .*/, "", c)
      s = $0; sub(/.*spheres=/, "", s); sub(/ .*/, "", s)
      if (n++ > 0 && c > pc) { hz = (s - ps) / ((c - pc) / 250.0); if (min == "" || hz < min) min = hz }
      pc = c; ps = s }
    END { if (min == "") print "none"; else printf "%.1f", min }' "$dir/safety_mcu.out")
  if [[ $rate == none ]] || awk -v r="$rate" 'BEGIN { exit !(r < 30) }'; then
    echo "soak run=$run check=spheres FAIL min_rate_hz=$rate (>= 30 per report interval)"
    bad=1
  else
    echo "soak run=$run check=spheres ok min_rate_hz=$rate"
  fi

  # Memory: a process may step up when the cell meets new work (sim_world by 23 MB when it first
  # renders a big part, planner_host by 2 MB), so the bound is on growth that goes on: the median
  # of the last sixth of the samples after warm-up against the highest median of the five sixths
  # before it. A leak per frame or per scan makes new highs there; memory that malloc gave back
  # and took again (planner_host 206 -> 201 -> 206 MB) does not. The peak must stay under
  # --rss-peak-mb.
  local mem
  mem=$(awk -v lim="$rss_growth_kb" -v cap="$rss_peak_mb" -v warm="$warmup_s" '
    function median(n, from, to,   i, j, m, v, a) {
      m = 0
      for (i = from; i <= to; ++i) {  # insertion sort of at most a few hundred samples
        v = kb[n, i]; j = m++
        while (j > 0 && a[j - 1] > v) { a[j] = a[j - 1]; --j }
        a[j] = v }
      return a[int((m - 1) / 2)] }
    { split($2, t, "="); split($3, p, "="); split($4, k, "="); n = p[2]
      if (!(n in start)) start[n] = t[2]
      if (t[2] - start[n] >= warm) { c = ++cnt[n]; kb[n, c] = k[2] }
      if (k[2] > peak[n]) peak[n] = k[2] }
    END { bad = 0; for (n in peak) {
        if (cnt[n] < 6) { printf "%s:shorter_than_warmup ", n; bad = 1; continue }
        sixth = int(cnt[n] / 6)
        m2 = median(n, cnt[n] - sixth + 1, cnt[n]); m1 = ""
        for (b = 2; b <= 6; ++b) { v = median(n, cnt[n] - b * sixth + 1, cnt[n] - (b - 1) * sixth); if (m1 == "" || v > m1) m1 = v }
        g = m2 - m1; if (g > lim || peak[n] > cap * 1024) bad = 1
        printf "%s:peak=%dkB,end=%dkB,growth_at_end=%dkB ", n, peak[n], m2, g }
      printf "%s\n", bad ? "FAIL" : "ok" }' "$dir/rss.log")
  if [[ $mem == *FAIL ]]; then echo "soak run=$run check=memory FAIL bound=${rss_growth_kb}kB,${rss_peak_mb}MB ${mem% FAIL}"; bad=1
  else echo "soak run=$run check=memory ok bound=${rss_growth_kb}kB,${rss_peak_mb}MB ${mem% ok}"; fi

  # Every line of every file the run wrote (the key and the generated config are not logs).
  local files=() f
  for f in "$dir"/*; do
    case ${f##*/} in key|safety_mcu.conf|lines.out) ;; *) files+=("$f") ;; esac
  done
  # kuka_sim traces every 4 ms cycle: a trace short of its life lost lines.
  local kuka_life trace_lines
  kuka_life=$(awk '$3 == "proc=kuka_sim" { split($2, t, "="); if (first == "") first = t[2]; last = t[2] }
                   END { printf "%d", (last - first) }' "$dir/rss.log")
  local lines_rc=0
  awk -f "$root/scripts/soak_logs.awk" "${files[@]}" >"$dir/lines.out" || lines_rc=$?
  trace_lines=$(sed -nE 's/^file=kuka_trace.log lines=([0-9]+)$/\1/p' "$dir/lines.out")
  if ((lines_rc == 0)) && ((${trace_lines:-0} >= (kuka_life > 2 ? kuka_life - 2 : 0) * 250 * 95 / 100)); then
    echo "soak run=$run check=logs ok $(tail -n 1 "$dir/lines.out") trace_lines=$trace_lines"
  else
    echo "soak run=$run check=logs FAIL $(tail -n 1 "$dir/lines.out") trace_lines=${trace_lines:-0} (>= 95 % of 250 Hz over ${kuka_life} s)"
    grep -v '^file=' "$dir/lines.out" | head -n 20
    bad=1
  fi
  return $bad
}

if [[ -n $check_dir ]]; then
  if soak_check "$check_dir" check; then echo "soak result=pass"; exit 0; fi
  echo "soak result=FAIL"; exit 1
fi
echo "soak_cell: $runs run(s) of scenario $scenario, work files in $work"
for run in $(seq 1 "$runs"); do
  soak_run "$work/run$run"
  soak_check "$work/run$run" "$run" || failed=1
done
if ((failed)); then echo "soak result=FAIL (work files kept in $work)"; exit 1; fi
echo "soak result=pass"
