// Demo and test peer standing in for planner_host: sends HumanSpheres frames to a receiver over
// UDP, and on --inject also the bad frames a black channel must catch (one of each kind),
// printing what it sends. It echoes the connection id of the receiver once it hears from it
// (an authenticated frame from source id 2), as the host must (docs/protocol.md, session
// binding). `--help` for usage.
#include <time.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "demo_common.hpp"
#include "hybridcell/protocol/frame.hpp"
#include "hybridcell/protocol/key_file.hpp"
#include "hybridcell/protocol/udp.hpp"

using namespace hybridcell::protocol;
using namespace hybridcell::protocol::tools;

namespace {

constexpr const char* kUsage =
    "usage: protocol_sender --peer-port P [options]\n"
    "\n"
    "Sends HumanSpheres frames (source id 1, destination id 2, 2 people of 21 spheres) to\n"
    "127.0.0.1:P, and with --inject one bad frame of each kind afterwards, then a good one.\n"
    "Frames echo the connection id of the receiver once it has sent an authenticated frame.\n"
    "\n"
    "options:\n"
    "  --peer-port P       receiver's UDP port (required)\n"
    "  --bind-port B       local UDP port to send from (default: ephemeral); a receiver that\n"
    "                      answers (protocol_receiver --peer-port B, safety_mcu) needs it\n"
    "  --frames N          good frames before the injected ones (default 20; >= 2 with --inject)\n"
    "  --period-ms M       pause after each frame (default 5)\n"
    "  --key FILE          pre-shared key file (64 hex digits, mode 0600); without: CRC only\n"
    "  --await-peer-ms W   before the first frame, wait up to W ms to hear the receiver's\n"
    "                      connection id (default 0: do not wait; echo 0 until heard)\n"
    "  --inject            also send the bad frames\n"
    "  --help              this text\n"
    "\n"
    "exit status: 0 sent, 1 cannot open the socket or encode, 2 bad usage or key file\n";

struct Sender {
  UdpEndpoint udp;
  Key key;
  FrameHeader header;
  std::vector<std::uint8_t> last;
  std::vector<std::uint8_t> rx = std::vector<std::uint8_t>(kMaxFrameSize + 64);
  std::uint32_t seq = 0;
  long period_ms = 5;

  void pause() const {
    timespec ts{period_ms / 1000, (period_ms % 1000) * 1'000'000L};
    nanosleep(&ts, nullptr);
  }

  // Adopts the connection id of the receiver's newest authenticated frame (the host does not
  // check the echo of what it receives; docs/protocol.md, session binding).
  void listen() {
    std::size_t n = 0;
    while (udp.receive(rx, &n) == UdpStatus::kOk) {
      Frame f;
      if (decode(std::span<const std::uint8_t>(rx.data(), n), key, &f) != DecodeStatus::kOk ||
          f.header.source_id != kSafetyId || f.header.connection_id == 0) {
        continue;
      }
      if (f.header.connection_id != header.echo_connection_id) {
        header.echo_connection_id = f.header.connection_id;
        std::printf("sender: receiver's connection %016llx, echoed from now on\n",
                    static_cast<unsigned long long>(f.header.connection_id));
      }
    }
  }

  std::vector<std::uint8_t> build(Payload p, const FrameHeader& h, const Key& k) {
    // A capture just before the send: within the receiver's capture-time bounds.
    if (auto* hs = std::get_if<HumanSpheres>(&p)) hs->capture_time_us = h.timestamp_us;
    std::vector<std::uint8_t> buf(kMaxFrameSize);
    std::size_t n = 0;
    if (encode(h, p, k, buf, &n) != DecodeStatus::kOk) {
      std::fprintf(stderr, "error: encode failed\n");
      std::exit(1);
    }
    buf.resize(n);
    return buf;
  }

  void transmit(const std::vector<std::uint8_t>& frame) {
    if (const UdpStatus st = udp.send(frame); st != UdpStatus::kOk) {
      std::fprintf(stderr, "warning: send failed (%s)\n", to_string(st));
    }
    pause();
  }

  FrameHeader next_header() {
    listen();
    FrameHeader h = header;
    h.sequence = ++seq;
    h.timestamp_us = monotonic_us();
    return h;
  }

  void send_good(const HumanSpheres& m) {
    const FrameHeader h = next_header();
    last = build(m, h, key);
    std::printf("send seq=%u HumanSpheres humans=%u spheres=%u bytes=%zu\n", h.sequence,
                m.human_count, m.humans[0].sphere_count, last.size());
    transmit(last);
  }

  void inject(const char* kind, const char* expect, const std::vector<std::uint8_t>& frame) {
    std::printf("inject %s (expect: %s) bytes=%zu\n", kind, expect, frame.size());
    transmit(frame);
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // line by line, also into a pipe
  if (has_flag(argc, argv, "--help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (const std::string bad = unknown_option(argc, argv,
                                             {"--peer-port", "--bind-port", "--frames",
                                              "--period-ms", "--key", "--await-peer-ms"},
                                             {"--inject"});
      !bad.empty()) {
    std::fprintf(stderr, "error: unknown option or missing value: '%s' (see --help)\n", bad.c_str());
    return 2;
  }
  Sender s;
  UdpConfig uc;
  uc.bind_port = static_cast<std::uint16_t>(arg_long(argc, argv, "--bind-port", 0));
  uc.peer_port = static_cast<std::uint16_t>(arg_long(argc, argv, "--peer-port", 0));
  if (uc.peer_port == 0) {
    std::fprintf(stderr, "error: --peer-port is required (see --help)\n");
    return 2;
  }
  const long frames = arg_long(argc, argv, "--frames", 20);
  s.period_ms = arg_long(argc, argv, "--period-ms", 5);
  const long await_ms = arg_long(argc, argv, "--await-peer-ms", 0);
  if (frames < 0 || s.period_ms < 0 || await_ms < 0) {
    std::fprintf(stderr, "error: --frames, --period-ms and --await-peer-ms must be >= 0\n");
    return 2;
  }
  const bool inject = has_flag(argc, argv, "--inject");
  if (inject && frames < 2) {
    std::fprintf(stderr, "error: --inject needs --frames >= 2\n");
    return 2;
  }
  const std::string key_path = arg(argc, argv, "--key", "");
  std::string err;
  if (!key_path.empty() && !load_key_file(key_path, &s.key, &err)) {
    std::fprintf(stderr, "error: %s\n", err.c_str());
    return 2;
  }
  if (const UdpStatus st = s.udp.open(uc); st != UdpStatus::kOk) {
    std::fprintf(stderr, "error: cannot open UDP socket: %s\n", to_string(st));
    return 1;
  }
  std::random_device rd;
  s.header.source_id = kHostId;
  s.header.destination_id = kSafetyId;
  while (s.header.connection_id == 0) s.header.connection_id = (std::uint64_t{rd()} << 32) | rd();
  std::printf("sender: connection %016llx, %s, to 127.0.0.1:%u\n",
              static_cast<unsigned long long>(s.header.connection_id),
              s.key.present ? "HMAC-SHA256" : "CRC only", uc.peer_port);
  for (const std::uint64_t give_up = monotonic_us() + static_cast<std::uint64_t>(await_ms) * 1000;
       s.header.echo_connection_id == 0 && monotonic_us() < give_up;) {
    s.listen();
    timespec ts{0, 1'000'000L};
    nanosleep(&ts, nullptr);
  }

  for (long i = 0; i < frames; ++i) {
    s.send_good(sample_spheres(2, 21, static_cast<std::uint32_t>(i)));
  }
  if (!inject) return 0;

  const HumanSpheres good = sample_spheres(2, 21, 7);
  s.inject("repeated", "repeated", s.last);

  auto f = s.build(good, s.next_header(), s.key);
  f[f.size() / 2] ^= 0x10;
  s.inject("corrupted-byte", "corrupt", f);

  f = s.build(good, s.next_header(), s.key);
  f.resize(f.size() - 5);
  s.inject("truncated", "corrupt", f);

  FrameHeader h = s.next_header();
  h.sequence = 1;  // below the last accepted one: a reordered or replayed frame
  s.inject("old-sequence", "old sequence", s.build(good, h, s.key));

  h = s.next_header();
  h.sequence += 100'000;
  s.inject("sequence-jump", "sequence jump", s.build(good, h, s.key));

  h = s.next_header();
  h.version = static_cast<std::uint8_t>(kVersion + 1);
  s.inject("wrong-version", "wrong version", s.build(good, h, s.key));

  h = s.next_header();
  h.connection_id ^= 0xFFFF;
  s.inject("wrong-connection", "wrong connection", s.build(good, h, s.key));

  h = s.next_header();
  h.source_id = 99;
  s.inject("foreign-source-id", "forged", s.build(good, h, s.key));

  if (s.key.present) {
    Key other = s.key;
    other.bytes[0] ^= 1;
    s.inject("wrong-key", "forged", s.build(good, s.next_header(), other));
  }

  if (s.header.echo_connection_id != 0) {  // only a session-bound receiver can tell
    h = s.next_header();
    h.echo_connection_id ^= 1;
    s.inject("wrong-session", "wrong session", s.build(good, h, s.key));
  }

  h = s.next_header();
  h.timestamp_us -= 1'000'000;
  s.inject("delayed-1s", "too old", s.build(good, h, s.key));

  h = s.next_header();
  h.timestamp_us += 1'000'000;
  s.inject("future-1s", "from the future", s.build(good, h, s.key));

  HumanSpheres bad = good;
  bad.humans[0].spheres[3].radius = std::nanf("");
  s.inject("nan-radius", "out of range", s.build(bad, s.next_header(), s.key));

  bad = good;
  bad.humans[1].spheres[0].radius = 5.0F;
  s.inject("absurd-radius", "out of range", s.build(bad, s.next_header(), s.key));

  // A good frame last shows the channel still works after every fault.
  s.send_good(good);
  return 0;
}
