// What the control-point depth sensors see: the robot's table, the bin table, some clutter, every
// part where it lies (a part in the hand is carried at the right hand), and the worker's body as
// capsules, rendered by sim/scanner's VirtualKinect from the sensor pose in the cell config.
// render() allocates; cost ~ one z-buffer pass over every triangle per frame (tens of ms).
// Thread-safe: const after construction.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hybridcell/humans/retarget.hpp"
#include "hybridcell/scanner/virtual_kinect.hpp"
#include "hybridcell/world/parts_world.hpp"

namespace hybridcell::world {

struct ScanFrame {
  std::string pcd;  // binary PCD (sim/scanner's pcd_bytes), VIEWPOINT = sensor origin
  std::size_t points = 0;
};

class ScanScene {
 public:
  ScanScene(const WorldConfig& config, std::uint64_t seed);

  // Renders `frames` noisy frames of control point `cp` ("cp1" or "cp2") with the parts in
  // `parts` and the worker in `worker` (nullptr: nobody in the cell): frames x sensors PCDs,
  // frame-major, each with its sensor's VIEWPOINT. Empty on an unknown cp.
  [[nodiscard]] std::vector<ScanFrame> render(const std::string& cp, int frames, const std::vector<PartState>& parts,
                                              const humans::Pose* worker, std::uint64_t seed) const;
  // The point cloud of one ideal frame (no sensor noise) of every sensor, merged; depth and
  // labels are the first sensor's. For tests.
  [[nodiscard]] scanner::Scan render_ideal(const std::string& cp, const std::vector<PartState>& parts,
                                           const humans::Pose* worker) const;

 private:
  std::vector<scanner::SceneObject> objects(const std::vector<PartState>& parts, const humans::Pose* worker,
                                            std::vector<parts::TriangleMesh>* scratch) const;
  const ControlPointConfig* cp(const std::string& name) const;

  WorldConfig config_;
  parts::TriangleMesh robot_table_, bin_table_, clutter_;
  std::vector<parts::Similarity> clutter_poses_;
};

}  // namespace hybridcell::world
