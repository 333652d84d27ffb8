#!/usr/bin/env bash
# Installs every Debian package hybridcell needs. The one list of dependencies lives here.
# Idempotent: packages already present are skipped, so a second run installs nothing.
# Usage (as root): scripts/setup.sh [--safety-only]
set -euo pipefail

# The industrial PC's minimal set: protocol, safety_mcu, fieldbus adapters and their tests.
SAFETY_PACKAGES=(
  build-essential     # g++ 12, make
  cmake               # the build (>= 3.25)
  ninja-build         # fast incremental builds
  ccache              # PCL-heavy translation units take ~25 s each; cache them
  pkg-config          # locates libmodbus, libsodium, CppUTest
  libeigen3-dev       # safety core geometry and kinematics
  libsodium-dev       # HMAC-SHA256 on the host <-> safety_mcu channel
  libmodbus-dev       # Modbus TCP robot link and kuka_sim's server
  libexpat1-dev       # kuka_sim reads the EthernetKRL channel file (kuka/EthernetKRL/HcJobs.xml)
  libcpputest-dev     # unit and integration test suites
  libfcl-dev          # test oracle for the safety core's distance code; planner collision checks
  libccd-dev          # FCL's GJK/EPA backend
  can-utils           # candump/cansend: independent CAN peer in the vcan suite
  iproute2            # ip link add vcan0 (native vcan where the kernel has it); ip netns, veth, bridge (distributed_netns)
  mbpoll              # independent Modbus TCP client against kuka_sim
  python3-pymodbus    # independent Modbus TCP server (the map re-implemented) for ModbusLink tests
  python3-serial      # pymodbus' server module imports it (Debian lists it only as Recommends)
  python3-serial-asyncio  # likewise
  clang               # libFuzzer targets
  libclang-rt-14-dev  # clang's sanitizer and fuzzer runtimes
  clang-tidy          # static analysis of protocol, safety_mcu, hw_adapters (ctest static_analysis)
  cppcheck            # likewise
  busybox-static      # init of the vcan test VM
  cpio                # packs the VM's initramfs
  qemu-system-x86     # boots the vcan test VM (this kernel has no AF_CAN)
  kmod                # modinfo/depmod for the VM's module set
  dpkg-dev            # dpkg-shlibdeps: the Debian packages' dependencies (cmake/Packaging.cmake)
  lintian             # checks those packages (ctest debian_packages_install_and_run_in_a_clean_root)
  mmdebstrap          # the clean Debian 12 root that test installs them into
)
# The perception workstation adds these (planner_host, simulators, display).
HOST_PACKAGES=(
  libpcl-dev          # segmentation, ICP/GICP, OpenNI2 grabber, PCD/PLY io
  libompl-dev         # motion planning for disassembly and robot motion
  libassimp-dev       # mesh and BVH loading
  assimp-testmodels   # real motion-capture clips (CMU 01_01, 01_03, Boxing_Toes)
  nlohmann-json3-dev  # manifests, skeleton stream, display messages
  libboost-dev        # Boost.Beast/Asio (header-only): the operator display's HTTP + WebSocket server
  chromium            # headless browser the display tests drive (DevTools protocol, screenshots)
  chromium-driver     # WebDriver for the same browser, for driving the display by hand or from CI
  gnuplot-nox         # part-tracking figures (docs/parts_fig6.png, docs/parts_fig7.png)
  zlib1g-dev          # CRC-32 of the MCAP recordings (planner_host/recording)
  cyclonedds-dev      # Eclipse Cyclone DDS (C API): the perception side's DDS topics (idl/, docs/distributed.md)
  cyclonedds-tools    # idlc, Cyclone's IDL compiler (idl/CMakeLists.txt), and ddsperf
  # Not installed: openscad, needed only to regenerate data/parts_general (make_parts.py); its
  # meshes are committed and nothing in the build or the tests runs it.
)

want=("${SAFETY_PACKAGES[@]}")
if [[ "${1:-}" != "--safety-only" ]]; then
  want+=("${HOST_PACKAGES[@]}")
fi

if [[ $(id -u) -ne 0 ]]; then
  echo "setup.sh: must run as root to install packages (try: sudo $0)" >&2
  exit 1
fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "setup.sh: all ${#want[@]} packages already installed"
  exit 0
fi

echo "setup.sh: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
if ! apt-get update -qq; then
  echo "setup.sh: apt-get update failed: is a Debian mirror reachable?" >&2
  exit 1
fi
if ! apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/hybridcell-setup.log 2>&1; then
  echo "setup.sh: apt-get install failed; last lines of /tmp/hybridcell-setup.log:" >&2
  tail -n 20 /tmp/hybridcell-setup.log >&2
  exit 1
fi
echo "setup.sh: done"
