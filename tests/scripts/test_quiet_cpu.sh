#!/usr/bin/env bash
# scripts/quiet_cpu.sh on /proc/interrupts layouts: the CPU with the fewest device interrupts.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d) && trap 'rm -rf "$tmp"' EXIT
failed=0
expect() {  # expect NAME WANT FILE
  local got
  got=$("$root/scripts/quiet_cpu.sh" "$3")
  if [[ $got == "$2" ]]; then echo "ok   $1"; else echo "FAIL $1: got '$got', want '$2'"; failed=1; fi
}
cat >"$tmp/disk_on_1" <<'T'
           CPU0       CPU1
 24:          1          0  IO-APIC   5-edge      ACPI:Ged
 36:          0    6219011  PCI-MSIX-0000:00:02.0   1-edge      virtio1-req.0
 41:       3555          0  PCI-MSIX-0000:00:04.0   1-edge      virtio3-rx
LOC:    9308620    8806869   Local timer interrupts
CAL:    4136637    1063493   Function call interrupts
T
expect "the disk's CPU is avoided though the other has more timer and IPI interrupts" 0 "$tmp/disk_on_1"
cat >"$tmp/disk_on_0" <<'T'
           CPU0       CPU1       CPU2       CPU3
 36:     900000         10        500          4
 37:          0         50        100          2
LOC:          1    9999999    9999999    9999999   Local timer interrupts
ERR:          0
T
expect "the quietest of four CPUs" 3 "$tmp/disk_on_0"
printf '           CPU0       CPU1       CPU2\n 36:   9   3   3  virtio\n' >"$tmp/tie"
expect "a tie goes to the lowest number" 1 "$tmp/tie"
printf '           CPU0\n 36:   5  virtio\n' >"$tmp/one"
expect "a machine with one CPU" 0 "$tmp/one"
expect "an unreadable file" 0 "$tmp/none"
HC_RT_CPU=1 expect "a core chosen in the environment" 1 "$tmp/disk_on_1"
if HC_RT_CPU=x "$root/scripts/quiet_cpu.sh" 2>/dev/null; then echo "FAIL a chosen core that is not a number is accepted"; failed=1
else echo "ok   a chosen core that is not a number is refused"; fi
others() {  # others NAME WANT FILE
  local got
  got=$("$root/scripts/quiet_cpu.sh" --others "$3")
  if [[ $got == "$2" ]]; then echo "ok   $1"; else echo "FAIL $1: got '$got', want '$2'"; failed=1; fi
}
others "the other CPU of two, for the cell's other processes" 1 "$tmp/disk_on_1"
others "the other CPUs of four" 0,1,2 "$tmp/disk_on_0"
others "no other CPU on a machine with one" "" "$tmp/one"
HC_RT_CPU=1 others "the others of a core chosen in the environment" 0 "$tmp/disk_on_1"
printf '           CPU0       CPU2\n 36:   9   3  virtio\n' >"$tmp/gap"
expect "the header's CPU numbers, not the column's" 2 "$tmp/gap"
others "the others by the header's numbers" 0 "$tmp/gap"
exit $failed
