// The local reset and start inputs of safety_mcu (issue 18, defect 5). A Unix datagram socket at
// a configured path; each datagram is one command, the text "reset" or "start" (an optional
// trailing newline). The kernel attaches the sender's credentials (SCM_CREDENTIALS, which an
// unprivileged sender cannot forge), and a command counts only when it comes from the one
// configured user: another user's command, an unknown word or a datagram without credentials is
// refused and counted. The socket file is created with mode 0660 and removed on close.
//
// IEC 60204-1 wants the reset to be a deliberate, local act: this socket is for the operator
// panel on the industrial PC. On a KR C4 the reset button can be wired to the controller instead
// (docs/safety.md, "Reset and start").
//
// open() may allocate and fails with a message; poll() is non-blocking, allocation-free and
// reads at most kMaxCommandsPerPoll datagrams. Not thread-safe. Owns its descriptor.
#pragma once

#include <cstdint>
#include <string>

namespace hybridcell::safety::app {

inline constexpr std::size_t kMaxCommandsPerPoll = 8;

struct ControlCommands {
  bool reset = false;  // at least one authorised "reset" since the last poll
  bool start = false;  // at least one authorised "start" since the last poll
};

struct ControlCounters {
  std::uint32_t accepted = 0;
  std::uint32_t refused_user = 0;     // credentials of another user, or none
  std::uint32_t refused_command = 0;  // neither "reset" nor "start"
};

class ControlSocket {
 public:
  ControlSocket() = default;
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  // Binds `path` (a stale socket file there is replaced) for commands from user `uid`.
  // False with `*error` naming the path and the reason.
  [[nodiscard]] bool open(const std::string& path, std::uint32_t uid, std::string* error);
  bool is_open() const { return fd_ >= 0; }

  // The commands that arrived since the last call; none when not open.
  ControlCommands poll();

  const ControlCounters& counters() const { return counters_; }

 private:
  int fd_ = -1;
  std::uint32_t uid_ = 0;
  std::string path_;
  ControlCounters counters_;
};

// Client side, for the operator panel and tests: sends `command` to the socket at `path`.
// False with `*error` on failure. Blocking for at most one local send.
[[nodiscard]] bool send_control_command(const std::string& path, const std::string& command,
                                        std::string* error);

}  // namespace hybridcell::safety::app
