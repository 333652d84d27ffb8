#include "cell_run.hpp"

#include <signal.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "net_client.hpp"
#include "process_util.hpp"

namespace hybridcell::cell::test {
namespace {

using namespace hybridcell::test;

const std::string kSrc = HC_SOURCE_DIR;
const std::string kBuild = HC_BUILD_DIR;

bool exited(pid_t pid, int* code) {
  int st = 0;
  if (waitpid(pid, &st, WNOHANG) != pid) return false;
  *code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return true;
}

// "-- operator display: http://127.0.0.1:PORT/" in the demo's output; 0 until it is there.
int display_port(const std::string& demo_out) {
  const std::string key = "operator display: http://127.0.0.1:";
  const auto at = demo_out.find(key);
  if (at == std::string::npos) return 0;
  return std::atoi(demo_out.c_str() + at + key.size());
}

int result_field(const std::string& result, const std::string& name) {
  const auto at = result.find(name + "=");
  return at == std::string::npos ? -1 : std::atoi(result.c_str() + at + name.size() + 1);
}

// Every distinct display state (the parts the assertions need, without the moving top view)
// seen over the page's WebSocket until `stop`.
void watch_display(int port, const std::atomic<bool>& stop, std::vector<std::string>* states) {
  std::set<std::string> seen;
  while (!stop) {
    try {
      display::test::WsClient ws(static_cast<std::uint16_t>(port), "/ws");
      while (!stop && !ws.closed()) {
        const auto m = ws.receive(std::chrono::milliseconds(200));
        if (!m) continue;
        auto j = nlohmann::json::parse(*m, nullptr, false);
        if (j.is_discarded() || !j.contains("instruction")) continue;
        nlohmann::json key = {{"instruction", j["instruction"]},
                              {"alerts", j["alerts"]},
                              {"pose_correction", j["pose_correction"]},
                              {"safety_mode", j["safety"]["mode"]}};
        if (seen.insert(key.dump()).second) states->push_back(key.dump());
      }
    } catch (const std::exception&) {
      sleep_ms(200);
    }
  }
}

}  // namespace

std::string CellRunResult::describe() const {
  return "work folder " + dir +
         (tick_errors.empty() ? "" : "\n--- on_tick errors\n" + tick_errors) +
         "\n--- planner_host\n" + host_out + "\n--- verify_safety\n" + verify_out +
         "\n--- replay\n" + replay_out + "\n--- sim_world (tail)\n" +
         world_out.substr(world_out.size() > 3000 ? world_out.size() - 3000 : 0);
}

CellRunResult run_cell(const std::string& scenario, const std::string& start_after, double run_for_s) {
  CellRunOptions o;
  o.scenario = scenario;
  o.start_after = start_after;
  o.run_for_s = run_for_s;
  return run_cell(o);
}

CellRunResult run_cell(const CellRunOptions& o) {
  const double run_for_s = o.run_for_s;
  CellRunResult r;
  char tmpl[] = "/tmp/hc_cell_it.XXXXXX";
  r.dir = mkdtemp(tmpl);
  const std::string& d = r.dir;
  // The README's main job itself, one scenario, headless: the tests check what a user runs.
  std::vector<std::string> args = {kSrc + "/scripts/demo_full_cell.sh",
                                   "--build",
                                   kBuild,
                                   "--scenario",
                                   o.scenario,
                                   "--headless",
                                   "--timeout",
                                   std::to_string(static_cast<int>(run_for_s)),
                                   "--work",
                                   d + "/cell"};
  if (!o.start_after.empty()) {
    args.push_back("--start-after");
    args.push_back(o.start_after);
  }
  if (o.hw_sim) args.push_back("--hw-sim");
  if (o.dds) args.push_back("--dds");
  const pid_t demo = spawn_to_file(args, d + "/demo.out");
  std::atomic<bool> stop{false};
  std::vector<std::string> states;
  std::thread watcher;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(run_for_s + 120);
  int code = -1;
  while (!exited(demo, &code)) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(demo, SIGTERM);
      code = wait_exit(demo);
      break;
    }
    if (!watcher.joinable()) {
      if (const int port = display_port(slurp(d + "/demo.out")); port > 0) {
        watcher = std::thread(watch_display, port, std::cref(stop), &states);
        r.display_port = port;
      }
    }
    if (o.on_tick && r.display_port > 0) {
      try {  // an escaping exception would leave the demo running and the watcher unjoined
        o.on_tick(r.display_port, d + "/cell");
      } catch (const std::exception& e) {
        r.tick_errors += std::string(e.what()) + "\n";
      }
    }
    sleep_ms(200);
  }
  stop = true;
  if (watcher.joinable()) watcher.join();
  r.display_states = states;
  const std::string w = d + "/cell";
  const std::string result = slurp(w + "/result");
  r.host_exit = result_field(result, "host");
  r.verify_exit = result_field(result, "verify");
  r.replay_exit = result_field(result, "replay");
  r.host_out = slurp(w + "/planner_host.out") + "\n--- demo\n" + slurp(d + "/demo.out");
  r.world_out = slurp(w + "/sim_world.out");
  r.event_log = slurp(w + "/cell.jsonl");
  r.verify_out = slurp(w + "/verify.out");
  r.replay_out = slurp(w + "/replay.out");
  return r;
}

std::vector<std::string> decisions(const CellRunResult& r, const std::string& kind) {
  std::vector<std::string> out;
  std::istringstream in(r.event_log);
  for (std::string l; std::getline(in, l);) {
    if (l.find("\"type\":\"decision\"") != std::string::npos &&
        l.find("\"kind\":\"" + kind + "\"") != std::string::npos) {
      out.push_back(l);
    }
  }
  return out;
}

}  // namespace hybridcell::cell::test
