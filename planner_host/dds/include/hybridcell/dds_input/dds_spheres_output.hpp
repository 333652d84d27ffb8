// The fused spheres on DDS for viewers (issue 25, docs/distributed.md): planner_host with
// --dds-domain N writes every publication of its tracker to rt/hybridcell/humans/spheres
// (spheres_topic.hpp), so RViz2 or Foxglove on a ROS 2 system with Cyclone DDS see the people as
// the safety loop does. Viewers only: safety_mcu hears spheres over the black-channel UDP protocol
// alone, and a failed write here changes nothing there (it is counted, never thrown).
//
// Owns its participant (Cyclone allows several per process). publish() is for one thread (the
// tracker's): it converts into storage owned here and calls dds_write, best-effort, which does not
// wait for readers; no allocation of ours per call. The constructor throws dds::DdsError naming
// the entity that could not be created.
#pragma once

#include <cstdint>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell/dds/spheres_topic.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::dds_input {

class DdsSpheresOutput {
 public:
  explicit DdsSpheresOutput(std::uint32_t domain_id);
  DdsSpheresOutput(const DdsSpheresOutput&) = delete;
  DdsSpheresOutput& operator=(const DdsSpheresOutput&) = delete;

  // False when Cyclone refused the write (counted in failed_writes()).
  bool publish(const protocol::HumanSpheres& spheres);
  [[nodiscard]] std::uint64_t written() const { return written_; }
  [[nodiscard]] std::uint64_t failed_writes() const { return failed_; }

 private:
  dds::Participant participant_;
  dds_entity_t writer_ = 0;
  dds::SpheresStorage storage_{};
  dds::SpheresSample sample_{};
  std::uint64_t written_ = 0;
  std::uint64_t failed_ = 0;
};

}  // namespace hybridcell::dds_input
