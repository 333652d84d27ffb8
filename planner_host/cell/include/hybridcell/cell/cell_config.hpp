// The cell's configuration file (config/cell/*.json, format "hybridcell-cell/1"): the assembly
// manifest, the robot and where it stands, the table, the fixture, the two control points with
// their depth sensors, the endpoints of the other processes and the flow's timings.
// Frame: the cell frame, metres, z up, floor z = 0. Relative paths are relative to the file.
// Unknown keys are ignored (other processes read the same file for their own keys).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace hybridcell::cell {

// Thrown by load_cell_config; what() reads "<file>: <key.path>: <problem>".
class CellConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Endpoint {
  std::string host;
  std::uint16_t port = 0;
  [[nodiscard]] std::string str() const { return host + ":" + std::to_string(port); }
};

struct DepthSensorConfig {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d look_at_m = Eigen::Vector3d::Zero();
  // "scan_server": frames from the scan channel (sim_world, or a recorder serving the same
  // protocol); "openni2": a live device through hw_adapters' DepthCamera (device URI in `device`).
  std::string source = "scan_server";
  std::string device;
};

// How a control point turns scans into decisions (optional object "decision" of a control point;
// docs/operation.md "Control points"). A scan counts only when it is clean: no tracked human
// within human_clearance_m of the region before and after it and, at cp1, no cluster the
// reference does not explain. A decision needs agree_scans consecutive clean scans that agree.
struct ControlPointDecisionConfig {
  int agree_scans = 2;                  // 1..5
  double human_clearance_m = 0.3;       // tracked sphere centres to the region box, m
  // cp1 (bin): scans are compared point by point: a point is explained by another scan that has
  // a point within point_match_m; a cluster is still there (or explained) when at least
  // cover_fraction of its points are.
  double point_match_m = 0.01;
  double cover_fraction = 0.5;
  // cp2 (intake): accepted when the rotation error (modulo the part's symmetry) is within
  // orientation_tolerance_deg and the symmetry centre is within position_tolerance_m of the
  // intake pose both toward the robot and sideways (the height follows from the part resting on
  // the table); a "move" is asked for only along a direction beyond the tolerance, so never by
  // less than it. Two scans agree when their centres lie within agree_position_m (horizontal)
  // and their orientations within agree_orientation_deg; position_tolerance_m >= agree_position_m.
  double position_tolerance_m = 0.02;
  double orientation_tolerance_deg = 10;
  double agree_position_m = 0.01;
  double agree_orientation_deg = 10;
};

struct ControlPointConfig {
  std::string name;  // "cp1" or "cp2"
  std::string role;  // "bin" or "robot_intake"
  Eigen::Vector3d region_min_m = Eigen::Vector3d::Zero(), region_max_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d anchor_m = Eigen::Vector3d::Zero();  // cp1: bin_top_m; cp2: place_m (table top)
  // "sensor" (one object) or "sensors" (an array of 1..4). A scan of the control point is one
  // frame of each sensor, points in the cell frame, merged (parts_station.cpp).
  std::vector<DepthSensorConfig> sensors;
  ControlPointDecisionConfig decision;
};

struct CellTimings {
  double scan_period_s = 1.0;          // control point scans while a part is awaited there
  int scan_frames = 1;                 // frames per scan request (1..20)
  double human_step_confirm_s = 0.0;   // > 0: a human's own step counts as done after this long
                                       // without a tap on the display (the simulated worker);
                                       // 0: only the display's confirmation (real cell)
  double robot_plan_period_s = 0.05;   // RobotPlan to safety_mcu while a plan runs (>= 5 Hz)
  // The controller's speed ramp (its path-speed factor from 0 to 1 when released, back to 0
  // on a stop 2): the host follows the robot's progress with it between status messages.
  double controller_ramp_s = 0.25;
  double spheres_period_s = 1.0 / 30;  // HumanSpheres at least this often
};

// The physical "Done" button (docs/operation.md, "Confirming a step"): a discrete input of a
// Modbus TCP I/O module that planner_host polls; a rising edge confirms the current human step.
struct ConfirmButtonSettings {
  bool enabled = false;         // the "confirm_button" object is present
  Endpoint modbus;              // the I/O module, "HOST:PORT" (Modbus TCP, usually port 502)
  int unit_id = 1;              // 1..247
  int discrete_input = 0;       // 0-based address of the button's input (function 02)
  double poll_period_s = 0.02;  // 0.005..0.1
};

struct CellConfig {
  std::string file;  // as given to the loader
  std::string name;
  std::string manifest_path;  // absolute or relative to the working directory after loading
  std::string robot_file;
  Eigen::Vector3d robot_base_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d robot_base_rpy_deg = Eigen::Vector3d::Zero();
  std::vector<double> home_q_rad;
  Eigen::Vector3d table_center_m = Eigen::Vector3d::Zero(), table_size_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d fixture_m = Eigen::Vector3d::Zero();
  double fixture_yaw_deg = 0;
  ControlPointConfig cp1, cp2;
  std::string skeleton_sensors_path, tracking_path;  // tracking's calibration and config files
  struct {
    Endpoint safety_mcu, host_bind, motion, scan, skeleton_listen, display_bind;
    std::string key_file;
  } endpoints;
  std::string robot_kind = "kuka_sim";  // "kuka_sim" or "kuka_krc4" (informational + checks)
  // robot.declare_payload "on": every RobotPlan declares the held part to safety_mcu (a sphere
  // about the tool point holding all of it, while it is held). "off" (default): no payload is
  // declared; the simulated cell's worker stands where only the bare gripper clears (issue 21
  // reworks that), so the shipped cells keep it off.
  bool declare_payload = false;
  // robot.avoid_people "on" (default): the robot driver starts a stretch of a transfer (to the
  // pick, then to the place) only while the tracked people, predicted ahead, are clear of it
  // (planner_host/motion person_clearance.hpp), waiting at most a limit; "off": it starts at
  // once and leaves every person to safety_mcu's slowing and stops.
  bool avoid_people = true;
  CellTimings timings;
  ConfirmButtonSettings confirm_button;  // optional
};

// Reads and checks the file. Throws CellConfigError naming the file and the key path for a
// missing file, bad JSON, a missing key, a wrong type, a non-finite or out-of-range value
// (region min > max, a port outside 1..65535, a control point outside the table for cp2, ...).
[[nodiscard]] CellConfig load_cell_config(const std::string& path);
// The same checks on JSON text; `origin` names the source in messages and is the base of relative
// paths (its directory).
[[nodiscard]] CellConfig parse_cell_config(const std::string& text, const std::string& origin);

// "host:port" -> Endpoint; false on a malformed string or a port outside 1..65535.
[[nodiscard]] bool parse_endpoint(const std::string& s, Endpoint* out);

}  // namespace hybridcell::cell
