// sim_world: the simulated cell around planner_host - the worker who reads the operator display
// and does what it says (with the scripted deviations of issue 8), the parts, the four skeleton
// Kinects streaming to the host, the depth sensors of the two control points behind the scan
// channel, and the ground-truth log of the worker's body. See docs/world.md.
//
//   sim_world --config config/cell/jet_engine_sim.json --scenario all|1|2|3|4|none --seed N
//             --skeleton-to HOST:PORT --scan-port N --display-url ws://HOST:PORT/ws --truth FILE
//             [--log FILE] [--start-after PART] [--run-for S] [--scan-bind ADDR] [--taps FILE]
//             [--sensor-to ID=HOST:PORT]...
//
// --sensor-to sends sensor ID's frames to their own address (that sensor's sensor_node, one per
// Kinect as on a cell with a PC per sensor, docs/distributed.md); the others go to --skeleton-to.
//
// Exit status: 0 after --run-for or SIGINT/SIGTERM, 2 on bad options or configuration.
#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "hybridcell/world/display_client.hpp"
#include "hybridcell/world/scan_server.hpp"
#include "hybridcell/world/skeleton_stream.hpp"
#include "hybridcell/world/worker_mind.hpp"

namespace {

using namespace hybridcell;

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "sim_world: %s\n", what.c_str());
  std::exit(2);
}

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// One structured line per event, CLOCK_MONOTONIC time first; shared by every thread.
class EventLog {
 public:
  explicit EventLog(std::FILE* f) : f_(f) {}
  void line(const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(f_, "world t=%.6f %s\n", monotonic_s(), text.c_str());
    std::fflush(f_);
  }

 private:
  std::FILE* f_;
  std::mutex mutex_;
};

struct Options {
  std::string config, scenario = "all", skeleton_to, display_url, truth, log, start_after, scan_bind = "127.0.0.1";
  std::vector<std::pair<std::uint16_t, std::string>> sensor_to;  // --sensor-to ID=HOST:PORT
  std::string taps;  // non-empty: the worker's taps go to this file for a real screen, not over /ws
  std::uint64_t seed = 1;
  int scan_port = -1;
  double run_for_s = 0;  // 0 = until a signal
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: sim_world --config FILE --skeleton-to HOST:PORT --scan-port N --display-url "
          "ws://HOST:PORT/ws\n"
          "                 --truth FILE [--scenario all|1|2|3|4|none] [--seed N] [--log FILE]\n"
          "                 [--start-after PART] [--run-for S] [--scan-bind ADDR] [--taps FILE]\n"
          "                 [--sensor-to ID=HOST:PORT]...\n"
          "  --sensor-to  sensor ID's frames go to HOST:PORT (its sensor_node), the others to\n"
          "               --skeleton-to\n"
          "  --taps FILE  the worker does not confirm over its display connection; each tap it\n"
          "               would make is appended to FILE as 'tap id=ID' for whoever works the "
          "real\n"
          "               screen (a person, or the hardware-path test's headless Chromium)\n");
      std::exit(0);
    }
    if (i + 1 >= argc) fail("option " + a + " needs a value (or is unknown)");
    const std::string v = argv[++i];
    char* end = nullptr;
    if (a == "--config") o.config = v;
    else if (a == "--scenario") o.scenario = v;
    else if (a == "--skeleton-to") o.skeleton_to = v;
    else if (a == "--display-url") o.display_url = v;
    else if (a == "--truth") o.truth = v;
    else if (a == "--log") o.log = v;
    else if (a == "--start-after") o.start_after = v;
    else if (a == "--scan-bind") o.scan_bind = v;
    else if (a == "--taps")
      o.taps = v;
    else if (a == "--sensor-to") {
      const auto eq = v.find('=');
      const long id = eq == std::string::npos ? -1 : std::strtol(v.substr(0, eq).c_str(), &end, 10);
      if (eq == std::string::npos || eq == 0 || *end != '\0' || id < 1 || id > 65535 ||
          v.rfind(':') == std::string::npos || v.rfind(':') < eq)
        fail("--sensor-to wants ID=HOST:PORT (ID 1..65535), got \"" + v + "\"");
      o.sensor_to.emplace_back(static_cast<std::uint16_t>(id), v.substr(eq + 1));
    } else if (a == "--seed") {
      o.seed = std::strtoull(v.c_str(), &end, 10);
      if (*end != '\0' || v.empty()) fail("--seed wants a non-negative integer, got \"" + v + "\"");
    } else if (a == "--scan-port") {
      const long p = std::strtol(v.c_str(), &end, 10);
      if (*end != '\0' || p < 0 || p > 65535) fail("--scan-port wants 0..65535, got \"" + v + "\"");
      o.scan_port = static_cast<int>(p);
    } else if (a == "--run-for") {
      o.run_for_s = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !(o.run_for_s > 0 && o.run_for_s <= 86400)) fail("--run-for wants seconds in (0, 86400], got \"" + v + "\"");
    } else {
      fail("unknown option " + a);
    }
  }
  if (o.config.empty()) fail("--config FILE is required");
  if (o.skeleton_to.empty()) fail("--skeleton-to HOST:PORT is required");
  if (o.scan_port < 0) fail("--scan-port N is required (0: any free port, printed)");
  if (o.display_url.empty()) fail("--display-url ws://HOST:PORT/ws is required");
  if (o.truth.empty()) fail("--truth FILE is required");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  world::ScenarioSet scenarios;
  if (!world::parse_scenarios(opt.scenario, &scenarios)) fail("--scenario must be all, none, 1, 2, 3 or 4, got \"" + opt.scenario + "\"");
  world::WsUrl url;
  if (!world::parse_ws_url(opt.display_url, &url)) fail("--display-url must look like ws://127.0.0.1:8080/ws, got \"" + opt.display_url + "\"");
  const auto colon = opt.skeleton_to.rfind(':');
  if (colon == std::string::npos) fail("--skeleton-to wants HOST:PORT, got \"" + opt.skeleton_to + "\"");
  const long skel_port = std::strtol(opt.skeleton_to.c_str() + colon + 1, nullptr, 10);
  if (skel_port < 1 || skel_port > 65535) fail("--skeleton-to: bad port in \"" + opt.skeleton_to + "\"");

  std::FILE* log_file = stdout;
  if (!opt.log.empty() && (log_file = std::fopen(opt.log.c_str(), "w")) == nullptr) fail("cannot write the log " + opt.log);
  EventLog log(log_file);
  std::FILE* truth = std::fopen(opt.truth.c_str(), "w");
  if (truth == nullptr) fail("cannot write the truth log " + opt.truth);
  std::FILE* taps = nullptr;
  if (!opt.taps.empty() && (taps = std::fopen(opt.taps.c_str(), "a")) == nullptr)
    fail("cannot write the taps file " + opt.taps);

  world::WorldConfig config;
  std::unique_ptr<world::PartsWorld> parts;
  try {
    config = world::load_world_config(opt.config);
    parts = std::make_unique<world::PartsWorld>(config, opt.seed, [&log](const std::string& kind, const world::PartState& p,
                                                                         const std::string& detail) {
      const Eigen::Vector3d t = p.pose.translation;
      char pos[96];
      std::snprintf(pos, sizeof pos, " at_m=%.3f,%.3f,%.3f", t.x(), t.y(), t.z());
      log.line("event=" + kind + " part=\"" + p.name + "\" where=" + world::to_string(p.where) + " " + detail + pos);
    });
  } catch (const std::exception& e) {
    fail(e.what());
  }
  // --start-after: every product part up to PART (manifest order = default sequence) is assembled.
  std::string base_part;
  {
    bool found = opt.start_after.empty();
    for (const std::string& name : parts->product_parts()) {
      if (base_part.empty()) base_part = name;
      if (found) break;
      std::string error;
      if (!parts->preassemble(name, &error)) fail(error);
      if (name == opt.start_after) found = true;
    }
    if (!found) fail("--start-after: no product part named \"" + opt.start_after + "\" in " + config.manifest_path);
  }

  {
    // The bin holds every part side by side; say so when that is wider than the CP1 region the
    // cell scans (its segmentation ignores parts outside the region).
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = Eigen::Vector3d::Constant(-1e9);
    int outside = 0;
    for (const world::PartState& p : parts->snapshot()) {
      if (p.where != world::Where::kBin) continue;
      const parts::Box b = parts::bounding_box(parts::transformed(p.mesh->vertices, p.pose));
      lo = lo.cwiseMin(b.min);
      hi = hi.cwiseMax(b.max);
      const Eigen::Vector3d c = b.center();
      if ((c.head<2>().array() < config.cp1.region_min_m.head<2>().array()).any() ||
          (c.head<2>().array() > config.cp1.region_max_m.head<2>().array()).any()) {
        ++outside;
      }
    }
    char text[256];
    std::snprintf(text, sizeof text, "event=bin_layout x_m=%.3f..%.3f y_m=%.3f..%.3f parts_outside_cp1_region=%d", lo.x(), hi.x(),
                  lo.y(), hi.y(), outside);
    log.line(text);
  }
  const double t0 = monotonic_s();
  world::ReactiveWorker body(world::MindConfig{}.standby_m, 0.0, t0);
  world::MindConfig mind_config;
  mind_config.base_part = base_part;

  const world::ScanScene scene(config, opt.seed);
  std::atomic<std::uint64_t> scan_seq{0};
  world::ScanServer scans(
      [&](const std::string& cp, int frames, std::vector<world::ScanFrame>* out, std::string* error) {
        const humans::Pose worker = body.pose_at(monotonic_s());
        *out = scene.render(cp, frames, parts->snapshot(), &worker, opt.seed * 7919 + ++scan_seq);
        if (out->empty()) *error = "unknown control point " + cp;
        return !out->empty();
      },
      [&log](const std::string& s) { log.line(s); });
  std::string error;
  if (!scans.start(opt.scan_bind, static_cast<std::uint16_t>(opt.scan_port), &error)) fail(error);

  hw::SkeletonUdpSender sender;
  if (sender.open(opt.skeleton_to.substr(0, colon), static_cast<std::uint16_t>(skel_port)) != hw::StreamStatus::kOk) {
    fail("cannot open a UDP socket to " + opt.skeleton_to);
  }
  world::SkeletonStream skeletons(world::kinect_configs(config, t0, opt.seed), &body, &sender, truth);
  std::vector<std::unique_ptr<hw::SkeletonUdpSender>> routes;
  for (const auto& [id, to] : opt.sensor_to) {
    const auto c = to.rfind(':');
    const long port = std::strtol(to.c_str() + c + 1, nullptr, 10);
    routes.push_back(std::make_unique<hw::SkeletonUdpSender>());
    if (port < 1 || port > 65535 ||
        routes.back()->open(to.substr(0, c), static_cast<std::uint16_t>(port)) !=
            hw::StreamStatus::kOk)
      fail("--sensor-to: cannot open a UDP socket to \"" + to + "\"");
    if (!skeletons.route(id, routes.back().get()))
      fail("--sensor-to: at most " + std::to_string(world::SkeletonStream::kMaxRoutes) +
           " sensors");
  }
  world::DisplayClient display(url, [&log](const std::string& s) { log.line(s); });
  world::WorkerMind mind(config, mind_config, scenarios, parts.get(), &body, [&log](const std::string& s) { log.line(s); },
                         [&](const std::string& id) {
                           // Ids come from the display: only plain ones are echoed into JSON.
                           for (char c : id) {
                             if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == ':' || c == ' ')) {
                               log.line("confirm_refused reason=\"id with unexpected characters\"");
                               return;
                             }
                           }
                           if (taps !=
                               nullptr) {  // the real screen's button is pressed by someone else
                             log.line("event=tap_requested id=\"" + id + "\"");
                             std::fprintf(taps, "tap id=%s\n", id.c_str());
                             std::fflush(taps);
                             return;
                           }
                           log.line("event=confirm id=\"" + id + "\"");
                           display.send(R"({"type":"control","action":"acknowledge","alert_id":")" + id + "\"}");
                         });
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::printf("sim_world: scan_port=%u skeleton_to=%s display=%s scenario=%s seed=%llu\n", scans.port(),
              opt.skeleton_to.c_str(), opt.display_url.c_str(), opt.scenario.c_str(), static_cast<unsigned long long>(opt.seed));
  std::fflush(stdout);
  log.line("event=start scenario=" + opt.scenario + " seed=" + std::to_string(opt.seed) +
           (opt.start_after.empty() ? "" : " start_after=\"" + opt.start_after + "\""));

  // 250 Hz: skeleton captures land within 4 ms of their time; the mind reacts within a tick.
  const auto period = std::chrono::microseconds(4000);
  auto next = std::chrono::steady_clock::now();
  while (!g_stop) {
    const double now = monotonic_s();
    if (opt.run_for_s > 0 && now - t0 >= opt.run_for_s) break;
    skeletons.poll(now);
    mind.tick(now, display.latest());
    next += period;
    std::this_thread::sleep_until(next);
    if (std::chrono::steady_clock::now() > next + std::chrono::milliseconds(100)) next = std::chrono::steady_clock::now();
  }
  const world::SkeletonStreamStats& st = skeletons.stats();
  log.line("event=stop captured=" + std::to_string(st.captured) + " sent=" + std::to_string(st.sent) +
           " truth_lines=" + std::to_string(st.truth_lines) + " scans=" + std::to_string(scans.requests()) +
           " scan_errors=" + std::to_string(scans.errors()) + " display_malformed=" + std::to_string(display.malformed()));
  scans.stop();
  std::fclose(truth);
  if (taps != nullptr) std::fclose(taps);
  if (log_file != stdout) std::fclose(log_file);
  return 0;
}
