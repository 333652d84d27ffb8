#include "hybridcell/hw/skeleton_recording.hpp"

#include <nlohmann/json.hpp>

#include "hybridcell/hw/skeleton_json.hpp"

namespace hybridcell::hw {

using nlohmann::json;

bool SkeletonRecorder::open(const std::string& path, std::string* error) {
  out_.open(path, std::ios::out | std::ios::trunc);
  if (!out_) {
    *error = "cannot create recording " + path;
    return false;
  }
  out_ << json{{"format", kRecordingFormat}, {"version", kRecordingVersion}}.dump() << '\n';
  return static_cast<bool>(out_);
}

bool SkeletonRecorder::write(std::uint64_t arrival_us, const SkeletonFrame& frame) {
  // The frame text is embedded verbatim so recordings and the live stream share one decoder.
  out_ << "{\"arrival_us\":" << arrival_us << ",\"frame\":" << encode_frame_json(frame) << "}\n";
  return static_cast<bool>(out_);
}

bool SkeletonReplayer::open(const std::string& path, std::string* error) {
  path_ = path;
  line_ = 0;
  in_.open(path);
  if (!in_) {
    *error = "cannot open recording " + path;
    return false;
  }
  std::string header;
  if (!std::getline(in_, header)) {
    *error = path + ": empty file, expected a recording header";
    return false;
  }
  line_ = 1;
  const json h = json::parse(header, nullptr, false);
  // Type-checked before the comparison: json::value() throws on a "format" that is no string
  // (fuzz/regressions/skeleton_recording/format_not_a_string).
  const auto format = h.find("format");  // end() for anything but an object
  if (!h.is_object() || format == h.end() || !format->is_string() ||
      format->get<std::string>() != kRecordingFormat) {
    *error = path + ":1: not a " + std::string(kRecordingFormat) + " file";
    return false;
  }
  if (!h.contains("version") || !h["version"].is_number_integer() ||
      h["version"].get<int>() != kRecordingVersion) {
    *error = path + ":1: unsupported recording version";
    return false;
  }
  return true;
}

ReplayStatus SkeletonReplayer::next(std::uint64_t* arrival_us, SkeletonFrame* frame) {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    if (line.empty()) continue;
    const std::string where = path_ + ":" + std::to_string(line_) + ": ";
    const json j = json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      last_error_ = where + "not a JSON object";
      return ReplayStatus::kBadLine;
    }
    const auto a = j.find("arrival_us");
    const auto f = j.find("frame");
    if (a == j.end() || !a->is_number_unsigned() || f == j.end()) {
      last_error_ = where + "needs \"arrival_us\" (unsigned) and \"frame\"";
      return ReplayStatus::kBadLine;
    }
    std::string error;
    if (!decode_frame_json(f->dump(), frame, &error)) {
      last_error_ = where + error;
      return ReplayStatus::kBadLine;
    }
    *arrival_us = a->get<std::uint64_t>();
    return ReplayStatus::kOk;
  }
  return ReplayStatus::kEnd;
}

}  // namespace hybridcell::hw
