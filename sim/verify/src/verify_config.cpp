// VerifyConfig from safety_mcu's own configuration loader, so the parameters cannot drift.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "app_config.hpp"
#include "hybridcell/verify/safety_checks.hpp"

namespace hybridcell::verify {

bool VerifyConfig::from_safety_config(const std::string& path, const safety::RobotModel& robot,
                                      VerifyConfig* out, std::string* error) {
  safety::app::AppConfig app;
  if (!safety::app::load_app_config(path, &app, error)) return false;
  const safety::MonitorConfig& m = app.monitor;
  out->human_speed_m_s = m.separation.human_speed_m_s;
  out->intrusion_m = m.separation.intrusion_m;
  out->tracking_uncertainty_m = m.separation.tracking_uncertainty_m;
  out->robot_uncertainty_m = m.separation.robot_uncertainty_m;
  out->extra_reaction_s = m.rollout.extra_reaction_s;
  // The oldest human frame safety_mcu accepts, its own share (2 cycles + fieldbus) and the
  // controller's reaction: the longest the chain may take from a true body position to braking.
  out->latency_s = static_cast<double>(app.max_frame_age_us) * 1e-6 + m.rollout.extra_reaction_s +
                   robot.reaction_time_s;
  return true;
}

}  // namespace hybridcell::verify
