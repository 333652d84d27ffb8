// The separate stop output of safety_mcu (issue 19 §3): when a commanded stop is not obeyed,
// the fieldbus is not trusted and this output opens the controller's hardwired safe stop. On a
// KR C4 it is a digital output of the industrial PC wired into a safe input of X11 (docs/safety.md
// "Stop-effect monitoring"); here it is a value file such as a sysfs GPIO line
// (`/sys/class/gpio/gpioN/value`) or, in simulation, a file kuka_sim reads (`--x11-file`).
// "1" = circuit closed (released), "0" = open (stop 0). Written at start ("1") and on change only.
//
// open() may allocate and fails with a message; set() is one pwrite of two bytes, never
// allocates, never throws. Owns its descriptor. Not thread-safe.
#pragma once

#include <string>

namespace hybridcell::safety::app {

class HardwiredStop {
 public:
  HardwiredStop() = default;
  ~HardwiredStop();
  HardwiredStop(const HardwiredStop&) = delete;
  HardwiredStop& operator=(const HardwiredStop&) = delete;

  // Opens (creating a plain file when none exists) and writes "1". False with `*error`.
  [[nodiscard]] bool open(const std::string& path, std::string* error);
  bool is_open() const { return fd_ >= 0; }
  // Opens the circuit (stop = true) or closes it; writes only on change. False when the write
  // failed (counted); the caller treats that as a fault of the output.
  bool set(bool stop);
  unsigned failures() const { return failures_; }

 private:
  int fd_ = -1;
  bool stopped_ = false;
  unsigned failures_ = 0;
};

}  // namespace hybridcell::safety::app
