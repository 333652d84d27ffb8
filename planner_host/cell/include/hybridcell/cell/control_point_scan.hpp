// One scan of a control point as the cell uses it: the frames of all its depth sensors merged in
// the cell frame, and the segmentation settings for that view. Shared by planner_host's scan
// worker (parts_station.cpp) and the tests that feed the watches rendered scenes.
#pragma once

#include <string>
#include <vector>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/parts/identify.hpp"
#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/scan_io.hpp"
#include "hybridcell/parts/segmentation.hpp"

namespace hybridcell::cell {

struct MergedScan {
  parts::Points points;                               // cell frame, m
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();   // mean of the sensors' viewpoints
  std::string error;                                  // non-empty: unusable, names why
  [[nodiscard]] bool ok() const { return error.empty(); }
};

// frames: one scan answer (frames x sensors, in any order). The first frame from each viewpoint
// (VIEWPOINT within 1 mm) is kept: the others repeat the same instant's scene. An answer that
// does not hold exactly `sensors` viewpoints is an error (a sensor missing, or a stranger's).
// Cost: O(points) copies.
[[nodiscard]] MergedScan merge_sensor_frames(const std::vector<parts::ScanFile>& frames, std::size_t sensors);

// Points this far beyond the control point's region are still its scene: the bin's parts may lie
// past the nominal region (sim_world widens the layout when they do not fit), and a big part
// placed at the intake overhangs it (part_radius_m: the awaited part's model radius; 0.05 m
// beyond what it needs, at least 0.05 m).
[[nodiscard]] Eigen::Vector3d roi_margin(const ControlPointConfig& cp, double part_radius_m = 0.0);

// segmentation_for_range() at the farthest sensor's range to the anchor, cropped to the region
// plus roi_margin(), the cell's cluster floor (200 points: noise fragments differ from scan
// to scan, parts give > 500) and clusters up to 0.9 m across.
[[nodiscard]] parts::SegmentationConfig control_point_segmentation(const ControlPointConfig& cp,
                                                                   double part_radius_m = 0.0);

// The control points' part models: identify_part's default density (6 000 samples, docs/parts.md)
// and at most 3.5 mm apart on the big parts (FRONT SHROUD SAFETY 0.59 m^2 -> 48 000 samples),
// whose own sampling would otherwise read as misfit. Errors as build_models.
[[nodiscard]] parts::ModelBuild cell_models(const parts::PartSet& set);
// CP2's pose check: at most 4.5 mm apart (SHELL 24 000 samples), not 3.5 mm: with COVER at
// 14 000 samples its estimate of a correct placement flipped upside down in 1 of 8 scans.
[[nodiscard]] parts::ModelBuild cell_pose_models(const parts::PartSet& set);

// Identification at the control points: the library's defaults with the silhouette check on
// (0.8), because the bin holds small parts beside big ones whose surfaces contain their shapes.
[[nodiscard]] parts::IdentifyConfig cell_identify_config();
// CP2's pose check (one candidate, the awaited part): the library's defaults. The silhouette is
// no help there and the oblique intake view costs the right part coverage (MAIN FAN: 0.82).
[[nodiscard]] parts::IdentifyConfig cell_pose_config();

}  // namespace hybridcell::cell
