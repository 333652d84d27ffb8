// libFuzzer target: a skeleton recording (track_humans --replay, docs/tracking.md "Recording
// format") read back through SkeletonReplayer. A recording is a file a user hands the tool, cut
// short by a crash or edited. Contract: open() refuses with an error naming the file, or every
// next() is a frame that passes check_frame, a skipped line with its reason, or the end; the
// replay ends within one call per line of the file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hybridcell/hw/skeleton_recording.hpp"
#include "input_file.hpp"

using namespace hybridcell::hw;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = hc_fuzz::write_input("humans.rec", data, size);
  std::size_t lines = 1;
  for (std::size_t i = 0; i < size; ++i) lines += data[i] == '\n' ? 1 : 0;
  SkeletonReplayer replay;
  std::string error;
  if (!replay.open(path, &error)) {
    if (error.find(path) == std::string::npos) __builtin_trap();
    return 0;
  }
  for (std::size_t call = 0;; ++call) {
    if (call > lines) __builtin_trap();  // more results than lines: the reader is not advancing
    std::uint64_t arrival_us = 0;
    SkeletonFrame frame;
    const ReplayStatus s = replay.next(&arrival_us, &frame);
    if (s == ReplayStatus::kEnd) break;
    if (s == ReplayStatus::kBadLine) {
      if (replay.last_error().empty()) __builtin_trap();
      continue;
    }
    if (check_frame(frame) != FrameCheck::kOk) __builtin_trap();
  }
  return 0;
}
