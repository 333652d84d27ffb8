#!/usr/bin/env bash
# Installs BUILD_DIR into WORK_DIR/prefix, then configures, builds and runs the consumer project
# against that prefix only (CMAKE_PREFIX_PATH); the consumer's arguments are ROBOT_FILE.
# The installed CMake files must not name the source or build tree: the package is relocatable.
# Usage: consume_installed_package.sh CMAKE BUILD_DIR CONSUMER_DIR WORK_DIR ROBOT_FILE [cmake-args...]
set -euo pipefail
cmake=$1 build=$2 consumer=$3 work=$4 robot=$5
shift 5
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix

step() {  # step NAME COMMAND...: runs COMMAND into WORK_DIR/NAME.log, shows the log on failure
  local name=$1
  shift
  if ! "$@" >"$work/$name.log" 2>&1; then
    tail -n 40 "$work/$name.log"
    echo "consume_installed_package: $name failed (log: $work/$name.log)"
    exit 1
  fi
}

step install "$cmake" --install "$build" --prefix "$prefix" --component dev  # not /etc (Packaging.cmake)
src=$(cd "$consumer/../../.." && pwd) build=$(cd "$build" && pwd)
if find "$prefix" -name '*.cmake' -exec grep -lF -e "$src/" -e "$build/" {} + | grep .; then
  echo "consume_installed_package: the installed package names the source or build tree"
  exit 1
fi
step configure "$cmake" -S "$consumer" -B "$work/build" -DCMAKE_PREFIX_PATH="$prefix" "$@"
step build "$cmake" --build "$work/build"
"$work/build/hybridcell_consumer" "$robot"
