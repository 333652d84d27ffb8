// planner_host: the perception workstation's software as one process (issue 8).
//
//   planner_host [--config config/cell/jet_engine_sim.json] [--log FILE] [--start-after PART]
//                [--mcap FILE] [--run-for S] [--headless] [--scenario NAME] [--key FILE]
//                [--endpoint NAME=HOST:PORT]... [--web-root DIR] [--dds-domain N [--dds-scans]]
//   planner_host --replay LOG
//   planner_host --check-config [the options above]
//
// Loads the cell configuration, plans the assembly and its instructions, serves the operator
// display (prints its URL), tracks the humans (skeleton UDP -> HumanSpheres to safety_mcu), shows
// safety_mcu's status, scans the control points, runs CellFlow and the robot's transfers, and
// writes the event log. Prints a timeline (one "cell t=..." line per decision) and a JSON summary.
// Exit: 0 assembly complete (or --run-for reached with no failure), 1 replay differs, 2 bad
// configuration or arguments (message names the problem; nothing was sent to the robot), 3 the
// run ended incomplete. --check-config loads every file the options name (config_check.hpp),
// exits 0 or 2 and starts nothing.
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "config_check.hpp"
#include "host.hpp"
#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/cell/event_log.hpp"

namespace {

[[noreturn]] void usage(const std::string& what) {
  std::fprintf(
      stderr,
      "planner_host: %s\n(usage at the top of planner_host/app/main.cpp, docs/operation.md)\n",
      what.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  hybridcell::cell::HostOptions o;
  std::string replay;
  bool check_only = false;
  std::vector<std::string> endpoints;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--check-config") {
      check_only = true;
      continue;
    }
    if (a == "--mcap") {  // the session as MCAP too (docs/recording.md)
      o.mcap_path = value();
      continue;
    }
    // Skeletons from sensor_node processes over DDS (docs/distributed.md).
    if (a == "--dds-domain") {
      char* end = nullptr;
      const std::string v = value();
      o.dds_domain = static_cast<int>(std::strtol(v.c_str(), &end, 10));
      if (v.empty() || *end != '\0' || o.dds_domain < 0 || o.dds_domain > 230)
        usage("--dds-domain wants 0..230");
      continue;
    }
    // The control points' scans from their depth nodes (scan_node) over DDS too.
    if (a == "--dds-scans") {
      o.dds_scans = true;
      continue;
    }
    if (a == "--config") o.config_path = value();
    else if (a == "--log") o.log_path = value();
    else if (a == "--start-after") o.start_after = value();
    else if (a == "--run-for") {
      char* end = nullptr;
      const std::string v = value();
      o.run_for_s = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(o.run_for_s > 0) || o.run_for_s > 86400) usage("--run-for wants seconds in (0, 86400]");
    } else if (a == "--headless") o.headless = true;
    else if (a == "--scenario") o.scenario = value();
    else if (a == "--key") o.key_file = value();
    else if (a == "--web-root") o.web_root = value();
    else if (a == "--endpoint") endpoints.push_back(value());
    else if (a == "--replay") replay = value();
    else if (a == "--help" || a == "-h") usage("help");
    else usage("unknown option " + a);
  }
  if (o.dds_scans && o.dds_domain < 0) usage("--dds-scans needs --dds-domain N");
  if (!replay.empty()) {
    const hybridcell::cell::ReplayResult r = hybridcell::cell::replay_log(replay);
    if (!r.error.empty()) {
      std::fprintf(stderr, "planner_host: replay: %s\n", r.error.c_str());
      return 2;
    }
    if (!r.same) {
      std::printf("replay: DIFFERS after %zu inputs: %s\n", r.inputs, r.first_difference.c_str());
      return 1;
    }
    std::printf("replay: same decisions (%zu inputs, %zu decisions)\n", r.inputs, r.decisions);
    return 0;
  }
  hybridcell::cell::CellConfig config;
  try {
    config = hybridcell::cell::load_cell_config(o.config_path);
  } catch (const std::exception& e) {
    usage(e.what());
  }
  for (const std::string& e : endpoints) {
    const auto eq = e.find('=');
    hybridcell::cell::Endpoint ep;
    if (eq == std::string::npos || !hybridcell::cell::parse_endpoint(e.substr(eq + 1), &ep)) {
      usage("--endpoint wants NAME=HOST:PORT, got " + e);
    }
    const std::string name = e.substr(0, eq);
    auto& eps = config.endpoints;
    if (name == "safety_mcu") eps.safety_mcu = ep;
    else if (name == "host_bind") eps.host_bind = ep;
    else if (name == "motion") eps.motion = ep;
    else if (name == "scan") eps.scan = ep;
    else if (name == "skeleton_listen") eps.skeleton_listen = ep;
    else if (name == "display_bind") eps.display_bind = ep;
    else usage("--endpoint: unknown endpoint " + name);
  }
  if (!o.key_file.empty()) config.endpoints.key_file = o.key_file;
  if (check_only) {
    std::string report;
    const std::string error = hybridcell::cell::check_host_config(config, o, &report);
    std::fputs(report.c_str(), stdout);
    if (!error.empty()) usage(error);
    std::printf("planner_host: config ok: %s\n", config.file.c_str());
    return 0;
  }
  std::signal(SIGPIPE, SIG_IGN);
  return hybridcell::cell::run_host(config, o);
}
