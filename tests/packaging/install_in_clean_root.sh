#!/usr/bin/env bash
# The Debian packages on a clean Debian 12 (issue 26): builds them with cpack, checks them with
# lintian, installs hybridcell-safety and hybridcell-kuka-sim with apt into a root made by
# mmdebstrap, and there, as the unit would (systemd cannot run here: chroot, no system bus):
# checks the units with systemd-analyze verify, runs ExecStartPre= (the shipped configuration
# passes; a broken one and a key others can read are refused, naming the field), runs
# ExecStart= as the service user with a NOTIFY_SOCKET, and checks that the loop reports READY,
# pings the watchdog, answers a host's heartbeats and starts in STOP. hybridcell-host likewise:
# installed with its PCL/OMPL/VTK dependencies (about 50 s here), its check passes, it serves the
# display's page. Then remove keeps the edited conffile and purge leaves nothing behind.
#
# The root is cached in $HC_ROOTFS_CACHE (default /var/cache/hybridcell-test), keyed by the
# month and the mmdebstrap command, so a CI machine builds it once (about 45 s).
# Needs root (chroot, apt, mounts); exits 77 (ctest: skipped) otherwise.
# Usage: install_in_clean_root.sh BUILD_DIR WORK_DIR SAFETY_HOST_PEER
set -euo pipefail
build=$1 work=$2 peer=$3
if [[ $(id -u) != 0 ]]; then
  echo "SKIPPED: needs root (chroot, apt and mounts); CI runs it as root"
  exit 77
fi
for tool in cpack mmdebstrap lintian python3; do
  command -v "$tool" >/dev/null || { echo "install_in_clean_root: $tool missing (scripts/setup.sh)"; exit 1; }
done
root=$work/root
cleanup() {
  [[ -n ${sim_pid:-} ]] && kill "$sim_pid" 2>/dev/null || true
  [[ -n ${mcu_pid:-} ]] && kill "$mcu_pid" 2>/dev/null || true
  [[ -n ${host_pid:-} ]] && kill "$host_pid" 2>/dev/null || true
  [[ -n ${notify_pid:-} ]] && kill "$notify_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  for m in proc dev; do mountpoint -q "$root/$m" && umount -l "$root/$m"; done
  true
}
trap cleanup EXIT
fail() { echo "install_in_clean_root: FAILED: $*"; exit 1; }
step() { echo "--- $*"; }
in_root() { chroot "$root" "$@"; }
as_service() { chroot --userspec=hybridcell:hybridcell "$root" "$@"; }

for m in proc dev; do mountpoint -q "$root/$m" 2>/dev/null && umount -l "$root/$m"; done
rm -rf "$work"
mkdir -p "$work/debs"

step "cpack"
(cd "$build" && cpack -G DEB -B "$work/cpack" >"$work/cpack.log" 2>&1) || { tail -20 "$work/cpack.log"; fail cpack; }
cp "$work"/cpack/*.deb "$work/debs/"
step "lintian (documented exceptions: packaging/debian/*.lintian-overrides)"
lintian --fail-on error,warning "$work"/debs/*.deb 2>&1 | grep -v 'root privileges' || true
lintian --fail-on error,warning "$work"/debs/*.deb >/dev/null 2>&1 || fail "lintian reports errors or warnings"

step "hybridcell-host: control and contents"
host_deb=$(ls "$work"/debs/hybridcell-host_*.deb 2>/dev/null || true)
if [[ -n $host_deb ]]; then
  dpkg-deb --info "$host_deb" >"$work/host.info"
  dpkg-deb --contents "$host_deb" >"$work/host.contents"
  for want in ./usr/bin/planner_host ./usr/share/hybridcell/display/index.html \
      ./usr/share/hybridcell/data/jet_engine/manifest.json ./etc/hybridcell/cell/jet_engine_hw.json \
      ./lib/systemd/system/planner_host.service; do
    grep -q " $want\$" "$work/host.contents" || fail "hybridcell-host lacks $want"
  done
  grep -q 'Depends:.*libpcl' "$work/host.info" || fail "hybridcell-host: no PCL dependency from shlibdeps"
  grep -q '/etc/hybridcell/cell/jet_engine_hw.json' <(dpkg-deb --ctrl-tarfile "$host_deb" | tar -xO ./conffiles) ||
    fail "hybridcell-host: the cell file is no conffile"
fi
for deb in "$work"/debs/*.deb; do
  if dpkg-deb --contents "$deb" | awk '{print $NF}' | grep -vE '^\./(etc/hybridcell|usr/(bin|include|lib|share/(hybridcell|doc|lintian)))(/|$)|^\./lib/systemd/system/([a-z_]+\.service)?$|^\./(etc|usr|lib|lib/systemd|usr/share)?/?$'; then
    fail "$(basename "$deb") installs outside the places cmake/Packaging.cmake names (above)"
  fi
done

step "clean Debian 12 root"
cache=${HC_ROOTFS_CACHE:-/var/cache/hybridcell-test}
sources=/etc/apt/sources.list.d/debian.sources
[[ -f $sources ]] || sources=/etc/apt/sources.list
cmd="mmdebstrap --variant=apt --include=systemd --format=tar bookworm"
key=$(printf '%s %s %s' "$cmd" "$(date +%Y-%m)" "$(cat "$sources")" | sha256sum | cut -c1-16)
tarball=$cache/rootfs-$key.tar
if [[ ! -f $tarball ]]; then
  mkdir -p "$cache"
  start=$SECONDS
  $cmd "$tarball.tmp" "$sources" >"$work/mmdebstrap.log" 2>&1 || { tail -20 "$work/mmdebstrap.log"; fail mmdebstrap; }
  mv "$tarball.tmp" "$tarball"
  echo "made $tarball in $((SECONDS - start)) s"
fi
mkdir -p "$root"
tar -C "$root" -xf "$tarball"
cp /etc/resolv.conf "$root/etc/resolv.conf"
mount -t proc proc "$root/proc"
mount --bind /dev "$root/dev"
mkdir -p "$root/tmp/debs"
cp "$work"/debs/*.deb "$root/tmp/debs/"

packages=(hybridcell-safety hybridcell-kuka-sim)
[[ -n $host_deb ]] && packages+=(hybridcell-host)
step "apt install ${packages[*]}"
in_root apt-get update -q >"$work/apt-update.log" 2>&1 || { tail -20 "$work/apt-update.log"; fail "apt update"; }
debs=()
for p in "${packages[@]}"; do debs+=("$(cd "$root" && ls tmp/debs/"${p}"_*.deb | sed 's|^|/|')"); done
in_root apt-get install -y -q "${debs[@]}" >"$work/apt-install.log" 2>&1 ||
  { tail -30 "$work/apt-install.log"; fail "apt install"; }
grep -E 'newly installed' "$work/apt-install.log"
# Everything of ours, to be gone after purge: the packages' files and what postinst made.
for p in "${packages[@]}"; do in_root dpkg -L "$p"; done >"$work/ours.files"
echo /etc/hybridcell/safety_mcu.key >>"$work/ours.files"
in_root getent passwd hybridcell >/dev/null || fail "postinst made no system user hybridcell"
svc_uid=$(in_root id -u hybridcell)  # the root's own numbering, not this machine's
[[ $(stat -c '%a %u' "$root/etc/hybridcell/safety_mcu.key") == "600 $svc_uid" ]] ||
  fail "the generated key is not 0600 hybridcell: $(stat -c '%a %u' "$root/etc/hybridcell/safety_mcu.key")"

unit=$root/lib/systemd/system/safety_mcu.service
step "systemd-analyze verify"
in_root systemd-analyze verify /lib/systemd/system/safety_mcu.service || fail "systemd-analyze verify safety_mcu.service"
if [[ -n $host_deb ]]; then
  in_root systemd-analyze verify /lib/systemd/system/planner_host.service || fail "systemd-analyze verify planner_host.service"
fi

# What the unit would do before ExecStartPre=: RuntimeDirectory=hybridcell.
install -d -m 0750 -o "$svc_uid" -g "$(in_root id -g hybridcell)" "$root/run/hybridcell"
pre=$(sed -n 's/^ExecStartPre=//p' "$unit")
start_line=$(sed -n 's/^ExecStart=//p' "$unit")

step "ExecStartPre=: $pre"
# shellcheck disable=SC2086
as_service $pre >"$work/check.out" 2>&1 || { cat "$work/check.out"; fail "the shipped configuration is refused"; }
grep -q 'S_p' "$work/check.out" || fail "no separation derivation: $(cat "$work/check.out")"
grep -E 'T_r|S_p' "$work/check.out"
conf=/etc/hybridcell/safety_mcu.conf
sed 's/^hold_time_s = .*/hold_time_s = 99/' "$root$conf" >"$root/tmp/broken.conf"
chmod 644 "$root/tmp/broken.conf"
sed -i 's|^robot_file = robots/|robot_file = /etc/hybridcell/robots/|' "$root/tmp/broken.conf"
rc=0; as_service /usr/bin/safety_mcu --check-config /tmp/broken.conf >"$work/broken.out" 2>&1 || rc=$?
[[ $rc == 2 ]] && grep -q hold_time_s "$work/broken.out" || fail "broken hold_time_s: rc $rc, $(cat "$work/broken.out")"
chmod 640 "$root/etc/hybridcell/safety_mcu.key"
rc=0; as_service $pre >"$work/key.out" 2>&1 || rc=$?
chmod 600 "$root/etc/hybridcell/safety_mcu.key"
[[ $rc == 2 ]] && grep -q key_file "$work/key.out" || fail "group-readable key: rc $rc, $(cat "$work/key.out")"

step "the user edits the configuration: free ports, the fieldbus tolerance of a loaded machine"
# Without real time (a chroot under ctest -j2, niced) a Modbus answer can miss 1.5 ms: the
# development machine's N = 8 and the longest timeout the link takes (docs/safety.md).
base=$((20000 + RANDOM % 20000))
sed -i "s/^bind_port = .*/bind_port = $base/; s/^host_port = .*/host_port = $((base + 1))/;
  s/^modbus.port = .*/modbus.port = $((base + 2))/; s/^fieldbus_timeout_us = .*/fieldbus_timeout_us = 1900/;
  s/^max_consecutive_link_errors = .*/max_consecutive_link_errors = 8/" "$root$conf"
as_service $pre >/dev/null 2>&1 || fail "the edited configuration is refused"

step "kuka_sim on Modbus port $((base + 2)) (its controller watchdog relaxed for a loaded machine)"
chroot "$root" /usr/bin/kuka_sim --robot /etc/hybridcell/robots/kr6r900sixx.robot \
  --braking /usr/share/hybridcell/kuka_sim/kr6r900sixx_braking.txt --bind 127.0.0.1 \
  --modbus-port $((base + 2)) --motion-port -1 --heartbeat-timeout-ms 200 >"$work/kuka_sim.log" 2>&1 &
sim_pid=$!

step "ExecStart=: $start_line"
notify=$root/run/notify.sock
python3 - "$notify" "$work/notify.log" <<'PY' &
import os, socket, sys, time
s = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
s.bind(sys.argv[1]); os.chmod(sys.argv[1], 0o777); s.settimeout(0.5)
end = time.time() + 60
with open(sys.argv[2], "w", buffering=1) as out:
    while time.time() < end:
        try: out.write(s.recv(64).decode() + "\n")
        except socket.timeout: pass
PY
notify_pid=$!
for _ in $(seq 50); do [[ -S $notify ]] && break; sleep 0.1; done
# shellcheck disable=SC2086
# Background jobs run chroot itself (not a shell function), so $! is the process signalled.
NOTIFY_SOCKET=/run/notify.sock WATCHDOG_USEC=1000000 \
  chroot --userspec=hybridcell:hybridcell "$root" $start_line >"$work/safety_mcu.log" 2>&1 &
mcu_pid=$!
for _ in $(seq 100); do grep -q READY=1 "$work/notify.log" 2>/dev/null && break; sleep 0.1; done
grep -q READY=1 "$work/notify.log" || { cat "$work/safety_mcu.log"; fail "no READY=1 within 10 s"; }
"$peer" --peer-port "$base" --bind-port $((base + 1)) --key "$root/etc/hybridcell/safety_mcu.key" \
  --seconds 3 >"$work/peer.log" 2>&1 || { cat "$work/peer.log"; fail "safety_host_peer"; }
tail -1 "$work/peer.log"
python3 - "$work/peer.log" <<'PY' || { cat "$work/safety_mcu.log"; fail "no answer from the loop, or it did not hold STOP"; }
import json, sys
r = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
# start_required_at_startup = true in the installed file: a (re)started loop holds STOP.
# Under heavy load a missed deadline may latch FAULT (safe too); RUN or SLOW never.
sys.exit(0 if r["status_frames"] > 0 and r["run"] == r["slow"] == 0 and r["stop"] > 0 else 1)
PY
# ... and says why: kReasonStartRequired (1 << 12) in every mode line after start-up.
grep -q 'event=mode mode=STOP reasons=0x1[0-9a-f]\{3\} ' "$work/safety_mcu.log" ||
  fail "the loop's STOP does not wait for the start command"
[[ $(grep -c WATCHDOG=1 "$work/notify.log") -ge 2 ]] || fail "fewer than 2 watchdog pings in 3 s"
kill -TERM "$mcu_pid"
rc=0; wait "$mcu_pid" || rc=$?
mcu_pid=
[[ $rc == 0 ]] || { cat "$work/safety_mcu.log"; fail "safety_mcu exit $rc on SIGTERM"; }
grep -q 'event=start' "$work/safety_mcu.log" || fail "no start line in the log"
kill "$sim_pid"; wait "$sim_pid" 2>/dev/null || true; sim_pid=
kill "$notify_pid" 2>/dev/null || true; wait "$notify_pid" 2>/dev/null || true; notify_pid=
rm -rf "$root/run/hybridcell" "$notify"

if [[ -n $host_deb ]]; then
  hunit=$root/lib/systemd/system/planner_host.service
  hpre=$(sed -n 's/^ExecStartPre=//p' "$hunit")
  hstart=$(sed -n 's/^ExecStart=//p' "$hunit")
  step "planner_host ExecStartPre=: $hpre"
  # shellcheck disable=SC2086
  as_service $hpre >"$work/host-check.out" 2>&1 || { cat "$work/host-check.out"; fail "planner_host --check-config refuses the shipped cell"; }
  rc=0; as_service $hpre --web-root /nonexistent >"$work/host-broken.out" 2>&1 || rc=$?
  [[ $rc == 2 ]] && grep -q web_root "$work/host-broken.out" || fail "planner_host: missing page folder: rc $rc"
  # LogsDirectory=hybridcell; the field network's addresses moved to loopback, as a drop-in would.
  install -d -o "$svc_uid" "$root/var/log/hybridcell"
  eps=()
  for e in host_bind safety_mcu display_bind skeleton_listen motion scan; do
    eps+=(--endpoint "$e=127.0.0.1:$((base + 10 + ${#eps[@]} / 2))")
  done
  display=$((base + 12))
  step "planner_host ExecStart= (endpoints on loopback)"
  # shellcheck disable=SC2086
  chroot --userspec=hybridcell:hybridcell "$root" $hstart "${eps[@]}" >"$work/planner_host.log" 2>&1 &
  host_pid=$!
  for _ in $(seq 300); do grep -q 'display=' "$work/planner_host.log" && break; sleep 0.1; done
  grep -q "display=http://127.0.0.1:$display/" "$work/planner_host.log" || { cat "$work/planner_host.log"; fail "planner_host did not serve its display"; }
  python3 -c "import urllib.request,sys; sys.exit(0 if b'<html' in urllib.request.urlopen('http://127.0.0.1:$display/', timeout=10).read().lower() else 1)" ||
    fail "the display's page is not served from /usr/share/hybridcell/display"
  kill -TERM "$host_pid"; wait "$host_pid" || true; host_pid=
fi

step "apt remove keeps the edited conffile; purge leaves nothing of ours (dpkg purges edited conffiles too)"
in_root apt-get remove -y -q "${packages[@]}" >"$work/apt-remove.log" 2>&1 || fail "apt remove"
grep -q "^bind_port = $base" "$root$conf" || fail "remove lost the edited $conf"
[[ ! -e $root/usr/bin/safety_mcu ]] || fail "remove left /usr/bin/safety_mcu"
# Removed packages without conffiles (kuka-sim) are gone already; dpkg purges those left in
# state "rc" and ignores the others.
in_root dpkg --purge "${packages[@]}" >"$work/purge.log" 2>&1 || { cat "$work/purge.log"; fail "dpkg --purge"; }
# A path of ours that is still there, unless a directory other packages share (/usr/bin, ...).
while read -r f; do
  [[ -e $root$f || -L $root$f ]] || continue
  [[ -d $root$f && $f != *hybridcell* ]] && continue
  echo "$f"
done <"$work/ours.files" >"$work/left.files"
# ... and anything named after us elsewhere (logs aside: LogsDirectory= keeps them too).
find "$root" -xdev \( -path "$root/proc" -o -path "$root/dev" -o -path "$root/tmp" -o -path "$root/var/log" \) -prune \
  -o \( -name '*hybridcell*' -o -name 'safety_mcu*' -o -name 'planner_host*' -o -name 'kuka_sim*' \) -print |
  sed "s|^$root||" >>"$work/left.files"
if [[ -s $work/left.files ]]; then
  sort -u "$work/left.files"
  fail "purge left these behind"
fi
echo "install_in_clean_root: ok"
