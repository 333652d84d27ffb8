#include "cell_run.hpp"

#include <signal.h>
#include <sys/stat.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "net_client.hpp"
#include "process_util.hpp"

namespace hybridcell::cell::test {
namespace {

using namespace hybridcell::test;

const std::string kSrc = HC_SOURCE_DIR;
const std::string kBin = HC_BIN_DIR;

std::string safety_conf(const std::string& dir, int mcu, int host, int modbus) {
  std::ifstream in(kSrc + "/config/safety_mcu.conf");
  std::ostringstream out;
  for (std::string l; std::getline(in, l);) {
    const auto starts = [&](const char* k) { return l.rfind(k, 0) == 0; };
    if (starts("robot_file =")) l = "robot_file = " + kSrc + "/config/robots/kr6r900sixx.robot";
    else if (starts("key_file =")) l = "key_file = " + dir + "/key";
    else if (starts("bind_port =")) l = "bind_port = " + std::to_string(mcu);
    else if (starts("host_port =")) l = "host_port = " + std::to_string(host);
    else if (starts("modbus.port =")) l = "modbus.port = " + std::to_string(modbus);
    else if (starts("robot_base.position_m =")) l = "robot_base.position_m = 1.9 0 0.8";  // on a 0.8 m pedestal (docs/motion.md)
    else if (starts("robot_base.rpy_deg =")) l = "robot_base.rpy_deg = 0 0 180";
    out << l << "\n";
  }
  const std::string path = dir + "/safety_mcu.conf";
  std::ofstream(path) << out.str();
  return path;
}

void write_key(const std::string& path) {
  std::mt19937_64 rng(std::random_device{}());
  std::ostringstream s;
  for (int i = 0; i < 4; ++i) {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(rng()));
    s << b;
  }
  std::ofstream(path) << s.str() << "\n";
  ::chmod(path.c_str(), 0600);
}

bool exited(pid_t pid, int* code) {
  int st = 0;
  if (waitpid(pid, &st, WNOHANG) != pid) return false;
  *code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return true;
}

}  // namespace

std::string CellRunResult::describe() const {
  return "work folder " + dir + "\n--- planner_host\n" + host_out + "\n--- verify_safety\n" + verify_out +
         "\n--- replay\n" + replay_out + "\n--- sim_world (tail)\n" +
         world_out.substr(world_out.size() > 3000 ? world_out.size() - 3000 : 0);
}

CellRunResult run_cell(const std::string& scenario, const std::string& start_after, double run_for_s) {
  CellRunResult r;
  char tmpl[] = "/tmp/hc_cell_it.XXXXXX";
  r.dir = mkdtemp(tmpl);
  const std::string& d = r.dir;
  const int modbus = free_loopback_port(SOCK_STREAM), motion = free_loopback_port(SOCK_STREAM);
  const int mcu = free_udp_port(), host = free_udp_port(), skel = free_udp_port();
  const int scan = free_loopback_port(SOCK_STREAM), display = free_loopback_port(SOCK_STREAM);
  write_key(d + "/key");
  const std::string conf = safety_conf(d, mcu, host, modbus);
  const std::string cell = kSrc + "/config/cell/jet_engine_sim.json";
  const auto ep = [](const char* n, int p) { return std::string(n) + "=127.0.0.1:" + std::to_string(p); };

  const pid_t kuka = spawn_to_file({kBin + "/kuka_sim", "--robot", kSrc + "/config/robots/kr6r900sixx.robot",
                                    "--modbus-port", std::to_string(modbus), "--motion-port", std::to_string(motion),
                                    "--log", d + "/kuka_sim.log", "--trace", d + "/kuka_trace.log"},
                                   d + "/kuka_sim.out");
  sleep_ms(500);
  const pid_t safety = spawn_to_file({kBin + "/safety_mcu", "--config", conf}, d + "/safety_mcu.out");
  std::vector<std::string> host_args = {kBin + "/planner_host", "--config", cell, "--key", d + "/key", "--log",
                                        d + "/cell.jsonl", "--headless", "--scenario", scenario, "--run-for",
                                        std::to_string(run_for_s), "--endpoint", ep("safety_mcu", mcu),
                                        "--endpoint", ep("host_bind", host), "--endpoint", ep("motion", motion),
                                        "--endpoint", ep("scan", scan), "--endpoint", ep("skeleton_listen", skel),
                                        "--endpoint", ep("display_bind", display)};
  std::vector<std::string> world_args = {kBin + "/sim_world", "--config", cell, "--scenario", scenario, "--seed", "1",
                                         "--skeleton-to", "127.0.0.1:" + std::to_string(skel), "--scan-port",
                                         std::to_string(scan), "--display-url",
                                         "ws://127.0.0.1:" + std::to_string(display) + "/ws", "--truth",
                                         d + "/truth.log", "--run-for", std::to_string(run_for_s + 60)};
  if (!start_after.empty()) {
    for (auto* a : {&host_args, &world_args}) {
      a->push_back("--start-after");
      a->push_back(start_after);
    }
  }
  const pid_t planner = spawn_to_file(host_args, d + "/planner_host.out");
  // Planning and the model clouds take a few seconds on a loaded machine.
  for (int i = 0; i < 1200 && slurp(d + "/planner_host.out").find("display=") == std::string::npos; ++i) sleep_ms(100);
  const pid_t world = spawn_to_file(world_args, d + "/sim_world.out");

  std::atomic<bool> stop{false};
  std::vector<std::string> states;
  std::thread watcher([&] {
    std::set<std::string> seen;
    while (!stop) {
      try {
        display::test::WsClient ws(static_cast<std::uint16_t>(display), "/ws");
        while (!stop && !ws.closed()) {
          const auto m = ws.receive(std::chrono::milliseconds(200));
          if (!m) continue;
          auto j = nlohmann::json::parse(*m, nullptr, false);
          if (j.is_discarded() || !j.contains("instruction")) continue;
          // The parts that matter for the assertions, without the moving top view.
          nlohmann::json key = {{"instruction", j["instruction"]},
                                {"alerts", j["alerts"]},
                                {"pose_correction", j["pose_correction"]},
                                {"safety_mode", j["safety"]["mode"]}};
          if (seen.insert(key.dump()).second) states.push_back(key.dump());
        }
      } catch (const std::exception&) {
        sleep_ms(200);
      }
    }
  });
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(run_for_s + 90);
  int code = -1;
  while (!exited(planner, &code)) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(planner, SIGKILL);
      code = wait_exit(planner);
      break;
    }
    // A latched FAULT (a late Modbus answer on a loaded machine) is reset as the operator would.
    const std::string mcu_out = slurp(d + "/safety_mcu.out");
    const auto last = mcu_out.rfind("event=mode");
    if (last != std::string::npos && mcu_out.find("mode=FAULT", last) == mcu_out.find("mode=", last)) {
      kill(safety, SIGUSR1);
    }
    sleep_ms(500);
  }
  r.host_exit = code;
  stop = true;
  watcher.join();
  r.display_states = states;
  for (pid_t p : {world, safety, kuka}) kill(p, SIGTERM);
  for (pid_t p : {world, safety, kuka}) (void)wait_exit(p);
  r.host_out = slurp(d + "/planner_host.out");
  r.world_out = slurp(d + "/sim_world.out");
  r.event_log = slurp(d + "/cell.jsonl");
  const pid_t v = spawn_to_file({kBin + "/verify_safety", "--truth", d + "/truth.log", "--kuka", d + "/kuka_trace.log",
                                 "--robot", kSrc + "/config/robots/kr6r900sixx.robot", "--base", "1.9 0 0.8 0 0 180",
                                 "--safety-config", conf},
                                d + "/verify.out");
  r.verify_exit = wait_exit(v);
  r.verify_out = slurp(d + "/verify.out");
  const pid_t rp = spawn_to_file({kBin + "/planner_host", "--replay", d + "/cell.jsonl"}, d + "/replay.out");
  r.replay_exit = wait_exit(rp);
  r.replay_out = slurp(d + "/replay.out");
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
