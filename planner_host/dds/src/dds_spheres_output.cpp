#include "hybridcell/dds_input/dds_spheres_output.hpp"

namespace hybridcell::dds_input {

DdsSpheresOutput::DdsSpheresOutput(std::uint32_t domain_id) : participant_(domain_id) {
  const dds_entity_t topic = dds::create_spheres_topic(participant_.handle());
  writer_ = dds::create_spheres_writer(participant_.handle(), topic);
}

bool DdsSpheresOutput::publish(const protocol::HumanSpheres& spheres) {
  dds::to_sample(spheres, &storage_, &sample_);
  if (dds_write(writer_, &sample_) < 0) {
    ++failed_;
    return false;
  }
  ++written_;
  return true;
}

}  // namespace hybridcell::dds_input
