// libFuzzer target: one line of the motion-job channel (EKI-style XML, docs/kuka-deployment.md)
// through parse_message, as kuka_sim and the host's motion client read it. Accepted jobs and
// status messages must be within the documented bounds and re-encode to a message that parses
// to the same thing; a refusal must name the problem.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "hybridcell/hw/motion_job.hpp"

using namespace hybridcell::hw;

namespace {

void check_job(const MotionJob& job) {
  if (job.points.size() > kMaxWaypoints) __builtin_trap();
  if (job.type != JobType::kAbort && job.points.empty()) __builtin_trap();
  if (job.joint_count > hybridcell::safety::kMaxRobotJoints) __builtin_trap();
  for (const Waypoint& w : job.points) {
    if (!(w.speed > 0.0 && w.speed <= 1.0)) __builtin_trap();
    for (std::size_t j = 0; j < job.joint_count; ++j) {
      if (!std::isfinite(w.q[j])) __builtin_trap();
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The channel splits its stream at newlines, so a message never holds one.
  if (text.find('\n') != std::string_view::npos) return 0;
  MotionJob job;
  MotionStatus status;
  FaultRequest fault;
  std::string error;
  const MessageKind kind = parse_message(text, &job, &status, &fault, &error);
  MotionJob job2;
  MotionStatus status2;
  switch (kind) {
    case MessageKind::kInvalid:
      if (error.empty()) __builtin_trap();
      break;
    case MessageKind::kJob:
      check_job(job);
      if (parse_message(encode_job(job), &job2, &status2, &fault, &error) != MessageKind::kJob)
        __builtin_trap();
      if (job2.id != job.id || job2.type != job.type || job2.part != job.part ||
          job2.points.size() != job.points.size() || job2.joint_count != job.joint_count)
        __builtin_trap();
      for (std::size_t i = 0; i < job.points.size(); ++i) {
        if (job2.points[i].q != job.points[i].q || job2.points[i].speed != job.points[i].speed)
          __builtin_trap();
      }
      break;
    case MessageKind::kStatus:
      if (status.joint_count > hybridcell::safety::kMaxRobotJoints) __builtin_trap();
      if (parse_message(encode_status(status), &job2, &status2, &fault, &error) !=
          MessageKind::kStatus)
        __builtin_trap();
      if (status2.job_id != status.job_id || status2.state != status.state ||
          status2.message != status.message || status2.joint_count != status.joint_count ||
          status2.q != status.q)
        __builtin_trap();
      break;
    case MessageKind::kFault:
      break;
  }
  return 0;
}
