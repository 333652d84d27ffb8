// kuka_sim: the simulated KR C4 controller as a process. Runs until SIGINT/SIGTERM.
// Usage: kuka_sim [--robot FILE] [--bind ADDR] [--modbus-port N|-1] [--max-clients N]
//                 [--can IFACE] [--motion-port N|-1] [--cycle-ms X] [--heartbeat-timeout-ms X]
//                 [--rt-priority P] [--log FILE|-] [--trace FILE] [--command-peer ADDR|any]
//                 [--unit-id N] [--initial-q Q1,Q2,...] (rad, the posture at power-on)
//                 [--braking FILE] (how the simulated robot brakes; default: the shipped
//                 sim/kuka_sim/data file) [--brake-wear W] ((0, 1]: 0.8 = brakes 20 % weaker)
//                 [--slow-brake-factor F] (>= 1, braking time x F under the slow_brake fault)
//                 [--override-ramp-s S] (a lowered override ramps the path speed down by
//                 100 % per S seconds; default 0.25)
//                 [--x11-file FILE] (the hardwired safe stop input: "0" in FILE = STOP 0)
//                 [--eki-config FILE] (the EthernetKRL channel file; default: the shipped
//                 kuka/EthernetKRL/HcJobs.xml; its PORT unless --motion-port is given)
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "hybridcell/sim/kuka_sim.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

bool parse_int(const char* s, int lo, int hi, int* out) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < lo || v > hi) return false;
  *out = static_cast<int>(v);
  return true;
}

bool parse_ms(const char* s, double* out_s) {
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v > 0.0) || v > 10000.0) return false;
  *out_s = v / 1000.0;
  return true;
}

// "q1,q2,...": exactly `count` finite numbers.
bool parse_q(const char* s, std::size_t count, std::array<double, hybridcell::safety::kMaxRobotJoints>* out) {
  const char* p = s;
  for (std::size_t j = 0; j < count; ++j) {
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) return false;
    (*out)[j] = v;
    if (j + 1 < count) {
      if (*end != ',') return false;
      p = end + 1;
    } else if (*end != '\0') {
      return false;
    }
  }
  return true;
}

int usage(const char* why) {
  std::fprintf(stderr,
               "kuka_sim: %s\nusage: kuka_sim [--robot FILE] [--bind ADDR] [--modbus-port N|-1] "
               "[--max-clients N] [--can IFACE] [--motion-port N|-1] [--cycle-ms X] "
               "[--heartbeat-timeout-ms X] [--rt-priority P] [--log FILE|-] [--trace FILE] "
               "[--command-peer ADDR|any] [--unit-id N] [--initial-q Q1,Q2,... (rad)] "
               "[--braking FILE] [--brake-wear W (0..1]] [--slow-brake-factor F (>= 1)] "
               "[--override-ramp-s S] [--x11-file FILE] [--eki-config FILE]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using hybridcell::sim::KukaSim;
  hybridcell::sim::KukaSimConfig config;
  std::string robot_path = HC_DEFAULT_ROBOT_FILE;
  std::string initial_q;  // parsed once the robot's joint count is known
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(("missing value after " + a).c_str());
    const char* v = argv[++i];
    bool ok = true;
    if (a == "--robot") {
      robot_path = v;
    } else if (a == "--bind") {
      config.modbus_address = v;
    } else if (a == "--modbus-port") {
      ok = parse_int(v, -1, 65535, &config.modbus_port);
    } else if (a == "--max-clients") {
      ok = parse_int(v, 1, 64, &config.max_modbus_clients);
    } else if (a == "--can") {
      config.can_interface = v;
    } else if (a == "--motion-port") {
      ok = parse_int(v, -1, 65535, &config.motion_port);
    } else if (a == "--cycle-ms") {
      ok = parse_ms(v, &config.controller.cycle_s);
    } else if (a == "--heartbeat-timeout-ms") {
      ok = parse_ms(v, &config.controller.heartbeat_timeout_s);
    } else if (a == "--rt-priority") {
      ok = parse_int(v, 0, 99, &config.rt_priority);
    } else if (a == "--unit-id") {
      ok = parse_int(v, 1, 247, &config.modbus_unit_id);
    } else if (a == "--command-peer") {
      config.command_peer = v;
    } else if (a == "--log") {
      config.log_path = v;
    } else if (a == "--trace") {
      config.trace_path = v;
    } else if (a == "--braking") {
      config.controller.braking_file = v;
    } else if (a == "--brake-wear") {
      char* end = nullptr;
      config.controller.brake_wear = std::strtod(v, &end);
      ok = end != v && *end == '\0' && config.controller.brake_wear > 0.0 &&
           config.controller.brake_wear <= 1.0;
    } else if (a == "--slow-brake-factor") {
      char* end = nullptr;
      config.controller.slow_brake_factor = std::strtod(v, &end);
      ok = end != v && *end == '\0' && config.controller.slow_brake_factor >= 1.0 &&
           config.controller.slow_brake_factor <= 100.0;
    } else if (a == "--override-ramp-s") {
      char* end = nullptr;
      config.controller.override_ramp_s = std::strtod(v, &end);
      ok = end != v && *end == '\0' && config.controller.override_ramp_s > 0.0 &&
           config.controller.override_ramp_s <= 10.0;
    } else if (a == "--eki-config") {
      config.eki_config_file = v;
    } else if (a == "--x11-file") {
      config.x11_file = v;
    } else if (a == "--initial-q") {
      initial_q = v;
    } else {
      return usage(("unknown option " + a).c_str());
    }
    if (!ok) return usage(("bad value '" + std::string(v) + "' for " + a).c_str());
  }
  hybridcell::safety::RobotModel robot;
  std::string error;
  if (!hybridcell::safety::load_robot_model(robot_path, &robot, &error)) {
    std::fprintf(stderr, "kuka_sim: %s\n", error.c_str());
    return 1;
  }
  if (!initial_q.empty()) {
    if (!parse_q(initial_q.c_str(), robot.joint_count, &config.controller.initial_q_rad)) {
      return usage(("--initial-q needs " + std::to_string(robot.joint_count) +
                    " comma-separated angles in rad, got '" + initial_q + "'").c_str());
    }
    config.controller.has_initial_q = true;
  }
  try {
    KukaSim sim(config, robot);
    if (!sim.start(&error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::printf("kuka_sim ready robot=\"%s\" modbus_port=%d motion_port=%d can=%s\n",
                robot.name.c_str(), sim.modbus_port(), sim.motion_port(),
                config.can_interface.empty() ? "-" : config.can_interface.c_str());
    std::fflush(stdout);
    while (g_stop == 0) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    sim.stop();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "kuka_sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
