#include "hybridcell/dds/scan_topic.hpp"

#include <cmath>
#include <cstring>
#include <memory>

#include "hybridcell/dds/time_msg.hpp"

namespace hybridcell::dds {
namespace {

constexpr std::uint8_t kFloat32 = 7;  // sensor_msgs/PointField FLOAT32

std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> scan_qos() {
  std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> qos(dds_create_qos(), dds_delete_qos);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, static_cast<std::int32_t>(kMaxScanAnswer));
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  return qos;
}

void set_fields(DepthScanStorage* st, DepthScanSample* out) {
  const char axes[3] = {'x', 'y', 'z'};
  for (std::uint32_t k = 0; k < 3; ++k) {
    st->names[k][0] = axes[k];
    st->names[k][1] = '\0';
    st->fields[k] = {st->names[k], 4 * k, kFloat32, 1};
  }
  out->cloud.fields._maximum = 3;
  out->cloud.fields._length = 3;
  out->cloud.fields._buffer = st->fields;
  out->cloud.fields._release = false;
}

}  // namespace

bool valid_control_point_name(const std::string& cp) {
  if (cp.empty() || cp.size() > 32) return false;
  for (char c : cp) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

std::string scan_request_topic_name(const std::string& cp) {
  return "rt/hybridcell/" + cp + "/scan_request";
}
std::string depth_scan_topic_name(const std::string& cp) {
  return "rt/hybridcell/" + cp + "/depth_scans";
}

void to_sample(const float* xyz, std::uint32_t n, const Eigen::Vector3d& viewpoint,
               std::uint64_t stamp_us, std::uint32_t seq, std::uint16_t index, std::uint16_t count,
               const char* frame_id, DepthScanStorage* st, DepthScanSample* out) {
  std::memset(out, 0, sizeof *out);
  out->request_seq = seq;
  out->index = index;
  out->count = count;
  st->frame_id[0] = '\0';
  std::strncat(st->frame_id, frame_id, sizeof st->frame_id - 1);
  out->error = st->frame_id + std::strlen(st->frame_id);  // the empty string at its end
  out->viewpoint = {viewpoint.x(), viewpoint.y(), viewpoint.z()};
  out->cloud.header.stamp = to_time_msg(stamp_us);
  out->cloud.header.frame_id = st->frame_id;
  out->cloud.height = 1;
  out->cloud.width = n;
  set_fields(st, out);
  out->cloud.is_bigendian = false;
  out->cloud.point_step = 12;
  out->cloud.row_step = 12 * n;
  out->cloud.data._maximum = 12 * n;
  out->cloud.data._length = 12 * n;
  // The sample only reads the buffer; the IDL's C binding has no const sequences.
  out->cloud.data._buffer = reinterpret_cast<std::uint8_t*>(const_cast<float*>(xyz));
  out->cloud.data._release = false;
  out->cloud.is_dense = true;
}

void error_sample(std::uint32_t seq, const char* error, DepthScanStorage* st,
                  DepthScanSample* out) {
  to_sample(nullptr, 0, Eigen::Vector3d::Zero(), 0, seq, 0, 0, "", st, out);
  out->error = const_cast<char*>(error);
}

const char* to_string(CloudCheck c) {
  switch (c) {
    case CloudCheck::kOk:
      return "ok";
    case CloudCheck::kBadLayout:
      return "not an x, y, z FLOAT32 little-endian cloud";
    case CloudCheck::kBadLength:
      return "data shorter than its rows and points say";
    case CloudCheck::kTooManyPoints:
      return "more points than a scan may have";
  }
  return "invalid";
}

CloudCheck from_sample(const DepthScanSample& s, std::vector<Eigen::Vector3d>* points,
                       std::size_t* dropped_non_finite) {
  const auto& c = s.cloud;
  if (c.is_bigendian || c.point_step < 12 || c.fields._buffer == nullptr)
    return CloudCheck::kBadLayout;
  std::uint32_t found = 0;
  const char axes[3] = {'x', 'y', 'z'};
  for (std::uint32_t f = 0; f < c.fields._length; ++f) {
    const sensor_msgs_msg_dds__PointField_& pf = c.fields._buffer[f];
    for (std::uint32_t k = 0; k < 3; ++k) {
      if (pf.name != nullptr && pf.name[0] == axes[k] && pf.name[1] == '\0') {
        if (pf.offset != 4 * k || pf.datatype != kFloat32 || pf.count != 1) {
          return CloudCheck::kBadLayout;
        }
        found |= 1U << k;
      }
    }
  }
  if (found != 7) return CloudCheck::kBadLayout;
  const std::uint64_t n = static_cast<std::uint64_t>(c.width) * c.height;
  if (n > kMaxScanPoints) return CloudCheck::kTooManyPoints;
  if (static_cast<std::uint64_t>(c.row_step) < static_cast<std::uint64_t>(c.width) * c.point_step ||
      static_cast<std::uint64_t>(c.data._length) <
          static_cast<std::uint64_t>(c.row_step) * c.height ||
      (n > 0 && c.data._buffer == nullptr)) {
    return CloudCheck::kBadLength;
  }
  points->reserve(points->size() + n);
  for (std::uint32_t row = 0; row < c.height; ++row) {
    for (std::uint32_t col = 0; col < c.width; ++col) {
      const std::uint8_t* p = c.data._buffer + static_cast<std::size_t>(row) * c.row_step +
                              static_cast<std::size_t>(col) * c.point_step;
      float v[3];
      std::memcpy(v, p, sizeof v);
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
        ++*dropped_non_finite;
        continue;
      }
      points->emplace_back(v[0], v[1], v[2]);
    }
  }
  return CloudCheck::kOk;
}

dds_entity_t create_scan_request_topic(dds_entity_t participant, const std::string& cp) {
  const std::string name = scan_request_topic_name(cp);
  return check(dds_create_topic(participant, &hybridcell_msgs_msg_dds__ScanRequest__desc,
                                name.c_str(), nullptr, nullptr),
               "dds_create_topic(" + name + ")");
}

dds_entity_t create_depth_scan_topic(dds_entity_t participant, const std::string& cp) {
  const std::string name = depth_scan_topic_name(cp);
  return check(dds_create_topic(participant, &hybridcell_msgs_msg_dds__DepthScan__desc,
                                name.c_str(), nullptr, nullptr),
               "dds_create_topic(" + name + ")");
}

dds_entity_t create_scan_writer(dds_entity_t participant, dds_entity_t topic) {
  const auto q = scan_qos();
  return check(dds_create_writer(participant, topic, q.get(), nullptr), "dds_create_writer(scan)");
}

dds_entity_t create_scan_reader(dds_entity_t participant, dds_entity_t topic) {
  const auto q = scan_qos();
  return check(dds_create_reader(participant, topic, q.get(), nullptr), "dds_create_reader(scan)");
}

}  // namespace hybridcell::dds
