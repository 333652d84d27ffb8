#include "log_ring.hpp"

#include <sched.h>
#include <time.h>

namespace hybridcell::safety::app {

LogRing::LogRing() : slots_(std::make_unique<Slot[]>(kSlots)) {}

// printf-style on purpose: the format attribute in the header lets the compiler check every
// call's arguments against its format, which a parameter pack would not.
// NOLINTNEXTLINE(cert-dcl50-cpp)
bool LogRing::printf(const char* fmt, ...) {
  const std::uint64_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kSlots) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  Slot& s = slots_[head % kSlots];
  va_list args;
  va_start(args, fmt);
  const int n = std::vsnprintf(s.text, kLineBytes, fmt, args);
  va_end(args);
  std::size_t len = n < 0 ? 0 : static_cast<std::size_t>(n);
  if (len >= kLineBytes) {  // cut: keep the line a line
    len = kLineBytes - 1;
    s.text[len - 1] = '\n';
  }
  s.length = static_cast<std::uint16_t>(len);
  head_.store(head + 1, std::memory_order_release);
  return true;
}

std::size_t LogRing::drain(std::FILE* out) {
  const std::uint64_t head = head_.load(std::memory_order_acquire);
  std::uint64_t tail = tail_.load(std::memory_order_relaxed);
  const std::size_t lines = static_cast<std::size_t>(head - tail);
  for (; tail != head; ++tail) {
    const Slot& s = slots_[tail % kSlots];
    if (std::fwrite(s.text, 1, s.length, out) != s.length) ++write_failures_;
    // Each slot goes back as soon as it is written, so a slow write frees the ring gradually.
    tail_.store(tail + 1, std::memory_order_release);
  }
  const std::uint64_t dropped = dropped_.load(std::memory_order_relaxed);
  if (dropped != reported_dropped_) {
    std::fprintf(out, "safety_mcu: event=log_dropped lines=%llu total=%llu\n",
                 static_cast<unsigned long long>(dropped - reported_dropped_),
                 static_cast<unsigned long long>(dropped));
    reported_dropped_ = dropped;
  }
  std::fflush(out);
  return lines;
}

LogWriter::LogWriter(LogRing* ring, std::FILE* out, unsigned period_ms)
    : ring_(ring), out_(out), period_ms_(period_ms) {
  pthread_attr_t attr;
  if (pthread_attr_init(&attr) != 0) return;
  sched_param normal{};
  normal.sched_priority = 0;
  const bool configured = pthread_attr_setstacksize(&attr, std::size_t{256} * 1024) == 0 &&
                          pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED) == 0 &&
                          pthread_attr_setschedpolicy(&attr, SCHED_OTHER) == 0 &&
                          pthread_attr_setschedparam(&attr, &normal) == 0;
  started_ = configured && pthread_create(&thread_, &attr, &LogWriter::run, this) == 0;
  pthread_attr_destroy(&attr);
}

void* LogWriter::run(void* self) {
  auto* w = static_cast<LogWriter*>(self);
  const timespec pause{0, static_cast<long>(w->period_ms_) * 1'000'000L};
  while (w->running_.load(std::memory_order_acquire)) {
    w->ring_->drain(w->out_);
    nanosleep(&pause, nullptr);
  }
  return nullptr;
}

LogWriter::~LogWriter() { stop(); }

void LogWriter::stop() {
  running_.store(false, std::memory_order_release);
  if (started_) {
    pthread_join(thread_, nullptr);
    started_ = false;
  }
  ring_->drain(out_);
}

}  // namespace hybridcell::safety::app
