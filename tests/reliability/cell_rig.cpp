#include "cell_rig.hpp"

#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fake_host.hpp"
#include "hybridcell/hw/motion_client.hpp"
#include "process_util.hpp"

namespace hybridcell::test {

double scheduling_allowance_ms() {
  const char* s = std::getenv("HC_TIMING_SLACK");
  const double slack = s ? std::atof(s) : 1.0;
  return 8.0 * (slack >= 1.0 ? slack : 1.0);
}

namespace {

std::string set_key(std::string text, const std::string& key, const std::string& value) {
  const std::size_t at = text.find("\n" + key + " ");
  if (at == std::string::npos) return text + key + " = " + value + "\n";
  const std::size_t end = text.find('\n', at + 1);
  text.replace(at + 1, end - at - 1, key + " = " + value);
  return text;
}

std::string field(const std::string& line, const std::string& name) {
  const std::size_t at = line.find(" " + name + "=");
  if (at == std::string::npos) return "";
  const std::size_t from = at + name.size() + 2;
  return line.substr(from, line.find(' ', from) - from);
}

std::uint64_t field_u64(const std::string& line, const std::string& name, int base = 10) {
  const std::string v = field(line, name);
  return v.empty() ? 0 : std::strtoull(v.c_str(), nullptr, base);
}

std::vector<std::string> lines_of(const std::string& path) {
  std::vector<std::string> out;
  std::istringstream in(slurp(path));
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

void end_process(pid_t pid) {
  if (pid <= 0) return;
  kill(pid, SIGCONT);  // a test may have left it stopped
  kill(pid, SIGTERM);
  for (int i = 0; i < 200; ++i) {
    if (waitpid(pid, nullptr, WNOHANG) == pid) return;
    sleep_ms(10);
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
}

}  // namespace

CellRig::CellRig(const RigOptions& o, const RobotRigOptions& ro) {
  char tmpl[] = "/tmp/hc_rel.XXXXXX";
  dir_ = mkdtemp(tmpl);
  mcu_port_ = free_loopback_port(SOCK_DGRAM);
  host_port_ = free_loopback_port(SOCK_DGRAM);  // with a proxy: its downstream socket
  const int host_bind = o.proxy ? free_loopback_port(SOCK_DGRAM) : host_port_;
  proxy_port_ = o.proxy ? free_loopback_port(SOCK_DGRAM) : 0;

  // A port that was free a moment ago can be taken meanwhile (an ephemeral port of another
  // connection: seen once, "cannot listen for motion jobs ... Address already in use"), so
  // kuka_sim gets new ports and another start when it exits instead of becoming ready.
  for (int attempt = 0; attempt < 5; ++attempt) {
    modbus_port_ = free_loopback_port(SOCK_STREAM);
    motion_port_ = free_loopback_port(SOCK_STREAM);
    std::vector<std::string> sim_args = {HC_KUKA_SIM, "--robot",
                                         HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot"};
    sim_args.insert(sim_args.end(),
                    {"--modbus-port", std::to_string(modbus_port_), "--motion-port",
                     std::to_string(motion_port_), "--log", dir_ + "/kuka_sim.log"});
    if (ro.hardwired_stop) {
      sim_args.push_back("--x11-file");
      sim_args.push_back(dir_ + "/x11");
    }
    if (ro.sim_trace) {
      sim_args.push_back("--trace");
      sim_args.push_back(dir_ + "/kuka_trace");
    }
    sim_args.insert(sim_args.end(), ro.sim_args.begin(), ro.sim_args.end());
    sim_ = spawn_to_file(sim_args, dir_ + "/kuka_sim.out");
    bool exited = false;
    for (int i = 0; i < 500 && slurp(dir_ + "/kuka_sim.out").find("ready") == std::string::npos; ++i) {
      int status = 0;
      if (waitpid(sim_, &status, WNOHANG) == sim_) {
        exited = true;
        break;
      }
      sleep_ms(10);
    }
    if (!exited) break;
    sim_ = -1;
  }

  key_path_ = dir_ + "/key";
  std::ofstream(key_path_) << std::string(64, 'a') << "\n";
  chmod(key_path_.c_str(), 0600);
  std::string conf = slurp(HC_SOURCE_DIR "/config/safety_mcu.conf");
  const std::vector<std::pair<std::string, std::string>> base = {
      {"robot_file", HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot"},
      {"bind_port", std::to_string(mcu_port_)},
      {"host_port", std::to_string(host_port_)},
      {"key_file", key_path_},
      {"modbus.port", std::to_string(modbus_port_)},
      {"rt_priority", "0"},
      {"cpu", "-1"},
      {"lock_memory", "false"},
      {"report_every_s", "0.5"}};
  for (const auto& [k, v] : base) conf = set_key(conf, k, v);
  if (ro.hardwired_stop) conf = set_key(conf, "hardwired_stop_file", dir_ + "/x11");
  for (const auto& [k, v] : o.config) conf = set_key(conf, k, v);
  std::ofstream(dir_ + "/safety_mcu.conf") << conf;
  if (o.proxy) {
    std::vector<std::string> args = {HC_BIN_DIR "/udp_impair", "--listen",
                                     std::to_string(proxy_port_), "--forward",
                                     std::to_string(mcu_port_), "--bind-forward",
                                     std::to_string(host_port_), "--start-clean", "--trace",
                                     dir_ + "/trace"};
    args.insert(args.end(), o.impairment.begin(), o.impairment.end());
    proxy_ = spawn_to_file(args, dir_ + "/udp_impair.out");
  }
  mcu_ = spawn_to_file({HC_SAFETY_MCU, "--config", dir_ + "/safety_mcu.conf", "--run-for", "150"},
                       dir_ + "/safety_mcu.out");
  if (o.host_thread) {
    FakeHostConfig h;
    h.bind_port = host_bind;
    h.peer_port = o.proxy ? proxy_port_ : mcu_port_;
    host_ = std::make_unique<FakeHost>(h);
  }
}

CellRig::~CellRig() {
  host_.reset();
  end_process(mcu_);
  end_process(proxy_);
  end_process(sim_);
  const char* keep = std::getenv("HC_KEEP_LOGS");
  if (keep == nullptr) std::filesystem::remove_all(dir_);
}

void CellRig::toggle_impairment() const {
  if (proxy_ > 0) kill(proxy_, SIGUSR1);
}

void CellRig::local_reset() const { test::operator_reset_and_start(dir_ + "/safety_mcu.ctl"); }

std::vector<ModeEvent> CellRig::modes() const {
  std::vector<ModeEvent> out;
  for (const std::string& l : lines_of(dir_ + "/safety_mcu.out")) {
    if (l.find("event=mode ") == std::string::npos) continue;
    ModeEvent e;
    e.t_us = field_u64(l, "t_us");
    e.mode = field(l, "mode");
    e.reasons = static_cast<std::uint32_t>(field_u64(l, "reasons", 16));
    e.faults = static_cast<std::uint32_t>(field_u64(l, "faults", 16));
    out.push_back(e);
  }
  return out;
}

std::vector<std::uint64_t> CellRig::overruns() const {
  std::vector<std::uint64_t> out;
  for (const std::string& l : lines_of(dir_ + "/safety_mcu.out")) {
    if (l.find("event=overrun ") != std::string::npos) out.push_back(field_u64(l, "t_us"));
  }
  return out;
}

std::vector<std::uint64_t> CellRig::robot_late_cycles() const {
  std::vector<std::uint64_t> out;
  for (const std::string& l : lines_of(dir_ + "/kuka_sim.log")) {
    if (l.find("event=late ") != std::string::npos) out.push_back(field_u64(l, "mono_us"));
  }
  return out;
}

bool overrun_within(const std::vector<std::uint64_t>& overruns, std::uint64_t from_us,
                    std::uint64_t to_us) {
  for (const std::uint64_t t : overruns) {
    if (t >= from_us && t <= to_us) return true;
  }
  return false;
}

std::vector<RobotEvent> CellRig::robot() const {
  std::vector<RobotEvent> out;
  for (const std::string& l : lines_of(dir_ + "/kuka_sim.log")) {
    if (l.find("event=stop_state") == std::string::npos) continue;
    out.push_back({field_u64(l, "mono_us"), field(l, "stop"), field(l, "drives") == "on"});
  }
  return out;
}

std::vector<Delivery> CellRig::deliveries() const {
  std::vector<Delivery> out;
  for (const std::string& raw : lines_of(dir_ + "/trace")) {
    const std::string l = " " + raw;
    if (l.find(" kind=") == std::string::npos) continue;
    Delivery d;
    d.t_us = field_u64(l, "t_us");
    d.kind = field(l, "kind");
    d.corrupted = field(l, "corrupted") == "1";
    d.truncated = field(l, "truncated") == "1";
    d.type = static_cast<unsigned>(field_u64(l, "type"));
    d.seq = static_cast<unsigned>(field_u64(l, "seq"));
    d.ts_us = field_u64(l, "ts_us");
    d.len = field_u64(l, "len");
    d.bit = field_u64(l, "bit");
    out.push_back(d);
  }
  return out;
}

std::vector<Toggle> CellRig::toggles() const {
  std::vector<Toggle> out;
  for (const std::string& raw : lines_of(dir_ + "/trace")) {
    const std::string l = " " + raw;
    if (l.find(" event=impair") == std::string::npos) continue;
    out.push_back({field_u64(l, "t_us"), l.find("impair on") != std::string::npos,
                   field_u64(l, "last_forward_us")});
  }
  return out;
}

std::string CellRig::mcu_log() const { return slurp(dir_ + "/safety_mcu.out"); }

std::string CellRig::mode_now() const {
  const std::vector<ModeEvent> m = modes();
  return m.empty() ? "" : m.back().mode;
}

bool CellRig::robot_released() const {
  for (int i = 0; i < 60; ++i) {
    const std::vector<RobotEvent> r = robot();
    if (!r.empty() && r.back().stop == "none") return true;
    sleep_ms(5);
  }
  return false;
}

RobotEvent CellRig::robot_stop_after(std::uint64_t since_us) const {
  for (int i = 0; i < 60; ++i) {
    const RobotEvent r = first_robot_stop(robot(), since_us);
    if (r.t_us != 0) return r;
    sleep_ms(5);
  }
  return RobotEvent{};
}

ModeEvent CellRig::wait_mode(std::uint64_t since_us,
                             const std::function<bool(const ModeEvent&)>& pred,
                             int timeout_ms) const {
  const std::uint64_t give_up = mono_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
  do {
    for (const ModeEvent& e : modes()) {
      if (e.t_us >= since_us && pred(e)) return e;
    }
    sleep_ms(5);
  } while (mono_us() < give_up);
  return ModeEvent{};
}

bool CellRig::reach_run(int timeout_ms) {
  const std::uint64_t give_up = mono_us() + static_cast<std::uint64_t>(timeout_ms) * 1000u;
  std::uint64_t last_reset = mono_us();
  while (mono_us() < give_up) {
    const std::string m = mode_now();
    const std::vector<RobotEvent> r = robot();
    const bool released = !r.empty() && r.back().stop == "none";
    if (m == "RUN" && released) return true;
    // The operator's reset: for a FAULT the machine latched, and for a controller that dropped
    // its drives on its own (its heartbeat watchdog, when the loaded machine stalled safety_mcu
    // for 50 ms) while safety_mcu has nothing latched.
    const bool robot_dropped = m == "RUN" && !r.empty() && r.back().stop == "stop1_off";
    if ((m == "FAULT" || robot_dropped) && mono_us() - last_reset > 400'000) {
      local_reset();
      last_reset = mono_us();
    }
    sleep_ms(10);
  }
  return false;
}

bool CellRig::inject_robot_fault(const std::string& kind, std::uint32_t ms) const {
  hw::MotionClient c;
  if (c.connect("127.0.0.1", static_cast<std::uint16_t>(motion_port_), 1000) !=
      hw::MotionStatusCode::kOk) {
    return false;
  }
  hw::FaultRequest f;
  f.kind = kind;
  f.ms = ms;
  return c.send_fault(f) == hw::MotionStatusCode::kOk;
}

void CellRig::pause_host(bool paused) const {
  if (host_) host_->pause(paused);
}

void CellRig::end_sim() {
  end_process(sim_);
  sim_ = -1;
}

RobotEvent first_robot_stop(const std::vector<RobotEvent>& events, std::uint64_t since_us) {
  for (const RobotEvent& e : events) {
    if (e.t_us >= since_us && e.stop != "none") return e;
  }
  return RobotEvent{};
}

std::string robot_stop_at(const std::vector<RobotEvent>& events, std::uint64_t t_us) {
  std::string stop;
  for (const RobotEvent& e : events) {
    if (e.t_us > t_us) break;
    stop = e.stop;
  }
  return stop;
}

std::string mode_at(const std::vector<ModeEvent>& events, std::uint64_t t_us) {
  std::string m;
  for (const ModeEvent& e : events) {
    if (e.t_us > t_us) break;
    m = e.mode;
  }
  return m;
}

}  // namespace hybridcell::test
