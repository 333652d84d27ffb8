// End to end over real processes and loopback sockets: sim_kinects records virtual Kinects
// watching two mocap people, track_humans replays the recording in real time and publishes
// authenticated HumanSpheres frames, and this test receives and decodes them as safety_mcu would.
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/protocol/udp.hpp"
#include "process_util.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

const std::string kBin = HC_BIN_DIR;
const std::string kKeyHex = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";

std::string temp(const char* name) {
  return "/tmp/hc_e2e_" + std::to_string(::getpid()) + "_" + name;
}

int run_command(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_GROUP(TrackHumansProcess){};

TEST(TrackHumansProcess, PublishesAuthenticatedSpheresForTwoTrackedPeople) {
  const std::string rec = temp("rec.jsonl"), cal = temp("cal.json"), key = temp("key");
  CHECK_EQUAL(0, run_command(kBin + "/sim_kinects --scenario clips --sensors 4 --seconds 4 --record " + rec +
                     " --calibration-out " + cal + " > /dev/null"));
  {
    std::ofstream k(key);
    k << kKeyHex << "\n";
  }
  ::chmod(key.c_str(), 0600);
  protocol::Key k;
  std::string error;
  CHECK_TRUE(protocol::load_key_file(key, &k, &error));

  protocol::UdpEndpoint rx;
  protocol::UdpConfig c;
  c.bind_port = 0;
  c.peer_port = 0;
  CHECK(rx.open(c) == protocol::UdpStatus::kOk);
  const std::string out = temp("out.txt");
  std::atomic<int> rc{-1};
  std::thread tracker([&] {
    rc = run_command(kBin + "/track_humans --calibration " + cal + " --replay " + rec + " --realtime --publish 127.0.0.1:" +
             std::to_string(rx.local_port()) + " --key " + key + " > " + out);
  });
  std::array<std::uint8_t, protocol::kMaxFrameSize> buf{};
  // Counted here and checked after the join: a failed check inside the loop would leave the
  // tracker's thread joinable and abort the whole suite.
  int frames = 0, two_tracked = 0, bad = 0, out_of_order = 0, stamp_before_capture = 0, wrong_spheres = 0;
  std::uint64_t oldest_us = 0;
  std::uint32_t last_seq = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    std::size_t n = 0;
    const protocol::UdpStatus s = rx.receive(buf, &n);
    if (s == protocol::UdpStatus::kWouldBlock) {
      if (rc >= 0) break;  // the tracker has exited and the queue is drained
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (s != protocol::UdpStatus::kOk) continue;  // a foreign sender: not ours
    protocol::Frame f;
    if (protocol::decode(std::span<const std::uint8_t>(buf.data(), n), k, &f) != protocol::DecodeStatus::kOk) {
      ++bad;
      continue;
    }
    ++frames;
    out_of_order += f.header.sequence > last_seq ? 0 : 1;
    last_seq = f.header.sequence;
    const auto& msg = std::get<protocol::HumanSpheres>(f.payload);
    if (msg.capture_time_us > f.header.timestamp_us) ++stamp_before_capture;
    else oldest_us = std::max(oldest_us, f.header.timestamp_us - msg.capture_time_us);
    int tracked = 0;
    for (std::size_t h = 0; h < msg.human_count; ++h) {
      wrong_spheres += msg.humans[h].sphere_count == 22 ? 0 : 1;
      tracked += msg.humans[h].state == protocol::TrackingState::kTracked ||
                         msg.humans[h].state == protocol::TrackingState::kOccluded
                     ? 1 : 0;
    }
    two_tracked += tracked == 2 ? 1 : 0;
  }
  tracker.join();
  CHECK_EQUAL(0, rc.load());
  CHECK_EQUAL(0, bad);
  CHECK_EQUAL(0, out_of_order);
  CHECK_EQUAL(0, stamp_before_capture);
  CHECK_EQUAL(0, wrong_spheres);
  // Never older than 0.4 s (times HC_TIMING_SLACK: a sanitized tracker replays more slowly).
  CHECK_TEXT(oldest_us < static_cast<std::uint64_t>(400'000 * hybridcell::test::timing_slack()),
             ("oldest frame " + std::to_string(oldest_us) + " us").c_str());
  CHECK(frames > 400);  // 4 s x 4 sensors x 30 Hz, less drops
  CHECK(two_tracked > frames * 8 / 10);
  CHECK(read_file(out).find("\"refused\":0") != std::string::npos);
  for (const auto& p : {rec, cal, key, out}) std::remove(p.c_str());
}

// A port that was free a moment ago (bind to 0, read it, close): good enough for loopback tests.
std::uint16_t free_udp_port() {
  protocol::UdpEndpoint probe;
  protocol::UdpConfig c;
  if (probe.open(c) != protocol::UdpStatus::kOk) return 0;
  return probe.local_port();
}

TEST(TrackHumansProcess, TracksALiveUdpStreamAndLosesThePersonWhenTheStreamStops) {
  const std::string cal = temp("live_cal.json"), out = temp("live_out.txt");
  protocol::UdpEndpoint rx;
  CHECK(rx.open(protocol::UdpConfig{}) == protocol::UdpStatus::kOk);
  const std::uint16_t listen = free_udp_port();
  CHECK(listen != 0);
  CHECK_EQUAL(0, run_command(kBin + "/sim_kinects --scenario boxer --seconds 0.1 --record /dev/null --calibration-out " +
                             cal + " > /dev/null"));
  std::atomic<int> rc_tracker{-1};
  std::thread tracker([&] {
    rc_tracker = run_command(kBin + "/track_humans --calibration " + cal + " --listen 127.0.0.1:" +
                             std::to_string(listen) + " --publish 127.0.0.1:" + std::to_string(rx.local_port()) +
                             " --no-auth --duration " + std::to_string(4.5 * hybridcell::test::timing_slack()) + " > " + out);
  });
  // Let it bind (longer under a sanitizer, HC_TIMING_SLACK).
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<long>(300 * hybridcell::test::timing_slack())));
  std::atomic<int> rc_sim{-1};
  std::thread sim([&] {
    rc_sim = run_command(kBin + "/sim_kinects --scenario boxer --sensors 4 --seconds 2.5 --send 127.0.0.1:" +
                         std::to_string(listen) + " > /dev/null");
  });
  std::array<std::uint8_t, protocol::kMaxFrameSize> buf{};
  bool seen_tracked = false;
  bool lost_after_tracked = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
  while (std::chrono::steady_clock::now() < deadline && !(rc_tracker >= 0)) {
    std::size_t n = 0;
    if (rx.receive(buf, &n) != protocol::UdpStatus::kOk) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    protocol::Frame f;
    if (protocol::decode(std::span<const std::uint8_t>(buf.data(), n), protocol::Key{}, &f) !=
        protocol::DecodeStatus::kOk) {
      continue;
    }
    const auto& msg = std::get<protocol::HumanSpheres>(f.payload);
    if (msg.human_count == 1 && msg.humans[0].state == protocol::TrackingState::kTracked) seen_tracked = true;
    if (seen_tracked && msg.human_count == 1 && msg.humans[0].state == protocol::TrackingState::kLost) {
      lost_after_tracked = true;
    }
  }
  sim.join();
  tracker.join();
  CHECK_EQUAL(0, rc_sim.load());
  CHECK_EQUAL(0, rc_tracker.load());
  CHECK_TRUE(seen_tracked);
  CHECK_TRUE(lost_after_tracked);  // the stream stopped: kLost is published, not silence
  std::remove(cal.c_str());
  std::remove(out.c_str());
}

TEST(TrackHumansProcess, RefusesABadCalibrationWithAClearMessage) {
  const std::string cal = temp("bad.json"), err = temp("err.txt");
  {
    std::ofstream f(cal);
    f << "{\"sensors\":[{\"id\":1,\"position_m\":[0,0],\"quaternion_wxyz\":[1,0,0,0]}]}";
  }
  CHECK_EQUAL(2, run_command(kBin + "/track_humans --calibration " + cal + " --replay /dev/null 2> " + err));
  const std::string text = read_file(err);
  CHECK_TEXT(text.find("sensors[0] (id 1): \"position_m\" must be an array of 3 numbers") != std::string::npos,
             text.c_str());
  CHECK_EQUAL(2, run_command(kBin + "/track_humans --calibration " + cal + " 2> /dev/null"));
  std::remove(cal.c_str());
  std::remove(err.c_str());
}

// sim_kinects --freeze: every sensor repeats its last frame for 1 s; track_humans refuses the
// repeats and reports the person implausible (docs/tracking.md "Frozen sensors").
TEST(TrackHumansProcess, ReportsThePersonImplausibleWhileTheKinectsAreFrozen) {
  const std::string rec = temp("frozen.jsonl"), cal = temp("frozen_cal.json"), out = temp("frozen_out.txt");
  CHECK_EQUAL(0, run_command(kBin + "/sim_kinects --scenario boxer --sensors 4 --seconds 4 --freeze all:1.5:2.5 --record " +
                             rec + " --calibration-out " + cal + " > /dev/null"));
  CHECK_EQUAL(0, run_command(kBin + "/track_humans --calibration " + cal + " --replay " + rec + " --print > " + out));
  const std::string text = read_file(out);
  CHECK_TEXT(text.find("refused=\"sensor frozen (repeats its bodies)\"") != std::string::npos, text.c_str());
  const std::string summary = text.substr(text.rfind('{'));
  CHECK_TEXT(summary.find("\"implausible\":0") == std::string::npos, summary.c_str());
  CHECK_TEXT(summary.find("\"refused\":0") == std::string::npos, summary.c_str());
  // Before the freeze, nobody is implausible.
  const std::size_t first_implausible = text.find("state=3");
  CHECK(first_implausible != std::string::npos);
  const std::size_t line = text.rfind("spheres t_us=", first_implausible);
  const unsigned long long t_us = std::strtoull(text.c_str() + line + 13, nullptr, 10);
  CHECK_TEXT(t_us > 1'500'000 && t_us < 1'800'000, std::to_string(t_us).c_str());
  for (const auto& p : {rec, cal, out}) std::remove(p.c_str());
}

TEST(TrackHumansProcess, SimKinectsNamesAnUnknownSensorInAFreeze) {
  const std::string err = temp("freeze_err.txt");
  CHECK_EQUAL(2, run_command(kBin + "/sim_kinects --sensors 2 --freeze 3:1:2 --record /dev/null 2> " + err));
  const std::string text = read_file(err);
  CHECK_TEXT(text.find("no sensor \"3\" in \"3\"") != std::string::npos, text.c_str());
  CHECK_EQUAL(2, run_command(kBin + "/sim_kinects --freeze all:2:1 --record /dev/null 2> " + err));
  CHECK(read_file(err).find("0 <= FROM < UNTIL") != std::string::npos);
  CHECK_EQUAL(2, run_command(kBin + "/sim_kinects --freeze-on-signal all --record /dev/null 2> " + err));
  CHECK(read_file(err).find("--freeze-on-signal needs --send") != std::string::npos);
  std::remove(err.c_str());
}
