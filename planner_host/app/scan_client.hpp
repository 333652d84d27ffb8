// Client of the scan channel (docs/operation.md, "Scan channel"): TCP, one request per line,
//   SCAN <cp1|cp2> <frames>\n  ->  OK <n>\n then n x (PCD <bytes>\n + the binary PCD)  |  ERR <reason>\n
// n = frames x the control point's sensors, frame-major.
// Each PCD is parsed by planner_host/parts (PCL io) with its VIEWPOINT as the sensor origin.
// Blocking with a timeout per request; one connection per request (the server may restart).
// Bad answers (no OK, a size over kMaxPcdBytes, short data, a PCD PCL cannot read) are errors
// with the reason, never a crash.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "hybridcell/parts/scan_io.hpp"

namespace hybridcell::cell {

inline constexpr std::size_t kMaxPcdBytes = 64u << 20;
// Frames in one answer: up to 20 per request, one per sensor of the control point (at most 4).
inline constexpr std::size_t kMaxFramesPerAnswer = 80;

struct ScanResult {
  std::vector<parts::ScanFile> frames;
  std::string error;  // names the control point, the server and the problem
  [[nodiscard]] bool ok() const { return error.empty() && !frames.empty(); }
};

[[nodiscard]] ScanResult request_scan(const std::string& host, unsigned port, const std::string& cp, int frames,
                                      int timeout_ms, const std::string& temp_dir);

}  // namespace hybridcell::cell
