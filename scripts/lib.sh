# Sourced by demo_cell.sh, demo_full_cell.sh and soak.sh once `root` (the source tree) is set:
# the blocks they share. Defines functions only (and free_ports.sh's free_port_base).
# shellcheck shell=bash disable=SC2154  # root and pids are the sourcing script's
. "$root/scripts/free_ports.sh"

# hc_require NAME RC BIN EXE...: exits RC with "NAME: BIN/EXE is missing: build first" on stderr
# at the first EXE that is not executable in BIN.
hc_require() {
  local name=$1 rc=$2 bin=$3 exe
  shift 3
  for exe; do
    [[ -x "$bin/$exe" ]] || { echo "$name: $bin/$exe is missing: build first" >&2; exit "$rc"; }
  done
}

# hc_end_pids: SIGTERM to every pid in the caller's `pids` array, then waits for all children.
# For the scripts' EXIT traps.
hc_end_pids() {
  local p
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
}

# hc_safety_mcu_conf WORK MCU_PORT HOST_PORT MODBUS_PORT BASE_XYZ [KEY=VALUE...]: sets umask 077
# for the rest of the script, writes a fresh key (32 random bytes, hex) to WORK/key and
# config/safety_mcu.conf to WORK/safety_mcu.conf with the simulated cell's settings: the
# KR 6 R900 sixx, that key, the ports, the robot base at BASE_XYZ turned 180° about z, safety_mcu
# on the core scripts/quiet_cpu.sh names (exit 2 with its message when it names none), and each
# KEY=VALUE as "KEY = VALUE".
# Two product defaults are off in the simulated cell unless a KEY=VALUE turns them on: the
# payload sweep without a plan (max_payload_m) and the plan-deviation pad
# (plan_deviation_by_acceleration). The simulated worker waits where only the bare gripper on its
# planned path clears the separation; with both on (and the held part declared) the full assembly
# stalled (docs/safety.md "Payload"; again 2026-12-24 in mode = scaling on a loaded VM: 2 of 11
# parts in 600 s, the worker waiting 0.66 m from the held part). A real cell keeps both on.
hc_safety_mcu_conf() {
  local work=$1 mcu=$2 host=$3 modbus=$4 base_xyz=$5 rt_cpu kv
  shift 5
  umask 077
  od -An -tx1 -N32 /dev/urandom | tr -d ' \n' >"$work/key"
  rt_cpu=$("$root/scripts/quiet_cpu.sh") || exit 2  # safety_mcu's core; the message is quiet_cpu's
  local args=(-e "s|^robot_file = .*|robot_file = $root/config/robots/kr6r900sixx.robot|"
              -e "s|^key_file = .*|key_file = $work/key|"
              -e "s|^bind_port = .*|bind_port = $mcu|" -e "s|^host_port = .*|host_port = $host|"
              -e "s|^modbus.port = .*|modbus.port = $modbus|"
              -e "s|^robot_base.position_m = .*|robot_base.position_m = $base_xyz|"
              -e "s|^robot_base.rpy_deg = .*|robot_base.rpy_deg = 0 0 180|"
              -e "s|^cpu = .*|cpu = $rt_cpu  # scripts/quiet_cpu.sh|")
  for kv; do  # a key the file does not have would be ignored silently: refuse it instead
    grep -q "^${kv%%=*} = " "$root/config/safety_mcu.conf" ||
      { echo "hc_safety_mcu_conf: config/safety_mcu.conf has no key '${kv%%=*}' (from '$kv')" >&2; exit 2; }
  done
  for kv in max_payload_m=0 plan_deviation_by_acceleration=false "$@"; do args+=(-e "s|^${kv%%=*} = .*|${kv%%=*} = ${kv#*=}|"); done
  sed "${args[@]}" "$root/config/safety_mcu.conf" >"$work/safety_mcu.conf"
}

# hc_hw_sim_config OUT: the hardware cell's configuration (config/cell/jet_engine_hw.json) for a
# run with kuka_sim and sim_world in place of the KR C4 and the room. Taken from the hardware file
# as it is: the timings (no confirmation timer), the robot and its controller profile, table,
# fixture, the control points' decisions. Replaced, because what stands in for the hardware is
# elsewhere: the sensors (sim_world's virtual Kinects are where config/cell/jet_engine_sim.json
# puts them, and the tracker must use those extrinsics), the depth sources ("openni2" -> the scan
# channel sim_world serves), the endpoints (loopback; the demo passes free ports), and the physical
# confirm button (no I/O module here; tests/display/test_confirm_button drives one). Paths become
# absolute because OUT lives in the work folder.
hc_hw_sim_config() {
  python3 - "$root/config/cell" "$1" <<'PY'
import json, os, sys
cells, out = sys.argv[1], sys.argv[2]
def load(name):
    path = os.path.join(cells, name)
    try:
        with open(path) as f: return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit("hc_hw_sim_config: cannot read %s: %s" % (path, e))
hw, sim = load("jet_engine_hw.json"), load("jet_engine_sim.json")
def absolute(p): return os.path.normpath(os.path.join(cells, p))
try:
    for key in ("manifest", "tracking"): hw[key] = absolute(hw[key])
    hw["robot"]["file"] = absolute(hw["robot"]["file"])
    hw["skeleton_sensors"] = absolute(sim["skeleton_sensors"])
    by_name = {cp["name"]: cp for cp in sim["control_points"]}
    for cp in hw["control_points"]:
        if cp["name"] not in by_name:
            sys.exit("hc_hw_sim_config: control point \"%s\" of jet_engine_hw.json is not in "
                     "jet_engine_sim.json" % cp["name"])
        for key in ("sensor", "sensors"): cp.pop(key, None)
        for key in ("sensor", "sensors"):
            if key in by_name[cp["name"]]: cp[key] = by_name[cp["name"]][key]
    hw["endpoints"] = {k: v for k, v in sim["endpoints"].items()}
    hw.pop("confirm_button", None)
    hw["name"] += ", with kuka_sim and sim_world standing in (scripts/lib.sh hc_hw_sim_config)"
except (KeyError, TypeError, AttributeError) as e:
    sys.exit("hc_hw_sim_config: config/cell/jet_engine_hw.json or jet_engine_sim.json lacks "
             "or misshapes the field %s" % e)
with open(out, "w") as f: json.dump(hw, f, indent=2)
PY
}

# hc_last_mode FILE: safety_mcu's last `event=mode` line in FILE (nothing before the first).
hc_last_mode() {
  grep "event=mode" "$1" | tail -n 1 || true
}

# hc_operator_reset BIN WORK: the operator at the cell acknowledges a latched FAULT on
# safety_mcu's control socket WORK/safety_mcu.ctl: reset, then the separate start (a reset alone
# never starts motion).
hc_operator_reset() {
  "$1/safety_ctl" --socket "$2/safety_mcu.ctl" reset 2>/dev/null || true
  sleep 0.1
  "$1/safety_ctl" --socket "$2/safety_mcu.ctl" start 2>/dev/null || true
}
