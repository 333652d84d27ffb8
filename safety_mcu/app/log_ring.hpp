// Log lines of the cyclic path, written by another thread. A write() to a log file can block for
// milliseconds (the kernel throttles writers while another process fills the page cache), so the
// cycle never writes itself: it formats a line into a slot of a ring preallocated at start-up,
// and LogWriter's thread, at normal priority, writes the ready slots to the FILE and flushes.
//
// One producer (the cycle) and one consumer (the writer); lock-free, no allocation and no system
// call on the producer side. A full ring drops the line and counts it; the writer reports the
// count in a line of its own (`safety_mcu: event=log_dropped lines=N total=M`) once it catches up,
// so a log with a gap says so. Lines longer than kLineBytes - 1 are cut (and still end in '\n').
#pragma once

#include <atomic>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <pthread.h>

#include <memory>

namespace hybridcell::safety::app {

class LogRing {
 public:
  static constexpr std::size_t kSlots = 512;       // about 2 s of one line per 4 ms cycle
  static constexpr std::size_t kLineBytes = 448;   // the longest line (report) is about 330

  LogRing();  // allocates the slots (kSlots * kLineBytes, about 230 kB)

  // Producer (the cyclic path): one line into the next free slot; false if the ring was full
  // (the line is dropped and counted). Never blocks, never allocates.
  bool printf(const char* fmt, ...) __attribute__((format(printf, 2, 3)));

  // Consumer: writes every ready line to `out` in order, then the drop notice if lines were
  // dropped since the last call, and flushes. Returns the number of lines written. May block in
  // write(): only LogWriter's thread (or the main thread once the cycle has stopped) calls it.
  std::size_t drain(std::FILE* out);

  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  // Lines the FILE refused (disk full, closed pipe), counted by the consumer; read it once the
  // writer has stopped.
  std::uint64_t write_failures() const { return write_failures_; }

 private:
  struct Slot {
    std::uint16_t length;
    char text[kLineBytes];
  };
  std::unique_ptr<Slot[]> slots_;
  std::atomic<std::uint64_t> head_{0};  // next slot the producer fills
  std::atomic<std::uint64_t> tail_{0};  // next slot the consumer writes
  std::atomic<std::uint64_t> dropped_{0};
  std::uint64_t reported_dropped_ = 0;  // consumer only
  std::uint64_t write_failures_ = 0;    // consumer only
};

// The thread that drains a LogRing into a FILE every `period_ms`, at SCHED_OTHER whatever its
// creator runs at, on a 256 kB stack (mlockall makes a thread's whole stack resident: the default
// 8 MB would be 8 MB of locked memory). stop() drains what is left. `started()` is false if the
// thread could not be created; then nothing is written until stop().
class LogWriter {
 public:
  LogWriter(LogRing* ring, std::FILE* out, unsigned period_ms = 5);
  bool started() const { return started_; }
  ~LogWriter();  // stop()
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  void stop();

 private:
  LogRing* ring_;
  std::FILE* out_;
  unsigned period_ms_;
  std::atomic<bool> running_{true};
  pthread_t thread_{};
  bool started_ = false;
  static void* run(void* self);
};

}  // namespace hybridcell::safety::app
