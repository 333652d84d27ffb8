// Host side of the motion channel: a TCP client that sends jobs and receives status lines
// (motion_job.hpp has the message format). Blocking with explicit timeouts; runs on the
// planner host, never in the safety loop. Bad or oversized lines from the controller are
// reported as kBadMessage and skipped; the connection stays usable.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/hw/motion_job.hpp"

namespace hybridcell::hw {

enum class MotionStatusCode : std::uint8_t {
  kOk = 0,
  kTimeout,       // nothing within the timeout
  kDisconnected,  // not connected, or the controller closed the connection
  kBadMessage,    // a line that does not parse (see last_error())
  kConnectFailed,
};
const char* to_string(MotionStatusCode c);

class MotionClient {
 public:
  MotionClient() = default;
  ~MotionClient();
  MotionClient(const MotionClient&) = delete;
  MotionClient& operator=(const MotionClient&) = delete;

  [[nodiscard]] MotionStatusCode connect(const std::string& host, std::uint16_t port,
                                         int timeout_ms);
  void close();
  bool connected() const { return fd_ >= 0; }

  [[nodiscard]] MotionStatusCode send(const MotionJob& job);
  // Sends a kuka_sim fault request (test seam; a real controller rejects it).
  [[nodiscard]] MotionStatusCode send_fault(const FaultRequest& fault);
  // Waits up to timeout_ms for the next status line.
  [[nodiscard]] MotionStatusCode receive(int timeout_ms, MotionStatus* status);
  // Receives until a status for `job_id` in one of the final states (done/aborted/rejected)
  // arrives, or the timeout passes.
  [[nodiscard]] MotionStatusCode wait_final(std::uint32_t job_id, int timeout_ms,
                                            MotionStatus* status);

  const std::string& last_error() const { return last_error_; }

 private:
  MotionStatusCode send_line(const std::string& line);

  int fd_ = -1;
  std::string buffer_;
  std::string last_error_;
};

}  // namespace hybridcell::hw
