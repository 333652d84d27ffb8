// track_humans: the host's human tracker as a process. Reads skeleton frames from the live
// UDP/JSON stream or from a recording, fuses them and publishes HumanSpheres to safety_mcu over
// the protocol's UDP black channel at every fused frame (and at least every 50 ms). The live
// path is tracking::LiveTracker, the loop planner_host runs in-process; a replay feeds the same
// SphereTracker from the recording.
//
//   track_humans --calibration sensors.json [--config tracking.json]
//                (--listen ADDR:PORT | --replay FILE [--realtime])
//                [--publish ADDR:PORT [--bind ADDR:PORT]] [--key FILE | --no-auth] [--record FILE]
//                [--source-id 1] [--destination-id 2] [--duration S] [--print]
//
// Replay without --realtime runs in the recording's own time as fast as it can (offline
// analysis); with --realtime it is paced and shifted to the current clock, as if live.
// Bad configuration: a message naming the problem and exit code 2. The last stdout line is a
// JSON summary.
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/hw/skeleton_recording.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/protocol/udp.hpp"
#include "hybridcell/tracking/live_tracker.hpp"
#include "hybridcell/tracking/sphere_tracker.hpp"
#include "hybridcell/tracking/tracking_config.hpp"

namespace {

using namespace hybridcell;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

using tracking::monotonic_us;

struct Options {
  std::string calibration, config, listen, replay, publish, bind, key, record;
  bool no_auth = false, realtime = false, print = false;
  std::uint16_t source_id = 1, destination_id = 2;
  double duration_s = 0;
};

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "track_humans: %s\n(see the usage at the top of track_humans.cpp or docs/tracking.md)\n",
               what.c_str());
  std::exit(2);
}

bool split_address(const std::string& s, std::string* host, std::uint16_t* port) {
  const auto colon = s.rfind(':');
  if (colon == std::string::npos) return false;
  *host = s.substr(0, colon);
  char* end = nullptr;
  const long p = std::strtol(s.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || p < 0 || p > 65535) return false;
  *port = static_cast<std::uint16_t>(p);
  return true;
}

// The option's value as a number within [lo, hi]; anything else is a usage error naming it.
double number(const std::string& option, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    usage_error(option + " wants a number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], not '" + text + "'");
  }
  return v;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--calibration") o.calibration = value();
    else if (a == "--config") o.config = value();
    else if (a == "--listen") o.listen = value();
    else if (a == "--replay") o.replay = value();
    else if (a == "--publish") o.publish = value();
    else if (a == "--bind") o.bind = value();
    else if (a == "--key") o.key = value();
    else if (a == "--record") o.record = value();
    else if (a == "--no-auth") o.no_auth = true;
    else if (a == "--realtime") o.realtime = true;
    else if (a == "--print") o.print = true;
    else if (a == "--source-id")
      o.source_id = static_cast<std::uint16_t>(number(a, value(), 0, 65535));
    else if (a == "--destination-id")
      o.destination_id = static_cast<std::uint16_t>(number(a, value(), 0, 65535));
    else if (a == "--duration")
      o.duration_s = number(a, value(), 0, 1e6);
    else usage_error("unknown option " + a);
  }
  if (o.calibration.empty()) usage_error("--calibration is required");
  if (o.listen.empty() == o.replay.empty()) usage_error("give exactly one of --listen and --replay");
  if (!o.publish.empty() && o.key.empty() && !o.no_auth) {
    usage_error("--publish needs --key FILE, or --no-auth to send unauthenticated frames");
  }
  return o;
}

class Publisher {
 public:
  void open(const Options& o) {
    if (o.publish.empty()) return;
    protocol::UdpConfig c;
    if (!split_address(o.publish, &c.peer_address, &c.peer_port)) usage_error("--publish wants ADDR:PORT");
    c.bind_address = "0.0.0.0";
    if (c.peer_address == "127.0.0.1") c.bind_address = "127.0.0.1";
    // safety_mcu accepts frames only from its configured host address and port.
    if (!o.bind.empty() && !split_address(o.bind, &c.bind_address, &c.bind_port)) {
      usage_error("--bind wants ADDR:PORT");
    }
    if (const auto s = udp_.open(c); s != protocol::UdpStatus::kOk) {
      usage_error(std::string("cannot open the publish socket: ") + protocol::to_string(s));
    }
    if (!o.key.empty()) {
      std::string error;
      if (!protocol::load_key_file(o.key, &key_, &error)) usage_error(error);
    }
    header_.source_id = o.source_id;
    header_.destination_id = o.destination_id;
    header_.connection_id = std::random_device{}() | (static_cast<std::uint64_t>(std::random_device{}()) << 32);
    open_ = true;
  }
  void send(const protocol::HumanSpheres& msg, std::uint64_t now_us) {
    if (!open_) return;
    learn_session();
    protocol::FrameHeader h = header_;
    h.sequence = ++sequence_;
    h.timestamp_us = now_us;
    std::size_t n = 0;
    if (protocol::encode(h, msg, key_, buffer_, &n) != protocol::DecodeStatus::kOk ||
        udp_.send(std::span<const std::uint8_t>(buffer_.data(), n)) != protocol::UdpStatus::kOk) {
      ++failures_;
      return;
    }
    ++sent_;
  }
  std::uint64_t sent() const { return sent_; }
  std::uint64_t failures() const { return failures_; }

 private:
  // safety_mcu answers every cycle to this socket: the newest authenticated frame from the
  // peer names the session id every frame sent must echo (protocol v2).
  void learn_session() {
    std::size_t n = 0;
    for (int i = 0; i < 256 && udp_.receive(rx_, &n) == protocol::UdpStatus::kOk; ++i) {
      if (protocol::decode(std::span<const std::uint8_t>(rx_.data(), n), key_, &frame_) ==
              protocol::DecodeStatus::kOk &&
          frame_.header.source_id == header_.destination_id) {
        header_.echo_connection_id = frame_.header.connection_id;
      }
    }
  }

  bool open_ = false;
  protocol::UdpEndpoint udp_;
  protocol::Key key_;
  protocol::FrameHeader header_;
  std::uint32_t sequence_ = 0;
  std::array<std::uint8_t, protocol::kMaxFrameSize> buffer_{};
  std::array<std::uint8_t, protocol::kMaxFrameSize> rx_{};
  protocol::Frame frame_;
  std::uint64_t sent_ = 0, failures_ = 0;
};

// What both paths do with the spheres: send, count the states, print with --print.
class Output {
 public:
  Output(const Options& opt, Publisher* publisher) : print_(opt.print), publisher_(publisher) {}
  void publish(const protocol::HumanSpheres& msg, std::uint64_t t_us) {
    publisher_->send(msg, t_us);
    ++published_;
    for (std::size_t h = 0; h < msg.human_count; ++h) ++state_counts_[static_cast<std::size_t>(msg.humans[h].state)];
    if (!print_) return;
    std::printf("spheres t_us=%llu capture_us=%llu humans=%u", static_cast<unsigned long long>(t_us),
                static_cast<unsigned long long>(msg.capture_time_us), msg.human_count);
    for (std::size_t h = 0; h < msg.human_count; ++h) {
      std::printf(" [id=%u state=%u spheres=%u]", msg.humans[h].id, static_cast<unsigned>(msg.humans[h].state),
                  msg.humans[h].sphere_count);
    }
    std::printf("\n");
  }
  std::uint64_t published() const { return published_; }
  std::uint64_t state_count(protocol::TrackingState s) const { return state_counts_[static_cast<std::size_t>(s)]; }

 private:
  bool print_;
  Publisher* publisher_;
  std::uint64_t published_ = 0;
  std::array<std::uint64_t, protocol::kTrackingStateCount> state_counts_{};
};

// A refused frame: a warning for the first and every 100th.
void log_refused(const hw::SkeletonFrame& frame, tracking::FrameStatus st, std::uint64_t count) {
  if (count % 100 == 1) {
    std::printf("track_humans: level=warn sensor=%u refused=\"%s\" count=%llu\n", frame.sensor_id,
                tracking::to_string(st), static_cast<unsigned long long>(count));
  }
}

struct RunCounts {
  std::uint64_t frames = 0, refused = 0, bad_lines = 0, bad_datagrams = 0;
  std::size_t humans = 0;
};

RunCounts run_live(const Options& opt, tracking::Calibration calibration, const tracking::TrackerConfig& config,
                   Output* output, hw::SkeletonRecorder* recorder) {
  tracking::LiveTrackerConfig live;
  if (!split_address(opt.listen, &live.listen_address, &live.listen_port)) usage_error("--listen wants ADDR:PORT");
  live.max_publish_period_s = 0.05;  // keeps the safety loop informed (and lets tracks go lost) without input
  live.tracker = config;
  const std::size_t sensor_count = calibration.sensors.size();
  std::uint64_t refused = 0;  // on the tracker's thread
  tracking::LiveTrackerHooks hooks;
  hooks.on_frame = [&](const hw::SkeletonFrame& frame, tracking::FrameStatus st, std::uint64_t now_us) {
    if (!opt.record.empty()) (void)recorder->write(now_us, frame);
    if (st != tracking::FrameStatus::kOk) log_refused(frame, st, ++refused);
  };
  hooks.on_bad_datagram = [](const std::string& error, std::uint64_t count) {
    if (count % 100 == 1) {
      std::printf("track_humans: level=warn bad_frame=\"%s\" count=%llu\n", error.c_str(),
                  static_cast<unsigned long long>(count));
    }
  };
  hooks.on_knock = [](const tracking::KnockReport& r, std::uint64_t now_us) {
    std::printf("track_humans: level=error %s\n", tracking::describe(r, now_us).c_str());
    std::fflush(stdout);
  };
  tracking::LiveTracker tracker(
      std::move(calibration), live, [&](const protocol::HumanSpheres& msg, std::uint64_t t_us) { output->publish(msg, t_us); },
      std::move(hooks));
  try {
    tracker.start();
  } catch (const std::exception& e) {
    usage_error(e.what());
  }
  std::printf("track_humans: level=info listening=%s:%u sensors=%zu\n", live.listen_address.c_str(),
              tracker.local_port(), sensor_count);
  std::fflush(stdout);
  const std::uint64_t start_us = monotonic_us();
  std::uint64_t last_log_us = start_us;
  while (g_stop == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const std::uint64_t now_us = monotonic_us();
    if (now_us - last_log_us > 1'000'000) {
      last_log_us = now_us;
      const tracking::LiveTrackerCounters c = tracker.counters();
      std::printf("track_humans: level=info frames=%llu refused=%llu humans=%zu published=%llu\n",
                  static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.refused), c.humans,
                  static_cast<unsigned long long>(c.published));
      std::fflush(stdout);
    }
    if (opt.duration_s > 0 && now_us - start_us > static_cast<std::uint64_t>(opt.duration_s * 1e6)) break;
  }
  tracker.stop();
  const tracking::LiveTrackerCounters c = tracker.counters();
  return {c.frames, c.refused, 0, c.bad_datagrams, c.humans};
}

RunCounts run_replay(const Options& opt, tracking::Calibration calibration, const tracking::TrackerConfig& config,
                     Output* output, hw::SkeletonRecorder* recorder) {
  hw::SkeletonReplayer replayer;
  std::string error;
  if (!replayer.open(opt.replay, &error)) usage_error(error);
  tracking::SphereTracker tracker(std::move(calibration), config);
  RunCounts n;
  std::int64_t shift_us = 0;  // --realtime: recording time -> current clock
  bool shift_set = false;
  while (g_stop == 0) {
    hw::SkeletonFrame frame;
    std::uint64_t arrival = 0;
    const hw::ReplayStatus s = replayer.next(&arrival, &frame);
    if (s == hw::ReplayStatus::kEnd) break;
    if (s == hw::ReplayStatus::kBadLine) {
      ++n.bad_lines;
      std::printf("track_humans: level=warn %s\n", replayer.last_error().c_str());
      continue;
    }
    std::uint64_t now_us = arrival;
    if (opt.realtime) {
      if (!shift_set) {
        shift_us = static_cast<std::int64_t>(monotonic_us()) - static_cast<std::int64_t>(arrival);
        shift_set = true;
      }
      const auto due = static_cast<std::uint64_t>(static_cast<std::int64_t>(arrival) + shift_us);
      while (monotonic_us() < due && g_stop == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
      frame.capture_time_us = static_cast<std::uint64_t>(static_cast<std::int64_t>(frame.capture_time_us) + shift_us);
      now_us = monotonic_us();
    }
    ++n.frames;
    if (!opt.record.empty()) (void)recorder->write(now_us, frame);
    const tracking::FrameStatus st = tracker.add_frame(frame, now_us);
    if (st != tracking::FrameStatus::kOk) log_refused(frame, st, ++n.refused);
    output->publish(tracker.spheres(now_us), now_us);
    n.humans = tracker.humans();
  }
  return n;
}

int run(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  tracking::TrackerConfig config;
  tracking::Calibration calibration;
  try {
    if (!opt.config.empty()) config = tracking::load_tracker_config(opt.config);
    calibration = tracking::load_calibration(opt.calibration);
    if (calibration.sensors.size() > tracking::kMaxSensors) {
      throw tracking::CalibrationError("calibration lists " + std::to_string(calibration.sensors.size()) +
                                       " sensors, the tracker supports " + std::to_string(tracking::kMaxSensors));
    }
  } catch (const std::exception& e) {
    usage_error(e.what());
  }
  Publisher publisher;
  publisher.open(opt);
  hw::SkeletonRecorder recorder;
  std::string error;
  if (!opt.record.empty() && !recorder.open(opt.record, &error)) usage_error(error);
  (void)std::signal(SIGINT, on_signal);
  (void)std::signal(SIGTERM, on_signal);
  Output output(opt, &publisher);
  const RunCounts n = opt.listen.empty() ? run_replay(opt, std::move(calibration), config, &output, &recorder)
                                         : run_live(opt, std::move(calibration), config, &output, &recorder);
  using protocol::TrackingState;
  nlohmann::json summary = {{"frames", n.frames},         {"refused", n.refused},
                            {"bad_lines", n.bad_lines},   {"bad_datagrams", n.bad_datagrams},
                            {"published", output.published()}, {"sent", publisher.sent()},
                            {"send_failures", publisher.failures()},
                            {"tracked", output.state_count(TrackingState::kTracked)},
                            {"occluded", output.state_count(TrackingState::kOccluded)},
                            {"lost", output.state_count(TrackingState::kLost)},
                            {"implausible", output.state_count(TrackingState::kImplausible)},
                            {"humans_at_end", n.humans}};
  std::printf("%s\n", summary.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Whatever escapes (an allocation failure, a JSON dump of bad text) ends with its message and
  // exit code 2, never an unexplained abort.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "track_humans: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "track_humans: unknown error\n");
  }
  return 2;
}
