// The control points' decisions (control_point_watch.hpp) on scans of the simulated cell
// (sim/world renders the bin and the intake with sim/scanner's noisy Kinect, the worker's body
// included) and on small synthetic clusters. The rendered cases reproduce what the demos showed:
// CP1 reporting THIRD COMPRESSOR while the worker walked behind it to fetch COVER (the old
// oblique bin sensor; now guarded against), CP2's corrections flipping from scan to scan for a
// COVER lying in the intake pose, and the full bin's views and takes (Cp1View).
// Seeds are fixed (world seed 1, the demo's; frame seeds 7919 * seed + n, as sim_world's).
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/cell/control_point_scan.hpp"
#include "hybridcell/cell/control_point_watch.hpp"
#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/scan_io.hpp"
#include "hybridcell/parts/segmentation.hpp"
#include "hybridcell/world/scan_scene.hpp"
#include "hybridcell/world/worker_mind.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using hybridcell::cell::Cp1Watch;
using hybridcell::cell::Cp2Watch;
using hybridcell::cell::ScanVerdict;

namespace {

const std::string kConfig = std::string(HC_SOURCE_DIR) + "/config/cell/jet_engine_sim.json";
constexpr std::uint64_t kSeed = 1;

struct Shared {
  cell::CellConfig cell = cell::load_cell_config(kConfig);
  world::WorldConfig world = world::load_world_config(kConfig);
  std::vector<parts::PartModel> models, pose_models;
  Shared() {
    const parts::PartSet set = parts::load_manifest(world.manifest_path);
    models = cell::cell_models(set).models;  // planner_host's models for CP1 and CP2
    pose_models = cell::cell_pose_models(set).models;
  }
  const parts::PartModel& model(const std::string& name) const {  // CP2's
    for (const auto& m : pose_models) {
      if (m.name == name) return m;
    }
    FAIL(("no model " + name).c_str());
    return models.front();
  }
};
const Shared& shared() {
  static const Shared s;
  return s;
}

// planner_host's bin region for CP1 (the nominal region widened, parts_station.cpp).
parts::Region cp1_bin(const cell::CellConfig& c) {
  return {c.cp1.region_min_m - cell::roi_margin(c.cp1), c.cp1.region_max_m + cell::roi_margin(c.cp1)};
}

struct Clusters {
  std::vector<parts::Points> clusters;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
};

// One rendered scan (a frame of each sensor) through the PCD bytes and planner_host's merge and
// segmentation settings.
Clusters segment(const std::vector<world::ScanFrame>& frames, const cell::ControlPointConfig& cp,
                 double part_radius_m = 0.0) {
  std::vector<parts::ScanFile> files;
  for (const world::ScanFrame& frame : frames) {
    const std::string path = "/tmp/hc-cp-test-" + std::to_string(getpid()) + ".pcd";
    {
      std::ofstream out(path, std::ios::binary);
      out << frame.pcd;
    }
    files.push_back(parts::load_scan(path));
    std::remove(path.c_str());
    CHECK_TRUE_TEXT(files.back().ok(), files.back().error.c_str());
  }
  const cell::MergedScan m = cell::merge_sensor_frames(files, cp.sensors.size());
  CHECK_TRUE_TEXT(m.ok(), m.error.c_str());
  const parts::Segmentation seg = parts::segment_scene(m.points, m.origin, cell::control_point_segmentation(cp, part_radius_m));
  CHECK_TRUE_TEXT(seg.ok(), seg.error.c_str());
  return {seg.clusters, m.origin};
}

// A region is clear when no body joint comes within the clearance of it: the stand-in for
// planner_host's test on the tracked spheres' centres.
bool clear_of(const humans::Pose& body, const cell::ControlPointConfig& cp) {
  for (const Eigen::Vector3d& j : body) {
    const Eigen::Vector3d out = (cp.region_min_m - j).cwiseMax(j - cp.region_max_m).cwiseMax(0.0);
    if (out.norm() < cp.decision.human_clearance_m) return false;
  }
  return true;
}

struct Cp1Frame {
  Clusters scan;
  bool human_clear = true;
  double t_s = 0;
};

struct CoverFetch {
  std::vector<Cp1Frame> idle;  // two scans of the bin before the instruction (worker at standby)
  std::vector<Cp1Frame> pick;  // the fetch
};

// The worker fetches COVER from the bin of a cell assembled up to EXHAUST TURBINE (the demo's
// --start-after), CP1 scanned every 0.5 s as planner_host does.
const CoverFetch& cover_fetch() {
  static const CoverFetch frames = [] {
    const Shared& s = shared();
    world::PartsWorld pw(s.world, kSeed);
    for (const std::string& n : pw.product_parts()) {
      std::string error;
      CHECK_TRUE(pw.preassemble(n, &error));
      if (n == "EXHAUST TURBINE") break;
    }
    world::ReactiveWorker body(world::MindConfig{}.standby_m, 0.0, 0.0);
    world::MindConfig mc;
    mc.base_part = "FRONT SHROUD SAFETY";
    world::WorkerMind mind(s.world, mc, {}, &pw, &body, [](const std::string&) {});
    world::DisplayView view;
    view.kind = world::StepKind::kPick;
    view.text = "Pick up COVER";
    view.part_name = "COVER";
    const world::ScanScene scene(s.world, kSeed);
    CoverFetch out;
    for (std::uint64_t k = 0; k < 2; ++k) {
      const humans::Pose pose = body.pose_at(0.0);
      const auto rendered = scene.render("cp1", 1, pw.snapshot(), &pose, kSeed * 7919 + 1000 + k);
      out.idle.push_back({segment(rendered, s.cell.cp1), clear_of(pose, s.cell.cp1), 0.0});
    }
    int n = 0;
    for (int tick = 0; tick <= 3500; ++tick) {  // 14 s at the world's 250 Hz
      const double t = tick * 0.004;
      mind.tick(t, view);
      if (tick % 125 != 0) continue;
      const humans::Pose pose = body.pose_at(t);
      const auto rendered = scene.render("cp1", 1, pw.snapshot(), &pose, kSeed * 7919 + static_cast<std::uint64_t>(++n));
      out.pick.push_back({segment(rendered, s.cell.cp1), clear_of(pose, s.cell.cp1), t});
    }
    CHECK_TRUE(pw.held().has_value() && *pw.held() == "COVER");
    return out;
  }();
  return frames;
}
const std::vector<Cp1Frame>& fetch_cover_scans() { return cover_fetch().pick; }

// `idle_first`: the scans before the instruction are fed while no pick is awaited (planner_host
// scans CP1 while nothing is awaited), so the pick starts with a carried reference.
std::vector<std::string> run_cp1(const std::vector<Cp1Frame>& frames, bool use_tracking, bool idle_first = false) {
  const Shared& s = shared();
  Cp1Watch watch(s.cell.cp1.decision, cp1_bin(s.cell), s.models, cell::cell_identify_config());
  if (idle_first) {
    for (const Cp1Frame& f : cover_fetch().idle) (void)watch.scan(f.scan.clusters, f.scan.origin, f.human_clear);
    CHECK_TRUE(watch.has_reference());
  }
  watch.start_pick();
  std::vector<std::string> events;
  for (const Cp1Frame& f : frames) {
    const auto e = watch.scan(f.scan.clusters, f.scan.origin, !use_tracking || f.human_clear);
    if (e) events.push_back(e->part);
  }
  return events;
}

}  // namespace

TEST_GROUP(Cp1Watch){};

TEST(Cp1Watch, NoSingleScanOfTheFetchNamesAnotherPartTaken) {
  // With the one oblique bin sensor the walking worker's body merged with THIRD COMPRESSOR in one
  // scan, which alone then showed that part "gone" (the demo's misidentification). The two
  // overhead sensors see over the body: scan by scan, only COVER is ever reported taken, and
  // only once the worker has it.
  const Shared& s = shared();
  const auto& frames = fetch_cover_scans();
  parts::Cp1Config c1;
  c1.bin = cp1_bin(s.cell);
  int cover = 0;
  for (std::size_t i = 1; i < frames.size(); ++i) {
    const parts::Cp1Event e = parts::detect_taken_part(frames.front().scan.clusters, frames[i].scan.clusters,
                                                       frames[i].scan.origin, s.models, cell::cell_identify_config(), c1);
    if (e.kind != parts::Cp1Kind::kPartTaken) continue;
    STRCMP_EQUAL("COVER", e.identification.part.c_str());
    ++cover;
  }
  CHECK(cover > 0);
}

TEST(Cp1Watch, ReportsCoverOnceTheWorkerHasLeftTheBin) {
  const std::vector<std::string> events = run_cp1(fetch_cover_scans(), true);
  LONGS_EQUAL(1, events.size());
  STRCMP_EQUAL("COVER", events.front().c_str());
}

TEST(Cp1Watch, ReportsCoverFromTheScansAloneWhenTrackingMissesTheWorker) {
  // Without the tracker's help the scene test (no cluster the reference cannot explain) and the
  // agreement of two scans must still keep the body's merged clusters from being a decision.
  const std::vector<std::string> events = run_cp1(fetch_cover_scans(), false);
  LONGS_EQUAL(1, events.size());
  STRCMP_EQUAL("COVER", events.front().c_str());
}

TEST(Cp1Watch, ReportsCoverWithTheReferenceLearntBeforeThePickInstruction) {
  const std::vector<std::string> events = run_cp1(fetch_cover_scans(), true, true);
  LONGS_EQUAL(1, events.size());
  STRCMP_EQUAL("COVER", events.front().c_str());
}

TEST(Cp1Watch, ReportsCoverWithTheReferenceLearntBeforeThePickInstructionWhenTrackingMissesTheWorker) {
  const std::vector<std::string> events = run_cp1(fetch_cover_scans(), false, true);
  LONGS_EQUAL(1, events.size());
  STRCMP_EQUAL("COVER", events.front().c_str());
}

// Synthetic bins: boxes of points (no model matches them: identification says "unknown").
namespace {

parts::Points blob(const Eigen::Vector3d& at, int n, double size = 0.05) {
  parts::Points p;
  for (int i = 0; i < n; ++i) {
    const double u = (i % 17) / 17.0 - 0.5, v = ((i / 17) % 17) / 17.0 - 0.5, w = (i % 5) / 5.0 * 0.3;
    p.emplace_back(at + size * Eigen::Vector3d(u, v, w));
  }
  return p;
}

struct Bin {
  std::vector<parts::Points> parts_ = {blob({-1.3, 0.8, 0.77}, 900), blob({-1.1, 1.0, 0.77}, 600),
                                       blob({-1.3, 1.1, 0.77}, 700)};
  Cp1Watch watch{cell::ControlPointDecisionConfig{}, parts::Region{{-2, 0, 0.6}, {-0.4, 1.8, 1.2}}, {}, {}};
  std::vector<parts::Points> without(std::size_t i) const {
    std::vector<parts::Points> out = parts_;
    out.erase(out.begin() + static_cast<long>(i));
    return out;
  }
  std::vector<parts::Points> only(std::size_t i) const { return {parts_[i]}; }
  // The " from x,y,z" of a kTaken message for part i.
  std::string from(std::size_t i) const {
    const Eigen::Vector3d at = parts::centroid(parts_[i]);
    char where[96];
    std::snprintf(where, sizeof where, " from %.3f,%.3f,%.3f", at.x(), at.y(), at.z());
    return where;
  }
  // Part i taken in a pick whose reference is the full bin.
  void take(std::size_t i) {
    reference();
    CHECK_FALSE(scan(without(i)));
    const auto e = scan(without(i));
    CHECK_TRUE(e.has_value());
  }
  // Two clean scans without part i: the first decides nothing, the second reports part i taken.
  void sees_taken(std::size_t i) {
    CHECK_FALSE(scan(without(i)));
    const auto e = scan(without(i));
    CHECK_TRUE(e.has_value());
    CHECK_TRUE_TEXT(e->message.find(from(i)) != std::string::npos, e->message.c_str());
  }
  std::optional<Cp1Watch::Event> scan(const std::vector<parts::Points>& c, bool clear = true) {
    return watch.scan(c, Eigen::Vector3d(-1.2, 0.35, 1.45), clear);
  }
  void reference() {
    watch.start_pick();
    CHECK_FALSE(scan(parts_));
    CHECK_FALSE(scan(parts_));
  }
};

}  // namespace

TEST_GROUP(Cp1WatchRules){};

TEST(Cp1WatchRules, DecidesOnlyAfterTwoAgreeingScansShowTheSamePartGone) {
  Bin b;
  b.reference();
  CHECK_FALSE(b.scan(b.without(1)));
  CHECK(ScanVerdict::kSettling == b.watch.last_verdict());
  CHECK_FALSE(b.scan(b.without(2)));  // a different part gone: the run starts again
  const auto e = b.scan(b.without(2));
  CHECK_TRUE(e.has_value());
  CHECK(Cp1Watch::Event::Kind::kTaken == e->kind);
  STRCMP_EQUAL("unknown", e->part.c_str());  // no model fits a box: "unknown", never a guess
  CHECK_TRUE(e->message.find("unrecognised") != std::string::npos);
  CHECK_FALSE(b.scan(b.without(2)));  // one event per wait
}

TEST(Cp1WatchRules, IgnoresScansTakenWhileAHumanIsNearTheBin) {
  Bin b;
  b.reference();
  CHECK_FALSE(b.scan(b.without(0)));
  CHECK_FALSE(b.scan(b.without(0), false));
  CHECK(ScanVerdict::kHumanNear == b.watch.last_verdict());
  CHECK_FALSE(b.scan(b.without(0)));  // the run restarted after the human
  CHECK_TRUE(b.scan(b.without(0)).has_value());
}

TEST(Cp1WatchRules, TreatsAClusterTheReferenceCannotExplainAsForeign) {
  Bin b;
  b.reference();
  auto scene = b.without(1);
  scene.push_back(blob({-1.0, 1.3, 0.9}, 3000, 0.2));  // an arm over the bin
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(scene));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
  // A part's cluster merged with the body: its centroid and size change, so it is foreign too.
  auto merged = b.without(1);
  merged[1] = blob({-1.2, 1.15, 0.8}, 2400, 0.15);
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(merged));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
}

TEST(Cp1WatchRules, NeedsAnAgreeingReferenceBeforeJudgingThePick) {
  Bin b;
  b.watch.start_pick();
  CHECK_FALSE(b.scan(b.without(0)));  // the first reference scan (an arm hid part 0, say)
  CHECK_FALSE(b.scan(b.parts_));      // disagrees: the reference starts again from here
  CHECK(ScanVerdict::kNoReference == b.watch.last_verdict());
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_FALSE(b.scan(b.without(0)));
  CHECK_TRUE(b.scan(b.without(0)).has_value());
}

TEST(Cp1WatchRules, ReportsTheBinRestoredWhenItMatchesTheBinBeforeTheWrongPick) {
  Bin b;
  b.reference();
  CHECK_FALSE(b.scan(b.without(1)));
  CHECK_TRUE(b.scan(b.without(1)).has_value());
  b.watch.start_return();
  CHECK_FALSE(b.scan(b.without(1)));
  CHECK_FALSE(b.scan(b.parts_, false));
  CHECK_FALSE(b.scan(b.parts_));
  const auto e = b.scan(b.parts_);
  CHECK_TRUE(e.has_value());
  CHECK(Cp1Watch::Event::Kind::kRestored == e->kind);
}

TEST(Cp1WatchRules, SeesAPickMadeBeforeAnyScanOfItsStepFromTheBinThePreviousDecisionLeft) {
  Bin b;
  b.take(1);
  b.watch.start_pick();  // the next step: the worker has already taken part 2 as well
  const std::vector<parts::Points> scene = {b.parts_[0]};
  CHECK_FALSE(b.scan(scene));
  CHECK(ScanVerdict::kSettling == b.watch.last_verdict());  // judged at once: no reference scans
  const auto e = b.scan(scene);
  CHECK_TRUE(e.has_value());
  CHECK(Cp1Watch::Event::Kind::kTaken == e->kind);
  CHECK_TRUE_TEXT(e->message.find(b.from(2)) != std::string::npos, e->message.c_str());
}

TEST(Cp1WatchRules, LearnsTheBinWhileNoPickIsAwaitedSoThePickNeedsNoReferenceScans) {
  Bin b;
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kNoReference == b.watch.last_verdict());
  CHECK_FALSE(b.watch.has_reference());
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kReferenceLearnt == b.watch.last_verdict());
  CHECK_TRUE(b.watch.has_reference());
  CHECK_TRUE(b.watch.last_note().find("new reference") != std::string::npos);
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kUnchanged == b.watch.last_verdict());
  b.watch.start_pick();
  b.sees_taken(0);
}

TEST(Cp1WatchRules, IgnoresIdleScansTakenWhileAHumanIsNearTheBin) {
  Bin b;
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_FALSE(b.scan(b.parts_, false));
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_FALSE(b.watch.has_reference());  // the human broke the run
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_TRUE(b.watch.has_reference());
}

TEST(Cp1WatchRules, LearnsAPartPutBackBetweenStepsFromIdleScans) {
  Bin b;
  b.take(1);
  b.watch.idle();  // the cell awaits nothing; part 1 is put back meanwhile
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kSettling == b.watch.last_verdict());
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kReferenceLearnt == b.watch.last_verdict());
  b.watch.start_pick();
  b.sees_taken(2);
}

TEST(Cp1WatchRules, ReplacesAStaleCarriedReferenceOnceAgreeingCleanScansContradictIt) {
  Bin b;
  b.take(1);
  b.watch.start_pick();  // part 1 was put back while no scan saw the bin
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
  CHECK_FALSE(b.scan(b.parts_, false));  // a human near: the run restarts
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kReferenceReplaced == b.watch.last_verdict());
  CHECK_TRUE_TEXT(b.watch.last_note().find("replaced") != std::string::npos, b.watch.last_note().c_str());
  CHECK_FALSE(b.scan(b.parts_));
  CHECK(ScanVerdict::kUnchanged == b.watch.last_verdict());
  b.sees_taken(0);
}

TEST(Cp1WatchRules, NeverReplacesAReferenceBuiltWithinThePick) {
  Bin b;
  b.reference();
  auto scene = b.parts_;
  scene.push_back(blob({-1.0, 1.3, 0.9}, 3000, 0.2));  // an arm over the bin, nothing taken yet
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(scene));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
}

TEST(Cp1WatchRules, StillTreatsTwoPartsGoneFromACarriedReferenceAsOcclusion) {
  Bin b;
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_FALSE(b.scan(b.parts_));
  b.watch.start_pick();
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(b.only(0)));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
  const std::string& w = b.watch.last_warning();
  CHECK_TRUE_TEXT(w.find("2 clusters gone (600+700 points) are not one known part") != std::string::npos, w.c_str());
  CHECK_TRUE_TEXT(w.find("try 2 of 3") != std::string::npos, w.c_str());
}

namespace {
// A carried reference of the full bin, then scans with parts 1 and 2 gone until two tries failed.
void two_gone_twice(Bin& b) {
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_FALSE(b.scan(b.parts_));
  b.watch.start_pick();
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(b.only(0)));
}
}  // namespace

TEST(Cp1WatchRules, ReportsTwoGoneClustersThatStayUnrecognisedAsAnUnknownTakeSoTheWorkerIsTold) {
  Bin b;
  two_gone_twice(b);
  CHECK_FALSE(b.scan(b.only(0)));
  CHECK(ScanVerdict::kSettling == b.watch.last_verdict());
  const auto e = b.scan(b.only(0));
  CHECK_TRUE(e.has_value());
  CHECK(Cp1Watch::Event::Kind::kTaken == e->kind);
  STRCMP_EQUAL("unknown", e->part.c_str());
  CHECK_TRUE_TEXT(e->message.find("2 clusters gone") != std::string::npos, e->message.c_str());
  CHECK_TRUE_TEXT(e->message.find("3 tries") != std::string::npos, e->message.c_str());
  CHECK_TRUE(b.watch.last_warning().empty());
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(b.only(0)));  // one event per wait
}

TEST(Cp1WatchRules, CountsTheTriesAgainWhenOtherClustersAreGone) {
  Bin b;
  two_gone_twice(b);
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(b.only(1)));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
  CHECK_TRUE_TEXT(b.watch.last_warning().find("try 2 of 3") != std::string::npos, b.watch.last_warning().c_str());
}

TEST(Cp1WatchRules, CountsTheTriesAgainOnceTheWholeBinWasSeen) {
  Bin b;
  two_gone_twice(b);
  CHECK_FALSE(b.scan(b.parts_));  // the occlusion ended
  CHECK(ScanVerdict::kUnchanged == b.watch.last_verdict());
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(b.only(0)));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
}

TEST(Cp1WatchRules, CountsTheTriesAgainInTheNextPick) {
  Bin b;
  two_gone_twice(b);
  b.watch.start_pick();
  for (int i = 0; i < 4; ++i) CHECK_FALSE(b.scan(b.only(0)));
  CHECK(ScanVerdict::kForeign == b.watch.last_verdict());
}

TEST(Cp1WatchRules, TakesTheRestoredBinAsTheNextPicksReference) {
  Bin b;
  b.take(1);
  b.watch.start_return();
  CHECK_FALSE(b.scan(b.parts_));
  CHECK_TRUE(b.scan(b.parts_).has_value());
  b.watch.start_pick();
  CHECK_FALSE(b.scan(b.without(2)));
  CHECK(ScanVerdict::kSettling == b.watch.last_verdict());
  const auto e = b.scan(b.without(2));
  CHECK_TRUE(e.has_value());
  CHECK_TRUE_TEXT(e->message.find(b.from(2)) != std::string::npos, e->message.c_str());
}

// Control point 2 on rendered scans.
namespace {

// The intake pose as cell_plan_build.cpp makes it: assembled orientation, part origin over
// place_m, resting on the table.
parts::Similarity intake(const world::PartsWorld& pw, const std::string& name, const world::WorldConfig& w) {
  parts::Similarity req;
  req.rotation = pw.assembled_pose(name)->rotation;
  double low = 1e9;
  for (const auto& v : pw.find(name)->mesh->vertices) low = std::min(low, (req.rotation * v).z());
  req.translation = w.cp2.surface_m;
  req.translation.z() = w.cp2.surface_m.z() - low;
  return req;
}

struct Cp2Run {
  std::vector<Cp2Watch::Decision> decisions;
  std::vector<std::string> single_scan_answers;  // check_placement of each scan alone (defaults)
};

Cp2Run run_cp2(const std::string& name, const parts::Similarity* placed_offset, int frames) {
  const Shared& s = shared();
  world::PartsWorld pw(s.world, kSeed);
  const parts::Similarity required = intake(pw, name, s.world);
  parts::Similarity placed = required;
  if (placed_offset != nullptr) placed = placed_offset->compose(required);
  std::string error;
  CHECK_TRUE(pw.take(name, &error));
  CHECK_TRUE_TEXT(pw.put_at_cp2(name, placed, &error), error.c_str());
  const world::ScanScene scene(s.world, kSeed);
  Cp2Watch watch(s.cell.cp2.decision, s.cell.robot_base_m - s.cell.cp2.anchor_m);
  watch.start(s.model(name), required);
  Cp2Run out;
  for (int k = 0; k < frames; ++k) {
    const auto rendered = scene.render("cp2", 1, pw.snapshot(), nullptr, kSeed * 7919 + static_cast<std::uint64_t>(k));
    const Clusters c = segment(rendered, s.cell.cp2, s.model(name).cloud.radius);
    CHECK_FALSE(c.clusters.empty());
    const auto d = watch.scan(c.clusters.front(), c.origin, true, cell::cell_pose_config());
    if (d) out.decisions.push_back(*d);
    const parts::Identification id = parts::identify_cluster(c.clusters.front(), c.origin, {s.model(name)}, {});
    parts::Cp2Config c2;
    const Eigen::Vector3d toward = s.cell.robot_base_m - s.cell.cp2.anchor_m;
    c2.toward_robot = Eigen::Vector3d(toward.x(), toward.y(), 0).normalized();
    out.single_scan_answers.push_back(parts::check_placement(id, name, required, s.model(name).symmetry, c2).message);
  }
  return out;
}

}  // namespace

TEST_GROUP(Cp2Watch){};

TEST(Cp2Watch, AcceptsTheCoverInTheIntakePoseThoughSingleScansJitter) {
  const Cp2Run r = run_cp2("COVER", nullptr, 8);
  // The demo's symptom: scan by scan, a 1 cm check of the dome flips between answers.
  bool differ = false;
  for (const std::string& a : r.single_scan_answers) differ = differ || a != r.single_scan_answers.front();
  CHECK_TRUE(differ);
  LONGS_EQUAL(1, r.decisions.size());
  CHECK_TRUE_TEXT(r.decisions.front().pose_ok, r.decisions.front().message.c_str());
}

TEST(Cp2Watch, AsksOnlyForTheScenario3MoveAndNotForTheInvisibleTurn) {
  // FRONT SHAFT turned 90 degrees about the vertical through it and 3 cm away from the robot:
  // the shaft is round about its vertical axis, so only the move is asked for.
  const Shared& s = shared();
  world::PartsWorld pw(s.world, kSeed);
  const parts::Similarity required = intake(pw, "FRONT SHAFT", s.world);
  const Eigen::Vector3d c = required.apply(s.model("FRONT SHAFT").symmetry.center);
  Eigen::Vector3d toward = s.cell.robot_base_m - s.cell.cp2.anchor_m;
  toward.z() = 0;
  parts::Similarity off;
  off.rotation = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  off.translation = c - off.rotation * c - 0.03 * toward.normalized();
  const Cp2Run r = run_cp2("FRONT SHAFT", &off, 4);
  LONGS_EQUAL(1, r.decisions.size());
  const Cp2Watch::Decision& d = r.decisions.front();
  CHECK_FALSE(d.pose_ok);
  LONGS_EQUAL_TEXT(1, d.corrections.size(), d.message.c_str());
  STRCMP_EQUAL("move 3 cm toward the robot", d.corrections.front().c_str());
}

// Control point 2's judgement of one measured pose.
namespace {

parts::Identification measured_at(const parts::Similarity& pose, const std::string& name) {
  parts::Identification id;
  id.part = name;
  id.known = true;
  parts::CandidateScore score;
  score.name = name;
  score.pose = pose;
  id.ranking.push_back(score);
  return id;
}

}  // namespace

TEST_GROUP(Cp2WatchRules){};

TEST(Cp2WatchRules, NeverAsksForAMoveWithinThePositionTolerance) {
  const Shared& s = shared();
  Cp2Watch watch(s.cell.cp2.decision, Eigen::Vector3d(1, 0, 0));
  parts::Similarity required;
  required.translation = Eigen::Vector3d(1.3, -0.35, 0.8);
  watch.start(s.model("MAIN FAN"), required);
  parts::Similarity p = required;
  p.translation += Eigen::Vector3d(-0.03, 0.015, 0);  // 3 cm away from the robot, 1.5 cm left
  Cp2Watch::Decision d = watch.judge(measured_at(p, "MAIN FAN"));
  CHECK_FALSE(d.pose_ok);
  LONGS_EQUAL(1, d.corrections.size());
  STRCMP_EQUAL("move 3 cm toward the robot", d.corrections.front().c_str());
  p.translation = required.translation + Eigen::Vector3d(0.015, -0.015, 0.01);  // within 2 cm each way
  d = watch.judge(measured_at(p, "MAIN FAN"));
  CHECK_TRUE_TEXT(d.pose_ok, d.message.c_str());
  CHECK_TRUE(d.corrections.empty());
}

TEST(Cp2WatchRules, ConfigRefusesAToleranceFinerThanTheScansAgree) {
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // The shipped cell states the tolerances (units in the key names).
  DOUBLES_EQUAL(0.02, shared().cell.cp2.decision.position_tolerance_m, 1e-12);
  DOUBLES_EQUAL(0.01, shared().cell.cp2.decision.agree_position_m, 1e-12);
  LONGS_EQUAL(2, shared().cell.cp1.decision.agree_scans);
  const std::string key = "\"position_tolerance_m\": 0.02";
  CHECK_TRUE(text.find(key) != std::string::npos);
  text.replace(text.find(key), key.size(), "\"position_tolerance_m\": 0.005");
  try {
    (void)cell::parse_cell_config(text, kConfig);
    FAIL("accepted");
  } catch (const cell::CellConfigError& e) {
    CHECK_TRUE_TEXT(std::string(e.what()).find("control_points[1].decision.position_tolerance_m") != std::string::npos, e.what());
  }
}

namespace {

// Every part the bin holds after `start_after`, scanned once with nobody in the cell: the clusters
// planner_host's CP1 segmentation finds, each matched to the part whose centre is nearest, and
// what identify_cluster makes of it. Prints one line per part.
struct BinViewResult {
  int parts = 0, seen = 0, identified = 0, wrong = 0;
};
BinViewResult view_bin_after(const std::string& start_after) {
  const Shared& s = shared();
  world::PartsWorld pw(s.world, kSeed);
  for (const std::string& n : pw.product_parts()) {
    if (start_after.empty()) break;
    std::string error;
    CHECK_TRUE(pw.preassemble(n, &error));
    if (n == start_after) break;
  }
  const world::ScanScene scene(s.world, kSeed);
  const Clusters c = segment(scene.render("cp1", 1, pw.snapshot(), nullptr, kSeed * 7919 + 77), s.cell.cp1);
  std::vector<Eigen::Vector3d> centroids;
  for (const parts::Points& k : c.clusters) centroids.push_back(parts::centroid(k));
  BinViewResult r;
  for (const world::PartState& p : pw.snapshot()) {
    if (p.where != world::Where::kBin) continue;
    ++r.parts;
    const Eigen::Vector3d centre = pw.centre_of(p);
    std::size_t best = c.clusters.size();
    for (std::size_t i = 0; i < centroids.size(); ++i) {
      if ((centroids[i] - centre).head<2>().norm() < 0.06 &&
          (best == c.clusters.size() || (centroids[i] - centre).norm() < (centroids[best] - centre).norm())) {
        best = i;
      }
    }
    std::string answer = "(no cluster)";
    if (best < c.clusters.size()) {
      ++r.seen;
      const parts::Identification id = parts::identify_cluster(c.clusters[best], c.origin, s.models, cell::cell_identify_config());
      answer = id.part;
      if (answer == p.name) ++r.identified;
      if (id.known && answer != p.name) ++r.wrong;
      if (!id.known) answer += " (" + id.reason + ")";
      for (const auto& k : id.ranking) {
        if (k.name == p.name || k.name == id.ranking.front().name) {
          answer += " [" + k.name + " cov " + std::to_string(k.silhouette_coverage) + " mse " + std::to_string(k.misfit_m2 * 1e4) + "]";
        }
      }
    }
    std::printf("  bin after \"%s\": %-20s at (%.2f, %.2f): %s\n", start_after.c_str(), p.name.c_str(), centre.x(),
                centre.y(), answer.c_str());
  }
  std::printf("  bin after \"%s\": %d parts, %d seen as a cluster, %d identified; %zu clusters\n", start_after.c_str(),
              r.parts, r.seen, r.identified, c.clusters.size());
  return r;
}

}  // namespace

TEST_GROUP(Cp1View){};

TEST(Cp1View, TheBinSensorsSeeAndIdentifyEveryPartLeftForScenario3) {
  const BinViewResult r = view_bin_after("SHROUD");
  LONGS_EQUAL(r.parts, r.seen);
  LONGS_EQUAL(r.parts, r.identified);
}

TEST(Cp1View, TheBinSensorsNeverNameTheWrongPartInTheFullBin) {
  // The full bin is packed tighter than CP1's view is wide apart: some clusters join or are
  // cut, and those must come out "unknown" (the cell scans again), never as another part.
  const BinViewResult r = view_bin_after("");
  LONGS_EQUAL(r.parts, r.seen);
  LONGS_EQUAL(0, r.wrong);
  CHECK(r.identified >= 9);
}

TEST(Cp2Watch, AsksToTurnAnUpsideDownCoverOnlyAfterTwiceTheAgreeingScans) {
  const Shared& s = shared();
  world::PartsWorld pw(s.world, kSeed);
  const parts::Similarity required = intake(pw, "COVER", s.world);
  const Eigen::Vector3d c = required.apply(s.model("COVER").symmetry.center);
  parts::Similarity flip;  // half a turn about the horizontal x axis through the centre
  flip.rotation = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  flip.translation = c - flip.rotation * c;
  LONGS_EQUAL(2, s.cell.cp2.decision.agree_scans);
  LONGS_EQUAL(0, run_cp2("COVER", &flip, 3).decisions.size());  // 3 agreeing scans: not yet
  const Cp2Run r = run_cp2("COVER", &flip, 6);
  LONGS_EQUAL(1, r.decisions.size());
  CHECK_FALSE(r.decisions.front().pose_ok);
  const auto& k = r.decisions.front().corrections;
  CHECK_TEXT(std::find(k.begin(), k.end(), std::string(parts::kTurnUpsideDown)) != k.end(), r.decisions.front().message.c_str());
}

TEST(Cp2Watch, IdentifiesEachBigPartPlacedInItsIntakePose) {
  // Parts larger than the 0.3 x 0.4 m intake region overhang it: CP2 looks as far beyond it as
  // the awaited part needs, and their area-sampled models fit (6 000 samples on SHELL's
  // 0.49 m^2 read as 0.23 cm^2 misfit, against the 0.09 cm^2 threshold).
  for (const char* name : {"SHROUD", "MAIN FAN", "SHELL", "FRONT SHROUD SAFETY"}) {
    const Shared& s = shared();
    world::PartsWorld pw(s.world, kSeed);
    const parts::Similarity required = intake(pw, name, s.world);
    std::string error;
    CHECK_TRUE(pw.take(name, &error));
    CHECK_TRUE_TEXT(pw.put_at_cp2(name, required, &error), error.c_str());
    const world::ScanScene scene(s.world, kSeed);
    const Clusters c = segment(scene.render("cp2", 1, pw.snapshot(), nullptr, kSeed * 7919), s.cell.cp2, s.model(name).cloud.radius);
    CHECK_FALSE_TEXT(c.clusters.empty(), name);
    const parts::Identification id = parts::identify_cluster(c.clusters.front(), c.origin, {s.model(name)}, cell::cell_pose_config());
    STRCMP_EQUAL_TEXT(name, id.part.c_str(), id.reason.c_str());
  }
}

namespace {
// The bin when FRONT SHAFT is picked in the full run (the four parts before it assembled, FIRST
// COMPRESSOR early: scenario 2), its scans, and a CP1 watch with the cell's models.
struct FrontShaftBin {
  const Shared& s = shared();
  world::PartsWorld pw{s.world, kSeed};
  const world::ScanScene scene{s.world, kSeed};
  Cp1Watch watch{s.cell.cp1.decision, cp1_bin(s.cell), s.models, cell::cell_identify_config()};
  std::string error;
  FrontShaftBin() {
    for (const char* n : {"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FIRST COMPRESSOR"}) {
      CHECK_TRUE(pw.take(n, &error));
      CHECK_TRUE(pw.put_at_cp2(n, *pw.cp2_default_pose(n), &error));
      CHECK_TRUE(pw.robot_take(n, &error));
    }
  }
  Clusters scan(std::uint64_t seed) const {
    return segment(scene.render("cp1", 1, pw.snapshot(), nullptr, seed), s.cell.cp1);
  }
};
}  // namespace

TEST(Cp1View, SeesFrontShaftTakenThoughItsEndsSegmentApart) {
  // The full run's stall after scenario 2: in the bin FRONT SHAFT is two clusters (its ends), so
  // its take showed two reference clusters gone, which read as occlusion (foreign) for good.
  FrontShaftBin b;
  const Eigen::Vector3d shaft = b.pw.centre_of(*b.pw.find("FRONT SHAFT"));
  int shaft_clusters = 0;
  for (std::uint64_t k = 0; k < 2; ++k) {
    const Clusters c = b.scan(500 + k);
    for (const parts::Points& p : c.clusters) shaft_clusters += (parts::centroid(p) - shaft).head<2>().norm() < 0.16 ? 1 : 0;
    (void)b.watch.scan(c.clusters, c.origin, true);
  }
  CHECK_TRUE(b.watch.has_reference());
  CHECK(shaft_clusters >= 3);  // two scans: the shaft is more than one cluster in at least one
  b.watch.start_pick();
  CHECK_TRUE(b.pw.take("FRONT SHAFT", &b.error));
  std::vector<std::string> events;
  for (std::uint64_t k = 0; k < 3; ++k) {
    const Clusters c = b.scan(600 + k);
    const auto e = b.watch.scan(c.clusters, c.origin, true);
    if (e) events.push_back(e->part);
  }
  LONGS_EQUAL(1, events.size());
  STRCMP_EQUAL("FRONT SHAFT", events.front().c_str());
}

TEST(Cp1View, ReportsFrontShaftUnknownWhenItsReferenceFitsNoModelAndKnowsItAfterItsReturn) {
  // A reference of the bin (scans with seeds 23000, 23001) in which FRONT SHAFT's two clusters
  // misfit its model (0.14 cm^2 against 0.09): identification of that reference fails on every
  // scan, so once the tries are spent the worker must be told. Returned, the restored bin is
  // the next reference, and the shaft is known in it. (The soak's 14-minute stall of 2026-12-23.)
  FrontShaftBin b;
  std::uint64_t seed = 23000;
  const auto scan_until = [&](int limit) -> std::optional<Cp1Watch::Event> {
    for (int k = 0; k < limit; ++k) {
      const Clusters c = b.scan(seed++);
      if (auto e = b.watch.scan(c.clusters, c.origin, true)) return e;
    }
    return std::nullopt;
  };
  CHECK_FALSE(scan_until(2));
  CHECK_TRUE(b.watch.has_reference());
  b.watch.start_pick();
  CHECK_TRUE(b.pw.take("FRONT SHAFT", &b.error));
  seed = 23100;
  const auto taken = scan_until(40);
  CHECK_TRUE(taken.has_value());
  STRCMP_EQUAL_TEXT("unknown", taken->part.c_str(), taken->message.c_str());
  CHECK_TRUE_TEXT(taken->message.find("2 clusters gone") != std::string::npos, taken->message.c_str());
  b.watch.start_return();
  CHECK_TRUE(b.pw.return_to_bin("FRONT SHAFT", &b.error));
  const auto restored = scan_until(20);
  CHECK_TRUE(restored.has_value());
  CHECK(Cp1Watch::Event::Kind::kRestored == restored->kind);
  b.watch.start_pick();
  CHECK_TRUE(b.pw.take("FRONT SHAFT", &b.error));
  const auto again = scan_until(20);
  CHECK_TRUE(again.has_value());
  STRCMP_EQUAL_TEXT("FRONT SHAFT", again->part.c_str(), again->message.c_str());
}
