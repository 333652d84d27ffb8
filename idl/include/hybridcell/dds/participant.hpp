// Owning handles for Cyclone DDS entities (C API): a participant on one domain, and the
// participant-scoped helpers both ends of the perception side need. Deleting the participant
// deletes every entity created under it (Cyclone's rule), so one handle owns a whole node.
// Not thread-safe to construct or destroy; Cyclone's calls on the entities are thread-safe.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

#include <dds/dds.h>

namespace hybridcell::dds {

// Thrown by the constructors below: `what()` names the entity and Cyclone's error text.
// Configuration time only; nothing in a node's cyclic path throws.
class DdsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Participant {
 public:
  // domain_id: 0..230 (DDS port mapping). Cyclone reads CYCLONEDDS_URI for its network settings.
  explicit Participant(std::uint32_t domain_id);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  [[nodiscard]] dds_entity_t handle() const { return participant_; }

 private:
  dds_entity_t participant_ = 0;
};

// `what`: the call and its return code, for DdsError texts and logs.
std::string dds_error_text(const std::string& what, dds_return_t rc);
// Throws DdsError(dds_error_text(what, rc)) when rc < 0 (a negative entity handle is an error
// code too); returns rc otherwise.
dds_entity_t check(dds_entity_t rc, const std::string& what);

}  // namespace hybridcell::dds
