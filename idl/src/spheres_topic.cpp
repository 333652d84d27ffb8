#include "hybridcell/dds/spheres_topic.hpp"

#include <algorithm>
#include <cstring>
#include <memory>

#include "hybridcell/dds/time_msg.hpp"

namespace hybridcell::dds {
namespace {

std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> spheres_qos() {
  std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> qos(dds_create_qos(), dds_delete_qos);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  return qos;
}

}  // namespace

void to_sample(const protocol::HumanSpheres& in, SpheresStorage* storage, SpheresSample* out) {
  std::memcpy(storage->frame_id, "cell", 5);
  out->header.stamp = to_time_msg(in.capture_time_us);
  out->header.frame_id = storage->frame_id;
  const std::size_t humans = std::min<std::size_t>(in.human_count, protocol::kMaxHumans);
  for (std::size_t h = 0; h < humans; ++h) {
    const protocol::Human& hu = in.humans[h];
    hybridcell_msgs_msg_dds__Human_& o = storage->humans[h];
    o.id = hu.id;
    o.state = static_cast<std::uint8_t>(hu.state);
    const std::size_t n = std::min<std::size_t>(hu.sphere_count, protocol::kMaxSpheresPerHuman);
    for (std::size_t k = 0; k < n; ++k) {
      const protocol::Sphere& s = hu.spheres[k];
      storage->spheres[h][k] = {
          {static_cast<double>(s.x), static_cast<double>(s.y), static_cast<double>(s.z)},
          s.radius,
          static_cast<float>(s.quality) / 255.0F};
    }
    o.spheres._maximum = static_cast<std::uint32_t>(protocol::kMaxSpheresPerHuman);
    o.spheres._length = static_cast<std::uint32_t>(n);
    o.spheres._buffer = storage->spheres[h];
    o.spheres._release = false;
  }
  out->humans._maximum = static_cast<std::uint32_t>(protocol::kMaxHumans);
  out->humans._length = static_cast<std::uint32_t>(humans);
  out->humans._buffer = storage->humans;
  out->humans._release = false;
  out->tracking_uncertainty = static_cast<float>(in.tracking_uncertainty_mm) * 1e-3F;
}

dds_entity_t create_spheres_topic(dds_entity_t participant) {
  return check(dds_create_topic(participant, &hybridcell_msgs_msg_dds__HumanSpheres__desc,
                                kSpheresTopicName, nullptr, nullptr),
               std::string("dds_create_topic(") + kSpheresTopicName + ")");
}

dds_entity_t create_spheres_writer(dds_entity_t participant, dds_entity_t topic) {
  const auto q = spheres_qos();
  return check(dds_create_writer(participant, topic, q.get(), nullptr),
               "dds_create_writer(spheres)");
}

dds_entity_t create_spheres_reader(dds_entity_t participant, dds_entity_t topic) {
  const auto q = spheres_qos();
  return check(dds_create_reader(participant, topic, q.get(), nullptr),
               "dds_create_reader(spheres)");
}

}  // namespace hybridcell::dds
