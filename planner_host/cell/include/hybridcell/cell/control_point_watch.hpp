// The control points' decisions from a stream of scans (docs/operation.md, "Control points").
// A single scan is not trusted: a worker walking behind the bin merges a part's points with the
// body's (that part "vanishes"), a hand at control point 2 becomes the largest cluster, and the
// registration of a symmetric part slides or flips from scan to scan. So a scan counts only
// when it is clean (no tracked human near the region before and after it; at cp1 no cluster the
// reference does not explain), and a decision needs `agree_scans` consecutive clean scans that
// agree. Scans are compared point by point, not cluster by cluster, because neighbouring parts
// join into one cluster in some frames and not in others. Anything else is "no decision yet, scan again": the cell waits instead of guessing.
//
// Both watches are deterministic state machines over their inputs (clusters from
// parts::segment_scene, the sensor origin, whether the region was clear of humans), with no I/O,
// clock or threads; not thread-safe. Identification costs |models| Iterative-WEOPA runs per
// call that needs one (hundreds of ms); nothing else is costly. Units: m, rad, cell frame.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/parts/control_points.hpp"
#include "hybridcell/parts/kdtree.hpp"

namespace hybridcell::cell {

// What one scan did to a watch (for logs and tests).
enum class ScanVerdict : std::uint8_t {
  kHumanNear,    // a tracked human was near the region: the scan is not used, agreement restarts
  kForeign,      // cp1: a cluster the reference does not explain (an arm, a body, a moved part)
  kSettling,     // clean, but not yet agree_scans in a row that agree
  kUnchanged,    // cp1: clean and agreed, nothing was taken (or the bin is not restored yet)
  kDecided,      // a decision was returned
  kNoReference,  // cp1: the reference is being established (agreeing clean scans of the bin)
  kUnrecognised, // cp2: the cluster is not the awaited part (logged by the caller)
  kReferenceLearnt,    // cp1, no wait active: agreeing clean scans show a bin other than the
                       // reference (or the first one): they are the reference now (last_note())
  kReferenceReplaced,  // cp1 pick: agreeing clean scans contradict the carried reference (a
                       // cluster it cannot explain, nothing gone): they replace it (last_note())
};
[[nodiscard]] const char* to_string(ScanVerdict v);

// Control point 1 (bin). start_pick() / start_return() begin a wait, idle() ends one; each clean
// scan of a pick is compared with the reference: agree_scans agreeing clean scans of the bin.
// The reference is kept across steps, so a pick made before the first scan of its step is seen:
// - after kTaken, the agreed scans that showed the part gone (the bin without it) become the
//   reference for the next pick; after kRestored, the agreed scans of the restored bin;
// - while no wait is active (idle, or done after a decision), every run of agree_scans agreeing
//   clean scans becomes the reference (a bin changed between steps is learnt; verdict
//   kReferenceLearnt when it differs from the previous one, else kUnchanged);
// - start_pick() keeps a complete reference ("carried"); only without one does the pick first
//   build it from agree_scans agreeing clean scans (kNoReference until then, as before);
// - a carried reference that agree_scans agreeing clean scans contradict (a cluster it cannot
//   explain while none of its clusters is gone: a part added or put back) is replaced by those
//   scans (kReferenceReplaced, last_note() says what), so a stale reference cannot hold the cell
//   forever. A reference built within the pick is not replaced (a body joined with the parts
//   stays kForeign), nor one contradicted while a cluster is gone (a part moved, an arm over a
//   lifted part: kForeign), all as before;
// - two or more reference clusters gone together (a part whose ends segment apart, FRONT SHAFT
//   in the full bin) are identified as one: a known part is the take. Otherwise (two parts, or
//   occlusion) it stays kForeign, with last_warning() naming the clusters and the reason, for
//   kMaxUnresolvedTries identifications of the same gone set; after that the take is reported as
//   "unknown" (the cell then raises its not-recognised alarm), so a bin that never explains
//   itself cannot hold the cell in silence.
// Failure modes: a part taken while no scan saw the bin (the cell awaited CP2) is seen at the
// next pick as that pick; a part taken while idle scans were clean (no tracked human near) is
// learnt as the bin's new state and never reported; a body the tracker misses that stands still
// for agree_scans scans while idle can become part of the reference (the next pick then shows
// two gone: kForeign, the cell waits; or one merged cluster gone: "unknown").
// Cost per scan: two point-by-point matches (kd-tree nearest per point, ~ms for 10^4 points),
// plus identification once per kTaken.
class Cp1Watch {
 public:
  struct Event {
    enum class Kind : std::uint8_t { kTaken, kRestored } kind = Kind::kTaken;
    std::string part;     // kTaken: the identified part, or "unknown" (both reference scans failed)
    std::string message;  // one line: which cluster, identification result
  };
  Cp1Watch(ControlPointDecisionConfig config, parts::Region bin, std::vector<parts::PartModel> models,
           parts::IdentifyConfig id_config);

  void start_pick();    // a new pick step: keeps a complete reference, else builds one
  void start_return();  // a wrong part is being returned: wait for the bin as before that pick
  void idle();          // no wait at CP1 (nothing awaited, or only CP2): scans refresh the reference
  // One scan's clusters (largest first); `human_clear`: no tracked human within the clearance of
  // the region before and after the scan. Returns an event at most once per wait.
  std::optional<Event> scan(const std::vector<parts::Points>& clusters, const Eigen::Vector3d& sensor_origin,
                            bool human_clear);
  [[nodiscard]] ScanVerdict last_verdict() const { return verdict_; }
  // One line for kReferenceLearnt / kReferenceReplaced (cluster counts), else empty.
  [[nodiscard]] const std::string& last_note() const { return note_; }
  // One line when the scan failed to identify several gone clusters as one part (their sizes,
  // where, the identification's reason, the try count), else empty.
  [[nodiscard]] const std::string& last_warning() const { return warning_; }
  // Identifications of one unchanging set of gone clusters that fail before it is reported as an
  // "unknown" take: each needs agree_scans agreeing clean scans, so 3 tries are 6 scans at the
  // default (about 8 s in the demo cell), long enough for a passing occlusion to end.
  static constexpr int kMaxUnresolvedTries = 3;
  [[nodiscard]] bool has_reference() const { return static_cast<int>(reference_.size()) >= config_.agree_scans; }

 private:
  struct Scene {
    std::vector<parts::Points> clusters;
    parts::KdTree tree;  // every point of every cluster
  };
  struct Match {
    bool clean = false;              // every current cluster explained by the reference's points
    std::vector<std::size_t> gone;   // reference clusters whose points the current scan lacks
  };
  [[nodiscard]] static Scene make_scene(std::vector<parts::Points> clusters);
  // Fraction of `c`'s points with a point of `tree` within point_match_m.
  [[nodiscard]] double covered(const parts::Points& c, const parts::KdTree& tree) const;
  [[nodiscard]] Match match(const Scene& ref, const Scene& now) const;
  [[nodiscard]] bool same_scene(const Scene& a, const Scene& b) const;

  enum class Mode : std::uint8_t { kIdle, kPick, kReturn, kDone } mode_ = Mode::kIdle;
  ControlPointDecisionConfig config_;
  parts::Region bin_;
  std::vector<parts::PartModel> models_;
  parts::IdentifyConfig id_config_;
  std::vector<Scene> reference_;  // agree_scans agreeing scans of the bin (empty: none)
  bool carried_ = false;          // the reference was there before this pick began
  std::optional<Scene> before_wrong_;  // the bin before a wrong pick
  std::vector<Scene> agreed_;          // the last clean scans that agree in a row (<= agree_scans)
  int run_ = 0;                                        // clean scans in a row that agree on the decision
  std::vector<std::size_t> pending_gone_;              // the vanished reference clusters of the run
  int unresolved_ = 0;  // failed identifications of pending_gone_ in a row (several clusters)
  Eigen::Vector3d ref_origin_ = Eigen::Vector3d::Zero();
  ScanVerdict verdict_ = ScanVerdict::kSettling;
  std::string note_;
  std::string warning_;
};

// Control point 2 (robot intake): is the awaited part in the intake pose? A decision needs
// agree_scans agreeing clean scans; one that asks the worker to turn the part upside down needs
// twice as many: the round COVER's estimate flipped in two scans in a row in both full runs of
// 2026-12-14 (docs/operation.md), while a part really placed upside down stays so.
class Cp2Watch {
 public:
  struct Decision {
    bool pose_ok = false;
    std::vector<std::string> corrections;  // check_placement's lines, moves within tolerance dropped
    parts::Similarity measured;            // the later of the agreeing scans (part -> cell)
    double offset_toward_robot_m = 0, offset_sideways_m = 0;  // intake - measured, symmetry centre
    double rotation_error_rad = 0;
    std::string message;
  };
  // `toward_robot`: horizontal unit vector from the intake to the robot base.
  Cp2Watch(ControlPointDecisionConfig config, Eigen::Vector3d toward_robot);

  // A new wait at CP2 for `part` (model and symmetry), to be placed at `required` (part -> cell).
  void start(const parts::PartModel& part, const parts::Similarity& required);
  // The largest cluster of one scan, identified against the awaited part only. Returns a
  // decision when agree_scans clean scans in a row agree and it differs from the last one returned.
  std::optional<Decision> scan(const parts::Points& cluster, const Eigen::Vector3d& sensor_origin, bool human_clear,
                               const parts::IdentifyConfig& id_config);
  [[nodiscard]] ScanVerdict last_verdict() const { return verdict_; }
  [[nodiscard]] const std::string& last_reason() const { return reason_; }  // kUnrecognised

  // The decision for one measured pose (no agreement involved); public for tests.
  [[nodiscard]] Decision judge(const parts::Identification& id) const;

 private:
  ControlPointDecisionConfig config_;
  Eigen::Vector3d toward_;
  std::optional<parts::PartModel> part_;
  parts::Similarity required_;
  std::optional<parts::Similarity> last_pose_;
  int run_ = 0;
  std::string sent_;  // key of the last decision returned
  ScanVerdict verdict_ = ScanVerdict::kSettling;
  std::string reason_;
};

}  // namespace hybridcell::cell
