#!/usr/bin/env bash
# distributed_netns (issue 25 §1, docs/distributed.md "The namespace test"): the DDS perception
# side across machines, honestly on one box. Three sensor PCs and the host each get a network
# namespace; each sensor namespace has one veth to a bridge in the host namespace
# (192.168.77.0/24, host .1, sensor K .1K). In each sensor namespace a sensor_node and a virtual
# Kinect feeding it over that namespace's loopback; in the host namespace netns_probe host, which
# receives the frames over DDS through the veths and checks: fused joint RMS within 2 mm of the
# frames fed directly; sensor 3's node SIGKILLed and reported within the QoS bound; sensor 1's
# link cut for 1.5 s after that (namespace run only) reported and recovered; sensor 2's
# node 200 ms ahead and corrected; sensor 3 losing 5 % of its DDS packets (Cyclone's
# XmitLossiness: this kernel has no netem) with the fused data age within the 100 ms watchdog.
# The same cell runs first with all processes in one namespace (the local run); the script then
# checks the two runs' RMS within 2 mm of each other and prints the latency the hop adds.
# Everything it creates has this run's pid in its name and is removed on any exit.
# Exit 77 (ctest SKIP) when network namespaces cannot be created (no CAP_NET_ADMIN).
#
#   netns_test.sh SENSOR_NODE NETNS_PROBE
set -euo pipefail
node_bin=$1 probe=$2
id=$$ seed=${HC_NETNS_SEED:-42} domain=7 duration_s=12 kill_at_s=8
pids=()
namespaces=()
reports=$(mktemp -d)
cleanup() {
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  for ns in "${namespaces[@]}"; do ip netns del "$ns" 2>/dev/null || true; done
  rm -rf "$reports"
}
trap cleanup EXIT
trap 'exit 143' TERM INT  # ctest's timeout: the EXIT trap still cleans up

new_ns() {
  ip netns add "$1"
  namespaces+=("$1")
  ip -n "$1" link set lo up
}
if ! ip netns add "hc${id}l" 2>/dev/null; then
  echo "SKIP: cannot create a network namespace (needs root / CAP_NET_ADMIN)"
  exit 77
fi
namespaces+=("hc${id}l")
ip -n "hc${id}l" link set lo up
echo "seed $seed, namespaces hc${id}{l,h,s1,s2,s3}, DDS domain $domain"

# Cyclone on one named interface only (not lo): its traffic must cross the veth. Discovery uses
# multicast (SPDP on 239.255.0.1), which the bridge floods to every port like a switch would.
cyclone_uri() {  # interface [xmit loss per mille]
  local loss=""
  [ -n "${2:-}" ] && loss="<Internal><Test><XmitLossiness>$2</XmitLossiness></Test></Internal>"
  echo "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"$1\"/></Interfaces></General>$loss</Domain></CycloneDDS>"
}

# The local run: every process in hc<pid>l on a veth whose peer sits in the same namespace, so
# the kernel delivers all DDS traffic locally (the loopback case; lo itself has no multicast).
ip -n "hc${id}l" link add l0 type veth peer name l1
ip -n "hc${id}l" addr add 192.168.78.1/24 dev l0
ip -n "hc${id}l" link set l0 up
ip -n "hc${id}l" link set l1 up

# The namespace run: a bridge in the host namespace, one veth per sensor namespace.
host_ns=hc${id}h
new_ns "$host_ns"
ip -n "$host_ns" link add br0 type bridge mcast_snooping 0
ip -n "$host_ns" addr add 192.168.77.1/24 dev br0
ip -n "$host_ns" link set br0 up
for k in 1 2 3; do
  ns=hc${id}s$k
  new_ns "$ns"
  ip -n "$host_ns" link add "vs$k" type veth peer name eth0 netns "$ns"
  ip -n "$host_ns" link set "vs$k" master br0 up
  ip -n "$ns" addr add "192.168.77.1$k/24" dev eth0
  ip -n "$ns" link set eth0 up
done

# One cell run: run_cell NAME HOST_NS HOST_IF SENSOR_NS_PREFIX SENSOR_IF [PROBE ARGS] (sensor K
# in PREFIX$K, or PREFIX itself when it names a namespace). Its figures go to $reports/NAME.
run_cell() {
  local name=$1 hns=$2 hif=$3 sprefix=$4 sif=$5 k ns offset drift loss rc=0
  shift 5
  local -a node_pid run_pids
  echo "== $name"
  local t0=$(($("$probe" now) + 6000000))  # the feeders build the scene meanwhile
  for k in 1 2 3; do
    ns=$sprefix$k offset=0 drift=0 loss=""
    [ -e "/run/netns/$ns" ] || ns=$sprefix
    # Sensor 2's PC clock: 200 ms ahead and running 100 ppm fast (a PC without time sync).
    [ "$k" = 2 ] && offset=200 drift=100
    [ "$k" = 3 ] && loss=50
    # ip netns exec and env exec: $! is the node's own pid, the one the host kills.
    ip netns exec "$ns" env CYCLONEDDS_URI="$(cyclone_uri "$sif" $loss)" "$node_bin" \
      --sensor "$k" --listen 127.0.0.1:740$k --domain "$domain" --offset-ms "$offset" \
      --drift-ppm "$drift" --exit-with-parent &
    node_pid[$k]=$!
    run_pids+=($!)
    ip netns exec "$ns" "$probe" feed --sensor "$k" --port "740$k" --t0-us "$t0" \
      --duration-s "$duration_s" --seed "$seed" &
    run_pids+=($!)
  done
  ip netns exec "$hns" env CYCLONEDDS_URI="$(cyclone_uri "$hif")" "$probe" host --t0-us "$t0" \
    --duration-s "$duration_s" --seed "$seed" --domain "$domain" --kill-pid "${node_pid[3]}" \
    --kill-at-s "$kill_at_s" --offset-sensor 2 --drift-ppm 100 \
    --node-start-us $((t0 - 6000000)) --lossy-sensor 3 --report "$reports/$name" "$@" &
  run_pids+=($!)
  pids+=("${run_pids[@]}")
  wait $! || rc=$?
  kill -TERM "${node_pid[1]}" "${node_pid[2]}" 2>/dev/null || true  # their summary lines
  wait "${run_pids[@]}" 2>/dev/null || true
  return $rc
}

status=0
run_cell local "hc${id}l" l0 "hc${id}l" l0 || status=1
# Only across namespaces can one sensor PC be cut off: its veth's bridge side goes down.
run_cell namespaces "$host_ns" br0 "hc${id}s" eth0 \
  --cut-sensor 1 --cut-dev vs1 --cut-at-s $((kill_at_s + 1)) --cut-for-s 1.5 || status=1
# What crossed each veth (the host side's counters): the frames had no other way.
for k in 1 2 3; do
  stats=/sys/class/net/vs$k/statistics  # ip netns exec mounts the namespace's own sysfs
  echo "veth of sensor $k (bridge side): $(ip netns exec "$host_ns" cat $stats/rx_packets) packets in," \
    "$(ip netns exec "$host_ns" cat $stats/tx_packets) out"
done
# Both runs against each other: the issue's check, and the latency the namespace hop adds.
read -r l_rms l_med l_p99 <"$reports/local" || { echo "FAIL: the local run left no figures"; exit 1; }
read -r n_rms n_med n_p99 <"$reports/namespaces" || { echo "FAIL: the namespace run left no figures"; exit 1; }
awk -v l="$l_rms" -v n="$n_rms" -v lm="$l_med" -v nm="$n_med" -v lp="$l_p99" -v np="$n_p99" 'BEGIN {
  ok = (n - l <= 2 && l - n <= 2)
  printf "%s fused joint RMS across namespaces %.2f mm vs the local DDS run %.2f mm (within 2 mm)\n", ok ? "PASS" : "FAIL", n, l
  printf "latency added by the namespace hop: median %+.3f ms (%.3f vs %.3f), p99 %+.3f ms (%.3f vs %.3f)\n", nm - lm, nm, lm, np - lp, np, lp
  exit ok ? 0 : 1 }' || status=1
exit $status
