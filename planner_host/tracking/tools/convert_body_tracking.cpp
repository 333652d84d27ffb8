// convert_body_tracking: a Kinect v2 or Azure Kinect body-tracking JSON export (formats in
// tracking/body_tracking_import.hpp and docs/tracking.md) into a hybridcell skeleton recording
// that track_humans --replay and calibrate_sensors read; or, with --to-azure-kinect, one sensor
// of a recording back into an Azure Kinect export (how data/tracking's test file was made).
//
//   convert_body_tracking --format azure-kinect|kinect-v2 --in FILE --sensor ID --out REC
//                         [--clock-offset-us N] [--latency-ms 60]
//   convert_body_tracking --to-azure-kinect --in REC --sensor ID --out FILE
//
// Arrival times in the recording are capture + latency (the export has none). Exit codes: 0 done,
// 2 bad options or input (a message naming file, frame, body and field; nothing is written).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "hybridcell/hw/skeleton_recording.hpp"
#include "hybridcell/tracking/body_tracking_import.hpp"

namespace {

using namespace hybridcell;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "convert_body_tracking: %s\n", what.c_str());
  std::exit(2);
}

long long integer(const std::string& v, const std::string& option, long long lo, long long hi) {
  char* end = nullptr;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || n < lo || n > hi)
    fail(option + " needs an integer " + std::to_string(lo) + ".." + std::to_string(hi));
  return n;
}

int export_azure(const std::string& in, std::uint16_t sensor, const std::string& out) {
  hw::SkeletonReplayer replay;
  std::string error;
  if (!replay.open(in, &error)) fail(error);
  std::vector<hw::SkeletonFrame> frames;
  std::uint64_t arrival = 0;
  hw::SkeletonFrame f;
  for (hw::ReplayStatus s = replay.next(&arrival, &f); s != hw::ReplayStatus::kEnd;
       s = replay.next(&arrival, &f)) {
    if (s == hw::ReplayStatus::kBadLine) fail(replay.last_error());
    if (f.sensor_id == sensor) frames.push_back(f);
  }
  if (frames.empty()) fail(in + " has no frames of sensor " + std::to_string(sensor));
  std::ofstream(out) << tracking::to_azure_kinect_json(frames);
  std::printf("convert_body_tracking: wrote %zu frames of sensor %u to %s\n", frames.size(), sensor,
              out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string format, in, out;
  bool to_azure = false;
  long long sensor = -1, offset_us = 0, latency_ms = 60;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(a + " needs a value");
      return argv[++i];
    };
    if (a == "--format")
      format = value();
    else if (a == "--in")
      in = value();
    else if (a == "--out")
      out = value();
    else if (a == "--to-azure-kinect")
      to_azure = true;
    else if (a == "--sensor")
      sensor = integer(value(), a, 0, 65535);
    else if (a == "--clock-offset-us")
      offset_us = integer(value(), a, -(1LL << 62), 1LL << 62);
    else if (a == "--latency-ms")
      latency_ms = integer(value(), a, 0, 1000);
    else
      fail("unknown option " + a);
  }
  if (in.empty() || out.empty() || sensor < 0)
    fail("--in FILE, --sensor ID and --out FILE are required");
  if (to_azure) return export_azure(in, static_cast<std::uint16_t>(sensor), out);
  tracking::ImportConfig config;
  if (format == "azure-kinect")
    config.format = tracking::BodyFormat::kAzureKinect;
  else if (format == "kinect-v2")
    config.format = tracking::BodyFormat::kKinectV2;
  else
    fail("--format must be azure-kinect or kinect-v2");
  config.sensor_id = static_cast<std::uint16_t>(sensor);
  config.clock_offset_us = offset_us;
  std::vector<hw::SkeletonFrame> frames;
  try {
    frames = tracking::load_body_tracking(in, config);
  } catch (const tracking::ImportError& e) {
    fail(std::string(e.what()) + "; nothing written");
  }
  hw::SkeletonRecorder rec;
  std::string error;
  if (!rec.open(out, &error)) fail(error);
  for (const hw::SkeletonFrame& f : frames) {
    if (!rec.write(f.capture_time_us + static_cast<std::uint64_t>(latency_ms) * 1000, f))
      fail("cannot write " + out);
  }
  rec.close();
  std::printf("convert_body_tracking: %zu frames of sensor %lld from %s to %s\n", frames.size(),
              sensor, in.c_str(), out.c_str());
  return 0;
}
