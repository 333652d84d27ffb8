#!/usr/bin/env bash
# ctest mcap_reference_reader (issue 25 §2): planner_host's MCAP recordings, read by the
# reference reader @mcap/core (npm, pinned in tests/recording/reader/package-lock.json).
#   0. planner_host --mcap into a folder that does not exist: exit 2, the message names the file.
#   1. mcap_fixture writes 3000 messages of known content (seeded); check_mcap.mjs reads them back
#      through the indexes and as a stream: same messages, counts, times, CRCs.
#   2. A 60 s whole-cell session (scripts/demo_full_cell.sh, scenario 1, --mcap): every channel
#      and schema listed, /cell/log the event log line for line, times as written; and the
#      decisions replayed from the MCAP file (planner_host --replay on its /cell/log) are the
#      live run's.
# Usage: run_mcap_checks.sh SOURCE_DIR BUILD_DIR [SESSION_S]. Exit 0 pass, 1 fail, 77 skip (no node).
set -euo pipefail
src=$1 build=$2 session_s=${3:-60}  # the first pick waits for CP1's reference: ~30 s on a loaded VM
command -v node >/dev/null && command -v npm >/dev/null || { echo "SKIP: node and npm are needed for @mcap/core"; exit 77; }
reader=$build/tests/recording/reader
mkdir -p "$reader"
cp "$src/tests/recording/reader/package.json" "$src/tests/recording/reader/package-lock.json" \
   "$src/tests/recording/reader/check_mcap.mjs" "$reader/"
if ! cmp -s "$reader/package-lock.json" "$reader/node_modules/.package-lock.json.installed" 2>/dev/null; then
  echo "-- npm ci: installs the MCAP reference reader @mcap/core (pinned) into $reader"
  npm ci --prefix "$reader" --ignore-scripts --no-audit --no-fund >"$reader/npm.log" 2>&1 ||
    { echo "FAIL: npm ci of @mcap/core failed (registry unreachable?):"; tail -n 5 "$reader/npm.log"; exit 1; }
  cp "$reader/package-lock.json" "$reader/node_modules/.package-lock.json.installed"
fi
work=$(mktemp -d /tmp/hc_mcap_test.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail=0

echo "-- 0. planner_host refuses a recording it cannot create, naming it (exit 2, before the cell starts)"
. "$src/scripts/free_ports.sh"
base=$(free_port_base 3)
od -An -tx1 -N32 /dev/urandom | tr -d ' \n' >"$work/key"
chmod 600 "$work/key"
rc=0
"$build/bin/planner_host" --config "$src/config/cell/jet_engine_sim.json" --key "$work/key" --headless --run-for 1 \
  --mcap /nonexistent-dir/cell.mcap --endpoint "display_bind=127.0.0.1:$base" \
  --endpoint "skeleton_listen=127.0.0.1:$((base + 1))" --endpoint "host_bind=127.0.0.1:$((base + 2))" \
  >"$work/refuse.out" 2>&1 || rc=$?
if ((rc == 2)) && grep -q "/nonexistent-dir/cell.mcap: cannot create the recording" "$work/refuse.out"; then
  echo "   $(tail -n 1 "$work/refuse.out")"
else
  echo "FAIL: planner_host --mcap /nonexistent-dir/cell.mcap exited $rc:"; cat "$work/refuse.out"; fail=1
fi

echo "-- 1. a file of known content (mcap_fixture)"
"$build/bin/tests/mcap_fixture" "$work/fixture.mcap" "$work/fixture.jsonl" 25
node "$reader/check_mcap.mjs" "$work/fixture.mcap" --expect "$work/fixture.jsonl" >"$work/fixture.report" ||
  { echo "FAIL: the reference reader disagrees with what mcap_fixture wrote:"; cat "$work/fixture.report"; fail=1; }
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  console.log(`   ${Object.values(r.counts).reduce((a,b)=>a+b,0)} messages, ${r.channels.length} channels, ${r.chunks} chunks read back; failures: ${r.failures.length}`)' "$work/fixture.report"

echo "-- 2. a ${session_s} s cell session recorded by planner_host --mcap"
"$src/scripts/demo_full_cell.sh" --build "$build" --scenario 1 --headless --timeout "$session_s" \
  --work "$work/cell" --mcap "$work/cell.mcap" >"$work/demo.out" 2>&1 || true  # incomplete by design
result=$(cat "$work/cell/result" 2>/dev/null || echo "none")
echo "   demo result: $result"
if [[ "$result" != *"verify=0 replay=0"* || ! -s "$work/cell.mcap" ]]; then
  echo "FAIL: the session did not run (result: $result)"; tail -n 30 "$work/demo.out"; cat "$work/cell/planner_host.err" 2>/dev/null; exit 1
fi
node "$reader/check_mcap.mjs" "$work/cell.mcap" --cell "$work/cell/cell.jsonl" --dump /cell/log "$work/from_mcap.jsonl" \
  >"$work/cell.report" || { echo "FAIL: the recording:"; cat "$work/cell.report"; fail=1; }
node -e 'const r=JSON.parse(require("fs").readFileSync(process.argv[1]));
  console.log(`   ${(require("fs").statSync(r.file).size/1e6).toFixed(1)} MB, ${r.chunks} chunks; schemas: ${r.schemas.map(s=>s.name).join(" ")}`);
  for (const [t,n] of Object.entries(r.counts).sort()) console.log(`   ${t.padEnd(22)} ${n}`);
  if (r.failures.length) console.log("   failures:\n   " + r.failures.slice(0,20).join("\n   "))' "$work/cell.report"
echo "-- replay of the decisions from the MCAP file"
if "$build/bin/planner_host" --replay "$work/from_mcap.jsonl" >"$work/replay.out" 2>&1; then
  sed 's/^/   /' "$work/replay.out"
else
  echo "FAIL: the replay from the MCAP file differs:"; cat "$work/replay.out"; fail=1
fi
live=$(grep -c '"type":"decision"' "$work/cell/cell.jsonl" || true)
replayed=$(sed -n 's/.*(\([0-9]*\) inputs, \([0-9]*\) decisions).*/\2/p' "$work/replay.out")
echo "   live run: $live decisions; replayed from the MCAP file: ${replayed:-none}"
[[ "$live" == "$replayed" && "$live" -gt 0 ]] || { echo "FAIL: decision counts differ or are zero"; fail=1; }
((fail == 0)) && echo "PASS" || { cp -r "$work" "$work.kept" && echo "work files kept in $work.kept"; }
exit $fail
