#include "host.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "hybridcell/cell/cell_flow.hpp"
#include "hybridcell/cell/cell_plan.hpp"
#include "hybridcell/cell/event_log.hpp"
#include "hybridcell/cell/zones.hpp"
#include "hybridcell/dds_input/dds_cell_output.hpp"
#include "hybridcell/dds_input/dds_scan_source.hpp"
#include "hybridcell/dds_input/dds_skeleton_input.hpp"
#include "hybridcell/dds_input/dds_spheres_output.hpp"
#include "hybridcell/display/confirm_button.hpp"
#include "hybridcell/display/display_server.hpp"
#include "hybridcell/display/safety_view.hpp"
#include "hybridcell/planning/instructions.hpp"
#include "hybridcell/planning/precedence.hpp"
#include "hybridcell/recording/cell_recorder.hpp"
#include "hybridcell/tracking/knock_guard.hpp"
#include "hybridcell/tracking/live_tracker.hpp"
#include "parts_station.hpp"
#include "robot_driver.hpp"
#include "safety_link.hpp"

namespace hybridcell::cell {
namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

double now_s() { return static_cast<double>(tracking::monotonic_us()) * 1e-6; }

CellPlan build_plan(const CellConfig& config, const planning::Manifest& m) {
  planning::Planner planner(m, planning::config_from(m));
  const planning::PlanResult r = planner.plan();
  if (r.status != planning::PlanStatus::kComplete)
    throw std::runtime_error("assembly plan incomplete: " + r.message);
  std::vector<int> sequence = {r.base};
  for (int p : planning::lowest_first_order(r.parts, r.before)) sequence.push_back(p);
  const planning::InstructionSet steps = planning::make_instructions(m, r, sequence, {});
  return make_cell_plan(m, r, steps, sequence, config);
}

// Prints one timeline line per decision that is not "ignored" (those go to the log only).
void print_decisions(const std::vector<Decision>& ds, double t0) {
  for (const Decision& d : ds) {
    std::printf("cell t=%8.3f %-14s %s%s%s\n", d.t_s - t0, d.kind.c_str(),
                d.part.empty() ? "" : d.part.c_str(), d.part.empty() ? "" : ": ", d.text.c_str());
  }
  if (!ds.empty()) std::fflush(stdout);
}

// Everything run_host wires together, owned in one place; destroyed in reverse order of
// construction (the robot driver and the station before the tracker and the link they use).
struct Host {
  CellPlan plan;
  std::unique_ptr<planning::Manifest> assembly;
  // Before the server: its I/O thread may still tap "Done" while it shuts down.
  std::mutex control_mutex;
  std::vector<std::string> confirmations;  // display "Done" taps, under control_mutex
  int button_presses = 0;                  // the physical button's, under control_mutex
  std::unique_ptr<display::DisplayServer> server;
  std::unique_ptr<display::ConfirmButton> button;  // null without "confirm_button"
  std::unique_ptr<SafetyLink> safety;
  std::unique_ptr<recording::CellRecorder> recorder;  // null without --mcap; outlives the tracker
  // The spheres for DDS viewers: null without --dds-domain; outlives the tracker that writes it.
  std::unique_ptr<dds_input::DdsSpheresOutput> dds_spheres;
  // The cell's state for DDS viewers (joints, safety status, instruction, event-log lines):
  // null without --dds-domain; written by the main loop only.
  std::unique_ptr<dds_input::DdsCellOutput> dds_cell;
  std::unique_ptr<tracking::LiveTracker> tracker;
  // Sensors the running calibration check reported knocked (the tracker's check thread adds).
  mutable std::mutex knock_mutex;
  std::vector<tracking::KnockReport> knocked;        // under knock_mutex
  std::unique_ptr<dds_input::DdsSkeletonInput> dds;  // null without --dds-domain; feeds the tracker
  std::unique_ptr<dds_input::DdsScanSource> dds_scans;  // null without --dds-scans; the station's
  std::unique_ptr<PartsStation> station;
  std::unique_ptr<RobotDriver> robot;
};

// The physical "Done" button: each press is counted for the main loop, which turns it into a
// confirmation of whatever step is current then.
display::ConfirmButtonConfig button_config(const CellConfig& config, Host* h) {
  const ConfirmButtonSettings& b = config.confirm_button;
  display::ConfirmButtonConfig bc;
  bc.host = b.modbus.host;
  bc.port = b.modbus.port;
  bc.unit_id = b.unit_id;
  bc.discrete_input = b.discrete_input;
  bc.poll_period_s = b.poll_period_s;
  bc.on_press = [h] {
    std::lock_guard<std::mutex> lock(h->control_mutex);
    ++h->button_presses;
  };
  bc.log = [](std::string_view line) {
    std::printf("planner_host: %.*s\n", static_cast<int>(line.size()), line.data());
    std::fflush(stdout);
  };
  return bc;
}

// The DDS input: one reader per calibrated sensor, frames into the tracker's own UDP port
// (docs/distributed.md); health changes are logged as they happen.
void start_dds_input(const CellConfig& config, const HostOptions& o, Host* h) {
  dds_input::DdsSkeletonInputConfig dc;
  dc.domain_id = static_cast<std::uint32_t>(o.dds_domain);
  for (const tracking::SensorPose& s :
       tracking::load_calibration(config.skeleton_sensors_path).sensors)
    dc.sensors.push_back(s.sensor_id);
  const std::string& listen = config.endpoints.skeleton_listen.host;
  dc.forward_address = listen == "0.0.0.0" ? "127.0.0.1" : listen;
  dc.forward_port = h->tracker->local_port();
  h->dds = std::make_unique<dds_input::DdsSkeletonInput>(
      dc, [](std::uint16_t sensor, dds_input::SensorHealth s, std::uint64_t now_us) {
        std::printf("planner_host: dds sensor=%u health=%s t_us=%llu\n",
                    static_cast<unsigned>(sensor), dds_input::to_string(s),
                    static_cast<unsigned long long>(now_us));
        std::fflush(stdout);
      });
  h->dds->start();
}

// Loads the assembly once (planner, display, control points and robot driver all work on it),
// plans it, and starts the display server, the safety link and the tracker. Throws with the
// reason on bad configuration or files.
void wire(const CellConfig& config, const HostOptions& o, const char* temp_dir, Host* h) {
  h->assembly = std::make_unique<planning::Manifest>(planning::load_manifest(config.manifest_path));
  h->plan = build_plan(config, *h->assembly);
  display::DisplayServerConfig dc;
  dc.bind_address = config.endpoints.display_bind.host;
  dc.port = config.endpoints.display_bind.port;
  dc.web_root = o.web_root.empty() ? std::string(HC_DISPLAY_WEB_ROOT) : o.web_root;
  dc.assembly = h->assembly.get();
  dc.allow_control = true;  // the person at the cell confirms their own steps on the screen
  dc.on_control = [h](const display::ControlAction& a) {
    if (a.kind != display::ControlKind::kAcknowledge) return;
    std::lock_guard<std::mutex> lock(h->control_mutex);
    h->confirmations.push_back(a.alert_id);
  };
  h->server = std::make_unique<display::DisplayServer>(dc);
  if (config.confirm_button.enabled)
    h->button = std::make_unique<display::ConfirmButton>(button_config(config, h));
  SafetyLinkConfig sc;
  sc.bind_address = config.endpoints.host_bind.host;
  sc.bind_port = config.endpoints.host_bind.port;
  sc.peer_address = config.endpoints.safety_mcu.host;
  sc.peer_port = config.endpoints.safety_mcu.port;
  sc.key_file = config.endpoints.key_file;
  h->safety = std::make_unique<SafetyLink>(sc);
  tracking::LiveTrackerConfig tc;
  tc.listen_address = config.endpoints.skeleton_listen.host;
  tc.listen_port = config.endpoints.skeleton_listen.port;
  tc.max_publish_period_s = config.timings.spheres_period_s;
  tc.tracker = tracking::load_tracker_config(config.tracking_path);
  SafetyLink* link = h->safety.get();
  tracking::LiveTrackerHooks hooks;
  if (!o.mcap_path.empty()) {
    recording::CellRecorderConfig rc;
    rc.path = o.mcap_path;
    rc.config_file = config.file;
    rc.scenario = o.scenario;
    h->recorder = std::make_unique<recording::CellRecorder>();
    if (std::string error; !h->recorder->open(rc, &error)) throw std::runtime_error(error);
    hooks.on_frame = [r = h->recorder.get()](const hw::SkeletonFrame& f, tracking::FrameStatus st,
                                             std::uint64_t now_us) {
      r->skeleton(f, tracking::to_string(st), now_us);
    };
  }
  // A knocked sensor: logged as an error with what to do, and listed on the display until the
  // cell is recalibrated (restarted with the new calibration file).
  hooks.on_knock = [h](const tracking::KnockReport& r, std::uint64_t now_us) {
    std::printf("planner_host: tracking level=error %s\n", tracking::describe(r, now_us).c_str());
    std::fflush(stdout);
    std::lock_guard<std::mutex> lock(h->knock_mutex);
    h->knocked.push_back(r);
  };
  if (o.dds_domain >= 0) {
    const auto domain = static_cast<std::uint32_t>(o.dds_domain);
    h->dds_spheres = std::make_unique<dds_input::DdsSpheresOutput>(domain);
    h->dds_cell = std::make_unique<dds_input::DdsCellOutput>(domain);
  }
  h->tracker = std::make_unique<tracking::LiveTracker>(
      tracking::load_calibration(config.skeleton_sensors_path), tc,
      [link, r = h->recorder.get(), d = h->dds_spheres.get()](const protocol::HumanSpheres& s,
                                                              std::uint64_t now_us) {
        (void)link->send(s, now_us);  // the safety channel first
        if (r != nullptr) r->spheres(s, now_us);
        if (d != nullptr) (void)d->publish(s);
      },
      hooks);
  h->station = std::make_unique<PartsStation>(config, *h->assembly, temp_dir);
  if (o.dds_scans) {
    h->dds_scans = std::make_unique<dds_input::DdsScanSource>(
        static_cast<std::uint32_t>(o.dds_domain),
        std::vector<std::string>{config.cp1.name, config.cp2.name});
    h->station->set_scan_source(
        [s = h->dds_scans.get()](const std::string& cp, int frames, int timeout_ms) {
          dds_input::DdsScanAnswer a = s->request(cp, frames, timeout_ms);
          ScanResult r;
          r.error = std::move(a.error);
          for (dds_input::DdsScanFrame& f : a.frames) {
            parts::ScanFile file;
            file.points = std::move(f.points);  // the clouds are handed on, not copied
            file.sensor_origin = f.origin;
            file.dropped_non_finite = f.dropped_non_finite;
            r.frames.push_back(std::move(file));
          }
          return r;
        });
  }
  if (h->recorder) {
    h->station->set_scan_observer([r = h->recorder.get()](const std::string& cp,
                                                          const std::vector<Eigen::Vector3d>& pts,
                                                          std::size_t clusters) {
      std::vector<float> xyz;
      xyz.reserve(3 * pts.size());
      for (const Eigen::Vector3d& p : pts)
        xyz.insert(xyz.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z())});
      r->scan(cp, xyz, clusters, tracking::monotonic_us());
    });
  }
  h->robot = std::make_unique<RobotDriver>(config, *h->assembly, h->safety.get());
  h->robot->set_people([tracker = h->tracker.get()] { return tracker->latest(); });
  h->tracker->start();
  if (o.dds_domain >= 0) start_dds_input(config, o, h);
}

// Feeds one input to the flow: logs it (always, or only when it caused decisions), prints the
// decisions and hands the robot requests that became due to the driver.
class Feeder {
 public:
  Feeder(CellFlow* flow, EventLog* log, RobotDriver* robot, double t0)
      : flow_(flow), log_(log), robot_(robot), t0_(t0) {}
  void operator()(const CellInput& in, bool log_always) {
    std::vector<RobotRequest> reqs;
    const std::vector<Decision> ds = flow_->step(in, &reqs);
    if (log_always || !ds.empty()) {
      log_->input(in);
      log_->decisions(ds);
    }
    print_decisions(ds, t0_);
    for (const RobotRequest& r : reqs) robot_->submit(r);
  }

 private:
  CellFlow* flow_;
  EventLog* log_;
  RobotDriver* robot_;
  double t0_;
};

// The robot driver's events (picked, done, failed) as inputs.
void poll_robot(Host& h, Feeder& feed) {
  for (const RobotEvent& e : h.robot->take_events()) {
    CellInput in;
    in.kind = e.kind;
    in.t_s = now_s();
    in.part = e.part;
    in.detail = e.detail;
    feed(in, true);
  }
}

// The display's "Done" taps (each names the step it confirms) and the button's presses (they
// confirm the step current now; with none, the flow logs the press as ignored) as confirmations.
void poll_confirmations(Host& h, const CellFlow& flow, Feeder& feed) {
  std::vector<std::string> ids;
  {
    std::lock_guard<std::mutex> lock(h.control_mutex);
    ids.swap(h.confirmations);
    for (; h.button_presses > 0; --h.button_presses) ids.push_back(flow.pending_confirm_id());
  }
  for (const std::string& id : ids) {
    CellInput in;
    in.kind = InputKind::kConfirm;
    in.t_s = now_s();
    in.confirm_id = id;
    feed(in, true);
  }
}

// What the main loop remembers between its turns, to feed only changes.
struct LoopState {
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
  std::uint64_t recorded_status_us = 0;  // the last safety_mcu status recorded (--mcap)
  std::string dds_instruction;           // the instruction last written to DDS (--dds-domain)
  // Where the robot's time went (issue 21's side-by-side figures), summed over the loop's turns.
  double last_t = -1;
  double robot_pending_s = 0;   // a robot job was pending (CellFlow::robot_busy)
  double robot_blocked_s = 0;   // ... and safety_mcu reported STOP or FAULT
  double reduced_s = 0;         // ... and it reported SLOW (a lowered override)
  double reduced_lambda_s = 0;  // the integral of the override fraction over reduced_s
};

// Adds the time since the last turn to the robot's time accounts (status `status`, if any).
void account_robot_time(LoopState& st, const CellFlow& flow, const protocol::SafetyStatus* status,
                        double t) {
  const double dt = st.last_t < 0 ? 0.0 : t - st.last_t;
  st.last_t = t;
  if (!flow.robot_busy() || !(dt > 0)) return;
  st.robot_pending_s += dt;
  if (status == nullptr || status->mode == protocol::SafetyMode::kStop ||
      status->mode == protocol::SafetyMode::kFault) {
    st.robot_blocked_s += dt;
  } else if (status->mode == protocol::SafetyMode::kSlow) {
    st.reduced_s += dt;
    st.reduced_lambda_s += dt * status->speed_override_pct / 100.0;
  }
}

protocol::SafetyMode to_protocol(display::SafetyMode m) {
  switch (m) {
    case display::SafetyMode::kRun:
      return protocol::SafetyMode::kRun;
    case display::SafetyMode::kSlow:
      return protocol::SafetyMode::kSlow;
    case display::SafetyMode::kStop:
      return protocol::SafetyMode::kStop;
    case display::SafetyMode::kFault:
      break;
  }
  return protocol::SafetyMode::kFault;
}

// The DDS viewers' samples of this turn (the loop's rate, 20 Hz): the posture and safety_mcu's
// status as the display shows it, repeated every turn so a viewer also sees safety_mcu fall silent.
void publish_dds_turn(Host& h, const display::SafetyView& sv, const std::vector<double>& q,
                      std::uint64_t now) {
  (void)h.dds_cell->publish_joints(q, now);
  dds_input::CellSafety s;
  if (const auto reading = h.safety->latest()) {
    s.status = reading->status;
    s.received_us = reading->received_us;
    s.fresh = now - reading->received_us < 500'000;
  }
  s.mode = to_protocol(sv.mode);
  s.mode_text = display::to_string(sv.mode);
  s.reason = sv.reason;
  s.action = sv.action;
  (void)h.dds_cell->publish_safety(s);
}

// The recording's samples of this turn: safety_mcu's status when a new one came, the posture;
// and the DDS viewers' (publish_dds_turn), with or without the recording.
void record_turn(Host& h, const display::SafetyView& sv, LoopState& st) {
  if (!h.recorder && !h.dds_cell) return;
  const std::uint64_t now = tracking::monotonic_us();
  const std::vector<double> q = h.robot->posture();
  if (h.dds_cell) publish_dds_turn(h, sv, q, now);
  if (!h.recorder) return;
  if (const auto reading = h.safety->latest();
      reading && reading->received_us != st.recorded_status_us) {
    st.recorded_status_us = reading->received_us;
    recording::SafetyRecord r;
    r.status = reading->status;
    r.mode = display::to_string(sv.mode);
    r.reason = sv.reason;
    r.received_us = reading->received_us;
    h.recorder->safety(r, now);
  }
  h.recorder->joints(q, now);
}

// safety_mcu's status: a mode change is an input; silence over 0.5 s reads as STOP. Returns
// what the display shows of it.
display::SafetyView poll_safety(Host& h, LoopState& st, Feeder& feed, double t) {
  const auto reading = h.safety->latest();
  display::SafetyView sv;
  sv.mode = display::SafetyMode::kStop;
  sv.reason = "no status from safety_mcu";
  if (reading && tracking::monotonic_us() - reading->received_us < 500'000) {
    sv = display::to_safety_view(reading->status);
  }
  if (!st.have_mode || sv.mode != st.mode) {
    st.have_mode = true;
    st.mode = sv.mode;
    CellInput in;
    in.kind = InputKind::kSafety;
    in.t_s = t;
    in.mode = st.mode;
    in.detail = sv.reason;
    feed(in, true);
  }
  return sv;
}

// Tracking: the number of people and whether one is at the robot's table, fed when either
// changes.
void poll_tracking(const protocol::HumanSpheres& hs, const Box2& table, LoopState& st, Feeder& feed,
                   double t) {
  const bool in_zone = human_in_zone(hs, table);
  if (static_cast<int>(hs.human_count) == st.humans_seen && in_zone == st.zone_seen) return;
  st.humans_seen = static_cast<int>(hs.human_count);
  st.zone_seen = in_zone;
  CellInput in;
  in.kind = InputKind::kHumans;
  in.t_s = t;
  in.humans = st.humans_seen;
  in.human_in_robot_zone = in_zone;
  feed(in, true);
}

// Tells the control points what the flow waits for and whether a person is clear of them.
void update_station(Host& h, const CellConfig& config, const CellFlow& flow,
                    const protocol::HumanSpheres& hs, LoopState& st, double t, double t0) {
  const Awaiting w = flow.awaiting();
  if (w != st.last_wait || flow.awaited_cp2_part() != st.last_cp2) {
    ++st.generation;
    st.last_wait = w;
    st.last_cp2 = flow.awaited_cp2_part();
  }
  StationTask task;
  task.awaiting = w;
  task.cp2_part = st.last_cp2;
  task.generation = st.generation;
  const double near1 = nearest_human_m(hs, config.cp1), near2 = nearest_human_m(hs, config.cp2);
  task.cp1_clear = near1 >= config.cp1.decision.human_clearance_m;
  task.cp2_clear = near2 >= config.cp2.decision.human_clearance_m;
  if (task.cp1_clear != st.last_task.cp1_clear || task.cp2_clear != st.last_task.cp2_clear) {
    std::printf(
        "planner_host: level=info t=%.3f cp1_clear=%d cp1_nearest_m=%.2f cp2_clear=%d "
        "cp2_nearest_m=%.2f\n",
        t - t0, task.cp1_clear ? 1 : 0, std::min(near1, 99.0), task.cp2_clear ? 1 : 0,
        std::min(near2, 99.0));
    std::fflush(stdout);
  }
  st.last_task = task;
  if (const int p = h.plan.index_of(st.last_cp2); p >= 0) {
    task.cp2_required = h.plan.parts[static_cast<std::size_t>(p)].intake;
  }
  h.station->set_task(task);
}

// The current instruction for DDS viewers, written when what it says changes (the writer keeps
// it for viewers that join later).
void publish_dds_instruction(Host& h, const display::DisplayState& v, LoopState& st) {
  if (!h.dds_cell) return;
  const display::InstructionView& iv = v.instruction;
  std::string key = std::to_string(iv.step) + "|" + v.action.kind + "|" + iv.part_name + "|" +
                    iv.text + "|" + iv.look_alike_hint + "|" + v.action.confirm_id;
  if (key == st.dds_instruction) return;
  st.dds_instruction = std::move(key);
  dds_input::CellInstruction in;
  in.step = iv.step;
  in.step_count = iv.step_count;
  in.action = v.action.kind;
  in.part = iv.part_name;
  in.text = iv.text;
  in.hint = iv.look_alike_hint;
  in.confirm_id = v.action.confirm_id;
  in.since_us = tracking::monotonic_us();
  (void)h.dds_cell->publish_instruction(in);
}

// The display: the flow's view, mesh URLs, safety, the top view; published on change and at
// least every 0.5 s. The instruction also goes to DDS viewers.
void publish_display(Host& h, const CellConfig& config, const CellFlow& flow,
                     const protocol::HumanSpheres& hs, const display::SafetyView& sv, LoopState& st,
                     double t) {
  display::DisplayState v = flow.view();
  publish_dds_instruction(h, v, st);
  if (v.part) v.part->mesh_url = h.server->mesh_url(v.part->name).value_or("");
  for (auto& a : v.assembled) a.mesh_url = h.server->mesh_url(a.name).value_or("");
  display::show_safety(sv, &v);  // the panel and the banner give the same reason
  {
    // Info, not a banner: the worker need not act, the cell's maintainer must recalibrate.
    std::lock_guard<std::mutex> lock(h.knock_mutex);
    for (const tracking::KnockReport& r : h.knocked) {
      v.alerts.push_back({display::Severity::kInfo, "sensor-knocked-" + std::to_string(r.sensor_id),
                          "Sensor " + r.name + " has moved since calibration" +
                              (r.excluded ? " and is no longer used" : "") +
                              ": recalibrate the sensors (calibrate_sensors)"});
    }
  }
  display::TopView top;
  for (std::size_t p = 0; p < hs.human_count; ++p) {
    for (std::size_t k = 0; k < hs.humans[p].sphere_count; ++k) {
      const auto& s = hs.humans[p].spheres[k];
      top.human_spheres.push_back({s.x, s.y, s.radius});
    }
  }
  top.robot_links.push_back(h.robot->link_polyline());
  const Box2 outline = cell_outline(config);
  top.cell_outline_m = rect(outline.min_m, outline.max_m);
  top.zones = {rect(config.cp1.region_min_m, config.cp1.region_max_m),
               rect(config.cp2.region_min_m, config.cp2.region_max_m)};
  v.top_view = top;
  const std::string json = display::to_json(v);
  if (json != st.last_json || t - st.last_publish > 0.5) {
    h.server->publish(v);
    st.last_json = json;
    st.last_publish = t;
  }
}

void print_summary(const Host& h, const CellFlow& flow, const HostOptions& o, const LoopState& ls,
                   double t0) {
  const CellFlow::Stats st = flow.stats();
  const auto tc = h.tracker->counters();
  nlohmann::json summary = {
      {"complete", flow.complete()},
      {"elapsed_s", now_s() - t0},
      {"assembled", flow.assembled()},
      {"sequence", flow.sequence()},
      {"safety_stops", st.safety_stops},
      {"safety_stops_robot_pending", st.safety_stops_robot_pending},
      {"deviations",
       {{"process_error", st.deviations_error},
        {"improvement", st.deviations_improvement},
        {"adjustment", st.deviations_adjustment}}},
      {"robot_failures", st.robot_failures},
      {"robot",
       {{"pending_s", ls.robot_pending_s},
        {"blocked_s", ls.robot_blocked_s},
        {"reduced_s", ls.reduced_s},
        {"mean_reduced_fraction", ls.reduced_s > 0 ? ls.reduced_lambda_s / ls.reduced_s : 1.0}}},
      {"scans", h.station->scans()},
      {"tracker",
       {{"frames", tc.frames},
        {"refused", tc.refused},
        {"published", tc.published},
        {"excluded", tc.excluded},
        {"knocked_sensors", tc.knocked_sensors}}},
      {"scenario", o.scenario},
      {"log", o.log_path}};
  if (h.dds) {
    // Per sensor PC (--dds-domain): what reached the tracker over DDS, and the clock's offset.
    nlohmann::json sensors = nlohmann::json::array();
    for (const dds_input::DdsSensorStatus& s : h.dds->status()) {
      sensors.push_back({{"sensor", s.sensor_id},
                         {"health", dds_input::to_string(s.health)},
                         {"frames", s.frames},
                         {"refused", s.refused},
                         {"clock_refused", s.clock_refused},
                         {"clock_offset_ms", s.clock.valid ? s.clock.offset_us * 1e-3 : 0.0},
                         {"deadline_missed", s.deadline_missed}});
    }
    summary["dds_sensors"] = sensors;
  }
  std::printf("summary %s\n", summary.dump().c_str());
  std::fflush(stdout);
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
  Host h;
  try {
    wire(config, o, temp_dir, &h);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "planner_host: %s\n", e.what());
    return 2;
  }
  std::printf("planner_host: level=info config=%s plan_s=%.2f parts=%zu scenario=%s\n",
              config.file.c_str(), now_s() - t0, h.plan.sequence.size(),
              o.scenario.empty() ? "none" : o.scenario.c_str());
  std::printf("planner_host: display=%s%s\n", h.server->url().c_str(),
              o.headless ? " (headless)" : "  <- open this in a browser");
  std::fflush(stdout);

  const FlowConfig fc{config.timings.human_step_confirm_s};
  CellFlow flow(h.plan, fc);
  EventLog log;
  std::string error;
  if (!o.log_path.empty() && !log.open(o.log_path, &error)) {
    std::fprintf(stderr, "planner_host: %s\n", error.c_str());
    return 2;
  }
  if (h.recorder || h.dds_cell) {
    log.tee([r = h.recorder.get(), d = h.dds_cell.get()](const std::string& line) {
      const std::uint64_t now = tracking::monotonic_us();
      if (r != nullptr) r->log_line(line, now);
      if (d != nullptr) (void)d->publish_event(line, now);
    });
  }
  log.header(h.plan, fc, config.file);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  h.station->start(g_stop);
  h.robot->start();

  Feeder feed(&flow, &log, h.robot.get(), t0);
  CellInput start;
  start.kind = InputKind::kStart;
  start.t_s = now_s();
  start.part = o.start_after;
  feed(start, true);
  const double loop_t0 = now_s();  // --run-for counts from here (planning can take seconds)

  LoopState st;
  const Box2 table = robot_table_zone(config);
  while (!g_stop) {
    const double t = now_s();
    for (const CellInput& in : h.station->take_inputs()) feed(in, true);
    poll_robot(h, feed);
    poll_confirmations(h, flow, feed);
    const display::SafetyView sv = poll_safety(h, st, feed, t);
    {
      const auto reading = h.safety->latest();
      const bool fresh = reading && tracking::monotonic_us() - reading->received_us < 500'000;
      account_robot_time(st, flow, fresh ? &reading->status : nullptr, t);
    }
    const protocol::HumanSpheres hs = h.tracker->latest();
    poll_tracking(hs, table, st, feed, t);
    CellInput tick;
    tick.kind = InputKind::kTick;
    tick.t_s = t;
    feed(tick, false);
    update_station(h, config, flow, hs, st, t, t0);
    publish_display(h, config, flow, hs, sv, st, t);
    record_turn(h, sv, st);

    if (flow.complete() && !flow.robot_busy() && st.complete_at < 0) st.complete_at = t;
    if (st.complete_at >= 0 && t - st.complete_at > 1.5) break;
    if (o.run_for_s > 0 && t - loop_t0 > o.run_for_s) break;
    if (!log.ok() && !o.log_path.empty()) {
      std::fprintf(stderr,
                   "planner_host: the event log %s cannot be written any more; stopping the cell\n",
                   o.log_path.c_str());
      break;
    }
    if (h.recorder && !h.recorder->ok()) {  // asked for, so treated as the event log is
      std::fprintf(
          stderr,
          "planner_host: the recording cannot be written any more (%s); stopping the cell\n",
          h.recorder->error().c_str());
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  print_summary(h, flow, o, st, t0);
  if (h.dds_cell) {
    std::printf(
        "planner_host: level=info dds_out spheres_written=%llu spheres_failed=%llu "
        "cell_written=%llu cell_failed=%llu\n",
        static_cast<unsigned long long>(h.dds_spheres->written()),
        static_cast<unsigned long long>(h.dds_spheres->failed_writes()),
        static_cast<unsigned long long>(h.dds_cell->written()),
        static_cast<unsigned long long>(h.dds_cell->failed_writes()));
    std::fflush(stdout);
  }
  h.robot.reset();
  h.station.reset();
  h.tracker.reset();
  std::filesystem::remove_all(temp_dir);
  if (h.recorder && !h.recorder->close(&error)) {
    std::fprintf(stderr, "planner_host: %s\n", error.c_str());
    return 3;
  }
  return flow.complete() ? 0 : 3;
}

}  // namespace hybridcell::cell
