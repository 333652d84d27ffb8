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
# Usage: scripts/quiet_cpu.sh [INTERRUPTS_FILE]   (default /proc/interrupts; a file for tests)
# HC_RT_CPU=N in the environment is printed instead (a chosen core, or an A/B comparison).
set -uo pipefail
if [[ -n ${HC_RT_CPU:-} ]]; then
  [[ $HC_RT_CPU =~ ^[0-9]+$ ]] || { echo "quiet_cpu: HC_RT_CPU must be a CPU number, not '$HC_RT_CPU'" >&2; exit 2; }
  echo "$HC_RT_CPU"
  exit 0
fi
awk '
  NR == 1 { ncpu = NF; next }
  $1 ~ /^[0-9]+:$/ { for (i = 1; i <= ncpu; ++i) if ($(i + 1) ~ /^[0-9]+$/) n[i - 1] += $(i + 1) }
  END {
    best = 0
    for (c = 1; c < ncpu; ++c) if (n[c] < n[best]) best = c
    print best
  }' "${1:-/proc/interrupts}" 2>/dev/null || echo 0
