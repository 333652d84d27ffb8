// The motion channel: the XML codec's strictness, and MotionClient against kuka_sim.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "hybridcell/hw/modbus_link.hpp"
#include "hybridcell/hw/motion_client.hpp"
#include "sim_harness.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::test;

namespace {
hw::MessageKind parse(const std::string& text, hw::MotionJob* job, std::string* error) {
  hw::MotionStatus st;
  hw::FaultRequest f;
  return hw::parse_message(text, job, &st, &f, error);
}
hw::MotionJob one_point_job(std::uint32_t id, double q1, double speed = 1.0) {
  hw::MotionJob j;
  j.id = id;
  j.joint_count = 6;
  hw::Waypoint w;
  w.q = {q1, -0.5, 0.5, 0, 0.3, 0, 0};
  w.speed = speed;
  j.points.push_back(w);
  return j;
}
}  // namespace

TEST_GROUP(MotionXml) {
  hw::MotionJob job;
  std::string error;
};

TEST(MotionXml, JobSurvivesARoundTrip) {
  hw::MotionJob in = one_point_job(42, 0.25, 0.5);
  in.type = hw::JobType::kPick;
  in.part = "MAIN FAN & <cover>";
  CHECK(parse(hw::encode_job(in), &job, &error) == hw::MessageKind::kJob);
  LONGS_EQUAL(42, job.id);
  CHECK(job.type == hw::JobType::kPick);
  STRCMP_EQUAL("MAIN FAN & <cover>", job.part.c_str());
  LONGS_EQUAL(6, job.joint_count);
  DOUBLES_EQUAL(0.25, job.points[0].q[0], 1e-6);
  DOUBLES_EQUAL(0.5, job.points[0].speed, 1e-4);
}

TEST(MotionXml, RejectsASpeedAboveOne) {
  CHECK(parse("<Job id=\"1\" type=\"move\"><Point q=\"0 0 0 0 0 0\" speed=\"1.5\"/></Job>", &job,
              &error) == hw::MessageKind::kInvalid);
  STRCMP_CONTAINS("speed", error.c_str());
}

TEST(MotionXml, RejectsNonFiniteJointValues) {
  CHECK(parse("<Job id=\"1\" type=\"move\"><Point q=\"0 nan 0 0 0 0\" speed=\"1\"/></Job>", &job,
              &error) == hw::MessageKind::kInvalid);
}

TEST(MotionXml, RejectsTruncatedAndNestedInput) {
  CHECK(parse("<Job id=\"1\" type=\"move\"><Point q=\"0\"", &job, &error) ==
        hw::MessageKind::kInvalid);
  CHECK(parse("<Job id=\"1\" type=\"move\"><Point q=\"0\" speed=\"1\"><X/></Point></Job>", &job,
              &error) == hw::MessageKind::kInvalid);
  CHECK(parse("<Job id=\"1\" type=\"teleport\"/>", &job, &error) == hw::MessageKind::kInvalid);
  CHECK(parse("", &job, &error) == hw::MessageKind::kInvalid);
}

TEST(MotionXml, RejectsPointsWithDifferentJointCounts) {
  CHECK(
      parse("<Job id=\"1\" type=\"move\"><Point q=\"0 0\" speed=\"1\"/><Point q=\"0\" speed=\"1\"/>"
            "</Job>",
            &job, &error) == hw::MessageKind::kInvalid);
}

TEST(MotionXml, AJobWhosePointCountDisagreesWithItsPointsIsRejected) {
  CHECK(parse("<Job id=\"1\" type=\"move\" part=\"\" n=\"2\"><Point q=\"0\" speed=\"1\"/></Job>",
              &job, &error) == hw::MessageKind::kInvalid);
  STRCMP_CONTAINS("n=\"2\" but 1 Points", error.c_str());
}

TEST(MotionXml, EveryMoveCarriesPartAndPointCountAndAnAbortNeither) {
  // EthernetKRL keeps one FIFO per attribute path: an attribute only some jobs carry would
  // shift the values of the jobs after it.
  const std::string move = hw::encode_job(one_point_job(3, 0.1));
  STRCMP_CONTAINS("part=\"\" n=\"1\"", move.c_str());
  hw::MotionJob abort;
  abort.id = 4;
  abort.type = hw::JobType::kAbort;
  abort.part = "MAIN FAN";
  STRCMP_EQUAL("<Job id=\"4\" type=\"abort\"/>", hw::encode_job(abort).c_str());
}

TEST(MotionXml, MessagesWithoutNewlinesAreSplitAtTheEndOfTheirRootElement) {
  // EthernetKRL's EKI_Send ends a Status with its closing tag, no newline.
  const std::string two =
      "<Status job=\"1\" state=\"done\" gripper=\"open\" q=\"0\" msg=\"a/>b\"/>"
      "<Job id=\"2\" type=\"move\" part=\"\" n=\"1\"><Point q=\"0\" speed=\"1\"/></Job>";
  const std::size_t first = hw::message_length(two);
  CHECK(first != std::string::npos);
  STRCMP_CONTAINS("msg=\"a/>b\"/>", two.substr(0, first).c_str());  // '/>' in a value is text
  LONGS_EQUAL(two.size() - first, hw::message_length(std::string_view(two).substr(first)));
  LONGS_EQUAL(4, hw::message_length("junk\nmore"));  // a newline still ends a message
  CHECK(hw::message_length("<Job id=\"2\"><Point q=\"0\"/>") == std::string::npos);
}

// A controller that ends each Status with its closing tag and no newline (EthernetKRL's
// EKI_Send), played by a plain listening socket.
TEST(MotionXml, TheClientReadsStatusLinesThatEndWithoutANewline) {
  const int srv = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  CHECK(::bind(srv, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  CHECK(::listen(srv, 1) == 0);
  CHECK(::getsockname(srv, reinterpret_cast<sockaddr*>(&addr), &len) == 0);
  hw::MotionClient client;
  CHECK(client.connect("127.0.0.1", ntohs(addr.sin_port), 1000) == hw::MotionStatusCode::kOk);
  const int peer = ::accept(srv, nullptr, nullptr);
  const std::string two =
      "<Status job=\"5\" state=\"queued\" gripper=\"open\" q=\"0.1 0.2\" msg=\"\"/>"
      "<Status job=\"5\" state=\"done\" gripper=\"closed\" q=\"1.5E-01 0.2\" msg=\"\"/>";
  CHECK(::send(peer, two.data(), two.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(two.size()));
  hw::MotionStatus st;
  CHECK(client.receive(1000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kQueued);
  CHECK(client.receive(1000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kDone);
  CHECK_TRUE(st.gripper_closed);
  DOUBLES_EQUAL(0.15, st.q[0], 1e-12);  // exponent notation, as KRL may write a REAL
  ::close(peer);
  ::close(srv);
}

// The robot only moves while the safety side releases it: a thread plays safety_mcu over Modbus.
TEST_GROUP(MotionClient) {
  std::unique_ptr<sim::KukaSim> s;
  std::unique_ptr<hw::ModbusLink> link;
  std::atomic<bool> stop{false};
  std::thread safety_loop;
  hw::MotionClient client;

  void setup() override {
    // The channel is under test here, not the controller's heartbeat watchdog (its own tests):
    // a safety thread descheduled past 8 ms on a loaded machine tripped it and held the pick job
    // for good (fresh-clone run of 2026-12-25, beside two helpers' builds).
    sim::KukaSimConfig config;
    config.controller.heartbeat_timeout_s = 0.5;
    s = start_sim("", config);
    hw::ModbusLinkConfig c;
    c.port = static_cast<std::uint16_t>(s->modbus_port());
    link = std::make_unique<hw::ModbusLink>(c);
    CHECK(link->configure() == hw::LinkStatus::kOk);
    CHECK(link->activate() == hw::LinkStatus::kOk);
    safety_loop = std::thread([this] {
      std::uint16_t hb = 0;
      while (!stop.load()) {
        (void)link->write(now_us(), run_command(++hb));
        sleep_ms(4);
      }
    });
    CHECK(client.connect("127.0.0.1", static_cast<std::uint16_t>(s->motion_port()), 1000) ==
          hw::MotionStatusCode::kOk);
  }
  void teardown() override {
    stop.store(true);
    safety_loop.join();
    client.close();
    link.reset();
    s.reset();
  }
};

TEST(MotionClient, MoveJobIsQueuedRunsAndEndsAtItsWaypoint) {
  CHECK(client.send(one_point_job(7, 0.3)) == hw::MotionStatusCode::kOk);
  hw::MotionStatus st;
  CHECK(client.receive(1000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kQueued);
  CHECK(client.wait_final(7, 5000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kDone);
  DOUBLES_EQUAL(0.3, st.q[0], 1e-3);
  DOUBLES_EQUAL(-0.5, st.q[1], 1e-3);
}

TEST(MotionClient, PickJobClosesTheGripperAtTheEnd) {
  hw::MotionJob j = one_point_job(8, 0.1);
  j.type = hw::JobType::kPick;
  j.part = "MAIN_FAN";
  CHECK(client.send(j) == hw::MotionStatusCode::kOk);
  hw::MotionStatus st;
  CHECK(client.wait_final(8, 5000, &st) == hw::MotionStatusCode::kOk);
  CHECK_TRUE(st.gripper_closed);
}

TEST(MotionClient, JobOutsideTheSoftwareLimitsIsRejectedWithAReason) {
  CHECK(client.send(one_point_job(9, 4.0)) == hw::MotionStatusCode::kOk);  // A1 limit is 170 deg
  hw::MotionStatus st;
  CHECK(client.wait_final(9, 1000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kRejected);
  STRCMP_CONTAINS("limits", st.message.c_str());
}

TEST(MotionClient, AbortBrakesTheRunningJob) {
  CHECK(client.send(one_point_job(10, 2.5, 0.5)) == hw::MotionStatusCode::kOk);
  hw::MotionStatus st;
  CHECK(client.receive(1000, &st) == hw::MotionStatusCode::kOk);  // queued
  CHECK(client.receive(1000, &st) == hw::MotionStatusCode::kOk);  // running
  CHECK(st.state == hw::JobState::kRunning);
  sleep_ms(200);
  hw::MotionJob abort;
  abort.id = 11;
  abort.type = hw::JobType::kAbort;
  CHECK(client.send(abort) == hw::MotionStatusCode::kOk);
  CHECK(client.wait_final(10, 2000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kAborted);
  CHECK_TRUE(st.q[0] < 2.4);
}

TEST(MotionClient, MalformedLineGetsARejectionNamingTheProblem) {
  hw::FaultRequest bogus;
  bogus.kind = "meteor";
  CHECK(client.send_fault(bogus) == hw::MotionStatusCode::kOk);
  hw::MotionStatus st;
  CHECK(client.receive(1000, &st) == hw::MotionStatusCode::kOk);
  CHECK(st.state == hw::JobState::kRejected);
  STRCMP_CONTAINS("meteor", st.message.c_str());
}
