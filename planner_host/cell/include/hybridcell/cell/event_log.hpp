// The cell's event log: JSON lines, flushed line by line, so a crash loses at most the line
// being written. Line 1 is the header (format "hybridcell-cell-log/1", the flow's settings and
// the whole CellPlan); then, in order, every input CellFlow received and every decision it made:
//   {"type":"input","t":12.5,"input":{"kind":"cp1_taken","part":"MAIN FAN",...}}
//   {"type":"decision","t":12.5,"kind":"accept","part":"MAIN FAN","text":"MAIN FAN as planned"}
// Times are CLOCK_MONOTONIC seconds. Ticks are logged only when they caused a decision (a tick
// without one changes no state, so the replay is the same without it).
// replay_log feeds the logged inputs to a fresh CellFlow and compares its decisions, in order,
// with the logged ones (kind, part and text; times are the inputs').
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "hybridcell/cell/cell_flow.hpp"

namespace hybridcell::cell {

[[nodiscard]] std::string input_to_json(const CellInput& in);
// Throws std::invalid_argument naming the bad field.
[[nodiscard]] CellInput input_from_json(const std::string& text);
[[nodiscard]] std::string decision_to_json(const Decision& d);

class EventLog {
 public:
  EventLog() = default;
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  // Creates (truncates) the file; false with *error set when it cannot be written.
  [[nodiscard]] bool open(const std::string& path, std::string* error);
  void header(const CellPlan& plan, const FlowConfig& flow, const std::string& config_file);
  void input(const CellInput& in);
  void decisions(const std::vector<Decision>& ds);
  [[nodiscard]] bool ok() const { return file_ != nullptr && !failed_; }  // false after a write error
  // Every line, as written, also goes to `sink` (planner_host's MCAP recording, issue 25); set
  // before header(). Called on the writing thread; with no file open the sink still gets them.
  void tee(std::function<void(const std::string& line)> sink) { sink_ = std::move(sink); }

 private:
  void line(const std::string& text);
  std::FILE* file_ = nullptr;
  bool failed_ = false;
  std::function<void(const std::string&)> sink_;
};

struct ReplayResult {
  bool same = false;             // every decision matched and none is missing or extra
  std::size_t inputs = 0, decisions = 0;
  std::string first_difference;  // "line N: logged ... / replayed ..." when !same
  std::string error;             // unreadable or malformed log (then same is false)
};

// Never throws; cost: one CellFlow step per logged input.
[[nodiscard]] ReplayResult replay_log(const std::string& path);

}  // namespace hybridcell::cell
