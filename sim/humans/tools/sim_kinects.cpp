// sim_kinects: virtual Kinects watching simulated people, as a skeleton-stream source for
// track_humans and the end-to-end demo. Streams UDP/JSON frames live (paced, capture times on
// CLOCK_MONOTONIC) or writes a recording (simulation time), and writes the nominal calibration.
//
//   sim_kinects [--scenario worker|clips|boxer] [--sensors N] [--seconds S] [--seed N]
//               (--send ADDR:PORT | --record FILE) [--calibration-out FILE] [--truth FILE]
//
// --truth writes the people's true bodies (sim/verify truth_log.hpp) at 60 Hz: CLOCK_MONOTONIC
// times with --send (written as the stream goes, so the file ends where the stream did),
// simulation seconds with --record.
//
// Scenarios: worker = the scripted assembly worker; clips = CMU 01_01 walking past Boxing_Toes;
// boxer = Boxing_Toes alone. Sensors stand on a 3 m ring at 2.2 m aimed at the cell centre.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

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
  std::string scenario = "worker", send, record, calibration_out, truth;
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
    else fail("unknown option " + a);
  }
  if (sensors < 1 || sensors > 16) fail("--sensors must be 1..16");
  if (!(seconds > 0 && seconds <= 3600)) fail("--seconds must be in (0, 3600]");
  if (send.empty() == record.empty()) fail("give exactly one of --send and --record");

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
  for (humans::Delivery d : deliveries) {
    const std::uint64_t due = t0 + static_cast<std::uint64_t>(d.arrival_s * 1e6);
    while (monotonic_us() < due) std::this_thread::sleep_for(std::chrono::microseconds(300));
    truth_out.write_until(d.arrival_s);
    d.frame.capture_time_us += t0;
    sent += tx.send(d.frame) == hw::StreamStatus::kOk ? 1 : 0;
  }
  truth_out.write_until(seconds);
  std::printf("sim_kinects: sent %zu of %zu frames to %s\n", sent, deliveries.size(), send.c_str());
  return 0;
}
