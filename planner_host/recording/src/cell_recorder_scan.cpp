// CellRecorder::scan: a control point's cloud as foxglove.PointCloud (x, y, z float32, packed
// little-endian; JSON carries the bytes as base64, as Foxglove's JSON schemas do).
#include <cstring>
#include <nlohmann/json.hpp>

#include "hybridcell/recording/cell_recorder.hpp"
#include "schemas.hpp"

namespace hybridcell::recording {
namespace {

std::string base64(const std::vector<unsigned char>& in) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t n = (static_cast<std::uint32_t>(in[i]) << 16) |
                            (i + 1 < in.size() ? static_cast<std::uint32_t>(in[i + 1]) << 8 : 0U) |
                            (i + 2 < in.size() ? static_cast<std::uint32_t>(in[i + 2]) : 0U);
    out += kAlphabet[(n >> 18) & 63U];
    out += kAlphabet[(n >> 12) & 63U];
    out += i + 1 < in.size() ? kAlphabet[(n >> 6) & 63U] : '=';
    out += i + 2 < in.size() ? kAlphabet[n & 63U] : '=';
  }
  return out;
}

}  // namespace

void CellRecorder::scan(const std::string& cp, const std::vector<float>& xyz_m,
                        std::size_t clusters, std::uint64_t now_us) {
  using nlohmann::json;
  const std::size_t points = xyz_m.size() / 3;
  const std::size_t stride = points > config_.max_scan_points && config_.max_scan_points > 0
                                 ? (points + config_.max_scan_points - 1) / config_.max_scan_points
                                 : 1;
  std::vector<unsigned char> bytes;
  bytes.reserve(points / stride * 12 + 12);
  for (std::size_t p = 0; p < points; p += stride) {
    const std::size_t at = bytes.size();
    bytes.resize(at + 12);
    std::memcpy(bytes.data() + at, &xyz_m[3 * p], 12);  // x86-64 and aarch64: little-endian already
  }
  const std::uint64_t ns = unix_ns(now_us);
  const json fields = json::array({{{"name", "x"}, {"offset", 0}, {"type", 7}},
                                   {{"name", "y"}, {"offset", 4}, {"type", 7}},
                                   {{"name", "z"}, {"offset", 8}, {"type", 7}}});
  const std::string text =
      json({{"timestamp", {{"sec", ns / 1'000'000'000U}, {"nsec", ns % 1'000'000'000U}}},
            {"frame_id", "cell"},
            {"pose",
             {{"position", {{"x", 0}, {"y", 0}, {"z", 0}}},
              {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}},
            {"point_stride", 12},
            {"fields", fields},
            {"data", base64(bytes)},
            {"clusters", clusters},
            {"points_in_scan", points}})
          .dump();
  std::lock_guard<std::mutex> lock(mutex_);
  const std::uint16_t channel =
      lazy_channel("/control_points/" + cp + "/scan", "foxglove.PointCloud", schemas::kPointCloud);
  if (channel != 0) put(channel, now_us, now_us, text);
}

}  // namespace hybridcell::recording
