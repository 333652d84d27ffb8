// The skeleton stream's JSON format, its UDP transport over loopback, and recordings.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <thread>
#include <unistd.h>

#include "hybridcell/hw/skeleton_json.hpp"
#include "hybridcell/hw/skeleton_recording.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::hw;

namespace {

SkeletonFrame sample_frame() {
  SkeletonFrame f;
  f.sensor_id = 3;
  f.frame_seq = 77;
  f.capture_time_us = 1'700'000'000'123'456ULL;
  f.body_count = 2;
  for (std::size_t b = 0; b < 2; ++b) {
    f.bodies[b].body_id = static_cast<std::uint32_t>(10 + b);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      f.bodies[b].joints[j].position_m = {0.01 * static_cast<double>(j), 0.5 + static_cast<double>(b),
                                          2.0 + 0.001 * static_cast<double>(j)};
      f.bodies[b].joints[j].state = static_cast<JointState>(j % 3);
    }
  }
  return f;
}

void check_equal(const SkeletonFrame& a, const SkeletonFrame& b) {
  CHECK_EQUAL(a.sensor_id, b.sensor_id);
  CHECK_EQUAL(a.frame_seq, b.frame_seq);
  CHECK(a.capture_time_us == b.capture_time_us);
  CHECK_EQUAL(a.body_count, b.body_count);
  for (std::size_t i = 0; i < a.body_count; ++i) {
    CHECK_EQUAL(a.bodies[i].body_id, b.bodies[i].body_id);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      CHECK(a.bodies[i].joints[j].state == b.bodies[i].joints[j].state);
      for (std::size_t k = 0; k < 3; ++k) {
        DOUBLES_EQUAL(a.bodies[i].joints[j].position_m[k], b.bodies[i].joints[j].position_m[k], 1e-12);
      }
    }
  }
}

std::string decode_error(const std::string& text) {
  SkeletonFrame f;
  std::string error;
  if (decode_frame_json(text, &f, &error)) return "";
  return error;
}

std::string temp_path(const char* name) {
  return "/tmp/hc_tracking_test_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace

TEST_GROUP(SkeletonJson){};

TEST(SkeletonJson, RoundTripsAFrameExactly) {
  const SkeletonFrame f = sample_frame();
  SkeletonFrame back;
  std::string error;
  CHECK_TRUE(decode_frame_json(encode_frame_json(f), &back, &error));
  check_equal(f, back);
}

TEST(SkeletonJson, NamesTheFieldOfEveryKindOfBadInput) {
  STRCMP_EQUAL("not valid JSON", decode_error("{\"v\":1,").c_str());
  STRCMP_EQUAL("missing field \"sensor\"", decode_error("{\"v\":1}").c_str());
  STRCMP_EQUAL("unsupported stream version 2",
               decode_error("{\"v\":2,\"sensor\":1,\"seq\":1,\"t_us\":1,\"bodies\":[]}").c_str());
  STRCMP_EQUAL("field \"sensor\" out of range",
               decode_error("{\"v\":1,\"sensor\":70000,\"seq\":1,\"t_us\":1,\"bodies\":[]}").c_str());
  STRCMP_EQUAL("field \"t_us\" is not a non-negative integer",
               decode_error("{\"v\":1,\"sensor\":1,\"seq\":1,\"t_us\":-5,\"bodies\":[]}").c_str());
  STRCMP_EQUAL("bodies[0]: \"joints\" must be an array of 20 entries",
               decode_error("{\"v\":1,\"sensor\":1,\"seq\":1,\"t_us\":1,\"bodies\":[{\"id\":1,"
                            "\"joints\":[[0,0,1,2]]}]}").c_str());
  std::string text = encode_frame_json(sample_frame());
  const std::size_t at = text.find(",2]");  // the first joint with state 2
  text.replace(at, 3, ",7]");
  const std::string e = decode_error(text);
  CHECK_TRUE(e.find("state 7 outside 0..2") != std::string::npos);
}

TEST(SkeletonJson, RefusesMoreBodiesThanASensorReports) {
  std::string bodies;
  for (int i = 0; i < 7; ++i) bodies += std::string(i ? "," : "") + "{\"id\":" + std::to_string(i) + ",\"joints\":[]}";
  const std::string e =
      decode_error("{\"v\":1,\"sensor\":1,\"seq\":1,\"t_us\":1,\"bodies\":[" + bodies + "]}");
  STRCMP_EQUAL("more than 6 bodies", e.c_str());
}

TEST(SkeletonJson, RefusesAbsurdPositionsAndDuplicateIds) {
  SkeletonFrame f = sample_frame();
  f.bodies[1].joints[2].position_m[2] = 40.0;
  f.bodies[1].joints[2].state = JointState::kTracked;
  STRCMP_EQUAL("joint position beyond sensor range", decode_error(encode_frame_json(f)).c_str());
  f = sample_frame();
  f.bodies[1].body_id = f.bodies[0].body_id;
  STRCMP_EQUAL("duplicate body id", decode_error(encode_frame_json(f)).c_str());
  f = sample_frame();
  f.bodies[0].joints[5].position_m[0] = std::numeric_limits<double>::quiet_NaN();
  f.bodies[0].joints[5].state = JointState::kTracked;
  CHECK(check_frame(f) == FrameCheck::kNonFinite);
}

TEST_GROUP(SkeletonUdp){};

TEST(SkeletonUdp, DeliversFramesFromSeveralBridgesAndDropsGarbage) {
  SkeletonUdpReceiver rx;
  CHECK(rx.open("127.0.0.1", 0) == StreamStatus::kOk);
  SkeletonUdpSender a;
  SkeletonUdpSender b;
  CHECK(a.open("127.0.0.1", rx.local_port()) == StreamStatus::kOk);
  CHECK(b.open("127.0.0.1", rx.local_port()) == StreamStatus::kOk);
  SkeletonFrame f = sample_frame();
  CHECK(a.send(f) == StreamStatus::kOk);
  CHECK(b.send_raw("{\"v\":1,\"sensor\":\"x\"}") == StreamStatus::kOk);
  f.sensor_id = 4;
  CHECK(b.send(f) == StreamStatus::kOk);
  int ok = 0;
  int bad = 0;
  SkeletonFrame got;
  for (int i = 0; i < 200 && ok + bad < 3; ++i) {
    const StreamStatus s = rx.poll(&got);
    if (s == StreamStatus::kOk) {
      ++ok;
      CHECK_EQUAL(77u, got.frame_seq);
    } else if (s == StreamStatus::kBadFrame) {
      ++bad;
      STRCMP_EQUAL("field \"sensor\" is not a non-negative integer", rx.last_error().c_str());
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  }
  CHECK_EQUAL(2, ok);
  CHECK_EQUAL(1, bad);
  CHECK(rx.bad_frames() == 1);
  CHECK(rx.poll(&got) == StreamStatus::kWouldBlock);
}

TEST(SkeletonUdp, ReportsABadAddressAsAValue) {
  SkeletonUdpReceiver rx;
  CHECK(rx.open("not-an-ip", 0) == StreamStatus::kBadAddress);
  SkeletonFrame f;
  CHECK(rx.poll(&f) == StreamStatus::kNotOpen);
}

TEST_GROUP(SkeletonRecording){};

TEST(SkeletonRecording, ReplaysWhatWasRecordedWithArrivalTimes) {
  const std::string path = temp_path("rec.jsonl");
  std::string error;
  {
    SkeletonRecorder rec;
    CHECK_TRUE(rec.open(path, &error));
    SkeletonFrame f = sample_frame();
    CHECK_TRUE(rec.write(1000, f));
    f.frame_seq = 78;
    CHECK_TRUE(rec.write(2000, f));
  }
  SkeletonReplayer rep;
  CHECK_TRUE(rep.open(path, &error));
  std::uint64_t arrival = 0;
  SkeletonFrame f;
  CHECK(rep.next(&arrival, &f) == ReplayStatus::kOk);
  CHECK(arrival == 1000);
  check_equal(sample_frame(), f);
  CHECK(rep.next(&arrival, &f) == ReplayStatus::kOk);
  CHECK(arrival == 2000);
  CHECK_EQUAL(78u, f.frame_seq);
  CHECK(rep.next(&arrival, &f) == ReplayStatus::kEnd);
  std::remove(path.c_str());
}

TEST(SkeletonRecording, NamesFileAndLineOfABadLineAndGoesOn) {
  const std::string path = temp_path("bad.jsonl");
  {
    std::ofstream out(path);
    out << "{\"format\":\"hybridcell-skeleton-recording\",\"version\":1}\n";
    out << "{\"arrival_us\":5,\"frame\":{\"v\":1}}\n";
    out << "{\"arrival_us\":6,\"frame\":" << encode_frame_json(sample_frame()) << "}\n";
  }
  SkeletonReplayer rep;
  std::string error;
  CHECK_TRUE(rep.open(path, &error));
  std::uint64_t arrival = 0;
  SkeletonFrame f;
  CHECK(rep.next(&arrival, &f) == ReplayStatus::kBadLine);
  STRCMP_EQUAL((path + ":2: missing field \"sensor\"").c_str(), rep.last_error().c_str());
  CHECK(rep.next(&arrival, &f) == ReplayStatus::kOk);
  CHECK(arrival == 6);
  std::remove(path.c_str());
}

TEST(SkeletonRecording, RefusesAFileWithoutTheHeader) {
  const std::string path = temp_path("nohdr.jsonl");
  {
    std::ofstream out(path);
    out << "{\"something\":\"else\"}\n";
  }
  SkeletonReplayer rep;
  std::string error;
  CHECK_FALSE(rep.open(path, &error));
  STRCMP_EQUAL((path + ":1: not a hybridcell-skeleton-recording file").c_str(), error.c_str());
  CHECK_FALSE(rep.open("/nonexistent/x.jsonl", &error));
  STRCMP_EQUAL("cannot open recording /nonexistent/x.jsonl", error.c_str());
  std::remove(path.c_str());
}

// Found by the skeleton_recording fuzz target within seconds of its first measured run
// (2026-12-23): json::value() threw on a "format" that is no string, out of open().
TEST(SkeletonRecording, RefusesAHeaderWhoseFormatIsNotAString) {
  const std::string path = temp_path("fmtnum.jsonl");
  {
    std::ofstream out(path);
    out << "{\"format\":1,\"version\":1}\n";
  }
  SkeletonReplayer rep;
  std::string error;
  CHECK_FALSE(rep.open(path, &error));
  STRCMP_EQUAL((path + ":1: not a hybridcell-skeleton-recording file").c_str(), error.c_str());
  std::remove(path.c_str());
}
