#include "hardwired_stop.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace hybridcell::safety::app {

HardwiredStop::~HardwiredStop() {
  if (fd_ >= 0) ::close(fd_);
}

bool HardwiredStop::open(const std::string& path, std::string* error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    *error = "hardwired_stop_file '" + path + "': " + std::strerror(errno);
    return false;
  }
  fd_ = fd;
  stopped_ = true;  // so that the first set(false) writes
  if (!set(false)) {
    *error = "hardwired_stop_file '" + path + "': cannot write: " + std::strerror(errno);
    return false;
  }
  return true;
}

bool HardwiredStop::set(bool stop) {
  if (fd_ < 0 || stop == stopped_) return true;
  const char* v = stop ? "0\n" : "1\n";
  if (::pwrite(fd_, v, 2, 0) != 2) {
    ++failures_;
    return false;
  }
  stopped_ = stop;
  return true;
}

}  // namespace hybridcell::safety::app
