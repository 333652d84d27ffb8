// The sphere model the safety loop checks: one sphere per bone of the 20-joint tree (19),
// centred on the bone's midpoint with radius half the bone length plus the limb's half
// thickness, plus a head sphere and one per hand (22 spheres per human). Every radius is padded
// by `pad_sigmas` times the larger position uncertainty of the bone's joints.
//
// Default half thicknesses come from DIN 33402-2 95th-percentile body dimensions (values and
// derivation in docs/tracking.md) and can be overridden in the tracking config file.
// Units: m. No allocation, no exceptions.
#pragma once

#include <array>
#include <cstddef>

#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/tracking/fusion.hpp"

namespace hybridcell::tracking {

inline constexpr std::size_t kSpheresPerHuman = hw::kBoneCount + 3;
static_assert(kSpheresPerHuman <= protocol::kMaxSpheresPerHuman);

struct SphereModelConfig {
  // Half thickness per bone, in hw::kBones order, m.
  std::array<double, hw::kBoneCount> limb_radius_m = {
      0.16, 0.16,              // trunk: HipCenter-Spine, Spine-ShoulderCenter
      0.07,                    // neck
      0.10, 0.06, 0.05, 0.05,  // left shoulder girdle, upper arm, forearm, wrist-hand
      0.10, 0.06, 0.05, 0.05,  // right
      0.12, 0.11, 0.07, 0.06,  // left pelvis, thigh, shank, foot
      0.12, 0.11, 0.07, 0.06,  // right
  };
  double head_radius_m = 0.13;  // around the Head joint (head centre)
  double hand_radius_m = 0.13;  // around each Hand joint (mid palm) to the fingertips
  double pad_sigmas = 3.0;      // padding = pad_sigmas x joint 1-sigma
  double max_pad_m = 0.5;       // cap so a lost joint does not swallow the cell
  // Largest radius the safety loop accepts (protocol CheckerConfig::max_sphere_radius_m). A bone
  // that would need more is no plausible body: its sphere is capped here and the human reported
  // kImplausible, so safety_mcu stops on the track instead of rejecting every frame.
  double max_radius_m = 1.0;
};

// Writes the spheres of `track` into `*out` (sphere_count = kSpheresPerHuman). A sphere that
// would exceed `max_radius_m` is capped to it and the human's state set to kImplausible.
void make_spheres(const TrackView& track, const SphereModelConfig& config, protocol::Human* out);

// All tracks of `fused`. More tracks than protocol::kMaxHumans: the last slot is reported
// kImplausible so the safety loop stops rather than overlooking a person. The tracker's own
// uncertainty (FusedHumans::uncertainty_m) goes out as tracking_uncertainty_mm, which safety_mcu
// uses as Z_d above its configured floor; beyond the protocol's kMaxTrackingUncertaintyMm every
// person is reported kLost (STOP).
void make_human_spheres(const FusedHumans& fused, const SphereModelConfig& config,
                        protocol::HumanSpheres* out);

// FusedHumans::uncertainty_m as the protocol carries it: mm rounded up, 0 for none (<= 0, NaN),
// saturated at protocol::kMaxTrackingUncertaintyMm.
std::uint16_t uncertainty_mm(double uncertainty_m);

}  // namespace hybridcell::tracking
