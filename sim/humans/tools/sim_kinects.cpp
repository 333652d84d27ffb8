// sim_kinects: virtual Kinects watching simulated people, as a skeleton-stream source for
// track_humans and the end-to-end demo. Streams UDP/JSON frames live (paced, capture times on
// CLOCK_MONOTONIC) or writes a recording (simulation time), and writes the nominal calibration.
//
//   sim_kinects [--scenario worker|clips|boxer] [--sensors N] [--seconds S] [--seed N]
//               (--send ADDR:PORT | --record FILE) [--calibration-out FILE] [--truth FILE]
//               [--freeze SENSORS:FROM:UNTIL]... [--freeze-on-signal SENSORS]
//
// --truth writes the people's true bodies (sim/verify truth_log.hpp) at 60 Hz: CLOCK_MONOTONIC
// times with --send (written as the stream goes, so the file ends where the stream did),
// simulation seconds with --record.
//
// Sensor freeze (docs/tracking.md "Frozen sensors"): the sensors repeat their last frame's bodies
// with fresh sequence numbers and capture times, as a hung driver or bridge does. SENSORS is
// `all` or a comma list of sensor ids (1..N). --freeze schedules a window in simulation seconds
// (the virtual Kinect's FaultKind::kFrozen; may be repeated); --freeze-on-signal (with --send)
// toggles a freeze on each SIGUSR1 and logs `sim_kinects: event=freeze on|off sensors=...
// t_us=T`, T on CLOCK_MONOTONIC: frames captured from T on repeat the last one captured before.
//
// Scenarios: worker = the scripted assembly worker; clips = CMU 01_01 walking past Boxing_Toes;
// boxer = Boxing_Toes alone. Sensors stand on a 3 m ring at 2.2 m aimed at the cell centre.
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/humans/cell_script.hpp"
#include "hybridcell/humans/scene.hpp"
#include "hybridcell/hw/skeleton_recording.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/verify/truth_log.hpp"

namespace {

using namespace hybridcell;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "sim_kinects: %s\n", what.c_str());
  std::exit(2);
}

// protocol/clock.hpp's clock (CLOCK_MONOTONIC µs), written out: the simulated sensors speak
// the skeleton stream (hw_adapters/host), not the protocol, and do not link it.
std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec / 1000);
}

void write_calibration(const humans::Scene& scene, const std::string& path, std::uint64_t seed) {
  nlohmann::json sensors = nlohmann::json::array();
  for (const humans::NominalPose& n : scene.nominal_poses(0.01, 0.005, seed)) {
    const Eigen::Quaterniond q(n.cell_from_sensor.linear());
    const Eigen::Vector3d t = n.cell_from_sensor.translation();
    sensors.push_back({{"id", n.sensor_id},
                       {"name", "kinect" + std::to_string(n.sensor_id)},
                       {"position_m", {t.x(), t.y(), t.z()}},
                       {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}});
  }
  std::ofstream out(path);
  out << nlohmann::json{{"sensors", sensors}}.dump(2) << "\n";
  if (!out) fail("cannot write calibration " + path);
}

volatile std::sig_atomic_t g_freeze_toggles = 0;
void on_sigusr1(int) { g_freeze_toggles = g_freeze_toggles + 1; }

// "all" or "1,3": which of the scene's sensor ids a freeze applies to.
std::vector<std::uint16_t> parse_sensors(const std::string& spec, const humans::Scene& scene) {
  std::vector<std::uint16_t> ids;
  if (spec == "all") {
    for (std::size_t i = 0; i < scene.sensor_count(); ++i) {
      ids.push_back(scene.sensor(i).config().sensor_id);
    }
    return ids;
  }
  std::size_t pos = 0;
  while (pos <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', pos), spec.size());
    const std::string item = spec.substr(pos, comma - pos);
    char* end = nullptr;
    const long id = std::strtol(item.c_str(), &end, 10);
    bool known = false;
    for (std::size_t i = 0; i < scene.sensor_count(); ++i) {
      known = known || scene.sensor(i).config().sensor_id == id;
    }
    if (item.empty() || *end != '\0' || !known) fail("no sensor \"" + item + "\" in \"" + spec + "\" (all, or ids 1..N)");
    ids.push_back(static_cast<std::uint16_t>(id));
    pos = comma + 1;
  }
  return ids;
}

// Live freeze for --freeze-on-signal: per sensor, the last frame captured before the freeze.
class LiveFreeze {
 public:
  explicit LiveFreeze(std::vector<std::uint16_t> sensors) : sensors_(std::move(sensors)) {}
  void set(bool on, std::uint64_t t_us) {
    on_ = on;
    since_us_ = t_us;
  }
  // Replaces the bodies of a frame captured while frozen by the sensor's last live frame.
  void apply(hw::SkeletonFrame* f) {
    bool listed = false;
    for (const std::uint16_t id : sensors_) listed = listed || id == f->sensor_id;
    if (!listed || f->sensor_id >= last_.size()) return;
    Last& last = last_[f->sensor_id];
    if (on_ && f->capture_time_us >= since_us_ && last.valid) {
      f->body_count = last.frame.body_count;
      f->bodies = last.frame.bodies;
      return;
    }
    last.frame = *f;
    last.valid = true;
  }
  std::string names() const {
    std::string s;
    for (const std::uint16_t id : sensors_) s += (s.empty() ? "" : ",") + std::to_string(id);
    return s;
  }

 private:
  struct Last {
    bool valid = false;
    hw::SkeletonFrame frame;
  };
  std::vector<std::uint16_t> sensors_;
  std::array<Last, 17> last_{};  // by sensor id, 1..16
  bool on_ = false;
  std::uint64_t since_us_ = 0;
};

constexpr double kTruthPeriodS = 1.0 / 60.0;

// Writes truth samples on the kTruthPeriodS grid up to simulation time `until_s`.
class TruthWriter {
 public:
  TruthWriter(const humans::Scene& scene, const std::string& path, double time_offset_s)
      : scene_(scene), offset_s_(time_offset_s) {
    if (path.empty()) return;
    file_ = std::fopen(path.c_str(), "w");
    if (file_ == nullptr) fail("cannot write truth " + path);
  }
  ~TruthWriter() {
    if (file_ != nullptr) std::fclose(file_);
  }
  TruthWriter(const TruthWriter&) = delete;
  TruthWriter& operator=(const TruthWriter&) = delete;

  void write_until(double until_s) {
    if (file_ == nullptr) return;
    for (; static_cast<double>(next_) * kTruthPeriodS <= until_s; ++next_) {
      const double t = static_cast<double>(next_) * kTruthPeriodS;
      const std::vector<humans::Pose> poses = scene_.truth(t);
      for (std::size_t p = 0; p < poses.size(); ++p) {
        const verify::BodyCapsules c = verify::body_capsules(poses[p]);
        line_.clear();
        verify::append_truth_line(offset_s_ + t, static_cast<std::uint32_t>(p), c.data(), c.size(), &line_);
        if (std::fputs(line_.c_str(), file_) < 0) fail("truth write failed");
      }
    }
    std::fflush(file_);
  }

 private:
  const humans::Scene& scene_;
  double offset_s_;
  std::FILE* file_ = nullptr;
  std::uint64_t next_ = 0;
  std::string line_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string scenario = "worker", send, record, calibration_out, truth, freeze_on_signal;
  std::vector<std::string> freezes;
  int sensors = 4;
  double seconds = 20;
  std::uint64_t seed = 42;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) fail("option " + a + " needs a value (or is unknown)");
    const std::string v = argv[++i];
    if (a == "--scenario") scenario = v;
    else if (a == "--sensors") sensors = std::atoi(v.c_str());
    else if (a == "--seconds") seconds = std::atof(v.c_str());
    else if (a == "--seed") seed = std::strtoull(v.c_str(), nullptr, 10);
    else if (a == "--send") send = v;
    else if (a == "--record") record = v;
    else if (a == "--calibration-out") calibration_out = v;
    else if (a == "--truth") truth = v;
    else if (a == "--freeze") freezes.push_back(v);
    else if (a == "--freeze-on-signal") freeze_on_signal = v;
    else fail("unknown option " + a);
  }
  if (sensors < 1 || sensors > 16) fail("--sensors must be 1..16");
  if (!(seconds > 0 && seconds <= 3600)) fail("--seconds must be in (0, 3600]");
  if (send.empty() == record.empty()) fail("give exactly one of --send and --record");
  if (!freeze_on_signal.empty() && send.empty()) fail("--freeze-on-signal needs --send");

  humans::Scene scene;
  for (const auto& c : humans::ring_of_sensors(sensors, {0, 0}, 3.0, 2.2, {0, 0, 1.0}, seed)) {
    scene.add_sensor(c);
  }
  try {
    const std::string dir = humans::kMocapDir;
    if (scenario == "worker") {
      humans::CellLayout layout;
      scene.add_person(std::make_shared<humans::ScriptedWorker>(humans::assembly_cycle(layout), layout.start_m));
    } else if (scenario == "clips" || scenario == "boxer") {
      auto boxer = std::make_shared<humans::KinectClip>(humans::load_kinect_clip(dir + "/Boxing_Toes.bvh", 1.70));
      humans::Placement b;
      b.position_m = {0.3, scenario == "clips" ? 0.8 : 0.0};
      b.yaw_rad = -M_PI / 2;
      if (scenario == "clips") {
        auto walker = std::make_shared<humans::KinectClip>(humans::load_kinect_clip(dir + "/01_01.bvh", 1.78));
        humans::Placement a;
        a.yaw_rad = M_PI / 2;
        a.path_scale = 0.5;
        scene.add_person(std::make_shared<humans::ClipPerformer>(walker, a));
      }
      scene.add_person(std::make_shared<humans::ClipPerformer>(boxer, b));
    } else {
      fail("unknown scenario " + scenario + " (worker, clips, boxer)");
    }
  } catch (const std::exception& e) {
    fail(e.what());
  }
  for (const std::string& f : freezes) {
    const auto c1 = f.find(':');
    const auto c2 = f.find(':', c1 == std::string::npos ? c1 : c1 + 1);
    if (c1 == std::string::npos || c2 == std::string::npos) fail("--freeze wants SENSORS:FROM:UNTIL, got " + f);
    char* end1 = nullptr;
    char* end2 = nullptr;
    const std::string from_text = f.substr(c1 + 1, c2 - c1 - 1), until_text = f.substr(c2 + 1);
    const double from_s = std::strtod(from_text.c_str(), &end1), until_s = std::strtod(until_text.c_str(), &end2);
    if (from_text.empty() || until_text.empty() || *end1 != '\0' || *end2 != '\0' || !(from_s >= 0) ||
        !(until_s > from_s)) {
      fail("--freeze " + f + ": FROM and UNTIL are seconds with 0 <= FROM < UNTIL");
    }
    const std::vector<std::uint16_t> ids = parse_sensors(f.substr(0, c1), scene);
    for (std::size_t i = 0; i < scene.sensor_count(); ++i) {
      for (const std::uint16_t id : ids) {
        if (scene.sensor(i).config().sensor_id == id) {
          scene.sensor(i).add_fault({humans::FaultKind::kFrozen, from_s, until_s, 0});
        }
      }
    }
  }
  LiveFreeze live_freeze(freeze_on_signal.empty() ? std::vector<std::uint16_t>{}
                                                  : parse_sensors(freeze_on_signal, scene));
  if (!freeze_on_signal.empty()) std::signal(SIGUSR1, on_sigusr1);
  if (!calibration_out.empty()) write_calibration(scene, calibration_out, seed);
  const std::vector<humans::Delivery> deliveries = scene.run(seconds);

  std::string error;
  if (!record.empty()) {
    hw::SkeletonRecorder rec;
    if (!rec.open(record, &error)) fail(error);
    TruthWriter truth_out(scene, truth, 0.0);
    truth_out.write_until(seconds);
    for (const humans::Delivery& d : deliveries) {
      if (!rec.write(static_cast<std::uint64_t>(d.arrival_s * 1e6), d.frame)) fail("write failed: " + record);
    }
    std::printf("sim_kinects: wrote %zu frames of %d sensors to %s\n", deliveries.size(), sensors, record.c_str());
    return 0;
  }
  const auto colon = send.rfind(':');
  if (colon == std::string::npos) fail("--send wants ADDR:PORT");
  hw::SkeletonUdpSender tx;
  if (tx.open(send.substr(0, colon), static_cast<std::uint16_t>(std::atoi(send.c_str() + colon + 1))) !=
      hw::StreamStatus::kOk) {
    fail("cannot open a socket to " + send);
  }
  const std::uint64_t t0 = monotonic_us();
  TruthWriter truth_out(scene, truth, static_cast<double>(t0) * 1e-6);
  std::size_t sent = 0;
  int toggles_seen = 0;
  bool frozen = false;
  const auto poll_freeze = [&] {
    if (freeze_on_signal.empty() || g_freeze_toggles == toggles_seen) return;
    toggles_seen = g_freeze_toggles;
    if (frozen == (toggles_seen % 2 == 1)) return;  // toggled twice between two polls
    frozen = !frozen;
    const std::uint64_t now = monotonic_us();
    live_freeze.set(frozen, now);
    std::printf("sim_kinects: event=freeze %s sensors=%s t_us=%llu\n", frozen ? "on" : "off",
                live_freeze.names().c_str(), static_cast<unsigned long long>(now));
    std::fflush(stdout);
  };
  for (humans::Delivery d : deliveries) {
    const std::uint64_t due = t0 + static_cast<std::uint64_t>(d.arrival_s * 1e6);
    while (monotonic_us() < due) {
      poll_freeze();
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
    poll_freeze();
    truth_out.write_until(d.arrival_s);
    d.frame.capture_time_us += t0;
    live_freeze.apply(&d.frame);
    sent += tx.send(d.frame) == hw::StreamStatus::kOk ? 1 : 0;
  }
  truth_out.write_until(seconds);
  std::printf("sim_kinects: sent %zu of %zu frames to %s\n", sent, deliveries.size(), send.c_str());
  return 0;
}
