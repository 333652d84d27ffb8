# Counts the FAULTs latched for overruns in a safety_mcu log (soak.sh, soak_cell.sh). A latched
# FAULT writes a mode line each time its reasons change, so an overrun FAULT is a mode line with
# the overrun flag (0x40) whose previous mode line lacked it. Since the reaction-time budget is
# enforced (issue 19 §4) a stall beyond it must end in FAULT: one that follows the loop's own
# `event=overrun` line (a stall it measured) within 100 ms is that required reaction ("stall");
# one without such a stall is "lone". Prints "lone stall fieldbus_fault_lines".
function hex(s,   i, v) {  # "0x..." to a number (mawk has no strtonum)
  v = 0
  for (i = 3; i <= length(s); ++i) v = v * 16 + index("0123456789abcdef", substr(s, i, 1)) - 1
  return v
}
function bit(v, b) { return int(v / b) % 2 }
/event=overrun / { for (i = 1; i <= NF; ++i) if ($i ~ /^t_us=/) { split($i, a, "="); last = a[2] + 0 } }
/event=mode / {
  f = 0; t = 0
  for (i = 1; i <= NF; ++i) {
    if ($i ~ /^faults=/) { split($i, a, "="); f = hex(a[2]) }
    if ($i ~ /^t_us=/) { split($i, a, "="); t = a[2] + 0 }
  }
  if (bit(f, 64) && !bit(prev, 64)) { if (last > 0 && t >= last && t - last <= 100000) stall++; else lone++ }
  if (bit(f, 32)) link++
  prev = f
}
END { printf "%d %d %d\n", lone, stall, link }
