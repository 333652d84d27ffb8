// scan_node: one control point's depth-sensor PC on the perception network (issue 25,
// docs/distributed.md). Answers the host's scan requests on rt/hybridcell/<cp>/scan_request with
// the control point's frames on rt/hybridcell/<cp>/depth_scans (scan_topic.hpp: one PointCloud2
// per frame and sensor, with the sensor's origin), taking the frames from the scan channel of a
// depth source (sim_world's, or any server of docs/operation.md "Scan channel").
//
//   scan_node --control-point CP --scan-server HOST:PORT [--domain N] [--timeout-ms T]
//             [--exit-with-parent]
//
// A request the source cannot serve is answered with the reason (count 0), so the host does not
// wait out its timeout. SIGINT/SIGTERM end it with a summary line; --exit-with-parent (tests): it
// also ends when the process that started it is gone. Exit 2 on bad options or DDS set-up.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hybridcell/dds/scan_topic.hpp"
#include "hybridcell/protocol/clock.hpp"
#include "scan_client.hpp"

namespace {

using namespace hybridcell;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "scan_node: %s\n", what.c_str());
  std::exit(2);
}

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

long integer(const std::string& option, const std::string& v, long lo, long hi) {
  char* end = nullptr;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || x < lo || x > hi)
    fail(option + " wants an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
         "], got \"" + v + "\"");
  return x;
}

struct Options {
  std::string cp, server_host;
  unsigned server_port = 0;
  std::uint32_t domain = 0;
  int timeout_ms = 5000;
  pid_t parent = 0;
};

Options parse(int argc, char** argv) {
  Options o;
  std::string server;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--exit-with-parent") {
      o.parent = getppid();
      continue;
    }
    if (i + 1 >= argc) fail("option " + a + " needs a value (or is unknown)");
    const std::string v = argv[++i];
    if (a == "--control-point")
      o.cp = v;
    else if (a == "--scan-server")
      server = v;
    else if (a == "--domain")
      o.domain = static_cast<std::uint32_t>(integer(a, v, 0, 230));
    else if (a == "--timeout-ms")
      o.timeout_ms = static_cast<int>(integer(a, v, 1, 600000));
    else
      fail("unknown option " + a);
  }
  if (!dds::valid_control_point_name(o.cp))
    fail("--control-point wants a name of 1..32 of a-z, 0-9, _ (cp1), got \"" + o.cp + "\"");
  const auto colon = server.rfind(':');
  if (colon == std::string::npos) fail("--scan-server HOST:PORT is required");
  o.server_host = server.substr(0, colon);
  o.server_port =
      static_cast<unsigned>(integer("--scan-server port", server.substr(colon + 1), 1, 65535));
  return o;
}

// Serves one request: the source's frames, one sample each, or one sample with the reason.
void serve(const Options& o, const dds::ScanRequestSample& rq, dds_entity_t writer,
           const std::string& temp_dir, std::uint64_t* answered, std::uint64_t* errors) {
  dds::DepthScanStorage storage{};
  dds::DepthScanSample sample{};
  std::string error;
  cell::ScanResult r;
  if (rq.frames < 1 || rq.frames > dds::kMaxScanFrames) {
    error = "asked for " + std::to_string(rq.frames) + " frames (1.." +
            std::to_string(dds::kMaxScanFrames) + ")";
  } else {
    r = cell::request_scan(o.server_host, o.server_port, o.cp, rq.frames, o.timeout_ms, temp_dir);
    if (!r.ok())
      error = r.error.empty() ? "the source sent no frames" : r.error;
    else if (r.frames.size() > dds::kMaxScanAnswer)
      error = std::to_string(r.frames.size()) + " clouds, more than one answer may have";
  }
  if (!error.empty()) {
    dds::error_sample(rq.seq, error.c_str(), &storage, &sample);
    (void)dds_write(writer, &sample);
    ++*errors;
    std::printf("scan_node: request=%u error=\"%s\"\n", rq.seq, error.c_str());
    std::fflush(stdout);
    return;
  }
  const std::uint64_t stamp = protocol::monotonic_us();
  std::vector<float> xyz;
  const auto count = static_cast<std::uint16_t>(r.frames.size());
  for (std::uint16_t i = 0; i < count; ++i) {
    const parts::ScanFile& f = r.frames[i];
    const std::size_t n = std::min<std::size_t>(f.points.size(), dds::kMaxScanPoints);
    xyz.resize(3 * n);
    for (std::size_t k = 0; k < n; ++k) {
      for (int c = 0; c < 3; ++c) xyz[3 * k + c] = static_cast<float>(f.points[k][c]);
    }
    // The scan channel's clouds are in the cell frame (as planner_host merges them).
    dds::to_sample(xyz.data(), static_cast<std::uint32_t>(n), f.sensor_origin, stamp, rq.seq, i,
                   count, "cell", &storage, &sample);
    if (dds_write(writer, &sample) < 0) ++*errors;
  }
  ++*answered;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  char temp_template[] = "/tmp/hc_scan_node.XXXXXX";
  const char* temp_dir = mkdtemp(temp_template);
  if (temp_dir == nullptr) fail("cannot make a temporary folder in /tmp");
  std::uint64_t answered = 0, errors = 0;
  try {
    const dds::Participant participant(o.domain);
    const dds_entity_t p = participant.handle();
    const dds_entity_t requests =
        dds::create_scan_reader(p, dds::create_scan_request_topic(p, o.cp));
    const dds_entity_t writer = dds::create_scan_writer(p, dds::create_depth_scan_topic(p, o.cp));
    const dds_entity_t waitset = dds::check(dds_create_waitset(p), "dds_create_waitset");
    dds::check(dds_waitset_attach(waitset,
                                  dds::check(dds_create_readcondition(requests, DDS_ANY_STATE),
                                             "dds_create_readcondition"),
                                  0),
               "dds_waitset_attach");
    std::printf("scan_node: control_point=%s topic=%s domain=%u source=%s:%u\n", o.cp.c_str(),
                dds::depth_scan_topic_name(o.cp).c_str(), o.domain, o.server_host.c_str(),
                o.server_port);
    std::fflush(stdout);
    while (g_stop == 0 && (o.parent == 0 || getppid() == o.parent)) {
      (void)dds_waitset_wait(waitset, nullptr, 0, DDS_MSECS(200));
      void* samples[4] = {};
      dds_sample_info_t infos[4];
      const dds_return_t n = dds_take(requests, samples, infos, 4, 4);
      for (dds_return_t k = 0; k < n; ++k) {
        if (!infos[k].valid_data) continue;
        serve(o, *static_cast<const dds::ScanRequestSample*>(samples[k]), writer, temp_dir,
              &answered, &errors);
      }
      if (n > 0) (void)dds_return_loan(requests, samples, n);
    }
  } catch (const dds::DdsError& e) {
    fail(e.what());
  }
  (void)rmdir(temp_dir);
  std::printf("scan_node: control_point=%s answered=%llu errors=%llu\n", o.cp.c_str(),
              static_cast<unsigned long long>(answered), static_cast<unsigned long long>(errors));
  return 0;
}
