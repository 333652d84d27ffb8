#include "parts_station.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "hybridcell/cell/control_point_scan.hpp"
#include "hybridcell/cell/control_point_watch.hpp"
#include "hybridcell/parts/control_points.hpp"
#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/segmentation.hpp"
#include "hybridcell/tracking/live_tracker.hpp"
#include "scan_client.hpp"

namespace hybridcell::cell {
namespace {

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
  std::vector<parts::PartModel> models;       // CP1 identification (cell_models)
  std::vector<parts::PartModel> pose_models;  // CP2 pose check (cell_pose_models)
  parts::IdentifyConfig id_config = cell_identify_config();  // CP1
  parts::IdentifyConfig pose_config = cell_pose_config();    // CP2
  std::mutex mutex;
  StationTask task;
  std::vector<CellInput> inputs;
  std::atomic<std::uint64_t> scans{0};
  PartsStation::ScanObserver on_scan;      // set before the thread starts
  PartsStation::ScanSource scan_source;    // the same; empty: the scan channel
  std::atomic<bool> cp1_reference{false};  // the CP1 watch has a reference of the bin
  std::atomic<bool> stop{false};
  std::thread thread;

  std::uint64_t done_generation = ~0ULL;
  std::unique_ptr<Cp1Watch> cp1_watch;
  std::unique_ptr<Cp2Watch> cp2_watch;
  bool cp2_ready = false;  // the awaited part has a model
  double cp2_radius_m = 0;  // its model radius: how far CP2 looks beyond its region
  int errors = 0;          // scan errors since start
  int unprinted = 0;       // of those, not printed since the last printed line
  std::string last_error;  // the last printed error
  std::string last_verdict;

  // A new error is printed at once; a repeat of the last one only every 20th time, because a
  // blocked sensor repeats it at the scan rate. Each line says how many were not printed
  // before it, so the count of every error stays in the log.
  void log_error(const std::string& what) {
    ++errors;
    if (what == last_error && unprinted < 19) {
      ++unprinted;
      return;
    }
    std::printf("planner_host: level=warn scan=\"%s\" count=%d unprinted=%d\n", what.c_str(), errors,
                unprinted);
    std::fflush(stdout);
    last_error = what;
    unprinted = 0;
  }
  // One line per change of a watch's verdict: why the cell has not decided yet.
  void log_verdict(const std::string& cp, ScanVerdict v) {
    const std::string line = cp + " " + to_string(v);
    if (line == last_verdict) return;
    last_verdict = line;
    std::printf("planner_host: level=info scan_verdict=%s\n", line.c_str());
    std::fflush(stdout);
  }

  // Scan + segmentation of one control point; false (logged) on any error.
  bool clusters(const ControlPointConfig& cp, std::vector<parts::Points>* out, Eigen::Vector3d* origin,
                double part_radius_m = 0.0) {
    const ScanResult r = scan_source
                             ? scan_source(cp.name, config.timings.scan_frames, 5000)
                             : request_scan(config.endpoints.scan.host, config.endpoints.scan.port,
                                            cp.name, config.timings.scan_frames, 5000, temp_dir);
    ++scans;
    if (!r.ok()) {
      log_error(r.error.empty() ? cp.name + ": no frames" : r.error);
      return false;
    }
    const MergedScan m = merge_sensor_frames(r.frames, cp.sensors.size());
    if (!m.ok()) {
      log_error(cp.name + ": " + m.error);
      return false;
    }
    const parts::Segmentation seg = parts::segment_scene(m.points, m.origin, control_point_segmentation(cp, part_radius_m));
    if (!seg.ok()) {
      log_error(cp.name + ": " + seg.error);
      return false;
    }
    if (on_scan) on_scan(cp.name, m.points, seg.clusters.size());
    *out = seg.clusters;
    *origin = m.origin;
    return true;
  }

  void push(CellInput in) {
    std::lock_guard<std::mutex> lock(mutex);
    inputs.push_back(std::move(in));
  }
  StationTask current() {
    std::lock_guard<std::mutex> lock(mutex);
    return task;
  }

  // CP1 is scanned while a pick or a return is awaited, and also while nothing is awaited at
  // either control point (before the first instruction, while the robot works): those scans keep
  // the bin's reference current, so it exists before the worker is told to pick.
  void cp1(const StationTask& t) {
    if (t.generation != done_generation) {
      done_generation = t.generation;
      if (t.awaiting == Awaiting::kCp1Pick) cp1_watch->start_pick();
      if (t.awaiting == Awaiting::kCp1Return) cp1_watch->start_return();
      if (t.awaiting == Awaiting::kNothing) cp1_watch->idle();
    }
    std::vector<parts::Points> now;
    Eigen::Vector3d origin;
    if (!clusters(config.cp1, &now, &origin)) return;
    const StationTask after = current();
    if (after.generation != t.generation) return;  // the wait changed during the scan
    const auto e = cp1_watch->scan(now, origin, t.cp1_clear && after.cp1_clear);
    cp1_reference = cp1_watch->has_reference();
    log_verdict("cp1", cp1_watch->last_verdict());
    if (!cp1_watch->last_note().empty()) {
      std::printf("planner_host: level=info cp1_reference=\"%s\"\n", cp1_watch->last_note().c_str());
      std::fflush(stdout);
    }
    if (!cp1_watch->last_warning().empty()) {
      std::printf("planner_host: level=warn cp1_undecided=\"%s\"\n", cp1_watch->last_warning().c_str());
      std::fflush(stdout);
    }
    if (!e) return;
    CellInput in;
    in.kind = e->kind == Cp1Watch::Event::Kind::kTaken ? InputKind::kCp1Taken : InputKind::kCp1Restored;
    in.t_s = now_s();
    in.part = e->part;
    in.detail = e->message;
    push(in);
  }

  void cp2(const StationTask& t) {
    if (t.generation != done_generation) {
      done_generation = t.generation;
      const parts::PartModel* model = nullptr;
      for (const auto& m : pose_models) {
        if (m.name == t.cp2_part) model = &m;
      }
      cp2_ready = model != nullptr;
      cp2_radius_m = model != nullptr ? model->cloud.radius : 0.0;
      if (cp2_ready) cp2_watch->start(*model, to_similarity(t.cp2_required));
    }
    if (!cp2_ready) return;
    std::vector<parts::Points> now;
    Eigen::Vector3d origin;
    if (!clusters(config.cp2, &now, &origin, cp2_radius_m) || now.empty()) return;
    const StationTask after = current();
    if (after.generation != t.generation) return;
    const auto d = cp2_watch->scan(now.front(), origin, t.cp2_clear && after.cp2_clear, pose_config);
    log_verdict("cp2", cp2_watch->last_verdict());
    if (cp2_watch->last_verdict() == ScanVerdict::kUnrecognised) {
      log_error("cp2: " + t.cp2_part + " not recognised: " + cp2_watch->last_reason());
    }
    if (!d) return;
    CellInput in;
    in.kind = InputKind::kCp2Placed;
    in.t_s = now_s();
    in.part = t.cp2_part;
    in.pose_ok = d->pose_ok;
    in.corrections = d->corrections;
    in.measured = to_pose(d->measured);
    in.detail = d->message;
    push(in);
  }

  void run() {
    while (!stop) {
      const auto begin = std::chrono::steady_clock::now();
      const StationTask t = current();
      // CP2 has priority: while a placement is awaited only CP2 is scanned.
      if (t.awaiting == Awaiting::kCp2Placement) {
        cp2(t);
      } else {
        cp1(t);
      }
      const auto period = std::chrono::duration<double>(config.timings.scan_period_s);
      while (!stop && std::chrono::steady_clock::now() - begin < period) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        std::lock_guard<std::mutex> lock(mutex);
        if (task.generation != t.generation) break;  // a new wait: scan at once
      }
    }
  }
};

PartsStation::PartsStation(const CellConfig& config, const model::Assembly& assembly,
                           const std::string& temp_dir)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->temp_dir = temp_dir;
  const parts::PartSet set = parts::make_part_set(assembly);
  if (!set.ok()) throw std::runtime_error("parts: " + set.error);
  parts::ModelBuild mb = cell_models(set);
  if (!mb.error.empty()) throw std::runtime_error("parts: " + mb.error);
  impl_->models = std::move(mb.models);
  parts::ModelBuild pb = cell_pose_models(set);
  if (!pb.error.empty()) throw std::runtime_error("parts: " + pb.error);
  impl_->pose_models = std::move(pb.models);
  parts::Region bin;
  bin.min = config.cp1.region_min_m - roi_margin(config.cp1);
  bin.max = config.cp1.region_max_m + roi_margin(config.cp1);
  impl_->cp1_watch = std::make_unique<Cp1Watch>(config.cp1.decision, bin, impl_->models, impl_->id_config);
  impl_->cp2_watch = std::make_unique<Cp2Watch>(config.cp2.decision, config.robot_base_m - config.cp2.anchor_m);
}

PartsStation::~PartsStation() {
  impl_->stop = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

void PartsStation::start(const std::atomic<bool>& stop) {
  impl_->thread = std::thread([this] { impl_->run(); });
  // The first instruction waits until CP1 has a reference of the bin (nothing is awaited yet, so
  // CP1 is scanned), so the first pick is judged against the bin as it was. Not bounded: a pick
  // told before the reference exists is judged against scans that may already lack the part (a
  // quick worker, slow scans under load: the part then never counts as taken and the cell
  // stalls). A cell whose CP1 sees no bin waits and says so every 10 s until stopped.
  const auto begin = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count(); };
  double next_warning_s = 10;
  while (!impl_->cp1_reference && !stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (elapsed() >= next_warning_s) {
      std::printf(
          "planner_host: level=warn cp1_reference=none after_s=%.2f: control point 1 has "
          "not seen the bin (%d agreeing clean scans); the first pick waits for it\n",
          elapsed(), impl_->config.cp1.decision.agree_scans);
      std::fflush(stdout);
      next_warning_s += 10;
    }
  }
  if (!impl_->cp1_reference) return;
  std::printf("planner_host: level=info cp1_reference=ready after_s=%.2f\n", elapsed());
  std::fflush(stdout);
}

void PartsStation::set_scan_source(ScanSource source) { impl_->scan_source = std::move(source); }

void PartsStation::set_scan_observer(ScanObserver observer) {
  impl_->on_scan = std::move(observer);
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
