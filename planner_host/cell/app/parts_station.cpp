#include "parts_station.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "hybridcell/parts/control_points.hpp"
#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/segmentation.hpp"
#include "hybridcell/tracking/live_tracker.hpp"
#include "scan_client.hpp"

namespace hybridcell::cell {
namespace {

constexpr std::size_t kModelSamples = 6000;  // identify_part's default (docs/parts.md)

parts::Similarity to_similarity(const display::Pose& p) {
  parts::Similarity s;
  const auto& q = p.quaternion_wxyz;
  s.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  s.translation = Eigen::Vector3d(p.position_m[0], p.position_m[1], p.position_m[2]);
  return s;
}

display::Pose to_pose(const parts::Similarity& s) {
  const Eigen::Quaterniond q(s.rotation);
  display::Pose p;
  p.position_m = {s.translation.x(), s.translation.y(), s.translation.z()};
  p.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

double now_s() { return static_cast<double>(tracking::monotonic_us()) * 1e-6; }

}  // namespace

struct PartsStation::Impl {
  CellConfig config;
  std::string temp_dir;
  std::vector<parts::PartModel> models;
  parts::IdentifyConfig id_config;
  std::mutex mutex;
  StationTask task;
  std::vector<CellInput> inputs;
  std::atomic<std::uint64_t> scans{0};
  std::atomic<bool> stop{false};
  std::thread thread;

  std::uint64_t done_generation = ~0ULL;
  std::vector<parts::Points> reference;     // bin clusters at the start of the pick
  std::vector<parts::Points> before_wrong;  // bin clusters before a wrong pick (return check)
  std::string last_cp2;                     // last CP2 answer sent (dedupe)
  int errors = 0;

  void log_error(const std::string& what) {
    if (errors++ % 20 == 0) {
      std::printf("planner_host: level=warn scan=\"%s\" count=%d\n", what.c_str(), errors);
      std::fflush(stdout);
    }
  }

  // The bin's parts may lie beyond the nominal region (sim_world widens the layout when they do
  // not fit): CP1 looks at everything its sensor sees on the bin surface nearby.
  static Eigen::Vector3d margin(const ControlPointConfig& cp) {
    return cp.role == "bin" ? Eigen::Vector3d(0.5, 0.5, 0.05) : Eigen::Vector3d(0.05, 0.05, 0.05);
  }

  // Scan + segmentation of one control point; false (logged) on any error.
  bool clusters(const ControlPointConfig& cp, std::vector<parts::Points>* out, Eigen::Vector3d* origin) {
    const ScanResult r = request_scan(config.endpoints.scan.host, config.endpoints.scan.port, cp.name,
                                      config.timings.scan_frames, 5000, temp_dir);
    ++scans;
    if (!r.ok()) {
      log_error(r.error.empty() ? cp.name + ": no frames" : r.error);
      return false;
    }
    // Several frames: the first is used (the scan server renders the same static scene; TSDF
    // fusion of depth images is the real sensor's path, see docs/operation.md).
    const parts::ScanFile& f = r.frames.front();
    parts::SegmentationConfig sc = parts::segmentation_for_range((cp.sensor.position_m - cp.anchor_m).norm());
    sc.use_roi = true;
    sc.roi_min = cp.region_min_m - margin(cp);
    sc.roi_max = cp.region_max_m + margin(cp);
    sc.min_cluster_points = 200;  // noise fragments differ from scan to scan; parts give > 500 points
    const parts::Segmentation seg = parts::segment_scene(f.points, f.sensor_origin, sc);
    if (!seg.ok()) {
      log_error(cp.name + ": " + seg.error);
      return false;
    }
    *out = seg.clusters;
    *origin = f.sensor_origin;
    return true;
  }

  void push(CellInput in) {
    std::lock_guard<std::mutex> lock(mutex);
    inputs.push_back(std::move(in));
  }

  void cp1(const StationTask& t) {
    std::vector<parts::Points> now;
    Eigen::Vector3d origin;
    if (!clusters(config.cp1, &now, &origin)) return;
    parts::Cp1Config c1;
    c1.bin.min = config.cp1.region_min_m - margin(config.cp1);
    c1.bin.max = config.cp1.region_max_m + margin(config.cp1);
    if (t.generation != done_generation) {
      done_generation = t.generation;
      if (t.awaiting == Awaiting::kCp1Pick) {
        reference = now;
        return;
      }
    }
    if (t.awaiting == Awaiting::kCp1Return) {
      if (now.size() >= before_wrong.size()) {
        const parts::Cp1Event e = parts::detect_taken_part(before_wrong, now, origin, {}, id_config, c1);
        if (e.kind == parts::Cp1Kind::kNothingTaken) {
          CellInput in;
          in.kind = InputKind::kCp1Restored;
          in.t_s = now_s();
          in.detail = e.message;
          reference = now;
          push(in);
        }
      }
      return;
    }
    const parts::Cp1Event e = parts::detect_taken_part(reference, now, origin, models, id_config, c1);
    // Several clusters gone at once is an arm over the bin (occlusion) or a split cluster, not a
    // decision: scan again until exactly one part is missing.
    if (e.kind != parts::Cp1Kind::kPartTaken) return;
    CellInput in;
    in.kind = InputKind::kCp1Taken;
    in.t_s = now_s();
    in.part = e.kind == parts::Cp1Kind::kPartTaken && e.identification.known ? e.identification.part : "unknown";
    in.detail = e.message;
    before_wrong = reference;
    reference = now;
    push(in);
  }

  void cp2(const StationTask& t) {
    if (t.generation != done_generation) {
      done_generation = t.generation;
      last_cp2.clear();
    }
    std::vector<parts::Points> now;
    Eigen::Vector3d origin;
    if (!clusters(config.cp2, &now, &origin) || now.empty()) return;
    std::vector<parts::PartModel> candidates;
    parts::Symmetry symmetry;
    for (const auto& m : models) {
      if (m.name == t.cp2_part) {
        candidates.push_back(m);
        symmetry = m.symmetry;
      }
    }
    if (candidates.empty()) return;
    const parts::Identification id = parts::identify_cluster(now.front(), origin, candidates, id_config);
    parts::Cp2Config c2;
    const Eigen::Vector3d toward = config.robot_base_m - config.cp2.anchor_m;
    c2.toward_robot = Eigen::Vector3d(toward.x(), toward.y(), 0).normalized();
    const parts::Cp2Decision d = parts::check_placement(id, t.cp2_part, to_similarity(t.cp2_required), symmetry, c2);
    CellInput in;
    in.kind = InputKind::kCp2Placed;
    in.t_s = now_s();
    in.part = t.cp2_part;
    in.pose_ok = d.action == parts::Cp2Action::kPickAndPlace;
    in.corrections = d.corrections;
    in.measured = to_pose(d.measured_pose);
    in.detail = d.message;
    if (!id.known) {
      log_error("cp2: " + t.cp2_part + " not recognised: " + id.reason);
      return;
    }
    std::string key = in.pose_ok ? "ok" : "wait";
    for (const auto& c : in.corrections) key += "|" + c;
    if (key == last_cp2) return;
    last_cp2 = key;
    push(in);
  }

  void run() {
    while (!stop) {
      const auto begin = std::chrono::steady_clock::now();
      StationTask t;
      {
        std::lock_guard<std::mutex> lock(mutex);
        t = task;
      }
      if (t.awaiting == Awaiting::kCp1Pick || t.awaiting == Awaiting::kCp1Return) cp1(t);
      if (t.awaiting == Awaiting::kCp2Placement) cp2(t);
      const auto period = std::chrono::duration<double>(config.timings.scan_period_s);
      while (!stop && std::chrono::steady_clock::now() - begin < period) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        std::lock_guard<std::mutex> lock(mutex);
        if (task.generation != t.generation) break;  // a new wait: scan at once
      }
    }
  }
};

PartsStation::PartsStation(const CellConfig& config, const std::string& temp_dir) : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->temp_dir = temp_dir;
  const parts::PartSet set = parts::load_manifest(config.manifest_path);
  if (!set.ok()) throw std::runtime_error("parts: " + set.error);
  parts::ModelBuild mb = parts::build_models(set, {}, kModelSamples);
  if (!mb.error.empty()) throw std::runtime_error("parts: " + mb.error);
  impl_->models = std::move(mb.models);
}

PartsStation::~PartsStation() {
  impl_->stop = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

void PartsStation::start() {
  impl_->thread = std::thread([this] { impl_->run(); });
}

void PartsStation::set_task(const StationTask& task) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->task = task;
}

std::vector<CellInput> PartsStation::take_inputs() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<CellInput> out;
  out.swap(impl_->inputs);
  return out;
}

std::uint64_t PartsStation::scans() const { return impl_->scans; }

}  // namespace hybridcell::cell
