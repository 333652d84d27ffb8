// The JSON Schemas (draft 2020-12 subset Foxglove reads) of the recording's channels. Names with
// the "foxglove." prefix follow Foxglove's published message schemas, so its panels (3D, Log)
// render them; "hybridcell." ones are the project's own (Raw Messages, Plot, State Transitions).
#pragma once

#include <string_view>

namespace hybridcell::recording::schemas {

// kLog foxglove.Log; kSceneUpdate foxglove.SceneUpdate (spheres only used); kPointCloud
// foxglove.PointCloud; kCellLogRecord one event-log line; kSkeletonFrame, kHumanSpheres,
// kJointState (sensor_msgs/JointState's fields), kSafetyStatus the project's messages.
// Shared fragments are spelt out in each schema: a schema record must stand alone.
inline constexpr std::string_view kLog = R"J({"title":"foxglove.Log","type":"object","properties":{
"timestamp":{"type":"object","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}},
"level":{"type":"integer","description":"0 unknown, 1 debug, 2 info, 3 warning, 4 error, 5 fatal"},
"message":{"type":"string"},"name":{"type":"string"},"file":{"type":"string"},"line":{"type":"integer","minimum":0}}})J";

inline constexpr std::string_view kSceneUpdate =
    R"J({"title":"foxglove.SceneUpdate","type":"object","properties":{
"deletions":{"type":"array","items":{"type":"object","properties":{"timestamp":{"type":"object"},"type":{"type":"integer"},"id":{"type":"string"}}}},
"entities":{"type":"array","items":{"type":"object","properties":{
 "timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},
 "frame_id":{"type":"string"},"id":{"type":"string"},
 "lifetime":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},
 "frame_locked":{"type":"boolean"},
 "metadata":{"type":"array","items":{"type":"object","properties":{"key":{"type":"string"},"value":{"type":"string"}}}},
 "spheres":{"type":"array","items":{"type":"object","properties":{
  "pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},
   "orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}},
  "size":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},
  "color":{"type":"object","properties":{"r":{"type":"number"},"g":{"type":"number"},"b":{"type":"number"},"a":{"type":"number"}}}}}},
 "arrows":{"type":"array"},"cubes":{"type":"array"},"cylinders":{"type":"array"},"lines":{"type":"array"},
 "triangles":{"type":"array"},"texts":{"type":"array"},"models":{"type":"array"}}}}}})J";

inline constexpr std::string_view kCellLogRecord =
    R"J({"title":"hybridcell.CellLogRecord","type":"object",
"description":"One line of the cell's event log (docs/recording.md): the header, an input CellFlow received or a decision it made; byte for byte the JSONL line",
"properties":{"type":{"type":"string","enum":["header","input","decision"]},"t":{"type":"number","description":"CLOCK_MONOTONIC s"}},"required":["type"]})J";

inline constexpr std::string_view kSkeletonFrame =
    R"J({"title":"hybridcell.SkeletonFrame","type":"object",
"description":"One Kinect v1 skeleton frame as the host received it, in the sensor's frame (m)",
"properties":{"sensor_id":{"type":"integer"},"frame_seq":{"type":"integer"},"capture_time_us":{"type":"integer"},
"status":{"type":"string","description":"the tracker's verdict: ok, unknown_sensor, too_old, ..."},
"bodies":{"type":"array","items":{"type":"object","properties":{"body_id":{"type":"integer"},
 "joints":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},
  "state":{"type":"string","enum":["not_tracked","inferred","tracked"]}}}}}}}}})J";

inline constexpr std::string_view kHumanSpheres =
    R"J({"title":"hybridcell.HumanSpheres","type":"object",
"description":"The fused spheres the host sends safety_mcu (cell frame, m)",
"properties":{"capture_time_us":{"type":"integer"},"tracking_uncertainty_mm":{"type":"integer"},"humans":{"type":"array","items":{"type":"object","properties":{
 "id":{"type":"integer"},"state":{"type":"string","enum":["tracked","occluded","lost","implausible"]},
 "spheres":{"type":"array","items":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"radius":{"type":"number"},"quality":{"type":"number"}}}}}}}}})J";

inline constexpr std::string_view kJointState =
    R"J({"title":"hybridcell.JointState","type":"object",
"description":"The posture the host believes the robot has; the fields of sensor_msgs/JointState (rad)",
"properties":{"header":{"type":"object","properties":{"stamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"}}},
"name":{"type":"array","items":{"type":"string"}},"position":{"type":"array","items":{"type":"number"}},
"velocity":{"type":"array","items":{"type":"number"}},"effort":{"type":"array","items":{"type":"number"}}}})J";

inline constexpr std::string_view kSafetyStatus =
    R"J({"title":"hybridcell.SafetyStatus","type":"object",
"description":"safety_mcu's status as the host received it over the black channel",
"properties":{"mode":{"type":"string","enum":["RUN","SLOW","STOP","FAULT"]},"reason":{"type":"string"},"reasons":{"type":"integer"},
"min_separation_m":{"type":"number"},"required_separation_m":{"type":"number"},"speed_override_pct":{"type":"integer"},
"cycle_count":{"type":"integer"},"overrun_count":{"type":"integer"},"rejected_count":{"type":"integer"},"received_us":{"type":"integer"}}})J";

inline constexpr std::string_view kPointCloud =
    R"J({"title":"foxglove.PointCloud","type":"object","properties":{
"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"frame_id":{"type":"string"},
"pose":{"type":"object","properties":{"position":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},
 "orientation":{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}},
"point_stride":{"type":"integer","minimum":0},
"fields":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"offset":{"type":"integer"},
 "type":{"type":"integer","description":"7 = FLOAT32"}}}},
"data":{"type":"string","contentEncoding":"base64"}}})J";

}  // namespace hybridcell::recording::schemas
