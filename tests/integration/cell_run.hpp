// Runs the whole simulated cell as real processes for one scenario (kuka_sim, safety_mcu,
// planner_host, sim_world on loopback with free ports, a fresh HMAC key), watches the operator
// display over its WebSocket while it runs, and afterwards runs verify_safety on the ground truth
// and planner_host --replay on the event log. Test-only.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace hybridcell::cell::test {

struct CellRunResult {
  int host_exit = -1;        // planner_host's exit status (0: assembly complete)
  int verify_exit = -1;      // verify_safety's
  int replay_exit = -1;      // planner_host --replay's
  std::string dir;           // work folder (kept for the failure message)
  int display_port = 0;      // the operator display's HTTP port (0: it never came up)
  std::string tick_errors;   // what CellRunOptions::on_tick threw, one line each
  std::string host_out;      // planner_host's stdout (timeline + summary)
  std::string verify_out;
  std::string replay_out;
  std::string world_out;
  std::string event_log;     // planner_host's JSONL event log
  std::vector<std::string> display_states;  // every distinct state JSON the page received
  [[nodiscard]] std::string describe() const;  // for failure messages
};

struct CellRunOptions {
  std::string scenario = "none";  // "1".."4", "all" or "none"
  std::string start_after;        // a part name or ""
  double run_for_s = 120;         // the demo's --timeout
  bool hw_sim = false;            // demo_full_cell.sh --hw-sim: the hardware configuration
  bool dds = false;               // demo_full_cell.sh --dds: one sensor_node per Kinect, over DDS
  // Called every 200 ms while the cell runs, once the display is up: its port and the demo's work
  // folder (WORK/taps lists the simulated worker's due taps with hw_sim). May block briefly.
  std::function<void(int display_port, const std::string& work)> on_tick;
};

[[nodiscard]] CellRunResult run_cell(const CellRunOptions& options);
// scenario: "1".."4"; start_after: a part name or ""; run_for_s: the demo's --timeout.
[[nodiscard]] CellRunResult run_cell(const std::string& scenario, const std::string& start_after, double run_for_s);

// Decisions (JSON lines of type "decision") of the event log with this kind, in order.
[[nodiscard]] std::vector<std::string> decisions(const CellRunResult& r, const std::string& kind);

}  // namespace hybridcell::cell::test
