// The physical parts of the simulated cell: where each part of the manifest (look-alikes
// included) lies and in which pose. Parts start in the bin (control point 1), laid out in rows
// on the bin top, centred on the CP1 region, with seeded yaws and stable sides; the worker takes them into the hand, puts
// them at control point 2 or on the fixture, corrects their pose, returns them; the robot takes
// them from control point 2 into the assembly.
//
// A part is never invented: every operation names an existing part in the right place, or it
// fails with a message and changes nothing. Thread-safe (one mutex); snapshot() copies poses,
// meshes are owned here and live as long as the PartsWorld. Units: m, rad; cell frame.
#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/world/world_config.hpp"

namespace hybridcell::world {

enum class Where : std::uint8_t { kBin, kHand, kCp2, kGripper, kFixture };
const char* to_string(Where where);

struct PartState {
  std::string name;
  const parts::TriangleMesh* mesh = nullptr;  // owned by the PartsWorld
  parts::Similarity pose;                     // part frame -> cell (in the hand: where it was taken;
                                              // the renderer carries it at the hand)
  Where where = Where::kBin;
  parts::Similarity bin_pose;                 // its slot in the bin (where it is returned to)
};

// One line per change for the world's event log: "taken", "placed", "corrected", ...
using EventSink = std::function<void(const std::string& kind, const PartState& part, const std::string& detail)>;

class PartsWorld {
 public:
  // Loads the manifest's meshes and assembled poses and lays every part out in the bin.
  // Throws WorldConfigError (manifest unreadable, a part without a mesh).
  PartsWorld(const WorldConfig& config, std::uint64_t seed, EventSink sink = {});

  // Moves `name` straight onto the fixture in its assembled pose (for --start-after).
  bool preassemble(const std::string& name, std::string* error);

  // Worker operations. False with *error when the part is not where the operation needs it.
  bool take(const std::string& name, std::string* error);  // from bin or CP2 into the hand
  bool put_at_cp2(const std::string& name, const parts::Similarity& pose, std::string* error);
  // Human's own step: at `pose` (as the display shows it) or, when null, the manifest's pose.
  bool put_on_fixture(const std::string& name, const parts::Similarity* pose, std::string* error);
  bool return_to_bin(const std::string& name, std::string* error);   // from the hand
  // Applies `delta` (cell frame, about the part's footprint centre) to a part at CP2.
  bool adjust_at_cp2(const std::string& name, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& shift_m,
                     std::string* error);
  // Robot operations: CP2 -> gripper; anywhere outside the bin -> fixture in the assembled pose.
  bool robot_take(const std::string& name, std::string* error);
  bool robot_assemble(const std::string& name, std::string* error);

  [[nodiscard]] std::vector<PartState> snapshot() const;
  [[nodiscard]] std::optional<PartState> find(const std::string& name) const;
  [[nodiscard]] std::optional<std::string> held() const;  // the part in the hand, if any
  [[nodiscard]] std::vector<std::string> names() const;
  // The product's parts in manifest order (the look-alikes that are not in it left out).
  [[nodiscard]] std::vector<std::string> product_parts() const;
  // Assembled pose of `name` on the fixture (part frame -> cell); nullopt for an unknown part.
  [[nodiscard]] std::optional<parts::Similarity> assembled_pose(const std::string& name) const;
  // The pose in which a part lies at CP2 upright (assembly orientation, footprint centred on the
  // configured place point, resting on the table) - the default when the display gives none.
  [[nodiscard]] std::optional<parts::Similarity> cp2_default_pose(const std::string& name) const;
  // Footprint centre of a part lying at `pose` (for hand targets and corrections).
  [[nodiscard]] Eigen::Vector3d centre_of(const PartState& part) const;

 private:
  PartState* get(const std::string& name);
  parts::Similarity fixture_pose(const PartState& p) const;
  void lay_out_bin();  // caller holds the mutex or is the constructor

  struct Slot {
    Eigen::Matrix3d rotation;  // the stable side and yaw the part lies in, in the bin
    double radius;             // its footprint's radius, m
  };
  std::vector<Slot> slots_;    // per part
  void emit(const std::string& kind, const PartState& p, const std::string& detail) const;

  WorldConfig config_;
  parts::PartSet set_;
  std::vector<parts::Similarity> assembled_;  // per part, manifest pose on the fixture
  std::vector<PartState> parts_;
  EventSink sink_;
  mutable std::mutex mutex_;
};

// The footprint-centre pose that rests `mesh` on z = surface_z with rotation `rotation`.
parts::Similarity resting_pose(const parts::TriangleMesh& mesh, const Eigen::Matrix3d& rotation,
                               const Eigen::Vector2d& xy, double surface_z);

}  // namespace hybridcell::world
