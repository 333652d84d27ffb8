// Stand-in for planner_host's tracking output in loop-timing runs: sends HumanSpheres (two
// humans x 24 spheres, one walking towards the robot and back) and Heartbeats to safety_mcu
// over the authenticated protocol, and counts the SafetyStatus modes it gets back.
//
//   safety_host_peer --peer-port P --bind-port B --key FILE [--seconds S] [--rate-hz R]
//
// Capture times are CLOCK_MONOTONIC minus a 20 ms sensor latency (one machine, time_base =
// monotonic). Last line: one JSON object with the counts.
#include <time.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <variant>

#include "hybridcell/protocol/clock.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/protocol/udp.hpp"

using namespace hybridcell::protocol;

namespace {

HumanSpheres humans(double walker_x, std::uint64_t capture_us) {
  HumanSpheres hs;
  hs.capture_time_us = capture_us;
  hs.human_count = 2;
  const double xs[2] = {walker_x, 2.5};
  const double ys[2] = {0.0, 1.5};
  for (std::size_t h = 0; h < 2; ++h) {
    Human& hm = hs.humans[h];
    hm.id = static_cast<std::uint16_t>(h + 1);
    hm.state = TrackingState::kTracked;
    hm.sphere_count = 24;
    for (std::size_t i = 0; i < 24; ++i) {
      const double a = 0.5 * static_cast<double>(i);
      hm.spheres[i] = Sphere{static_cast<float>(xs[h] + 0.15 * std::cos(a)),
                             static_cast<float>(ys[h] + 0.15 * std::sin(a)),
                             static_cast<float>(0.1 + 0.075 * static_cast<double>(i)), 0.1F, 255};
    }
  }
  return hs;
}

}  // namespace

int main(int argc, char** argv) {
  long peer = 0, bind = 0;
  double seconds = 60, rate = 30;
  std::string key_path;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    const char* v = argv[i + 1];
    if (a == "--peer-port")
      peer = std::strtol(v, nullptr, 10);
    else if (a == "--bind-port")
      bind = std::strtol(v, nullptr, 10);
    else if (a == "--key")
      key_path = v;
    else if (a == "--seconds")
      seconds = std::strtod(v, nullptr);
    else if (a == "--rate-hz")
      rate = std::strtod(v, nullptr);
    else {
      std::fprintf(stderr, "safety_host_peer: unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  if (peer <= 0 || peer > 65535 || bind <= 0 || bind > 65535 || key_path.empty() ||
      !(rate > 0 && rate <= 1000) || !(seconds > 0)) {
    std::fprintf(stderr,
                 "usage: safety_host_peer --peer-port P --bind-port B --key FILE "
                 "[--seconds S] [--rate-hz R]\n");
    return 2;
  }
  Key key;
  std::string error;
  if (!load_key_file(key_path, &key, &error)) {
    std::fprintf(stderr, "safety_host_peer: %s\n", error.c_str());
    return 2;
  }
  UdpEndpoint udp;
  UdpConfig uc;
  uc.bind_port = static_cast<std::uint16_t>(bind);
  uc.peer_port = static_cast<std::uint16_t>(peer);
  if (udp.open(uc) != UdpStatus::kOk) {
    std::fprintf(stderr, "safety_host_peer: cannot open UDP port %ld\n", bind);
    return 2;
  }
  FrameHeader h;
  h.source_id = 1;
  h.destination_id = 2;
  h.connection_id = monotonic_us() ^ 0x5A5A5A5AULL;
  std::array<std::uint8_t, kMaxFrameSize> buf{};
  Frame rx;
  std::array<std::uint64_t, 4> modes{};
  std::uint64_t sent = 0, status_frames = 0;
  const std::uint64_t start = monotonic_us();
  const auto period = static_cast<std::uint64_t>(1e6 / rate);
  std::uint64_t next = start;
  std::uint32_t hb = 0;
  while (monotonic_us() - start < static_cast<std::uint64_t>(seconds * 1e6)) {
    const double t = static_cast<double>(monotonic_us() - start) * 1e-6;
    // Walks between 3.0 m and 1.2 m from the base on a 10 s cycle.
    const double x = 2.1 + 0.9 * std::cos(2 * 3.14159265358979 * t / 10.0);
    const std::uint64_t now = monotonic_us();
    const Payload p =
        (sent % 3 == 2) ? Payload{Heartbeat{++hb, 0, 0}} : Payload{humans(x, now - 20'000)};
    h.sequence = static_cast<std::uint32_t>(++sent);
    h.timestamp_us = now;
    std::size_t n = 0;
    if (encode(h, p, key, buf, &n) == DecodeStatus::kOk) {
      (void)udp.send(std::span<const std::uint8_t>(buf.data(), n));
    }
    std::size_t got = 0;
    while (udp.receive(buf, &got) == UdpStatus::kOk) {
      if (decode(std::span<const std::uint8_t>(buf.data(), got), key, &rx) != DecodeStatus::kOk) {
        continue;
      }
      h.echo_connection_id = rx.header.connection_id;  // the session safety_mcu announces
      if (const auto* s = std::get_if<SafetyStatus>(&rx.payload)) {
        ++status_frames;
        ++modes[static_cast<std::size_t>(s->mode) % 4];
      }
    }
    next += period / 2;  // alternate spheres and heartbeats at twice the rate
    timespec ts{static_cast<time_t>(next / 1'000'000u),
                static_cast<long>((next % 1'000'000u) * 1000u)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  std::printf(
      "{\"sent\": %llu, \"status_frames\": %llu, \"run\": %llu, \"slow\": %llu, "
      "\"stop\": %llu, \"fault\": %llu}\n",
      static_cast<unsigned long long>(sent), static_cast<unsigned long long>(status_frames),
      static_cast<unsigned long long>(modes[0]), static_cast<unsigned long long>(modes[1]),
      static_cast<unsigned long long>(modes[2]), static_cast<unsigned long long>(modes[3]));
  return 0;
}
