// Issue 22, part 3: the hardware path end to end. The whole cell runs with the hardware
// configuration (scripts/demo_full_cell.sh --hw-sim: config/cell/jet_engine_hw.json with no
// confirmation timer, kuka_sim on the shipped EthernetKRL file, every endpoint a real socket) and
// the simulated worker does the work but never confirms it. Every "Done" is a real tap on the
// operator display in headless Chromium, made when the worker's hands are done (WORK/taps) and only
// on the button the page shows for that step. The assembly must complete, the ground truth hold and
// the replay match.
#include <chrono>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "browser_page.hpp"
#include "cdp_client.hpp"
#include "cell_run.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::cell::test;
using hybridcell::display::test::Chromium;
using namespace std::chrono_literals;

namespace {

// The person at the screen: opens the page once, taps "Tap to start" (the gesture the browser
// wants before sound), then taps "Done" for each step the simulated worker has finished.
class ScreenOperator {
 public:
  // One look at the screen; a DevTools call that fails (a loaded machine) throws, and the caller
  // (run_cell) notes it: the next tick looks again, as a person would tap again.
  void tick(int port, const std::string& work) {
    if (!browser_) {
      browser_ = std::make_unique<Chromium>(1280, 720, /*autoplay=*/false);
      browser_->navigate("http://127.0.0.1:" + std::to_string(port) + "/");
    }
    if (!sound_on_) start_sound();
    std::ifstream in(work + "/taps");
    std::vector<std::string> due;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("tap id=", 0) == 0) due.push_back(line.substr(7));
    }
    // The worker asks again while the step waits; one tap per step is what a person gives.
    if (!due.empty() && tapped_.count(due.back()) == 0) tap_done(due.back());
  }

  [[nodiscard]] const std::vector<std::string>& taps() const { return taps_; }
  [[nodiscard]] Chromium* browser() const { return browser_.get(); }
  [[nodiscard]] bool sound_on() const { return sound_on_; }

 private:
  // The full-screen "Tap to start" on first load: the one gesture the browser wants for sound.
  void start_sound() {
    if (!browser_->wait_for(
            "hcDisplay.connected === true && !!document.getElementById('tap-to-start') &&"
            " getComputedStyle(document.getElementById('tap-to-start')).display !== 'none'",
            2s)) {
      return;
    }
    tap_element("tap-to-start");
    sound_on_ = browser_->wait_for("hcDisplay.sound === 'running'", 5s);
  }

  // Taps the large Done button once the page shows it for `id`; the step may already have moved
  // on (the worker's request and the screen are not in lock step), then there is nothing to tap.
  void tap_done(const std::string& id) {
    const std::string shown = "hcDisplay.state && hcDisplay.state.instruction.confirm_id === '" +
                              id +
                              "' && !document.getElementById('done').classList.contains('hidden')"
                              " && !document.getElementById('done').disabled";
    if (!browser_->wait_for(shown, 2s)) return;
    tap_element("done");
    if (!browser_->wait_for("document.getElementById('done').disabled || "
                            "hcDisplay.state.instruction.confirm_id !== '" +
                                id + "'",
                            5s)) {
      return;  // the tap did not reach the button: look again next tick
    }
    tapped_.insert(id);
    taps_.push_back(id);
  }

  void tap_element(const std::string& element) {
    const auto r = browser_->evaluate(
        "(() => { const b = document.getElementById('" + element +
        "').getBoundingClientRect(); return [b.x + b.width / 2, b.y + b.height / 2]; })()");
    browser_->tap(static_cast<int>(r.at(0).get<double>()), static_cast<int>(r.at(1).get<double>()));
  }

  std::unique_ptr<Chromium> browser_;
  bool sound_on_ = false;
  std::set<std::string> tapped_;
  std::vector<std::string> taps_;
};

// The confirmation ids the event log's inputs carry, in order.
std::vector<std::string> logged_confirmations(const std::string& event_log) {
  std::vector<std::string> ids;
  std::istringstream in(event_log);
  for (std::string l; std::getline(in, l);) {
    const auto j = nlohmann::json::parse(l, nullptr, false);
    if (j.is_discarded() || j.value("type", "") != "input" || !j.contains("input")) continue;
    const auto& input = j["input"];
    if (input.value("kind", "") == "confirm" && input.contains("confirm_id") &&
        input["confirm_id"].is_string()) {
      ids.push_back(input["confirm_id"].get<std::string>());
    }
  }
  return ids;
}

}  // namespace

TEST_GROUP(HardwarePath){};

TEST(HardwarePath, TheWholeAssemblyCompletesWithEveryHumanStepConfirmedByATapOnTheDisplay) {
  ScreenOperator person;
  CellRunOptions o;
  o.scenario = "none";
  o.run_for_s = 700;  // one whole assembly: ~5 min on 2 cores, more under load
  o.hw_sim = true;
  o.on_tick = [&person](int port, const std::string& work) { person.tick(port, work); };
  const CellRunResult r = run_cell(o);
  std::string taps;
  for (const auto& t : person.taps()) taps += t + " ";
  const std::string why = "taps: " + taps + "\n" + r.describe();

  CHECK_TEXT(person.sound_on(), ("the page never took the Tap to start\n" + why).c_str());
  // The configuration is the hardware one: no timer stands in for the person.
  const auto header =
      nlohmann::json::parse(r.event_log.substr(0, r.event_log.find('\n')), nullptr, false);
  CHECK_TEXT(!header.is_discarded(), why.c_str());
  DOUBLES_EQUAL(0.0, header["flow"]["human_step_confirm_s"].get<double>(), 0.0);
  LONGS_EQUAL_TEXT(0, r.host_exit, why.c_str());  // assembly complete
  LONGS_EQUAL_TEXT(0, r.verify_exit, why.c_str());
  LONGS_EQUAL_TEXT(0, r.replay_exit, why.c_str());
  // Each step confirmed is one the page was tapped for, and the cell saw every tap.
  const std::vector<std::string> logged = logged_confirmations(r.event_log);
  CHECK_TEXT(!person.taps().empty(), why.c_str());
  const std::set<std::string> tapped(person.taps().begin(), person.taps().end());
  for (const auto& id : logged)
    CHECK_TEXT(tapped.count(id) == 1, ("confirmed without a tap: " + id + "\n" + why).c_str());
  const std::set<std::string> confirmed(logged.begin(), logged.end());
  for (const auto& id : person.taps())
    CHECK_TEXT(confirmed.count(id) == 1, ("a tap that never arrived: " + id + "\n" + why).c_str());
  // The page keeps the end of the run after planner_host has exited.
  CHECK_TEXT(person.browser()->wait_for("hcDisplay.finished === true", 15s), why.c_str());
  person.browser()->screenshot(hybridcell::display::test::screenshot_dir() /
                               "display_hw_path_finished.png");
}
