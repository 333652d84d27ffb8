// The control points' depth scans over DDS (dds_scan_source.hpp, scan_topic.hpp): planner_host's
// request on rt/hybridcell/<cp>/scan_request and a depth node's answer on .../depth_scans. The
// node here is written in the test from DepthScan.idl with Cyclone's C API alone (its samples are
// built by hand, not by dds::to_sample), on a domain of this process's own (1 + pid % 100).
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include "hybridcell/dds/scan_topic.hpp"
#include "hybridcell/dds/time_msg.hpp"
#include "hybridcell/dds_input/dds_scan_source.hpp"

// Last: CppUTest's leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

std::uint32_t own_domain() { return static_cast<std::uint32_t>(1 + getpid() % 100); }

// A depth node for "cp1": answers each request with what `answer` writes (given the request).
class FakeNode {
 public:
  using Answer = std::function<void(dds_entity_t writer, const dds::ScanRequestSample& rq)>;
  explicit FakeNode(Answer answer) : participant_(own_domain()), answer_(std::move(answer)) {
    const dds_entity_t p = participant_.handle();
    requests_ = dds::create_scan_reader(p, dds::create_scan_request_topic(p, "cp1"));
    writer_ = dds::create_scan_writer(p, dds::create_depth_scan_topic(p, "cp1"));
    thread_ = std::thread([this] { run(); });
  }
  ~FakeNode() {
    stop_ = true;
    thread_.join();
  }
  FakeNode(const FakeNode&) = delete;
  FakeNode& operator=(const FakeNode&) = delete;
  int requests() const { return served_; }

 private:
  void run() {
    while (!stop_) {
      void* samples[2] = {};
      dds_sample_info_t infos[2];
      const dds_return_t n = dds_take(requests_, samples, infos, 2, 2);
      for (dds_return_t k = 0; k < n; ++k) {
        if (!infos[k].valid_data) continue;
        answer_(writer_, *static_cast<const dds::ScanRequestSample*>(samples[k]));
        ++served_;
      }
      if (n > 0) (void)dds_return_loan(requests_, samples, n);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  dds::Participant participant_;
  Answer answer_;
  dds_entity_t requests_ = 0, writer_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> served_{0};
  std::thread thread_;
};

// One cloud sample built field by field: x, y, z FLOAT32 with `extra` padding bytes per point.
struct HandCloud {
  sensor_msgs_msg_dds__PointField_ fields[3];
  char names[3][2] = {{'x', 0}, {'y', 0}, {'z', 0}};
  std::vector<std::uint8_t> data;
  char frame_id[5] = "cell";
  char no_error[1] = "";
  dds::DepthScanSample s{};

  HandCloud(std::uint32_t seq, std::uint16_t index, std::uint16_t count,
            const std::vector<Eigen::Vector3f>& pts, std::uint32_t extra = 0) {
    const std::uint32_t step = 12 + extra;
    for (std::uint32_t k = 0; k < 3; ++k) fields[k] = {names[k], 4 * k, 7, 1};
    data.assign(pts.size() * step, 0xAB);
    for (std::size_t i = 0; i < pts.size(); ++i) std::memcpy(&data[i * step], pts[i].data(), 12);
    s.request_seq = seq;
    s.index = index;
    s.count = count;
    s.error = no_error;
    s.viewpoint = {0.5, -1.0, 2.0 + index};
    s.cloud.header.frame_id = frame_id;
    s.cloud.height = 1;
    s.cloud.width = static_cast<std::uint32_t>(pts.size());
    s.cloud.fields = {3, 3, fields, false};
    s.cloud.point_step = step;
    s.cloud.row_step = step * static_cast<std::uint32_t>(pts.size());
    s.cloud.data = {static_cast<std::uint32_t>(data.size()),
                    static_cast<std::uint32_t>(data.size()), data.data(), false};
    s.cloud.is_dense = true;
  }
};

}  // namespace

TEST_GROUP(DdsScan){};

TEST(DdsScan, TheHostGetsEveryCloudOfTheAnswerInIndexOrderWithItsOriginAndNoNonFinitePoint) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  FakeNode node([&](dds_entity_t w, const dds::ScanRequestSample& rq) {
    const std::uint16_t count = static_cast<std::uint16_t>(2 * rq.frames);  // two sensors
    for (int i = count - 1; i >= 0; --i) {  // out of order: the host sorts by index
      std::vector<Eigen::Vector3f> pts = {{0.1F * i, 1, 2}, {nan, 0, 0}, {3, 4, 5.0F + i}};
      HandCloud c(rq.seq, static_cast<std::uint16_t>(i), count, pts, i % 2 == 0 ? 0 : 4);
      CHECK(dds_write(w, &c.s) >= 0);
    }
  });
  dds_input::DdsScanSource source(own_domain(), {"cp1", "cp2"});
  const dds_input::DdsScanAnswer a = source.request("cp1", 3, 5000);
  CHECK_TEXT(a.ok(), a.error.c_str());
  LONGS_EQUAL(6, a.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    const dds_input::DdsScanFrame& f = a.frames[i];
    LONGS_EQUAL(2, f.points.size());
    LONGS_EQUAL(1, f.dropped_non_finite);
    DOUBLES_EQUAL(0.1 * static_cast<double>(i), f.points[0].x(), 1e-6);
    DOUBLES_EQUAL(5.0 + static_cast<double>(i), f.points[1].z(), 1e-6);
    DOUBLES_EQUAL(2.0 + static_cast<double>(i), f.origin.z(), 1e-12);
  }
  // A second request gets its own answer (the node echoes each request's seq).
  CHECK(source.request("cp1", 1, 5000).ok());
  LONGS_EQUAL(2, node.requests());
}

TEST(DdsScan, ANodeThatCannotScanIsReportedAtOnceWithItsReason) {
  FakeNode node([](dds_entity_t w, const dds::ScanRequestSample& rq) {
    HandCloud c(rq.seq, 0, 0, {});
    char why[] = "depth sensor 2 unplugged";
    c.s.error = why;
    CHECK(dds_write(w, &c.s) >= 0);
  });
  dds_input::DdsScanSource source(own_domain(), {"cp1"});
  const auto t0 = std::chrono::steady_clock::now();
  const dds_input::DdsScanAnswer a = source.request("cp1", 2, 5000);
  CHECK_FALSE(a.ok());
  CHECK_TEXT(a.error.find("cp1") != std::string::npos, a.error.c_str());
  CHECK_TEXT(a.error.find("depth sensor 2 unplugged") != std::string::npos, a.error.c_str());
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(4));  // not the timeout
}

TEST(DdsScan, WithoutADepthNodeTheRequestEndsAtItsTimeoutNamingTheTopic) {
  dds_input::DdsScanSource source(own_domain(), {"cp2"});
  const dds_input::DdsScanAnswer a = source.request("cp2", 1, 300);
  CHECK_FALSE(a.ok());
  CHECK_TEXT(a.error.find("rt/hybridcell/cp2/scan_request") != std::string::npos, a.error.c_str());
}

TEST(DdsScan, APartAnswerTimesOutSayingHowManyCloudsCame) {
  FakeNode node([](dds_entity_t w, const dds::ScanRequestSample& rq) {
    HandCloud c(rq.seq, 0, 4, {{1, 2, 3}});  // 1 of 4
    CHECK(dds_write(w, &c.s) >= 0);
  });
  dds_input::DdsScanSource source(own_domain(), {"cp1"});
  const dds_input::DdsScanAnswer a = source.request("cp1", 2, 800);
  CHECK_FALSE(a.ok());
  CHECK_TEXT(a.error.find("1 of 4 clouds") != std::string::npos, a.error.c_str());
}

TEST(DdsScan, AnAnswerToAnOlderRequestIsDroppedNotTakenForTheNewOne) {
  FakeNode node([](dds_entity_t w, const dds::ScanRequestSample& rq) {
    HandCloud stale(rq.seq - 1, 0, 1, {{9, 9, 9}});
    CHECK(dds_write(w, &stale.s) >= 0);
    HandCloud fresh(rq.seq, 0, 1, {{1, 2, 3}});
    CHECK(dds_write(w, &fresh.s) >= 0);
  });
  dds_input::DdsScanSource source(own_domain(), {"cp1"});
  const dds_input::DdsScanAnswer a = source.request("cp1", 1, 5000);
  CHECK_TEXT(a.ok(), a.error.c_str());
  DOUBLES_EQUAL(1.0, a.frames[0].points[0].x(), 1e-6);
  LONGS_EQUAL(1, source.stale_samples());
}

TEST(DdsScan, ACloudWithAnotherFieldLayoutIsRefusedNamingTheProblem) {
  FakeNode node([](dds_entity_t w, const dds::ScanRequestSample& rq) {
    HandCloud c(rq.seq, 0, 1, {{1, 2, 3}});
    c.fields[2].datatype = 8;  // z as FLOAT64
    CHECK(dds_write(w, &c.s) >= 0);
  });
  dds_input::DdsScanSource source(own_domain(), {"cp1"});
  const dds_input::DdsScanAnswer a = source.request("cp1", 1, 5000);
  CHECK_FALSE(a.ok());
  CHECK_TEXT(a.error.find("FLOAT32") != std::string::npos, a.error.c_str());
}

TEST(DdsScan, ACloudShorterThanItsRowsSayIsRefusedBeforeAnythingIsRead) {
  FakeNode node([](dds_entity_t w, const dds::ScanRequestSample& rq) {
    HandCloud c(rq.seq, 0, 1, {{1, 2, 3}, {4, 5, 6}});
    c.s.cloud.width = 1000;  // claims 1000 points, carries 2
    c.s.cloud.row_step = 12000;
    CHECK(dds_write(w, &c.s) >= 0);
  });
  dds_input::DdsScanSource source(own_domain(), {"cp1"});
  const dds_input::DdsScanAnswer a = source.request("cp1", 1, 5000);
  CHECK_FALSE(a.ok());
  CHECK_TEXT(a.error.find("shorter") != std::string::npos, a.error.c_str());
}

TEST(DdsScan, AControlPointNameThatCannotBeATopicIsRefusedAtConstruction) {
  CHECK_THROWS(std::invalid_argument, dds_input::DdsScanSource(own_domain(), {"CP 1"}));
}

TEST(DdsScan, TheConversionRoundTripsPointsOriginAndStamp) {
  const std::vector<float> xyz = {1, 2, 3, -4, 5.5F, 6};
  dds::DepthScanStorage st{};
  dds::DepthScanSample s{};
  dds::to_sample(xyz.data(), 2, Eigen::Vector3d(0.1, 0.2, 0.3), 123456789, 7, 1, 2, "cell", &st,
                 &s);
  STRCMP_EQUAL("cell", s.cloud.header.frame_id);
  STRCMP_EQUAL("", s.error);
  LONGS_EQUAL(7, s.request_seq);
  CHECK(dds::from_time_msg(s.cloud.header.stamp) == 123456789ULL);
  std::vector<Eigen::Vector3d> pts;
  std::size_t dropped = 0;
  CHECK(dds::from_sample(s, &pts, &dropped) == dds::CloudCheck::kOk);
  LONGS_EQUAL(2, pts.size());
  DOUBLES_EQUAL(5.5, pts[1].y(), 1e-6);
  LONGS_EQUAL(0, dropped);
}
