// Control points 1 and 2 for planner_host: a worker thread that scans the control point CellFlow
// is waiting at (CP2 while a placement is awaited, else CP1: also while nothing is awaited, so
// CP1 keeps a reference of the bin before a pick instruction; scan channel, scan_client.hpp),
// every timings.scan_period_s, segments the scene (planner_host/parts, PCL)
// and feeds the clusters to the watches of control_point_watch.hpp, which decide only on
// agreeing clean scans; their decisions become CellFlow inputs:
//   CP1 pick:   exactly one bin cluster gone from the reference (carried from the previous
//               decision or learnt while idle), in agree_scans clean scans
//               -> kCp1Taken with the identified part (or "unknown").
//   CP1 return: the bin as before the wrong pick, in agree_scans clean scans -> kCp1Restored.
//   CP2:        the largest cluster in the intake region, registered against the awaited part,
//               with agreeing poses -> kCp2Placed (sent again only when the answer changes).
// "Clean" includes the tracker's view: the task says whether a human was near each region;
// a scan counts only when the region was clear when it was requested and when it came back.
// Scan errors (server down, bad PCD, no table found) are logged (throttled) and retried next
// period; they never produce an input, so the cell waits instead of guessing.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/cell/cell_flow.hpp"
#include "hybridcell/model/assembly.hpp"
#include "scan_client.hpp"

namespace hybridcell::cell {

struct StationTask {
  Awaiting awaiting = Awaiting::kNothing;
  std::string cp2_part;         // part CP2 should see
  display::Pose cp2_required;   // intake pose of that part
  std::uint64_t generation = 0; // changes whenever CellFlow's wait changes (new reference scan)
  bool cp1_clear = true;        // no tracked human within cp1's decision.human_clearance_m
  bool cp2_clear = true;        // the same for cp2
};

class PartsStation {
 public:
  // Builds the model clouds of every part of the assembly (read only here; need not outlive the
  // station); throws std::runtime_error naming the problem.
  PartsStation(const CellConfig& config, const model::Assembly& assembly,
               const std::string& temp_dir);
  ~PartsStation();
  PartsStation(const PartsStation&) = delete;
  PartsStation& operator=(const PartsStation&) = delete;

  // Starts the scan thread and returns once CP1 has a reference of the bin (nothing is awaited
  // yet, so CP1 is scanned; the region counts as clear until the first set_task) or `stop` is
  // set; logs cp1_reference=ready, and a warning every 10 s while there is none.
  void start(const std::atomic<bool>& stop);
  // Sees every merged scan that segmented (control point name, the cell-frame points, the
  // number of clusters), on the scan thread; for the recording (--mcap). Set before start().
  using ScanObserver = std::function<void(
      const std::string& cp, const std::vector<Eigen::Vector3d>& points, std::size_t clusters)>;
  void set_scan_observer(ScanObserver observer);
  // Where the scans come from: by default the scan channel (scan_client.hpp, endpoints.scan);
  // planner_host --dds-scans sets the control points' depth nodes over DDS. Called on the scan
  // thread, blocks up to timeout_ms, returns errors as values. Set before start().
  using ScanSource = std::function<ScanResult(const std::string& cp, int frames, int timeout_ms)>;
  void set_scan_source(ScanSource source);
  void set_task(const StationTask& task);
  [[nodiscard]] std::vector<CellInput> take_inputs();  // t_s filled when the scan was taken
  [[nodiscard]] std::uint64_t scans() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::cell
