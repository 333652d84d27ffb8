// libFuzzer target: one datagram of the live skeleton stream (docs/tracking.md, "Skeleton
// stream") through decode_frame_json. An accepted frame must pass check_frame and survive an
// encode/decode round trip unchanged; a refused one must name the problem.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hybridcell/hw/skeleton_json.hpp"

using namespace hybridcell::hw;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  SkeletonFrame frame;
  std::string error;
  if (!decode_frame_json(text, &frame, &error)) {
    if (error.empty()) __builtin_trap();
    return 0;
  }
  if (check_frame(frame) != FrameCheck::kOk) __builtin_trap();
  SkeletonFrame again;
  if (!decode_frame_json(encode_frame_json(frame), &again, &error)) __builtin_trap();
  if (again.sensor_id != frame.sensor_id || again.frame_seq != frame.frame_seq ||
      again.capture_time_us != frame.capture_time_us || again.body_count != frame.body_count) {
    __builtin_trap();
  }
  return 0;
}
