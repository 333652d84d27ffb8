// libFuzzer target: the cell's event log as replay_log reads it back (planner_host --replay,
// demo_full_cell.sh's replay check). A log is a file anybody can hand the tool: truncated by a
// crash, edited, or not a log at all. Contract: replay_log never throws and never crashes; a
// log it does not call the same carries an error or the first difference, one it calls the same
// carries neither.
#include <cstddef>
#include <cstdint>

#include "hybridcell/cell/event_log.hpp"
#include "input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hc_fuzz::write_input("cell.jsonl", data, size);
  const hybridcell::cell::ReplayResult r = hybridcell::cell::replay_log(path);
  if (r.same && (!r.error.empty() || !r.first_difference.empty())) __builtin_trap();
  if (!r.same && r.error.empty() && r.first_difference.empty()) __builtin_trap();
  return 0;
}
