// A whole cell session as one MCAP file (docs/recording.md has the channel table and how to open
// it in Foxglove). JSON-encoded messages with JSON Schemas: Foxglove's own schemas where a panel
// draws them (foxglove.SceneUpdate for the spheres, foxglove.Log for the decisions), the
// project's for the rest. Channels:
//   /cell/log                 every event-log line (header, inputs, decisions), byte for byte
//   /cell/decisions           each decision as a log line (foxglove.Log)
//   /sensors/<id>/skeleton    every skeleton frame the tracker received from sensor <id>
//   /tracking/spheres         the fused spheres (foxglove.SceneUpdate, frame "cell")
//   /tracking/humans          the same HumanSpheres as sent to safety_mcu
//   /robot/joint_states       the posture the robot driver believes (rad)
//   /safety/status            safety_mcu's status at each new reading
//   /control_points/<cp>/scan every merged control-point scan (foxglove.PointCloud)
// Times: the callers' CLOCK_MONOTONIC; the file's log and publish times are Unix nanoseconds,
// monotonic + an offset measured once at open() (metadata "hybridcell" has it), so the file's
// times keep the monotonic order. publish_time is the capture time where the data has one.
//
// Thread-safe (one mutex): the tracker's thread records frames and spheres, the main loop the
// rest. A write error stops the recording (ok() false, error() says why); the callers decide
// what the cell does (planner_host stops, as for the event log).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "hybridcell/hw/skeleton.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell/recording/mcap_writer.hpp"

namespace hybridcell::recording {

struct CellRecorderConfig {
  std::string path;
  std::string config_file, scenario;     // written to the "hybridcell" metadata
  std::vector<std::string> joint_names;  // of /robot/joint_states; default a1..a6
  std::size_t max_scan_points = 20000;   // a scan's cloud is thinned to at most this
  McapWriterConfig mcap;
};

struct SafetyRecord {
  protocol::SafetyStatus status;
  std::string mode, reason;  // as the display words them
  std::uint64_t received_us = 0;
};

class CellRecorder {
 public:
  // Creates the file, registers every channel but the per-sensor ones (added at a sensor's first
  // frame); false with *error naming the file and the cause.
  [[nodiscard]] bool open(const CellRecorderConfig& config, std::string* error);
  // One event-log line (EventLog's tee); a decision line is also written to /cell/decisions.
  void log_line(const std::string& line, std::uint64_t now_us);
  void skeleton(const hw::SkeletonFrame& frame, std::string_view status, std::uint64_t now_us);
  void spheres(const protocol::HumanSpheres& spheres, std::uint64_t now_us);
  void joints(const std::vector<double>& q_rad, std::uint64_t now_us);
  void safety(const SafetyRecord& s, std::uint64_t now_us);
  // One control point's merged scan (cell frame, m, x y z per point) on /control_points/<cp>/scan
  // as a foxglove.PointCloud; more than max_scan_points are thinned by a constant stride.
  void scan(const std::string& cp, const std::vector<float>& xyz_m, std::size_t clusters,
            std::uint64_t now_us);
  // Writes the summary and the footer; false with *error when any write failed.
  [[nodiscard]] bool close(std::string* error);

  [[nodiscard]] bool ok() const;
  [[nodiscard]] std::string error() const;

 private:
  void put(std::uint16_t channel, std::uint64_t log_us, std::uint64_t publish_us,
           const std::string& json);
  [[nodiscard]] std::uint16_t lazy_channel(const std::string& topic, std::string_view schema_name,
                                           std::string_view schema);
  [[nodiscard]] std::uint16_t schema_id(std::string_view name, std::string_view text);
  [[nodiscard]] std::uint64_t unix_ns(std::uint64_t monotonic_us) const;
  mutable std::mutex mutex_;
  McapWriter writer_;
  CellRecorderConfig config_;
  std::int64_t offset_ns_ = 0;  // Unix time - CLOCK_MONOTONIC, at open()
  bool failed_ = false;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::uint16_t log_ = 0, decisions_ = 0, scene_ = 0, humans_ = 0, joints_ = 0, safety_ = 0;
  std::map<std::string, std::uint16_t> lazy_channels_;  // per sensor and control point, by topic
};

}  // namespace hybridcell::recording
