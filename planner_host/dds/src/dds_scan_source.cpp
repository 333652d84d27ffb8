#include "hybridcell/dds_input/dds_scan_source.hpp"

#include <chrono>
#include <stdexcept>
#include <thread>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell/dds/scan_topic.hpp"
#include "hybridcell/dds/time_msg.hpp"

namespace hybridcell::dds_input {

struct DdsScanSource::Impl {
  struct Point {
    std::string name;
    dds_entity_t requests = 0, answers = 0, waitset = 0;
  };
  explicit Impl(std::uint32_t domain) : participant(domain) {}
  dds::Participant participant;
  std::vector<Point> points;
};

DdsScanSource::DdsScanSource(std::uint32_t domain_id,
                             const std::vector<std::string>& control_points)
    : impl_(std::make_unique<Impl>(domain_id)) {
  const dds_entity_t p = impl_->participant.handle();
  for (const std::string& cp : control_points) {
    if (!dds::valid_control_point_name(cp))
      throw std::invalid_argument("control point name \"" + cp +
                                  "\" cannot be a DDS topic component (1..32 of a-z, 0-9, _)");
    Impl::Point pt;
    pt.name = cp;
    pt.requests = dds::create_scan_writer(p, dds::create_scan_request_topic(p, cp));
    pt.answers = dds::create_scan_reader(p, dds::create_depth_scan_topic(p, cp));
    pt.waitset = dds::check(dds_create_waitset(p), "dds_create_waitset(" + cp + ")");
    const dds_entity_t rc = dds::check(dds_create_readcondition(pt.answers, DDS_ANY_STATE),
                                       "dds_create_readcondition(" + cp + ")");
    dds::check(dds_waitset_attach(pt.waitset, rc, 0), "dds_waitset_attach(" + cp + ")");
    impl_->points.push_back(pt);
  }
}

DdsScanSource::~DdsScanSource() = default;  // the participant deletes every entity under it

DdsScanAnswer DdsScanSource::request(const std::string& cp, int frames, int timeout_ms) {
  DdsScanAnswer a;
  const Impl::Point* pt = nullptr;
  for (const Impl::Point& p : impl_->points) {
    if (p.name == cp) pt = &p;
  }
  if (pt == nullptr) {
    a.error = cp + ": not a control point of the DDS scan source";
    return a;
  }
  if (frames < 1 || frames > dds::kMaxScanFrames) {
    a.error = cp + ": " + std::to_string(frames) + " frames asked, 1.." +
              std::to_string(dds::kMaxScanFrames) + " allowed";
    return a;
  }
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  const auto left_ns = [&] {
    return std::max<std::int64_t>(
        0, std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now()).count());
  };
  // A request written before the node's reader matched would go nowhere (volatile).
  dds_publication_matched_status_t matched{};
  while ((dds_get_publication_matched_status(pt->requests, &matched), matched.current_count == 0)) {
    if (left_ns() == 0) {
      a.error = cp + ": no depth node (scan_node) on " + dds::scan_request_topic_name(cp);
      return a;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const std::uint32_t seq = ++seq_;
  dds::ScanRequestSample rq{};
  char frame_id[] = "host";
  rq.header.frame_id = frame_id;
  rq.header.stamp = dds::to_time_msg(static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
          .count()));
  rq.seq = seq;
  rq.frames = static_cast<std::uint16_t>(frames);
  if (const dds_return_t rc = dds_write(pt->requests, &rq); rc < 0) {
    a.error = cp + ": " + dds::dds_error_text("scan request write", rc);
    return a;
  }
  std::vector<DdsScanFrame> got;
  std::vector<bool> have;
  std::size_t received = 0;
  std::uint16_t count = 0;
  constexpr std::size_t kBatch = 8;
  for (;;) {
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    const dds_return_t n = dds_take(pt->answers, samples, infos, kBatch, kBatch);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const auto& s = *static_cast<const dds::DepthScanSample*>(samples[k]);
      if (s.request_seq != seq) {
        ++stale_;
        continue;
      }
      if (s.count == 0) {
        a.error = cp + ": the depth node cannot scan: " + (s.error != nullptr ? s.error : "");
        break;
      }
      if (s.count > dds::kMaxScanAnswer || s.index >= s.count || (count != 0 && s.count != count)) {
        a.error = cp + ": answer " + std::to_string(s.index) + " of " + std::to_string(s.count) +
                  " is not part of one answer of at most " + std::to_string(dds::kMaxScanAnswer);
        break;
      }
      if (count == 0) {
        count = s.count;
        got.resize(count);
        have.assign(count, false);
      }
      DdsScanFrame& f = got[s.index];
      f.points.clear();
      f.dropped_non_finite = 0;
      if (const dds::CloudCheck c = dds::from_sample(s, &f.points, &f.dropped_non_finite);
          c != dds::CloudCheck::kOk) {
        a.error = cp + ": cloud " + std::to_string(s.index) + ": " + dds::to_string(c);
        break;
      }
      f.origin = Eigen::Vector3d(s.viewpoint.x, s.viewpoint.y, s.viewpoint.z);
      if (!have[s.index]) ++received;
      have[s.index] = true;
    }
    if (n > 0) (void)dds_return_loan(pt->answers, samples, n);
    if (!a.error.empty()) return a;
    if (count != 0 && received == count) break;
    const std::int64_t left = left_ns();
    if (left == 0) {
      a.error = cp + ": timed out after " + std::to_string(timeout_ms) + " ms with " +
                std::to_string(received) + " of " +
                (count == 0 ? std::string("?") : std::to_string(count)) + " clouds";
      return a;
    }
    (void)dds_waitset_wait(pt->waitset, nullptr, 0, left);
  }
  a.frames = std::move(got);
  return a;
}

}  // namespace hybridcell::dds_input
