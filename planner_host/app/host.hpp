// planner_host's run: wires configuration, planning, CellFlow, the display, tracking, the safety
// link, the control points and the robot driver, and runs the cell's main loop (20 Hz) until the
// assembly is complete, --run-for passes, or SIGINT/SIGTERM. CellFlow runs on the main loop's
// thread only; the other threads hand it inputs through queues.
#pragma once

#include <string>

#include "hybridcell/cell/cell_config.hpp"

namespace hybridcell::cell {

struct HostOptions {
  std::string config_path = "config/cell/jet_engine_sim.json";
  std::string log_path;     // event log (JSONL); empty = none
  std::string mcap_path;    // the session as an MCAP recording (docs/recording.md); empty = none
  std::string start_after;  // parts up to this one count as assembled
  double run_for_s = 0;     // 0 = until complete
  bool headless = false;    // no banner asking to open the page (the WebSocket is still served)
  std::string scenario;     // recorded in the log and the summary (the world plays it)
  std::string key_file;
  std::string web_root;     // the bundled page; default: the build's share/hybridcell/display
  // Skeleton frames over DDS too (docs/distributed.md): the DDS domain of the sensor_node
  // processes, one reader per calibrated sensor; -1 = UDP/JSON input only.
  int dds_domain = -1;
  // The control points' scans from their depth nodes over DDS (scan_node, dds_scan_source.hpp)
  // instead of the scan channel; needs dds_domain.
  bool dds_scans = false;
};

// Returns the process exit status (see main.cpp).
[[nodiscard]] int run_host(const CellConfig& config, const HostOptions& options);

}  // namespace hybridcell::cell
