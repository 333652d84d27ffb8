#include "realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace hybridcell::safety::app {
namespace {

// Touches this much stack now so the cyclic path never takes a page fault on it.
constexpr std::size_t kStackPrefaultBytes = std::size_t{256} * 1024;

void prefault_stack() {
  volatile unsigned char buf[kStackPrefaultBytes];
  for (std::size_t i = 0; i < kStackPrefaultBytes; i += 4096) buf[i] = 0;
  // buf[0] was written by the loop; cppcheck 2.10 does not see it (false positive).
  // cppcheck-suppress uninitvar
  (void)buf[0];
}

}  // namespace

std::string apply_realtime(const RealtimeRequest& r) {
  std::string notes;
  if (r.lock_memory) {
    if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
      notes += std::string("mlockall refused (") + std::strerror(errno) +
               "): running with pageable memory\n";
    }
  }
  if (r.priority > 0) {
    sched_param sp{};
    sp.sched_priority = r.priority;
    if (const int rc = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &sp); rc != 0) {
      notes += std::string("SCHED_FIFO priority ") + std::to_string(r.priority) + " refused (" +
               std::strerror(rc) + "): running with the default scheduler\n";
    }
  }
  if (r.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(static_cast<unsigned>(r.cpu), &set);
    if (const int rc = ::pthread_setaffinity_np(::pthread_self(), sizeof set, &set); rc != 0) {
      notes += std::string("pinning to CPU ") + std::to_string(r.cpu) + " refused (" +
               std::strerror(rc) + "): running unpinned\n";
    }
  }
  prefault_stack();
  return notes;
}

}  // namespace hybridcell::safety::app
