#!/usr/bin/env bash
# Boots a small qemu VM (TCG, no KVM needed) whose kernel has AF_CAN and vcan, runs one program
# in it on vcan0, and exits with that program's exit status. This machine's kernel has no
# AF_CAN, so the CAN suite and the CAN benchmark run here.
#
# Usage: tests/vm/can_vm.sh --cache DIR [--timeout S] [--robot FILE] -- PROGRAM [ARGS...]
#
# The kernel and modules come from Debian's linux-image-amd64 dependency (the versioned
# linux-image-6.1.0-*-amd64 package), fetched once with `apt-get download` into DIR and unpacked
# with `dpkg -x`; nothing is installed on the host. The initramfs holds busybox-static, the CAN
# modules (can, can-raw, can-dev, vcan), iproute2's ip, can-utils' candump/cansend, PROGRAM and
# every shared library they need (from ldd). The guest's init loads the modules, creates vcan0,
# runs PROGRAM, prints "HC_VM_EXIT=<status>" on the serial console and powers off.
set -euo pipefail

cache=""
timeout_s=600
robot=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --cache) cache=$2; shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    --robot) robot=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "can_vm.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -n "$cache" && $# -ge 1 ]] || { echo "usage: can_vm.sh --cache DIR [--timeout S] [--robot FILE] -- PROGRAM [ARGS...]" >&2; exit 2; }
program=$(readlink -f "$1"); shift
[[ -x "$program" ]] || { echo "can_vm.sh: $program is not an executable" >&2; exit 2; }
for tool in qemu-system-x86_64 busybox cpio gzip candump cansend ip modinfo dpkg apt-get; do
  command -v "$tool" >/dev/null || { echo "can_vm.sh: $tool missing (run scripts/setup.sh)" >&2; exit 2; }
done
mkdir -p "$cache"
cache=$(readlink -f "$cache")

# 1. Kernel and modules, fetched once.
if [[ ! -f "$cache/kernel.ready" ]]; then
  pkg=$(apt-cache depends linux-image-amd64 2>/dev/null |
        sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*-amd64\)$/\1/p' | head -n 1)
  [[ -n "$pkg" ]] || { echo "can_vm.sh: cannot resolve linux-image-amd64's kernel package (apt-get update?)" >&2; exit 2; }
  echo "can_vm.sh: fetching $pkg into $cache"
  rm -rf "$cache/deb" "$cache/root"
  mkdir -p "$cache/deb"
  (cd "$cache/deb" && apt-get download "$pkg" >/dev/null 2>"$cache/apt.log") ||
    { echo "can_vm.sh: apt-get download $pkg failed:" >&2; tail -n 5 "$cache/apt.log" >&2; exit 2; }
  dpkg -x "$cache"/deb/*.deb "$cache/root"
  touch "$cache/kernel.ready"
fi
kernel=$(ls "$cache"/root/boot/vmlinuz-* | head -n 1)
moddir=$(ls -d "$cache"/root/lib/modules/* | head -n 1)

# 2. The initramfs.
stage=$(mktemp -d "$cache/stage.XXXXXX")
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage"/{bin,sbin,proc,sys,dev,tmp,lib/modules,etc,robot}
cp "$(command -v busybox)" "$stage/bin/busybox"
for applet in sh mount mkdir cat echo sleep poweroff insmod timeout ls dmesg; do
  ln -s busybox "$stage/bin/$applet"
done
bins=("$program" "$(command -v candump)" "$(command -v cansend)" "$(command -v ip)")
for b in "${bins[@]}"; do cp "$b" "$stage/bin/"; done
for b in "${bins[@]}"; do
  ldd "$b" | awk '/=>/ {print $3} /^[ \t]*\// {print $1}' | while read -r lib; do
    [[ -f "$lib" ]] || continue
    mkdir -p "$stage$(dirname "$lib")"
    cp -L "$lib" "$stage$lib"
  done
done
mods=()
for m in kernel/net/can/can.ko kernel/drivers/net/can/dev/can-dev.ko kernel/net/can/can-raw.ko \
         kernel/drivers/net/can/vcan.ko; do
  for dep in $(modinfo -F depends "$moddir/$m" | tr ',' ' '); do
    case "$dep" in can|can-dev|can-raw|vcan|'') ;; *) echo "can_vm.sh: unexpected module dependency $dep" >&2; exit 2 ;; esac
  done
  cp "$moddir/$m" "$stage/lib/modules/"
  mods+=("/lib/modules/$(basename "$m")")
done
# kuka_sim's own braking data, at the absolute source path its binaries were built with.
braking_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/sim/kuka_sim/data"
mkdir -p "$stage$braking_dir"
cp "$braking_dir"/* "$stage$braking_dir/"
# ... and the EthernetKRL channel file its motion server reads (kuka/EthernetKRL, issue 22).
eki_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/kuka/EthernetKRL"
mkdir -p "$stage$eki_dir"
cp "$eki_dir"/*.xml "$stage$eki_dir/"
if [[ -n "$robot" ]]; then
  cp "$robot" "$stage/robot/robot.robot"
  # The stopping data file the robot description names (relative to it) goes along.
  stopping=$(sed -nE 's/^stopping_data[[:space:]]*=[[:space:]]*([^[:space:]#]+).*/\1/p' "$robot")
  if [[ -n "$stopping" ]]; then cp "$(dirname "$robot")/$stopping" "$stage/robot/$stopping"; fi
fi
args=""
for a in "$@"; do args+=" '${a//\'/}'"; done
cat > "$stage/init" <<INIT
#!/bin/sh
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
export PATH=/bin HC_ROBOT_FILE=/robot/robot.robot
# TCG emulation runs several times slower than the host: widen the tests' wall-clock bounds.
export HC_IN_VM=qemu-tcg
export HC_TIMING_SLACK=\${HC_TIMING_SLACK:-5}
for m in ${mods[*]}; do insmod \$m || echo "init: insmod \$m failed"; done
ip link set lo up
ip link add dev vcan0 type vcan && ip link set vcan0 up || echo "init: cannot create vcan0"
cd /tmp
/bin/$(basename "$program")$args
echo "HC_VM_EXIT=\$?"
poweroff -f
INIT
chmod +x "$stage/init"
initrd="$stage.cpio.gz"
(cd "$stage" && find . | cpio -o -H newc --quiet | gzip -1) > "$initrd"
trap 'rm -rf "$stage" "$initrd"' EXIT

# 3. Boot. TCG (software emulation): no KVM needed.
log="$stage.log"
set +e
timeout "$timeout_s" qemu-system-x86_64 -nographic -no-reboot -m 512 -smp 2 \
  -kernel "$kernel" -initrd "$initrd" \
  -append "console=ttyS0 quiet loglevel=3 panic=-1 rdinit=/init" </dev/null | tee "$log"
qemu_rc=${PIPESTATUS[0]}
set -e
status=$(sed -n 's/.*HC_VM_EXIT=\([0-9]*\).*/\1/p' "$log" | tail -n 1)
rm -f "$log"
if [[ -z "$status" ]]; then
  echo "can_vm.sh: the VM ended without a result (qemu exit $qemu_rc)" >&2
  exit 1
fi
exit "$status"
