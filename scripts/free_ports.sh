# Sourced by the demo and soak scripts: free_port_base N prints a base port B such that
# B .. B+N-1 are free on this machine (no TCP or UDP socket on them in `ss`), below the kernel's
# ephemeral range, so the ports other processes get from bind(0) or connect() never take them
# between this check and the processes' own binds. Exits 1 after 100 tries.
free_port_base() {
  local n=$1 lo=20000 hi tries base p used
  hi=$(($(cut -f1 /proc/sys/net/ipv4/ip_local_port_range 2>/dev/null || echo 32768) - n))
  ((hi > lo)) || hi=32000
  used=" $(ss -Htanu 2>/dev/null | awk '{n = split($5, a, ":"); print a[n]}' | tr '\n' ' ') "
  for ((tries = 0; tries < 100; ++tries)); do
    base=$((lo + RANDOM % (hi - lo)))
    for ((p = base; p < base + n; ++p)); do
      [[ "$used" == *" $p "* ]] && continue 2
    done
    echo "$base"
    return 0
  done
  echo "free_port_base: no $n free ports in $lo..$hi" >&2
  return 1
}
