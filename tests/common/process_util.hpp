// Helpers for tests that run the project's executables as real processes: spawn with stdout to
// a file, wait, read the file back, find a free loopback UDP port. Test-only; POSIX.
#pragma once

#include <fcntl.h>
#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace hybridcell::test {

// Starts args[0] with args, stdout into `out_path`; returns the pid, or -1.
inline pid_t spawn_to_file(const std::vector<std::string>& args, const std::string& out_path) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Exit code of `pid`, or -1 if it did not exit normally.
inline int wait_exit(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A port on 127.0.0.1 that was free a moment ago (the kernel's choice for port 0);
// `type` is SOCK_DGRAM or SOCK_STREAM.
inline int free_loopback_port(int type) {
  const int fd = socket(AF_INET, type, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

inline std::uint16_t free_udp_port() {
  return static_cast<std::uint16_t>(free_loopback_port(SOCK_DGRAM));
}

// Factor on wall-clock bounds in tests: 1 on real hardware; the qemu VM (software emulation,
// several times slower than the host and sharing its cores) and the ThreadSanitizer variant
// (tests/sanitize/run_variant.sh) set HC_TIMING_SLACK. It scales a bound, never removes it.
// Latency targets themselves are measured by the benches, not by these bounds.
inline double timing_slack() {
  const char* env = std::getenv("HC_TIMING_SLACK");
  const double v = env != nullptr ? std::atof(env) : 1.0;
  return v >= 1.0 ? v : 1.0;
}

inline void sleep_ms(long ms) {
  timespec ts{ms / 1000, (ms % 1000) * 1'000'000};
  nanosleep(&ts, nullptr);
}

// The operator panel, written from docs/safety.md "Reset and start" rather than with
// safety_mcu's own client: one datagram with the word to safety_mcu's control socket.
inline bool operator_command(const std::string& socket_path, const std::string& word) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (socket_path.size() >= sizeof(a.sun_path)) return false;
  std::memcpy(a.sun_path, socket_path.c_str(), socket_path.size() + 1);
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const ssize_t n = sendto(fd, word.data(), word.size(), 0, reinterpret_cast<sockaddr*>(&a),
                           sizeof(a));
  close(fd);
  return n == static_cast<ssize_t>(word.size());
}

// An operator's reset and then, one loop period later, the separate start.
inline void operator_reset_and_start(const std::string& socket_path) {
  (void)operator_command(socket_path, "reset");
  sleep_ms(50);
  (void)operator_command(socket_path, "start");
}

}  // namespace hybridcell::test
