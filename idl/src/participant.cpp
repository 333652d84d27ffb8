#include "hybridcell/dds/participant.hpp"

namespace hybridcell::dds {

std::string dds_error_text(const std::string& what, dds_return_t rc) {
  return what + ": " + dds_strretcode(rc) + " (" + std::to_string(rc) + ")";
}

dds_entity_t check(dds_entity_t rc, const std::string& what) {
  if (rc < 0) throw DdsError(dds_error_text(what, rc));
  return rc;
}

Participant::Participant(std::uint32_t domain_id)
    : participant_(check(dds_create_participant(domain_id, nullptr, nullptr),
                         "dds_create_participant(domain " + std::to_string(domain_id) + ")")) {}

Participant::~Participant() { (void)dds_delete(participant_); }

}  // namespace hybridcell::dds
