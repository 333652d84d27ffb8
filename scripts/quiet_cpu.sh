#!/usr/bin/env bash
# Prints the CPU that has served the fewest device interrupts since boot, for safety_mcu's `cpu`
# on a machine without an isolated core (a developer's PC, the CI VM).
#
# Why: interrupt handlers and their softirqs run before any SCHED_FIFO task on their CPU. On the
# 2-core CI VM the disk's interrupts all go to CPU 1 (6.2 million in 3 h), and safety_mcu pinned
# there overran its 4 ms cycle 3 to 6 times as often as on CPU 0 under the same disk load
# (docs/reliability.md, "Soak"). On the industrial PC the core is isolated and the shipped
# configuration names it; this helper is only for the scripts that run the simulated cell.
#
# Counts the numbered lines of /proc/interrupts (devices; not the per-CPU timer, IPI or
# rescheduling rows, which every CPU has); a tie goes to the lowest number. Prints 0 when the
# file cannot be read or lists one CPU.
# With --others: the other CPUs of the file's header instead, comma-separated (empty with one
# CPU), for `taskset -c` of the cell's non-real-time processes, so that safety_mcu's core runs
# only safety_mcu, as an isolated core would (docs/reliability.md, "Soak").
# Usage: scripts/quiet_cpu.sh [--others] [INTERRUPTS_FILE]   (default /proc/interrupts)
# HC_RT_CPU=N in the environment is taken as the chosen core (an A/B comparison).
set -uo pipefail
others=0
[[ ${1:-} == --others ]] && { others=1; shift; }
file=${1:-/proc/interrupts}
if [[ -n ${HC_RT_CPU:-} && ! $HC_RT_CPU =~ ^[0-9]+$ ]]; then
  echo "quiet_cpu: HC_RT_CPU must be a CPU number, not '$HC_RT_CPU'" >&2
  exit 2
fi
awk -v chosen="${HC_RT_CPU:-}" -v others="$others" '
  NR == 1 { ncpu = NF; for (i = 1; i <= NF; ++i) id[i - 1] = substr($i, 4) + 0; next }
  $1 ~ /^[0-9]+:$/ { for (i = 1; i <= ncpu; ++i) if ($(i + 1) ~ /^[0-9]+$/) n[i - 1] += $(i + 1) }
  END {
    if (ncpu == 0) { ncpu = 1; id[0] = 0 }
    best = 0
    for (c = 1; c < ncpu; ++c) if (n[c] < n[best]) best = c
    rt = chosen != "" ? chosen + 0 : id[best]
    if (!others) { print rt; exit }
    list = ""
    for (c = 0; c < ncpu; ++c) if (id[c] != rt) list = list (list == "" ? "" : ",") id[c]
    print list
  }' "$file" 2>/dev/null || { ((others)) && echo "" || echo "${HC_RT_CPU:-0}"; }
