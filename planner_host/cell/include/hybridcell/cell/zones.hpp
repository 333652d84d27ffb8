// The cell's zones as pure functions of the cell configuration and the tracked spheres: the
// robot's table zone (a person there while the robot has a job gets "step back"), the cell
// outline the display draws, and a person's distance from a control point's region (the scans
// wait until it is clear). Plain geometry in the cell frame, m; no allocation beyond the
// returned polylines; never throws.
#pragma once

#include <Eigen/Core>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/display/display_state.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::cell {

// Margins of the robot's table zone around the assembly table: 0.1 m on the worker's sides,
// 0.3 m towards +x, where the robot reaches in past the table's edge.
inline constexpr double kTableZoneSideM = 0.1;
inline constexpr double kTableZoneRobotSideM = 0.3;
// The drawn cell outline: the bins, the table and the robot base, 0.6 m around.
inline constexpr double kOutlineMarginM = 0.6;

struct Box2 {  // axis-aligned in x and y (z ignored), cell frame, m
  Eigen::Vector3d min_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_m = Eigen::Vector3d::Zero();
};

// The robot's table zone: the assembly table grown by the margins above.
[[nodiscard]] Box2 robot_table_zone(const CellConfig& config);
// The outline of the cell: CP1's region, the table zone and the robot base, grown by
// kOutlineMarginM.
[[nodiscard]] Box2 cell_outline(const CellConfig& config);

// True when any sphere of any tracked person overlaps `zone` in the top view (centre within
// radius of the box).
[[nodiscard]] bool human_in_zone(const protocol::HumanSpheres& hs, const Box2& zone);

// The nearest tracked sphere centre to the control point's region (box), m; 1e9 when nobody is
// tracked. Centres only: the spheres' safety padding (up to 0.5 m for inferred joints) would
// keep a worker waiting a step away "near" for ever.
[[nodiscard]] double nearest_human_m(const protocol::HumanSpheres& hs,
                                     const ControlPointConfig& cp);

// A closed top-view rectangle for the display.
[[nodiscard]] display::Polyline2 rect(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);

}  // namespace hybridcell::cell
