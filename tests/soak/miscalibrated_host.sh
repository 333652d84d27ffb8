#!/usr/bin/env bash
# A --host for scripts/soak.sh: track_humans with every sensor's calibrated position moved 3 m
# along -x, so safety_mcu sees the worker 3 m from where they are (a miscalibrated cell). The
# ground-truth check must catch the robot moving near the real worker.
set -euo pipefail
# sim_kinects writes the file with nlohmann's dump(2): "position_m": [ then x, y, z a line each.
awk '/"position_m"/ { print; shift = 1; next }
     shift { sub(/-?[0-9.eE+-]+/, sprintf("%.6f", $1 - 3.0)); shift = 0 } { print }' \
  "$WORK/sensors.json" >"$WORK/sensors_shifted.json"
exec "$BIN/track_humans" --calibration "$WORK/sensors_shifted.json" --listen "127.0.0.1:$SKEL_PORT" \
  --publish "127.0.0.1:$MCU_PORT" --bind "127.0.0.1:$HOST_PORT" --key "$KEY" --duration "$SECONDS_TOTAL"
