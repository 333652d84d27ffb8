// sensor_node: one skeleton sensor's PC on the perception network (issue 25, docs/distributed.md).
// Takes the UDP/JSON skeleton stream a virtual Kinect sends (sim_kinects --send, sim_world) and
// publishes the frames of its one sensor on rt/hybridcell/kinect<ID>/skeletons (best-effort,
// keep-last, deadline, automatic liveliness: SkeletonQos), stamped in the node's own clock, and
// answers the host's clock requests (rt/hybridcell/clock/request) in that clock on
// rt/hybridcell/kinect<ID>/clock_reply (docs/distributed.md "Clocks").
//
//   sensor_node --sensor ID --listen ADDR:PORT [--domain N] [--offset-ms X] [--drift-ppm Y]
//               [--deadline-ms D] [--lease-ms L] [--exit-with-parent]
//
// The node's clock: own(t) = t + offset + drift * (t - t_start), t on CLOCK_MONOTONIC (the
// stream's capture times are on it too) and t_start the node's start; --offset-ms and
// --drift-ppm inject a clock error for tests (a real sensor PC's clock differs from the host's
// by its own amount).
// Frames of other sensors are counted and dropped. SIGINT/SIGTERM end it with a summary line;
// SIGKILL/SIGSTOP are what the tests use to make it die or freeze. --exit-with-parent (tests):
// it also ends when the process that started it is gone, so a test that fails half-way (CppUTest
// leaves a failed test by longjmp, skipping destructors) leaves no node behind.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "hybridcell/dds/clock_topic.hpp"
#include "hybridcell/dds/skeleton_topic.hpp"
#include "hybridcell/dds/time_msg.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/protocol/clock.hpp"

namespace {

using namespace hybridcell;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "sensor_node: %s\n", what.c_str());
  std::exit(2);
}

using protocol::monotonic_us;

// The node's own clock (see the top of this file).
class NodeClock {
 public:
  NodeClock(double offset_ms, double drift_ppm)
      : start_us_(monotonic_us()), offset_ms_(offset_ms), drift_ppm_(drift_ppm) {}
  [[nodiscard]] std::uint64_t own(std::uint64_t t_us) const {
    const double since_s = (static_cast<double>(t_us) - static_cast<double>(start_us_)) * 1e-6;
    return static_cast<std::uint64_t>(static_cast<double>(t_us) + offset_ms_ * 1e3 +
                                      drift_ppm_ * since_s);
  }
  [[nodiscard]] std::uint64_t now() const { return own(monotonic_us()); }

 private:
  std::uint64_t start_us_;
  double offset_ms_, drift_ppm_;
};

// Answers every queued clock request: t2 when taken, t3 just before the reply is written.
std::uint64_t answer_clock_requests(dds_entity_t requests, dds_entity_t replies,
                                    std::uint16_t sensor, const NodeClock& clock) {
  constexpr std::size_t kBatch = 4;
  void* samples[kBatch] = {};
  dds_sample_info_t infos[kBatch];
  const dds_return_t n = dds_take(requests, samples, infos, kBatch, kBatch);
  if (n <= 0) return 0;
  const std::uint64_t t2 = clock.now();
  char frame_id[16];
  std::snprintf(frame_id, sizeof frame_id, "kinect%u", static_cast<unsigned>(sensor));
  std::uint64_t answered = 0;
  for (dds_return_t k = 0; k < n; ++k) {
    if (!infos[k].valid_data) continue;
    const auto& rq = *static_cast<const dds::ClockRequest*>(samples[k]);
    dds::ClockReply r{};
    r.sensor_id = sensor;
    r.seq = rq.seq;
    r.request_stamp = rq.header.stamp;
    r.receive_stamp = dds::to_time_msg(t2);
    r.header.frame_id = frame_id;
    r.header.stamp = dds::to_time_msg(clock.now());
    answered += dds_write(replies, &r) >= 0 ? 1 : 0;
  }
  (void)dds_return_loan(requests, samples, n);
  return answered;
}

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

double number(const std::string& option, const std::string& v, double lo, double hi) {
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= lo && x <= hi)) {
    fail(option + " wants a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
         "], got \"" + v + "\"");
  }
  return x;
}

struct Options {
  std::uint16_t sensor = 0;
  std::string listen_host;
  std::uint16_t listen_port = 0;
  std::uint32_t domain = 0;
  double offset_ms = 0, drift_ppm = 0;
  dds::SkeletonQos qos;
  pid_t parent = 0;  // --exit-with-parent: the starter's pid, else 0
};

Options parse(int argc, char** argv) {
  Options o;
  std::string listen;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--exit-with-parent") {
      o.parent = getppid();
      continue;
    }
    if (i + 1 >= argc) fail("option " + a + " needs a value (or is unknown)");
    const std::string v = argv[++i];
    if (a == "--sensor")
      o.sensor = static_cast<std::uint16_t>(number(a, v, 1, 16));
    else if (a == "--listen")
      listen = v;
    else if (a == "--domain")
      o.domain = static_cast<std::uint32_t>(number(a, v, 0, 230));
    else if (a == "--offset-ms")
      o.offset_ms = number(a, v, -3.6e6, 3.6e6);
    else if (a == "--drift-ppm")
      o.drift_ppm = number(a, v, -1e4, 1e4);
    else if (a == "--deadline-ms")
      o.qos.deadline_s = number(a, v, 1, 1e4) * 1e-3;
    else if (a == "--lease-ms")
      o.qos.liveliness_lease_s = number(a, v, 1, 1e5) * 1e-3;
    else
      fail("unknown option " + a);
  }
  if (o.sensor == 0) fail("--sensor ID (1..16) is required");
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) fail("--listen ADDR:PORT is required");
  o.listen_host = listen.substr(0, colon);
  o.listen_port =
      static_cast<std::uint16_t>(number("--listen port", listen.substr(colon + 1), 1, 65535));
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  hw::SkeletonUdpReceiver rx;
  if (rx.open(o.listen_host, o.listen_port) != hw::StreamStatus::kOk) {
    fail("cannot listen on " + o.listen_host + ":" + std::to_string(o.listen_port) + ": " +
         rx.last_error());
  }
  std::uint64_t published = 0, other_sensor = 0, failed = 0, clock_replies = 0;
  const NodeClock clock(o.offset_ms, o.drift_ppm);
  try {
    const dds::Participant participant(o.domain);
    const dds_entity_t topic = dds::create_skeleton_topic(participant.handle(), o.sensor);
    const dds_entity_t writer = dds::create_skeleton_writer(participant.handle(), topic, o.qos);
    const dds_entity_t requests = dds::create_clock_request_reader(participant.handle());
    const dds_entity_t replies = dds::create_clock_reply_writer(participant.handle(), o.sensor);
    std::printf(
        "sensor_node: sensor=%u topic=%s domain=%u offset_ms=%.3f drift_ppm=%.3f listen=%s:%u\n",
        static_cast<unsigned>(o.sensor), dds::skeleton_topic_name(o.sensor).c_str(), o.domain,
        o.offset_ms, o.drift_ppm, o.listen_host.c_str(), static_cast<unsigned>(o.listen_port));
    std::fflush(stdout);
    hybridcell_msgs_msg_dds__Body_ bodies[hw::kMaxBodiesPerFrame];
    char frame_id[16];
    while (g_stop == 0 && (o.parent == 0 || getppid() == o.parent)) {
      clock_replies += answer_clock_requests(requests, replies, o.sensor, clock);
      hw::SkeletonFrame frame;
      const hw::StreamStatus s = rx.poll(&frame);
      if (s == hw::StreamStatus::kWouldBlock || s == hw::StreamStatus::kBadFrame) {
        if (s == hw::StreamStatus::kWouldBlock)
          std::this_thread::sleep_for(std::chrono::microseconds(300));
        continue;
      }
      if (s != hw::StreamStatus::kOk) fail(std::string("receive failed: ") + hw::to_string(s));
      if (frame.sensor_id != o.sensor) {
        ++other_sensor;
        continue;
      }
      dds::SkeletonSample sample{};
      dds::to_sample(frame, clock.own(frame.capture_time_us), bodies, frame_id, &sample);
      if (dds_write(writer, &sample) < 0) {
        ++failed;
      } else {
        ++published;
      }
    }
  } catch (const dds::DdsError& e) {
    fail(e.what());
  }
  std::printf(
      "sensor_node: sensor=%u published=%llu clock_replies=%llu other_sensor=%llu "
      "write_failed=%llu "
      "bad_datagrams=%llu\n",
      static_cast<unsigned>(o.sensor), static_cast<unsigned long long>(published),
      static_cast<unsigned long long>(clock_replies), static_cast<unsigned long long>(other_sensor),
      static_cast<unsigned long long>(failed), static_cast<unsigned long long>(rx.bad_frames()));
  return 0;
}
