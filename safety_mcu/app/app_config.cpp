#include "app_config.hpp"

#include <algorithm>
#include <cmath>

#include "hybridcell/safety/kv_text.hpp"

namespace hybridcell::safety::app {
namespace {

std::string resolve(const std::string& base_dir, const std::string& path) {
  if (path.empty() || path.front() == '/' || base_dir.empty()) return path;
  return base_dir + "/" + path;
}

template <typename T>
bool get_int(KvDocument& doc, const char* key, double lo, double hi, T* out, std::string* e) {
  double v = static_cast<double>(*out);
  if (!doc.opt_double(key, lo, hi, &v, e)) return false;
  if (v != std::floor(v)) {
    *e = std::string("'") + key + "' must be an integer";
    return false;
  }
  *out = static_cast<T>(v);
  return true;
}

bool get_seconds_us(KvDocument& doc, const char* key, double lo, double hi, std::uint64_t* out,
                    std::string* e) {
  double s = static_cast<double>(*out) * 1e-6;
  if (!doc.opt_double(key, lo, hi, &s, e)) return false;
  *out = static_cast<std::uint64_t>(std::llround(s * 1e6));
  return true;
}

bool get_choice(KvDocument& doc, const char* key, const char* a, const char* b, bool* is_b,
                std::string* e) {
  std::string v;
  if (!doc.opt_string(key, &v, e)) return false;
  if (v.empty()) return true;
  if (v == a) {
    *is_b = false;
  } else if (v == b) {
    *is_b = true;
  } else {
    *e = std::string("'") + key + "' must be '" + a + "' or '" + b + "', got '" + v + "'";
    return false;
  }
  return true;
}

// `mode`: bimodal | trimodal | scaling (issue 21), and the speed-scaling keys.
bool parse_mode(KvDocument& doc, MonitorConfig* m, std::string* e) {
  std::string mode;
  if (!doc.opt_string("mode", &mode, e)) return false;
  if (mode == "bimodal" || mode == "trimodal" || mode == "scaling") {
    m->tri_modal = mode == "trimodal";
    m->speed_scaling = mode == "scaling";
  } else if (!mode.empty()) {
    *e = "'mode' must be 'bimodal', 'trimodal' or 'scaling', got '" + mode + "'";
    return false;
  }
  SpeedScalingConfig& c = m->scaling;
  return doc.opt_double("scaling_min_fraction", 0.01, 1.0, &c.min_fraction, e) &&
         doc.opt_double("scaling_rise_per_s", 0.01, 10.0, &c.rise_per_s, e) &&
         doc.opt_double("scaling_hysteresis", 0.0, 0.5, &c.hysteresis, e) &&
         doc.opt_double("scaling_override_ramp_s", 0.01, 5.0, &c.override_ramp_s, e) &&
         doc.opt_double("scaling_lookahead_s", 0.0, 2.0, &c.lookahead_s, e) &&
         doc.opt_double("scaling_speed_tolerance", 0.0, 0.5, &c.speed_tolerance, e);
}

bool parse_monitor(KvDocument& doc, MonitorConfig* m, std::string* e) {
  if (!parse_mode(doc, m, e)) return false;
  SeparationConfig& s = m->separation;
  RolloutConfig& r = m->rollout;
  return doc.opt_double("slow_margin_m", 0, 5, &m->slow_margin_m, e) &&
         get_int(doc, "slow_override_pct", 1, 99, &m->slow_override_pct, e) &&
         get_seconds_us(doc, "hold_time_s", 0, 60, &m->hold_time_us, e) &&
         get_seconds_us(doc, "resume_age_margin_s", 0, 1.0, &m->resume_age_margin_us, e) &&
         get_seconds_us(doc, "human_watchdog_s", 0.001, 1.0, &m->human_watchdog_us, e) &&
         get_seconds_us(doc, "reject_window_s", 0, 3600, &m->reject_window_us, e) &&
         get_int(doc, "max_consecutive_overruns", 1, 1000, &m->max_consecutive_overruns, e) &&
         get_int(doc, "max_consecutive_link_errors", 1, 25, &m->max_consecutive_link_errors, e) &&
         doc.opt_double("joint_limit_tolerance_rad", 0, 0.5, &m->joint_limit_tolerance_rad, e) &&
         doc.opt_double("human_speed_m_s", 1.6, 10, &s.human_speed_m_s, e) &&
         doc.opt_double("human_speed_near_m_s", 2.0, 10, &s.human_speed_near_m_s, e) &&
         doc.opt_double("intrusion_m", 0, 2, &s.intrusion_m, e) &&
         doc.opt_double("tracking_uncertainty_m", 0, 1, &s.tracking_uncertainty_m, e) &&
         doc.opt_double("robot_uncertainty_m", 0, 1, &s.robot_uncertainty_m, e) &&
         get_int(doc, "rollout_intervals", 1, kMaxRolloutIntervals, &r.intervals, e) &&
         doc.opt_double("plan_max_age_s", 0, 5, &r.plan_max_age_s, e) &&
         doc.opt_double("plan_tolerance_rad", 0, 0.5, &r.plan_tolerance_rad, e) &&
         doc.opt_double("plan_velocity_tolerance_rad_s", 0, 5, &r.plan_velocity_tolerance_rad_s,
                        e) &&
         doc.opt_double("plan_max_lag_s", 0, 2, &r.plan_max_lag_s, e) &&
         doc.opt_double("plan_max_lead_s", 0, 2, &r.plan_max_lead_s, e) &&
         get_choice(doc, "plan_deviation_by_acceleration", "false", "true",
                    &r.plan_deviation_by_acceleration, e);
}

// The human-data checks of issue 18: capture in the future, body plausibility, start.
bool parse_human_checks(KvDocument& doc, MonitorConfig* m, std::string* e) {
  BodyPlausibilityConfig& b = m->body;
  bool start_at_startup = m->start_required_at_startup;
  if (!get_seconds_us(doc, "max_capture_future_s", 0, 0.05, &m->max_capture_future_us, e) ||
      !get_int(doc, "min_body_spheres", 1, protocol::kMaxSpheresPerHuman, &b.min_spheres, e) ||
      !doc.opt_double("max_body_radius_m", 0.5, 3.0, &b.max_body_radius_m, e) ||
      !doc.opt_double("max_human_speed_m_s", 2.0, 20, &b.max_speed_m_s, e) ||
      !doc.opt_double("body_noise_m", 0, 1, &b.noise_m, e) ||
      !get_choice(doc, "start_required_at_startup", "false", "true", &start_at_startup, e)) {
    return false;
  }
  m->start_required_at_startup = start_at_startup;
  // The largest payload: a sphere of this radius about the tool point (0: the bare gripper).
  double payload_m = 0;
  if (!doc.opt_double("max_payload_m", 0, 1.0, &payload_m, e)) return false;
  m->max_payload = Payload{};
  if (payload_m > 0) {
    m->max_payload.count = 1;
    m->max_payload.capsules[0].radius = static_cast<float>(payload_m);
  }
  RobotCheckConfig& r = m->robot_checks;
  return doc.opt_double("speed_mismatch_rad_s", 0.01, 5, &r.speed_mismatch_rad_s, e) &&
         get_int(doc, "speed_mismatch_cycles", 1, 100, &r.speed_mismatch_cycles, e) &&
         get_int(doc, "max_echo_lag_cycles", 1, 50, &r.max_echo_lag_cycles, e) &&
         doc.opt_double("envelope_tolerance_rad_s", 0, 1, &r.envelope_tolerance_rad_s, e) &&
         doc.opt_double("envelope_tolerance_frac", 0, 1, &r.envelope_tolerance_frac, e);
}

bool parse_control(KvDocument& doc, const std::string& base_dir, AppConfig* c, std::string* e) {
  std::string path;
  if (!doc.opt_string("control_socket", &path, e) ||
      !get_int(doc, "control_uid", -1, 4294967294.0, &c->control_uid, e)) {
    return false;
  }
  c->control_socket = resolve(base_dir, path);
  std::string hardwired;
  if (!doc.opt_string("hardwired_stop_file", &hardwired, e)) return false;
  c->hardwired_stop_file = resolve(base_dir, hardwired);
  if (!c->control_socket.empty() && c->control_uid < 0) {
    *e = "'control_socket' needs 'control_uid': the one user allowed to reset and start";
    return false;
  }
  return true;
}

bool parse_network(KvDocument& doc, const std::string& base_dir, AppConfig* c, std::string* e) {
  if (!doc.get_string("bind_address", &c->udp.bind_address, e) ||
      !get_int(doc, "bind_port", 1, 65535, &c->udp.bind_port, e) ||
      !doc.get_string("host_address", &c->udp.peer_address, e) ||
      !get_int(doc, "host_port", 1, 65535, &c->udp.peer_port, e) ||
      !get_int(doc, "own_id", 0, 65535, &c->own_id, e) ||
      !get_int(doc, "host_id", 0, 65535, &c->host_id, e) ||
      !get_seconds_us(doc, "max_frame_age_s", 0.001, 1.0, &c->max_frame_age_us, e) ||
      !get_int(doc, "heartbeat_every_cycles", 1, 10000, &c->heartbeat_every_cycles, e)) {
    return false;
  }
  bool allow = false;
  if (!get_choice(doc, "allow_unauthenticated", "false", "true", &allow, e)) return false;
  c->allow_unauthenticated = allow;
  std::string key;
  if (!doc.opt_string("key_file", &key, e)) return false;
  if (key.empty() && !allow) {
    *e = "missing required key 'key_file' (or set allow_unauthenticated = true for tests)";
    return false;
  }
  c->key_file = resolve(base_dir, key);
  return true;
}

bool parse_fieldbus(KvDocument& doc, AppConfig* c, std::string* e) {
  std::string bus;
  if (!doc.get_string("fieldbus", &bus, e)) return false;
  if (bus == "modbus") {
    c->fieldbus = Fieldbus::kModbus;
  } else if (bus == "can") {
    c->fieldbus = Fieldbus::kCan;
  } else {
    *e = "'fieldbus' must be 'modbus' or 'can', got '" + bus + "'";
    return false;
  }
  return doc.opt_string("modbus.host", &c->modbus_host, e) &&
         get_int(doc, "modbus.port", 1, 65535, &c->modbus_port, e) &&
         get_int(doc, "modbus.unit_id", 0, 247, &c->modbus_unit_id, e) &&
         get_int(doc, "fieldbus_timeout_us", 100, 100000, &c->fieldbus_timeout_us, e) &&
         doc.opt_string("can.interface", &c->can_interface, e);
}

}  // namespace

bool parse_app_config(const std::string& text, const std::string& base_dir, AppConfig* out,
                      std::string* error) {
  KvDocument doc;
  if (!doc.parse(text, error)) return false;
  AppConfig c;
  bool realtime = false;
  if (!doc.get_string("robot_file", &c.robot_file, error) ||
      !get_int(doc, "cycle_period_us", 500, 100000, &c.cycle_period_us, error) ||
      !get_choice(doc, "time_base", "monotonic", "realtime", &realtime, error) ||
      !parse_network(doc, base_dir, &c, error) || !parse_fieldbus(doc, &c, error) ||
      !parse_monitor(doc, &c.monitor, error) || !parse_human_checks(doc, &c.monitor, error) ||
      !parse_control(doc, base_dir, &c, error) ||
      !get_int(doc, "rt_priority", 0, 99, &c.rt_priority, error) ||
      !get_int(doc, "cpu", -1, 1023, &c.cpu, error) ||
      !doc.opt_double("report_every_s", 0.1, 3600, &c.report_every_s, error) ||
      !doc.opt_double("run_for_s", 0, 1e7, &c.run_for_s, error)) {
    return false;
  }
  c.time_base = realtime ? TimeBase::kRealtime : TimeBase::kMonotonic;
  bool lock = c.lock_memory;
  if (!get_choice(doc, "lock_memory", "false", "true", &lock, error)) return false;
  c.lock_memory = lock;
  // The cell placement of the robot base may override the robot file's.
  std::array<double, 3> pos{}, rpy{};
  const bool has_pos = doc.find("robot_base.position_m") != nullptr;
  const bool has_rpy = doc.find("robot_base.rpy_deg") != nullptr;
  if (has_pos && !doc.get_doubles("robot_base.position_m", pos, error)) return false;
  if (has_rpy && !doc.get_doubles("robot_base.rpy_deg", rpy, error)) return false;
  // safety_mcu's share of the reaction time: a measurement may be one cycle old when read, the
  // decision takes up to one cycle, and the command then needs the fieldbus transaction. Each
  // tolerated link error (max_consecutive_link_errors - 1 in a row) can hold a command back
  // by one more cycle.
  // The controller's own heartbeat watchdog (issue 19 §4): when safety_mcu dies right after
  // writing RUN, the controller keeps that command until its watchdog expires, so the budget
  // is also at least the watchdog plus the cycle in which the last decision was taken.
  const double cycle_s = static_cast<double>(c.cycle_period_us) * 1e-6;
  double watchdog_s = 0.008;
  if (!doc.opt_double("controller_watchdog_s", 0.001, 1.0, &watchdog_s, error)) return false;
  const double derived_extra =
      std::max(2.0 * cycle_s + static_cast<double>(c.fieldbus_timeout_us) * 1e-6 +
                   static_cast<double>(c.monitor.max_consecutive_link_errors - 1) * cycle_s,
               watchdog_s + cycle_s);
  double extra = derived_extra;
  if (!doc.opt_double("extra_reaction_s", derived_extra, 1.0, &extra, error)) return false;
  c.monitor.rollout.extra_reaction_s = extra;
  // The command in force may be at most T_r's share old: a measurement a cycle old, decided and
  // written, then no good write for longer than this => FAULT.
  c.monitor.cycle_period_us = c.cycle_period_us;
  c.monitor.max_write_gap_us =
      static_cast<std::uint64_t>(std::llround(extra * 1e6)) - c.cycle_period_us;
  if (const std::string unused = doc.first_unused(); !unused.empty()) {
    *error = unused;
    return false;
  }
  c.robot_file = resolve(base_dir, c.robot_file);
  if (!load_robot_model(c.robot_file, &c.robot, error)) {
    *error = "robot_file: " + *error;
    return false;
  }
  if (has_pos) c.robot.base_position = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  if (has_rpy) {
    constexpr double kDeg = 3.14159265358979323846 / 180.0;
    c.robot.base_rotation = rotation_from_rpy(rpy[0] * kDeg, rpy[1] * kDeg, rpy[2] * kDeg);
  }
  *out = std::move(c);
  return true;
}

bool load_app_config(const std::string& path, AppConfig* out, std::string* error) {
  std::string text;
  if (!read_text_file(path, &text, error)) return false;
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  if (!parse_app_config(text, dir, out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace hybridcell::safety::app
