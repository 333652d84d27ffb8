// libFuzzer target: the cell's event log as replay_log reads it back (planner_host --replay,
// demo_full_cell.sh's replay check). A log is a file anybody can hand the tool: truncated by a
// crash, edited, or not a log at all. Contract: replay_log never throws and never crashes; a
// log it does not call the same carries an error or the first difference, one it calls the same
// carries neither.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "hybridcell/cell/event_log.hpp"

namespace {

std::string make_input_path() {
  static char dir[] = "/tmp/hc_event_log_fuzz.XXXXXX";
  if (mkdtemp(dir) == nullptr) std::abort();
  std::atexit([] { std::filesystem::remove_all(dir); });
  return std::string(dir) + "/cell.jsonl";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = make_input_path();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) std::abort();
  }
  const hybridcell::cell::ReplayResult r = hybridcell::cell::replay_log(path);
  if (r.same && (!r.error.empty() || !r.first_difference.empty())) __builtin_trap();
  if (!r.same && r.error.empty() && r.first_difference.empty()) __builtin_trap();
  return 0;
}
