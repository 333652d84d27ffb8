// The simulated worker fed by a real DisplayServer over its WebSocket: fetches the named part,
// brings it to control point 2 in the published pose, applies a correction by its words,
// returns a part on an alarm, confirms a finishing step, and plays scenario 1.
// The worker runs on a clock 5x faster than real time (its body and mind take time as an
// argument); the display and its socket are real.
#include <chrono>
#include <ctime>
#include <mutex>
#include <string>
#include <thread>

#include "hybridcell/display/display_server.hpp"
#include "hybridcell/model/manifest.hpp"
#include "hybridcell/world/display_client.hpp"
#include "hybridcell/world/worker_mind.hpp"
#include "world_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::world;

namespace {

constexpr double kSpeedup = 5.0;

double real_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

display::Pose to_display(const parts::Similarity& s) {
  const Eigen::Quaterniond q(s.rotation);
  return {{s.translation.x(), s.translation.y(), s.translation.z()}, {q.w(), q.x(), q.y(), q.z()}};
}

struct Cell {
  std::mutex mutex;
  std::vector<std::string> confirmed;
  std::unique_ptr<display::DisplayServer> server;
  std::vector<std::string> events;
  std::vector<Eigen::Vector3d> hand_at_event;  // the worker's right hand when each event happened
  PartsWorld parts;
  const double t0 = real_s();
  double sim_now = t0;
  ReactiveWorker body{MindConfig{}.standby_m, 0.0, t0};
  std::unique_ptr<DisplayClient> client;
  std::unique_ptr<WorkerMind> mind;

  explicit Cell(ScenarioSet scenarios = {})
      : parts(test::shipped_config(), 3, [this](const std::string& kind, const PartState& p, const std::string&) {
          events.push_back(kind + ":" + p.name);
          hand_at_event.push_back(body.pose_at(sim_now)[hw::index(hw::Joint::kHandRight)]);
        }) {
    display::DisplayServerConfig c;
    c.web_root = HC_DISPLAY_WEB_ROOT;
    model::Assembly assembly;
    std::string error;
    CHECK_TEXT(model::load_assembly(test::shipped_config().manifest_path, &assembly, &error),
               error.c_str());
    c.assembly = &assembly;
    c.allow_control = true;
    c.on_control = [this](const display::ControlAction& a) {
      std::lock_guard<std::mutex> lock(mutex);
      confirmed.push_back(a.alert_id);
    };
    c.log = [](std::string_view) {};
    server = std::make_unique<display::DisplayServer>(c);
    client = std::make_unique<DisplayClient>(WsUrl{"127.0.0.1", server->port(), "/ws"}, [](const std::string&) {});
    MindConfig mc;
    mc.base_part = "FRONT SHROUD SAFETY";
    mind = std::make_unique<WorkerMind>(test::shipped_config(), mc, scenarios, &parts, &body, [](const std::string&) {},
                                        [this](const std::string& id) {
                                          client->send(R"({"type":"control","action":"acknowledge","alert_id":")" + id + "\"}");
                                        });
  }
  // Runs the worker until `done` holds or `timeout_s` of real time pass.
  template <class F>
  bool run_until(F done, double timeout_s = 20) {
    const double start = real_s();
    while (real_s() - start < timeout_s) {
      sim_now = t0 + kSpeedup * (real_s() - t0);
      mind->tick(sim_now, client->latest());
      if (done()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  void publish(display::DisplayState s) {
    static std::uint64_t seq = 0;
    s.sequence = ++seq;
    server->publish(s);
    std::uint64_t seen = 0;
    // Wait until the worker has read it (its view carries the sequence).
    run_until([&] {
      const auto v = client->latest(&seen);
      return v && v->sequence == s.sequence;
    }, 5);
  }
  Where where(const std::string& name) { return parts.find(name)->where; }
};

display::DisplayState instruction(const std::string& kind, const std::string& text, const std::string& part) {
  display::DisplayState s;
  s.instruction.step = 3;
  s.instruction.step_count = 22;
  s.action.kind = kind;
  s.instruction.text = text;
  s.instruction.part_name = part;
  return s;
}

}  // namespace

TEST_GROUP(Worker){};

TEST(Worker, FetchesTheNamedPartAndBringsItToControlPoint2InThePublishedPose) {
  Cell cell;
  const Eigen::Vector3d in_bin = cell.parts.centre_of(*cell.parts.find("MAIN FAN"));
  cell.publish(instruction("pick", "Pick up MAIN FAN", "MAIN FAN"));
  CHECK_TRUE(cell.run_until([&] { return cell.where("MAIN FAN") == Where::kHand; }));
  CHECK((cell.hand_at_event.back() - in_bin).norm() < 0.2);  // the hand was at the part when it was taken
  CHECK_TRUE(cell.run_until([&] { return !cell.mind->busy(cell.sim_now); }));

  // The published pose: turned 30 degrees and 2 cm to the side of the configured place point.
  parts::Similarity wanted = *cell.parts.cp2_default_pose("MAIN FAN");
  wanted.rotation = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  wanted.translation.y() += 0.02;
  display::DisplayState place = instruction("place_intake", "Place MAIN FAN on ASSEMBLY TABLE", "MAIN FAN");
  place.action.place = to_display(wanted);
  cell.publish(place);
  CHECK_TRUE(cell.run_until([&] { return cell.where("MAIN FAN") == Where::kCp2; }));
  const PartState at = *cell.parts.find("MAIN FAN");
  CHECK((at.pose.translation - wanted.translation).norm() < 1e-6);
  CHECK((at.pose.rotation - wanted.rotation).norm() < 1e-6);
  CHECK((cell.hand_at_event.back() - wanted.translation).norm() < 0.3);
  // Then out of the robot's area.
  CHECK_TRUE(cell.run_until([&] { return !cell.mind->busy(cell.sim_now); }));
  CHECK((cell.body.root_at_end() - test::shipped_config().robot_base_m.head<2>()).norm() > 1.2);

  // A correction line moves the part by what it says.
  const Eigen::Vector3d centre = cell.parts.centre_of(at);
  display::DisplayState fix = instruction("correct", "Correct the pose of MAIN FAN", "MAIN FAN");
  fix.pose_corrections = {"rotate 90 degrees about the vertical axis (counter-clockwise seen from above)",
                          "move 3 cm toward the robot"};
  fix.pose_correction = fix.pose_corrections[0] + "; " + fix.pose_corrections[1];
  cell.publish(fix);
  CHECK_TRUE(cell.run_until([&] { return !cell.events.empty() && cell.events.back() == "corrected:MAIN FAN"; }));
  const PartState moved = *cell.parts.find("MAIN FAN");
  // "Toward the robot": horizontal, from control point 2 to the robot's base (as the cell says it).
  Eigen::Vector3d toward = test::shipped_config().robot_base_m - test::shipped_config().cp2.surface_m;
  toward.z() = 0;
  toward.normalize();
  const Eigen::Vector3d delta = cell.parts.centre_of(moved) - centre;
  CHECK_TRUE_TEXT((delta - 0.03 * toward).norm() < 1e-6,
                  ("moved by " + std::to_string(delta.x()) + " " + std::to_string(delta.y()) + " " + std::to_string(delta.z())).c_str());
  const Eigen::Matrix3d quarter = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  CHECK((moved.pose.rotation - quarter * wanted.rotation).norm() < 1e-6);
}

TEST(Worker, ReturnsThePartAnAlarmNamesToTheBin) {
  Cell cell;
  cell.publish(instruction("pick", "Pick up SHROUD", "SHROUD"));
  CHECK_TRUE(cell.run_until([&] { return cell.where("SHROUD") == Where::kHand && !cell.mind->busy(cell.sim_now); }));
  display::DisplayState alarm = instruction("return", "Return SHROUD to the bin", "SHROUD");
  alarm.alerts.push_back({display::Severity::kAlarm, "cp1-wrong-part-1", "WRONG PART: return SHROUD to the bin"});
  cell.publish(alarm);
  CHECK_TRUE(cell.run_until([&] { return cell.where("SHROUD") == Where::kBin; }));
  STRCMP_EQUAL("returned:SHROUD", cell.events.back().c_str());
}

TEST(Worker, DoesAFinishingStepAtTheFixtureAndConfirmsItOnTheScreen) {
  Cell cell;
  display::DisplayState s = instruction("finish", "Secure REAR BEARING on the REAR SHAFT by hand", "REAR BEARING");
  s.action.confirm_id = "finish-REAR-BEARING-0";
  cell.publish(s);
  CHECK_TRUE(cell.run_until([&] {
    std::lock_guard<std::mutex> lock(cell.mutex);
    return !cell.confirmed.empty();
  }));
  std::lock_guard<std::mutex> lock(cell.mutex);
  STRCMP_EQUAL("finish-REAR-BEARING-0", cell.confirmed.front().c_str());
}

TEST(Worker, InScenario1TakesACompressorInsteadOfTheExhaustTurbine) {
  ScenarioSet s;
  s.wrong_part = true;
  Cell cell(s);
  cell.publish(instruction("pick", "Pick up EXHAUST TURBINE", "EXHAUST TURBINE"));
  CHECK_TRUE(cell.run_until([&] { return cell.parts.held().has_value(); }));
  CHECK(cell.parts.held()->find("COMPRESSOR") != std::string::npos);
  CHECK(cell.where("EXHAUST TURBINE") == Where::kBin);
}
