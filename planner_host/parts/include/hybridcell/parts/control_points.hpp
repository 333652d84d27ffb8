// The two control points of the cell (paper section 5, Fig. 5).
// CP1 (bin area): which part did the human take? The cluster that left the bin region between two
// scans, or the cluster inside the hand region, is identified and reported as an event.
// CP2 (robot workspace): is the placed part where the robot needs it? Pose compared with the
// required pose, modulo the part's symmetry; "pick and place" with the measured pose, or "wait"
// with corrections a person can follow ("rotate 90 degrees about the vertical axis", "move 3 cm
// toward the robot").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "hybridcell/parts/identify.hpp"

namespace hybridcell::parts {

struct Region {  // axis-aligned box, world frame, m
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  [[nodiscard]] bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct Cp1Config {
  Region bin;                          // where parts wait to be picked
  double same_cluster_m = 0.03;        // a cluster whose centroid stays within this did not move
  double hand_radius_m = 0.15;         // points within this of the hand belong to the hand region
};

// check_placement's correction for a part that lies upside down (the cell asks for more
// evidence before it, cp2_watch.cpp).
inline constexpr const char* kTurnUpsideDown = "turn the part upside down";

enum class Cp1Kind { kPartTaken, kPartInHand, kNothingTaken, kSeveralTaken };

struct Cp1Event {
  Cp1Kind kind = Cp1Kind::kNothingTaken;
  Identification identification;       // of the taken / held part
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // where it was (taken) or is (hand), m
  std::string message;                 // one line for the log and the cell
};

// Compares the bin-region clusters of two scans. Exactly one vanished cluster => kPartTaken.
[[nodiscard]] Cp1Event detect_taken_part(const std::vector<Points>& before, const std::vector<Points>& after,
                                         const Eigen::Vector3d& sensor_origin, const std::vector<PartModel>& models,
                                         const IdentifyConfig& id_config, const Cp1Config& config);

// The cluster nearest the tracked hand (within hand_radius_m) is identified; none => kNothingTaken.
[[nodiscard]] Cp1Event identify_in_hand(const std::vector<Points>& clusters, const Eigen::Vector3d& hand,
                                        const Eigen::Vector3d& sensor_origin, const std::vector<PartModel>& models,
                                        const IdentifyConfig& id_config, const Cp1Config& config);

struct Cp2Config {
  double position_tolerance_m = 0.01;
  double orientation_tolerance_rad = 5.0 * 3.14159265358979 / 180.0;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();              // world vertical
  Eigen::Vector3d toward_robot = Eigen::Vector3d::UnitX();    // horizontal, from CP2 to the robot
  double vertical_axis_cone_rad = 20.0 * 3.14159265358979 / 180.0;  // "about the vertical axis"
};

enum class Cp2Action { kPickAndPlace, kWait };

struct Cp2Decision {
  Cp2Action action = Cp2Action::kWait;
  Similarity measured_pose;              // part frame -> world: of the symmetric copies of the
                                         // measured pose, the one closest to the required pose
  double position_error_m = 0, rotation_error_rad = 0;  // modulo symmetry
  std::vector<std::string> corrections;  // human-followable, in the order to apply them
  std::string message;                   // "pick and place" or "wait: ..."
};

// `required` is the pose the robot's grasp needs (part frame -> world). Never throws.
[[nodiscard]] Cp2Decision check_placement(const Identification& placed, const std::string& expected_part,
                                          const Similarity& required, const Symmetry& symmetry,
                                          const Cp2Config& config);

}  // namespace hybridcell::parts
