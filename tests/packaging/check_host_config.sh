#!/usr/bin/env bash
# planner_host --check-config on the shipped simulated cell: accepted with a good key; refused,
# naming the field, with a key others can read and with a page folder that does not exist.
# Usage: check_host_config.sh PLANNER_HOST SOURCE_DIR
set -euo pipefail
host=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
printf '%064d\n' 7 >"$work/key"
chmod 600 "$work/key"
cfg=$src/config/cell/jet_engine_sim.json

expect() {  # expect RC FIELD ARGS...: planner_host --check-config ARGS exits RC naming FIELD
  local want=$1 field=$2 rc=0
  shift 2
  "$host" --check-config --config "$cfg" "$@" >"$work/out" 2>&1 || rc=$?
  if [[ $rc != "$want" ]] || ! grep -q -- "$field" "$work/out"; then
    cat "$work/out"
    echo "check_host_config: expected exit $want naming '$field' for: $*"
    exit 1
  fi
}

expect 0 "config ok" --key "$work/key"
chmod 644 "$work/key"
expect 2 "key_file: .*group or others" --key "$work/key"
chmod 600 "$work/key"
expect 2 "web_root: no index.html" --key "$work/key" --web-root "$work/none"
echo "check_host_config: ok"
