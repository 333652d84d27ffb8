// Multi-sensor skeleton fusion: any number of unsynchronised skeleton sensors, each with its own
// latency, into one set of tracked humans in the cell frame with stable identities.
//
// Per frame: bodies are moved into the cell frame with the sensor's extrinsics, associated with
// tracks by the median joint distance to the track's prediction at the frame's capture time
// (sticky to the sensor's own body id), checked for jumps faster than a human can move, and
// applied joint by joint to two-model IMM estimators (joint_imm.hpp: a steady and a manoeuvre
// constant-velocity Kalman filter) with measurement noise by joint state and range and a
// chi-square gate against outliers. Each track learns its person's bone lengths (and six trunk
// distances) and pulls every published pose toward them. Unmatched bodies start tentative
// tracks that become confirmed after a few hits.
//
// Frozen sensors: a real body always shows sensor noise (Kinect joints move by millimetres
// from frame to frame even for a person standing still), so a sensor whose bodies repeat, every
// coordinate within `frozen_tolerance_m` of an earlier frame, for `frozen_after_frames` frames in
// a row is stuck (a hung driver or bridge replaying its last frame with fresh capture times).
// Its frames are then refused (kFrozen) and every track it claims (its body ids, or within
// associate_max_m of its bodies) is reported kImplausible until `frozen_hold_s` after its last
// frozen frame, so the safety loop stops. A stuck sensor that sees nobody cannot be told from an
// empty view by skeletons alone.
//
// Time is an argument (µs, common time base). Not thread-safe. add_frame() costs
// O(bodies x tracks x joints), allocates nothing after construction (tracks are a fixed pool)
// and never throws; bad frames are refused with a FrameStatus and counted.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "hybridcell/hw/skeleton.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/tracking/calibration.hpp"
#include "hybridcell/tracking/joint_imm.hpp"
#include "hybridcell/tracking/residual_uncertainty.hpp"

namespace hybridcell::tracking {

inline constexpr std::size_t kMaxTracks = 8;
inline constexpr std::size_t kMaxSensors = 16;
static_assert(kMaxSensors == kMaxResidualSensors);
// The distances a person keeps: the 19 bones and, across the trunk, the hip and shoulder
// breadths and the spine to each hip and shoulder (fusion.cpp, kLinks).
inline constexpr std::size_t kLinkCount = hw::kBoneCount + 6;

// Measurement sigma per axis: base(state) + per_m2 * range^2 (Kinect depth error grows with
// the square of the range).
struct NoiseModel {
  double tracked_m = 0.02;
  double inferred_m = 0.07;
  double per_m2 = 0.003;
};

struct FusionConfig {
  JointFilterConfig filter;  // accel_psd here is the trunk's (hips, spine, shoulders, head)
  double limb_accel_scale = 5.0;    // elbows and knees: accel_psd x this
  double distal_accel_scale = 20.0; // wrists, hands, ankles, feet (punches reach 8 m/s)
  double reinit_after_s = 0.15;     // a joint gated out this long restarts at the measurement
  // Each joint is an IMM of two such filters (joint_imm.hpp) whose process noise is the joint's
  // accel_psd times these scales; equal scales make it one constant-velocity filter.
  double steady_accel_scale = 0.02;
  double manoeuvre_accel_scale = 3.0;
  double imm_switch_probability = 0.05;
  // Per-person bone lengths (and the trunk's cross links, kLinkCount), learnt from the filtered
  // joints while both ends are TRACKED (a running mean over up to bone_learn_samples updates):
  // once bone_min_samples are in, the published joints are pulled toward the learnt lengths,
  // each link's error shared by its ends by their variances, in bone_iterations sweeps;
  // bone_constraint scales the pull (0 disables).
  double bone_constraint = 1.0;
  int bone_iterations = 2;
  int bone_min_samples = 30;
  int bone_learn_samples = 300;
  NoiseModel noise;
  double gate_chi2 = 11.34;       // per joint, 3 dof, 99 %
  double gate_floor_m = 0.05;     // innovations below this are never gated out
  double associate_max_m = 1.0;   // median joint distance for a body to match a track
  double spawn_exclusion_m = 0.6; // an unmatched body this close to a track is not a new person
  double max_body_speed_mps = 3.0;  // faster median displacement is implausible (a jump)
  double jump_tolerance_m = 0.3;    // allowance for noise and occlusion-inferred joints
  int min_joints = 6;               // bodies with fewer used joints are ignored
  int confirm_hits = 3;             // hits within confirm_window_s to confirm a tentative track
  double confirm_window_s = 1.0;
  double joint_visible_s = 0.25;    // a joint measured (TRACKED) this recently is visible
  double anchor_after_s = 0.3;      // unmeasured longer (body still seen): follows the body
  double lost_after_s = 0.5;        // no accepted measurement for this long: kLost
  double implausible_after_s = 0.1; // only jumps and no accepted data for this long: kImplausible
  double forget_after_s = 10.0;     // lost tracks stay reported (kLost) this long, then go
  double max_frame_age_s = 1.0;     // frames captured longer ago than this are refused
  double max_frame_future_s = 0.05; // frames captured after `now` by more are refused
  // Frozen-sensor rule (see the top of this file). Default: 3 repeats = 100 ms at 30 Hz;
  // 0.1 mm is far below any body tracker's frame-to-frame jitter (Kinect v1: millimetres).
  int frozen_after_frames = 3;       // repeated frames in a row before a sensor counts as frozen
  double frozen_tolerance_m = 1e-4;  // per coordinate, sensor frame
  double frozen_hold_s = 1.0;        // claimed tracks stay implausible this long after the last
  // The residuals between sensors behind FusedHumans::uncertainty_m (residual_uncertainty.hpp).
  UncertaintyConfig uncertainty;
};

enum class FrameStatus : std::uint8_t {
  kOk = 0,
  kUnknownSensor,  // sensor id not in the calibration
  kInvalidFrame,   // hw::check_frame failed
  kTooOld,         // capture time older than max_frame_age_s
  kFromFuture,     // capture time later than now + max_frame_future_s
  kFrozen,         // the sensor repeats its bodies (frozen-sensor rule); its tracks implausible
  kExcluded,       // not fused: the running calibration check found the sensor knocked
                   // (LiveTracker with knock_guard.hpp; HumanTracker never returns it)
};
const char* to_string(FrameStatus s);

struct TrackView {
  std::uint16_t id = 0;
  protocol::TrackingState state = protocol::TrackingState::kLost;
  std::array<Eigen::Vector3d, hw::kJointCount> position{};  // at FusedHumans::state_time_us, m
  std::array<double, hw::kJointCount> sigma_m{};            // 1-sigma position uncertainty
  std::array<bool, hw::kJointCount> visible{};
  std::uint64_t last_update_us = 0;  // capture time of the newest accepted measurement
};

struct FusedHumans {
  std::uint64_t state_time_us = 0;  // positions are predicted to this capture time
  std::uint64_t capture_time_us = 0;  // oldest "newest measurement" over the reported tracks
  std::size_t count = 0;
  std::array<TrackView, kMaxTracks> tracks{};
  // The tracker's current bound on joint position error beyond the sigma padding (m): the worst
  // sensor's displacement from the others' consensus (residual_uncertainty.hpp), never below the
  // largest error the calibration file states (SensorPose::error_m: the same displacement as
  // measured when the sensors were calibrated), to be added to every sphere by the safety loop
  // as Z_d. 0 = no estimate (fewer than two sensors with enough residuals, and no stated
  // calibration error); a shift common to all sensors is not in it.
  double uncertainty_m = 0;
};

struct SensorStats {
  std::uint16_t sensor_id = 0;
  std::uint64_t frames = 0, refused = 0, joints_accepted = 0, joints_rejected = 0, jumps = 0;
  std::uint64_t frozen = 0;  // frames refused as frozen (also counted in `refused`)
  bool frozen_now = false;   // the newest frame of this sensor repeated its bodies
};

class HumanTracker {
 public:
  // Throws CalibrationError if the calibration holds more than kMaxSensors sensors.
  HumanTracker(Calibration calibration, FusionConfig config);

  [[nodiscard]] FrameStatus add_frame(const hw::SkeletonFrame& frame, std::uint64_t now_us);
  // Confirmed tracks and their states as of `now_us`. Cost O(tracks x joints), no allocation.
  void snapshot(std::uint64_t now_us, FusedHumans* out) const;

  // Per calibrated sensor, in calibration order; nullptr for an unknown id.
  const SensorStats* sensor_stats(std::uint16_t sensor_id) const;
  std::uint64_t refused_frames() const { return refused_; }
  const FusionConfig& config() const { return config_; }

 private:
  struct Measured;  // one body of a frame, in the cell frame (fusion.cpp)
  struct Track {
    bool used = false;
    bool confirmed = false;
    std::uint16_t id = 0;
    int hits = 0;
    double born_s = 0;
    double last_accepted_s = 0;
    double last_jump_s = -1;  // capture time of the newest rejected jump
    double last_frozen_s = -1;  // capture time of the newest frozen frame claiming this track
    std::array<JointImm, hw::kJointCount> joints{};
    std::array<double, hw::kJointCount> last_tracked_s{};
    // Each joint's offset from HipCenter when last measured: a joint no sensor sees any more
    // moves with the body instead of staying where it was last seen.
    std::array<Eigen::Vector3d, hw::kJointCount> offset_from_root{};
    std::array<double, kLinkCount> bone_m{};  // learnt link lengths (see FusionConfig)
    std::array<int, kLinkCount> bone_samples{};
    std::array<std::uint32_t, kMaxSensors> body_of_sensor{};  // per sensor slot, last body id
    std::array<bool, kMaxSensors> has_body_of_sensor{};
    // Per joint, the sensor slot whose measurement it last took: a residual counts only against
    // an estimate another sensor has updated (against its own, a sensor's bias cancels).
    std::array<std::uint8_t, hw::kJointCount> last_slot{};
  };

  double sigma_for(hw::JointState state, double range_m) const;
  double median_distance(const Track& track, const Measured& body, double t_s) const;
  void apply(Track& track, const Measured& body, double t_s, std::size_t slot);
  void spawn(const Measured& body, double t_s, std::size_t slot);
  void expire(double now_s);
  // Frozen-sensor rule: true when `frame` repeats this sensor's remembered bodies often enough.
  bool frozen(const hw::SkeletonFrame& frame, std::size_t slot);
  void mark_frozen(const std::array<Measured, hw::kMaxBodiesPerFrame>& bodies,
                   std::size_t body_count, double t_s, std::size_t slot);
  void view(const Track& track, double state_s, double now_s, TrackView* out) const;
  // `at`: every initialised joint's estimate at the measurement time.
  void learn_bones(Track& track, const Measured& body,
                   const std::array<Eigen::Vector3d, hw::kJointCount>& at) const;
  void constrain_bones(const Track& track, TrackView* out) const;
  // add_frame's three steps: the frame's admission (its sensor slot, or a refusal), its bodies
  // in the cell frame (those with at least min_joints tracked joints), and their greedy
  // association with the tracks (apply, or spawn a new track).
  FrameStatus admit(const hw::SkeletonFrame& frame, double t_s, double now_s,
                    std::size_t* slot) const;
  std::size_t measure(const hw::SkeletonFrame& frame, std::size_t slot,
                      std::array<Measured, hw::kMaxBodiesPerFrame>* bodies) const;
  void associate(const std::array<Measured, hw::kMaxBodiesPerFrame>& bodies, std::size_t body_count,
                 double t_s, std::size_t slot);

  Calibration calibration_;
  FusionConfig config_;
  std::array<JointImmConfig, hw::kJointCount> filter_{};  // per joint, from config_
  std::array<SensorStats, kMaxSensors> sensor_stats_{};
  // Per sensor slot: the bodies a run of repeated frames started with, and the run's length.
  struct Repeats {
    std::array<hw::Body, hw::kMaxBodiesPerFrame> bodies{};
    std::size_t body_count = 0;
    int count = 0;
  };
  std::array<Repeats, kMaxSensors> repeats_{};
  std::array<Track, kMaxTracks> tracks_{};
  ResidualUncertainty uncertainty_;
  double calibration_error_m_ = 0;  // the largest SensorPose::error_m, uncertainty_m's floor
  std::uint64_t refused_ = 0;
  std::uint16_t next_id_ = 1;
  double newest_capture_s_ = 0;
};

}  // namespace hybridcell::tracking
