// safety_ctl: the operator's reset and start for safety_mcu, through its control socket.
//
//   safety_ctl --socket PATH reset|start
//
// safety_mcu takes the command only from its configured control_uid. A reset clears a latched
// FAULT (when no fault cause remains); motion then needs a separate start. Exit 0 when sent,
// 2 on bad usage or when the socket cannot be reached.
#include <cstdio>
#include <string>

#include "control_socket.hpp"

namespace {

int usage(const char* why) {
  std::fprintf(stderr,
               "safety_ctl: %s\nusage: safety_ctl --socket PATH reset|start\n"
               "  reset  clear a latched FAULT (the robot stays stopped)\n"
               "  start  allow motion after a reset\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path, command;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::printf("usage: safety_ctl --socket PATH reset|start\n");
      return 0;
    }
    if (a == "--socket" && i + 1 < argc) {
      path = argv[++i];
    } else if ((a == "reset" || a == "start") && command.empty()) {
      command = a;
    } else {
      return usage(("unknown argument '" + a + "'").c_str());
    }
  }
  if (path.empty() || command.empty()) return usage("needs --socket PATH and a command");
  std::string error;
  if (!hybridcell::safety::app::send_control_command(path, command, &error)) {
    std::fprintf(stderr, "safety_ctl: %s\n", error.c_str());
    return 2;
  }
  return 0;
}
