#include "host.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "hybridcell/cell/cell_flow.hpp"
#include "hybridcell/cell/cell_plan.hpp"
#include "hybridcell/cell/event_log.hpp"
#include "hybridcell/display/display_server.hpp"
#include "hybridcell/display/safety_view.hpp"
#include "hybridcell/planning/instructions.hpp"
#include "hybridcell/planning/precedence.hpp"
#include "hybridcell/tracking/live_tracker.hpp"
#include "parts_station.hpp"
#include "robot_driver.hpp"
#include "safety_link.hpp"

namespace hybridcell::cell {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double now_s() { return static_cast<double>(tracking::monotonic_us()) * 1e-6; }

// The nearest tracked sphere centre (bone midpoints, hands, head) to the control point's region
// (box), m; a large value when nobody is tracked. Clear = at least human_clearance_m. The radii
// are left out: their safety padding (up to 0.5 m for inferred joints) would keep a worker
// waiting a step away "near" for ever.
double nearest_human_m(const protocol::HumanSpheres& hs, const ControlPointConfig& cp) {
  double best = 1e9;
  for (std::size_t h = 0; h < hs.human_count; ++h) {
    for (std::size_t k = 0; k < hs.humans[h].sphere_count; ++k) {
      const auto& s = hs.humans[h].spheres[k];
      const Eigen::Vector3d c(s.x, s.y, s.z);
      best = std::min(best, (cp.region_min_m - c).cwiseMax(c - cp.region_max_m).cwiseMax(0.0).norm());
    }
  }
  return best;
}

display::Polyline2 rect(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}, {lo.x(), lo.y()}};
}

CellPlan build_plan(const CellConfig& config, const planning::Manifest& m) {
  planning::Planner planner(m, planning::config_from(m));
  const planning::PlanResult r = planner.plan();
  if (r.status != planning::PlanStatus::kComplete) throw std::runtime_error("assembly plan incomplete: " + r.message);
  std::vector<int> sequence = {r.base};
  for (int p : planning::lowest_first_order(r.parts, r.before)) sequence.push_back(p);
  const planning::InstructionSet steps = planning::make_instructions(m, r, sequence, {});
  return make_cell_plan(m, r, steps, sequence, config);
}

// Prints one timeline line per decision that is not "ignored" (those go to the log only).
void print_decisions(const std::vector<Decision>& ds, double t0) {
  for (const Decision& d : ds) {
    std::printf("cell t=%8.3f %-14s %s%s%s\n", d.t_s - t0, d.kind.c_str(), d.part.empty() ? "" : d.part.c_str(),
                d.part.empty() ? "" : ": ", d.text.c_str());
  }
  if (!ds.empty()) std::fflush(stdout);
}

}  // namespace

int run_host(const CellConfig& config, const HostOptions& o) {
  const double t0 = now_s();
  char tmpl[] = "/tmp/planner_host.XXXXXX";
  const char* temp_dir = mkdtemp(tmpl);
  if (temp_dir == nullptr) {
    std::fprintf(stderr, "planner_host: cannot create a temporary folder in /tmp\n");
    return 2;
  }
  CellPlan plan;
  std::unique_ptr<planning::Manifest> manifest;
  std::unique_ptr<display::DisplayServer> server;
  std::unique_ptr<SafetyLink> safety;
  std::unique_ptr<tracking::LiveTracker> tracker;
  std::unique_ptr<PartsStation> station;
  std::unique_ptr<RobotDriver> robot;
  std::mutex control_mutex;
  std::vector<std::string> confirmations;
  try {
    // The one read of the manifest and its meshes; planner, display, control points and robot
    // driver all work on this assembly.
    manifest = std::make_unique<planning::Manifest>(planning::load_manifest(config.manifest_path));
    plan = build_plan(config, *manifest);
    display::DisplayServerConfig dc;
    dc.bind_address = config.endpoints.display_bind.host;
    dc.port = config.endpoints.display_bind.port;
    dc.web_root = o.web_root.empty() ? std::string(HC_DISPLAY_WEB_ROOT) : o.web_root;
    dc.assembly = manifest.get();
    dc.allow_control = true;  // the person at the cell confirms their own steps on the screen
    dc.on_control = [&](const display::ControlAction& a) {
      if (a.kind != display::ControlKind::kAcknowledge) return;
      std::lock_guard<std::mutex> lock(control_mutex);
      confirmations.push_back(a.alert_id);
    };
    server = std::make_unique<display::DisplayServer>(dc);
    SafetyLinkConfig sc;
    sc.bind_address = config.endpoints.host_bind.host;
    sc.bind_port = config.endpoints.host_bind.port;
    sc.peer_address = config.endpoints.safety_mcu.host;
    sc.peer_port = config.endpoints.safety_mcu.port;
    sc.key_file = config.endpoints.key_file;
    safety = std::make_unique<SafetyLink>(sc);
    tracking::LiveTrackerConfig tc;
    tc.listen_address = config.endpoints.skeleton_listen.host;
    tc.listen_port = config.endpoints.skeleton_listen.port;
    tc.max_publish_period_s = config.timings.spheres_period_s;
    tc.tracker = tracking::load_tracker_config(config.tracking_path);
    SafetyLink* link = safety.get();
    tracker = std::make_unique<tracking::LiveTracker>(
        tracking::load_calibration(config.skeleton_sensors_path), tc,
        [link](const protocol::HumanSpheres& s, std::uint64_t now_us) { (void)link->send(s, now_us); });
    station = std::make_unique<PartsStation>(config, *manifest, temp_dir);
    robot = std::make_unique<RobotDriver>(config, *manifest, safety.get());
    tracker->start();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_host: %s\n", e.what());
    return 2;
  }
  std::printf("planner_host: level=info config=%s plan_s=%.2f parts=%zu scenario=%s\n", config.file.c_str(),
              now_s() - t0, plan.sequence.size(), o.scenario.empty() ? "none" : o.scenario.c_str());
  std::printf("planner_host: display=%s%s\n", server->url().c_str(), o.headless ? " (headless)" : "  <- open this in a browser");
  std::fflush(stdout);

  const FlowConfig fc{config.timings.human_step_confirm_s};
  CellFlow flow(plan, fc);
  EventLog log;
  std::string error;
  if (!o.log_path.empty() && !log.open(o.log_path, &error)) {
    std::fprintf(stderr, "planner_host: %s\n", error.c_str());
    return 2;
  }
  log.header(plan, fc, config.file);
  station->start();
  robot->start();
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const auto feed = [&](CellInput in, bool log_always) {
    std::vector<RobotRequest> reqs;
    const std::vector<Decision> ds = flow.step(in, &reqs);
    if (log_always || !ds.empty()) {
      log.input(in);
      log.decisions(ds);
    }
    print_decisions(ds, t0);
    for (const RobotRequest& r : reqs) robot->submit(r);
  };
  CellInput start;
  start.kind = InputKind::kStart;
  start.t_s = now_s();
  start.part = o.start_after;
  feed(start, true);
  const double loop_t0 = now_s();  // --run-for counts from here (planning can take seconds)

  display::SafetyMode mode = display::SafetyMode::kStop;
  bool have_mode = false;
  int humans_seen = -1;
  bool zone_seen = false;
  std::uint64_t generation = 0;
  StationTask last_task;
  Awaiting last_wait = Awaiting::kNothing;
  std::string last_cp2;
  double complete_at = -1, last_publish = 0;
  std::string last_json;
  const Eigen::Vector3d tmin = config.table_center_m - config.table_size_m / 2 - Eigen::Vector3d(0.1, 0.1, 0);
  const Eigen::Vector3d tmax = config.table_center_m + config.table_size_m / 2 + Eigen::Vector3d(0.3, 0.1, 0);
  Eigen::Vector3d lo = config.cp1.region_min_m.cwiseMin(tmin), hi = config.robot_base_m.cwiseMax(tmax);
  lo -= Eigen::Vector3d(0.6, 0.6, 0);
  hi += Eigen::Vector3d(0.6, 0.6, 0);

  while (!g_stop) {
    const double t = now_s();
    for (CellInput in : station->take_inputs()) feed(in, true);
    for (const RobotEvent& e : robot->take_events()) {
      CellInput in;
      in.kind = e.kind;
      in.t_s = now_s();
      in.part = e.part;
      in.detail = e.detail;
      feed(in, true);
    }
    {
      std::vector<std::string> ids;
      {
        std::lock_guard<std::mutex> lock(control_mutex);
        ids.swap(confirmations);
      }
      for (const std::string& id : ids) {
        CellInput in;
        in.kind = InputKind::kConfirm;
        in.t_s = now_s();
        in.confirm_id = id;
        feed(in, true);
      }
    }
    // safety_mcu's status: a mode change is an input; silence over 0.5 s reads as STOP.
    const auto reading = safety->latest();
    display::SafetyView sv;
    sv.mode = display::SafetyMode::kStop;
    sv.reason = "no status from safety_mcu";
    if (reading && tracking::monotonic_us() - reading->received_us < 500'000) sv = display::to_safety_view(reading->status);
    if (!have_mode || sv.mode != mode) {
      have_mode = true;
      mode = sv.mode;
      CellInput in;
      in.kind = InputKind::kSafety;
      in.t_s = t;
      in.mode = mode;
      in.detail = sv.reason;
      feed(in, true);
    }
    // Tracking: humans and whether one is at the robot's table.
    const protocol::HumanSpheres hs = tracker->latest();
    bool in_zone = false;
    display::TopView top;
    for (std::size_t h = 0; h < hs.human_count; ++h) {
      for (std::size_t k = 0; k < hs.humans[h].sphere_count; ++k) {
        const auto& s = hs.humans[h].spheres[k];
        const double x = s.x, y = s.y, rad = s.radius;
        top.human_spheres.push_back({x, y, rad});
        if (x + rad > tmin.x() && x - rad < tmax.x() && y + rad > tmin.y() && y - rad < tmax.y()) {
          in_zone = true;
        }
      }
    }
    if (static_cast<int>(hs.human_count) != humans_seen || in_zone != zone_seen) {
      humans_seen = static_cast<int>(hs.human_count);
      zone_seen = in_zone;
      CellInput in;
      in.kind = InputKind::kHumans;
      in.t_s = t;
      in.humans = humans_seen;
      in.human_in_robot_zone = in_zone;
      feed(in, true);
    }
    CellInput tick;
    tick.kind = InputKind::kTick;
    tick.t_s = t;
    feed(tick, false);

    // Tell the control points what the flow waits for.
    const Awaiting w = flow.awaiting();
    if (w != last_wait || flow.awaited_cp2_part() != last_cp2) {
      ++generation;
      last_wait = w;
      last_cp2 = flow.awaited_cp2_part();
    }
    StationTask task;
    task.awaiting = w;
    task.cp2_part = last_cp2;
    task.generation = generation;
    const double near1 = nearest_human_m(hs, config.cp1), near2 = nearest_human_m(hs, config.cp2);
    task.cp1_clear = near1 >= config.cp1.decision.human_clearance_m;
    task.cp2_clear = near2 >= config.cp2.decision.human_clearance_m;
    if (task.cp1_clear != last_task.cp1_clear || task.cp2_clear != last_task.cp2_clear) {
      std::printf("planner_host: level=info t=%.3f cp1_clear=%d cp1_nearest_m=%.2f cp2_clear=%d cp2_nearest_m=%.2f\n", t - t0,
                  task.cp1_clear ? 1 : 0, std::min(near1, 99.0), task.cp2_clear ? 1 : 0, std::min(near2, 99.0));
      std::fflush(stdout);
    }
    last_task = task;
    if (const int p = plan.index_of(last_cp2); p >= 0) task.cp2_required = plan.parts[static_cast<std::size_t>(p)].intake;
    station->set_task(task);

    // The display.
    display::DisplayState v = flow.view();
    if (v.part) v.part->mesh_url = server->mesh_url(v.part->name).value_or("");
    for (auto& a : v.assembled) a.mesh_url = server->mesh_url(a.name).value_or("");
    v.safety = sv;
    top.robot_links.push_back(robot->link_polyline());
    top.cell_outline_m = rect(lo, hi);
    top.zones = {rect(config.cp1.region_min_m, config.cp1.region_max_m), rect(config.cp2.region_min_m, config.cp2.region_max_m)};
    v.top_view = top;
    const std::string json = display::to_json(v);
    if (json != last_json || t - last_publish > 0.5) {
      server->publish(v);
      last_json = json;
      last_publish = t;
    }

    if (flow.complete() && !flow.robot_busy() && complete_at < 0) complete_at = t;
    if (complete_at >= 0 && t - complete_at > 1.5) break;
    if (o.run_for_s > 0 && t - loop_t0 > o.run_for_s) break;
    if (!log.ok() && !o.log_path.empty()) {
      std::fprintf(stderr, "planner_host: the event log %s cannot be written any more; stopping the cell\n", o.log_path.c_str());
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const CellFlow::Stats st = flow.stats();
  const auto tc = tracker->counters();
  nlohmann::json summary = {{"complete", flow.complete()},
                            {"elapsed_s", now_s() - t0},
                            {"assembled", flow.assembled()},
                            {"sequence", flow.sequence()},
                            {"safety_stops", st.safety_stops},
                            {"deviations",
                             {{"process_error", st.deviations_error},
                              {"improvement", st.deviations_improvement},
                              {"adjustment", st.deviations_adjustment}}},
                            {"robot_failures", st.robot_failures},
                            {"scans", station->scans()},
                            {"tracker", {{"frames", tc.frames}, {"refused", tc.refused}, {"published", tc.published}}},
                            {"scenario", o.scenario},
                            {"log", o.log_path}};
  std::printf("summary %s\n", summary.dump().c_str());
  std::fflush(stdout);
  robot.reset();
  station.reset();
  tracker.reset();
  std::filesystem::remove_all(temp_dir);
  return flow.complete() ? 0 : 3;
}

}  // namespace hybridcell::cell
