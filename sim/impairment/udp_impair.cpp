// udp_impair: a UDP relay that impairs the traffic between planner_host and safety_mcu for the
// fault-injection tests. Datagrams arriving on --listen go to --forward after the configured
// impairments; replies from the forward side go back, unimpaired, to the last sender.
//
// udp_impair --listen PORT --forward PORT [--bind-forward PORT] [--drop P] [--duplicate P]
//   [--reorder P] [--corrupt P] [--truncate P] [--replay P] [--foreign P] [--delay-ms D]
//   [--jitter-ms J] [--blackout-after-ms T] [--seed S] [--duration-s N] [--start-clean]
//   [--trace FILE]
// Prints one JSON line of counters when it ends (duration, SIGINT or SIGTERM).
// --start-clean: relay unimpaired until the first SIGUSR1; every SIGUSR1 toggles the
// impairments on or off, so a test can open and close fault windows in one running cell.
// --trace FILE: one line per datagram sent downstream and per toggle, stamped with
// CLOCK_MONOTONIC µs (same clock as safety_mcu's and kuka_sim's logs on one machine):
//   t_us=T kind=original|reordered|duplicate|replay|foreign|clean corrupted=0|1 truncated=0|1
//   type=N seq=N ts_us=N len=N bit=N   (type, sequence and send timestamp from the protocol
//                                 header, 0 if the datagram is shorter than the header; bit: the
//                                 bit a corruption flipped, counted from the first byte's LSB)
//   t_us=T event=impair on|off last_forward_us=T
#include <arpa/inet.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "impairment.hpp"

using hybridcell::sim::Delivery;
using hybridcell::sim::Impairment;
using hybridcell::sim::ImpairmentConfig;

namespace {

volatile sig_atomic_t g_stop = 0;
volatile sig_atomic_t g_toggles = 0;
void on_signal(int) { g_stop = 1; }
void on_toggle(int) { g_toggles = g_toggles + 1; }

double now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) / 1e6;
}

const char* value(int argc, char** argv, const char* name) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  }
  return nullptr;
}

double number(int argc, char** argv, const char* name, double fallback, double lo, double hi) {
  const char* v = value(argc, argv, name);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v, &end);
  if (end == v || *end != '\0' || d < lo || d > hi) {
    std::fprintf(stderr, "udp_impair: %s must be a number in [%g, %g], got '%s'\n", name, lo, hi, v);
    std::exit(2);
  }
  return d;
}

int udp_socket(std::uint16_t port) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (fd < 0 || bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    std::fprintf(stderr, "udp_impair: cannot bind 127.0.0.1:%u: %s\n", port, std::strerror(errno));
    std::exit(1);
  }
  return fd;
}

struct Pending {
  std::vector<std::uint8_t> bytes;
  bool foreign;
  const char* kind;
  bool corrupted, truncated;
  std::size_t corrupt_bit;
};

bool flag(int argc, char** argv, const char* name) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], name) == 0) return true;
  }
  return false;
}

// protocol/clock.hpp's clock (CLOCK_MONOTONIC µs), written out: the relay reads the frame
// header by its byte offsets and links no protocol library.
long long mono_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1'000'000 + ts.tv_nsec / 1000;
}

// Protocol header fields for the trace: type at byte 3, sequence (LE u32) at bytes 16..19.
void trace_delivery(std::FILE* f, const Pending& p) {
  unsigned type = 0, seq = 0;
  unsigned long long ts = 0;
  if (p.bytes.size() >= 28) {
    type = p.bytes[3];
    seq = static_cast<unsigned>(p.bytes[16]) | (static_cast<unsigned>(p.bytes[17]) << 8) |
          (static_cast<unsigned>(p.bytes[18]) << 16) | (static_cast<unsigned>(p.bytes[19]) << 24);
    for (int i = 7; i >= 0; --i) ts = (ts << 8) | p.bytes[20 + static_cast<std::size_t>(i)];
  }
  std::fprintf(f,
               "t_us=%lld kind=%s corrupted=%d truncated=%d type=%u seq=%u ts_us=%llu len=%zu "
               "bit=%zu\n",
               mono_us(), p.kind, p.corrupted ? 1 : 0, p.truncated ? 1 : 0, type, seq, ts,
               p.bytes.size(), p.corrupted ? p.corrupt_bit : 0);
}

}  // namespace

int main(int argc, char** argv) {
  const auto listen_port = static_cast<std::uint16_t>(number(argc, argv, "--listen", 0, 1, 65535));
  const auto forward_port = static_cast<std::uint16_t>(number(argc, argv, "--forward", 0, 1, 65535));
  if (listen_port == 0 || forward_port == 0) {
    std::fprintf(stderr, "udp_impair: --listen and --forward are required\n");
    return 2;
  }
  ImpairmentConfig c;
  c.drop = number(argc, argv, "--drop", 0, 0, 1);
  c.duplicate = number(argc, argv, "--duplicate", 0, 0, 1);
  c.reorder = number(argc, argv, "--reorder", 0, 0, 1);
  c.corrupt = number(argc, argv, "--corrupt", 0, 0, 1);
  c.truncate = number(argc, argv, "--truncate", 0, 0, 1);
  c.replay = number(argc, argv, "--replay", 0, 0, 1);
  c.foreign = number(argc, argv, "--foreign", 0, 0, 1);
  c.delay_ms = number(argc, argv, "--delay-ms", 0, 0, 60'000);
  c.jitter_ms = number(argc, argv, "--jitter-ms", 0, 0, 60'000);
  c.seed = static_cast<std::uint32_t>(number(argc, argv, "--seed", 1, 0, 4294967295.0));
  const double blackout_after = number(argc, argv, "--blackout-after-ms", -1, -1, 1e9);
  const double duration_s = number(argc, argv, "--duration-s", 0, 0, 1e6);
  const auto bind_forward =
      static_cast<std::uint16_t>(number(argc, argv, "--bind-forward", 0, 0, 65535));

  const char* trace_path = value(argc, argv, "--trace");
  std::FILE* trace = trace_path ? std::fopen(trace_path, "w") : nullptr;
  if (trace_path && !trace) {
    std::fprintf(stderr, "udp_impair: cannot write trace %s: %s\n", trace_path, std::strerror(errno));
    return 2;
  }
  bool impairing = !flag(argc, argv, "--start-clean");
  int toggles_seen = 0;
  long long last_forward_us = 0;

  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  signal(SIGUSR1, on_toggle);
  const int up = udp_socket(listen_port);
  const int down = udp_socket(bind_forward);
  const int stranger = udp_socket(0);
  sockaddr_in target{};
  target.sin_family = AF_INET;
  target.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  target.sin_port = htons(forward_port);
  sockaddr_in client{};
  bool have_client = false;
  std::printf("udp_impair: 127.0.0.1:%u -> 127.0.0.1:%u, seed %u\n", listen_port, forward_port, c.seed);
  std::fflush(stdout);

  Impairment imp(c);
  std::multimap<double, Pending> queue;
  std::uint64_t blacked_out = 0;
  std::vector<std::uint8_t> buf(65536);
  const double t0 = now_ms();
  while (!g_stop && (duration_s == 0 || now_ms() - t0 < duration_s * 1e3)) {
    while (toggles_seen != g_toggles) {
      ++toggles_seen;
      impairing = !impairing;
      if (trace) {
        std::fprintf(trace, "t_us=%lld event=impair %s last_forward_us=%lld\n", mono_us(),
                     impairing ? "on" : "off", last_forward_us);
        std::fflush(trace);
      }
    }
    const double t = now_ms();
    while (!queue.empty() && queue.begin()->first <= t) {
      const Pending& p = queue.begin()->second;
      sendto(p.foreign ? stranger : down, p.bytes.data(), p.bytes.size(), 0,
             reinterpret_cast<const sockaddr*>(&target), sizeof target);
      last_forward_us = mono_us();
      if (trace) {
        trace_delivery(trace, p);
        std::fflush(trace);
      }
      queue.erase(queue.begin());
    }
    int timeout = 50;
    if (!queue.empty()) timeout = std::max(0, static_cast<int>(queue.begin()->first - t));
    pollfd fds[2] = {{up, POLLIN, 0}, {down, POLLIN, 0}};
    if (poll(fds, 2, timeout) <= 0) continue;
    if (fds[0].revents & POLLIN) {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = recvfrom(up, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n >= 0) {
        client = from;
        have_client = true;
        const std::vector<std::uint8_t> d(buf.begin(), buf.begin() + n);
        if (blackout_after >= 0 && now_ms() - t0 >= blackout_after) {
          ++blacked_out;
        } else if (!impairing) {
          queue.emplace(now_ms(), Pending{d, false, "clean", false, false, 0});
        } else {
          for (Delivery& out : imp.process(d)) {
            queue.emplace(
                now_ms() + out.delay_ms,
                Pending{std::move(out.bytes), out.foreign, hybridcell::sim::to_string(out.kind),
                        out.corrupted, out.truncated, out.corrupt_bit});
          }
        }
      }
    }
    if (fds[1].revents & POLLIN) {
      const ssize_t n = recv(down, buf.data(), buf.size(), 0);
      if (n >= 0 && have_client) {
        sendto(up, buf.data(), static_cast<std::size_t>(n), 0,
               reinterpret_cast<const sockaddr*>(&client), sizeof client);
      }
    }
  }
  const auto& k = imp.counters();
  std::printf(
      "{\"in\":%llu,\"out\":%llu,\"dropped\":%llu,\"duplicated\":%llu,\"reordered\":%llu,"
      "\"corrupted\":%llu,\"truncated\":%llu,\"replayed\":%llu,\"foreign\":%llu,"
      "\"blacked_out\":%llu}\n",
      static_cast<unsigned long long>(k.in), static_cast<unsigned long long>(k.out),
      static_cast<unsigned long long>(k.dropped), static_cast<unsigned long long>(k.duplicated),
      static_cast<unsigned long long>(k.reordered), static_cast<unsigned long long>(k.corrupted),
      static_cast<unsigned long long>(k.truncated), static_cast<unsigned long long>(k.replayed),
      static_cast<unsigned long long>(k.foreign), static_cast<unsigned long long>(blacked_out));
  if (trace) std::fclose(trace);
  return 0;
}
