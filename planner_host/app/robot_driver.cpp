#include "robot_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "hybridcell/hw/motion_client.hpp"
#include "hybridcell/motion/cell_layout.hpp"
#include "hybridcell/motion/cell_scene.hpp"
#include "hybridcell/motion/motion_planner.hpp"
#include "hybridcell/motion/person_clearance.hpp"
#include "hybridcell/motion/plan_tracker.hpp"
#include "hybridcell/motion/robot_plan_window.hpp"
#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/tracking/live_tracker.hpp"
#include "safety_link.hpp"

namespace hybridcell::cell {
namespace {

constexpr std::uint32_t kJobsPerTransfer = 5;
// A measured progress older than this is not extrapolated further (PlanTracker extrapolates at
// most 0.1 s); the path-rate model takes over.
constexpr std::uint64_t kMeasuredFreshUs = 100'000;
// A waiting stretch is re-judged this often (a path_clearance costs about 0.5 ms).
constexpr std::uint64_t kGateRecheckUs = 100'000;

Eigen::Isometry3d to_iso(const display::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const auto& q = p.quaternion_wxyz;
  t.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position_m[0], p.position_m[1], p.position_m[2]);
  return t;
}

}  // namespace

struct RobotDriver::Impl {
  CellConfig config;
  SafetyLink* safety;
  motion::CellLayout layout;
  safety::RobotModel robot;
  std::unique_ptr<motion::CellScene> scene;
  std::unique_ptr<motion::MotionPlanner> planner;
  hw::MotionClient client;

  std::mutex mutex;
  std::deque<RobotRequest> queue;
  std::vector<RobotEvent> events;
  hw::JointArray q{};  // believed posture
  std::string status = "idle";

  // The running transfer.
  bool active = false;
  std::string part;
  motion::TransferPlan plan;
  std::uint32_t first_id = 1, next_id = 1, plan_id = 0;
  // Idle, the robot stands where the last transfer left it (or at home): the host declares that
  // as an explicit hold, so that safety_mcu's roll-out need not assume an idle robot may drive
  // off at any moment (docs/safety.md, known limits of speed scaling). Not after a failed
  // transfer: the robot may still be braking from where the host last believed it.
  bool rest_known = true;
  bool idle_hold_id = false;  // the hold has its own plan id
  double progress_s = 0;
  double path_rate = 0;  // the controller's path-speed factor as the host follows it (0..1)
  // Progress measured from the controller's cyclic job status (joint positions): preferred
  // over the path-rate model above, which only fills in while no fresh sample is there.
  motion::PlanTracker tracker;
  std::uint64_t measured_us = 0;  // 0: no sample for this transfer yet
  // The stretches sent so far: jobs [0, next_job) are with the controller, and the path clock
  // never runs past the end of the last of them (sent_end_s) while the rest waits.
  std::size_t next_job = 0;
  std::size_t done_jobs = 0;
  double sent_end_s = 0;
  // The end of the last job the controller has reported running or done: its rate model never
  // carries the host's belief past it (modelled_progress).
  double started_end_s = 0;
  std::function<protocol::HumanSpheres()> people;
  motion::PersonPredictor predictor;
  motion::JobGate gate;
  std::uint64_t next_gate_us = 0;
  std::atomic<bool> stop{false};
  std::thread thread;

  void push(InputKind k, const std::string& p, const std::string& detail) {
    std::lock_guard<std::mutex> lock(mutex);
    events.push_back({k, p, detail});
  }
  void set_status(const std::string& s) {
    std::lock_guard<std::mutex> lock(mutex);
    status = s;
  }

  void fail(const std::string& why) {
    std::printf("planner_host: level=warn robot=failed part=\"%s\" reason=\"%s\"\n", part.c_str(), why.c_str());
    std::fflush(stdout);
    if (client.connected()) {
      hw::MotionJob abort;
      abort.id = next_id++;
      abort.type = hw::JobType::kAbort;
      (void)client.send(abort);
    }
    push(InputKind::kRobotFailed, part, why);
    active = false;
    rest_known = false;
    set_status("failed: " + why);
  }

  void begin(const RobotRequest& r) {
    part = r.part;
    motion::TransferRequest tr;
    {
      std::lock_guard<std::mutex> lock(mutex);
      tr.q_start = q;
    }
    tr.part = r.part;
    tr.part_pose_cp2 = to_iso(r.pick);
    tr.assembled = r.assembled;
    tr.insertion_direction = Eigen::Vector3d(r.insertion_direction[0], r.insertion_direction[1], r.insertion_direction[2]);
    first_id = next_id;
    next_id += kJobsPerTransfer + 1;
    motion::MotionConfig with_ids = planner->config();
    with_ids.first_job_id = first_id;
    planner = std::make_unique<motion::MotionPlanner>(robot, *scene, with_ids);
    set_status("planning " + r.part);
    const motion::MotionResult res = planner->plan_transfer(tr, &plan);
    if (!res.ok()) {
      active = true;  // so fail() reports this part
      fail(std::string("motion planning: ") + motion::to_string(res.error) + ": " + res.reason);
      return;
    }
    std::printf("planner_host: level=info robot=planned part=\"%s\" jobs=%zu duration_s=%.2f planning_s=%.3f\n",
                r.part.c_str(), plan.jobs.size(), plan.path.duration_s(), plan.planning_time_s);
    std::fflush(stdout);
    active = true;
    progress_s = 0;
    path_rate = 0;
    tracker = motion::PlanTracker();
    tracker.reset(&plan.path);
    measured_us = 0;
    next_job = done_jobs = 0;
    sent_end_s = 0;
    started_end_s = 0;
    gate.reset();
    next_gate_us = 0;
    ++plan_id;
    idle_hold_id = false;
    advance(tracking::monotonic_us());
  }

  // Sends the next stretch of the transfer once the one before it is done and the people let
  // it start (the class comment). Jobs are sent all at once when the plan is not the usual five.
  void advance(std::uint64_t now_us) {
    if (!active || next_job >= plan.jobs.size() || next_job > done_jobs) return;
    const bool five =
        plan.jobs.size() == kJobsPerTransfer && plan.job_end_s.size() == kJobsPerTransfer;
    const std::size_t end = !five ? plan.jobs.size() : next_job == 0 ? 2 : plan.jobs.size();
    if (config.avoid_people && people && five) {
      if (now_us < next_gate_us) return;
      next_gate_us = now_us + kGateRecheckUs;
      predictor.update(people(), now_us);
      const double from = next_job == 0 ? 0.0 : plan.job_end_s[next_job - 1];
      const motion::PathClearance c = motion::path_clearance(
          robot, plan.path, from, plan.job_end_s[end - 1], predictor.spheres(), predictor.config());
      const bool was_waiting = gate.waiting();
      const double now_s = static_cast<double>(now_us) * 1e-6;
      const double waited = gate.waited_s(now_s);
      const char* stretch = next_job == 0 ? "pick" : "place";
      if (!gate.may_start(c, now_s)) {
        if (!was_waiting) {
          std::printf(
              "planner_host: level=info robot=waits part=\"%s\" stretch=%s clearance_m=%.2f "
              "at_path_s=%.2f "
              "reason=\"a person is in the way of the %s\"\n",
              part.c_str(), stretch, c.clearance_m, c.at_path_s, stretch);
          std::fflush(stdout);
          set_status("waiting: a person is in the way of the " + std::string(stretch) + " of " +
                     part);
        }
        return;
      }
      if (was_waiting) {
        std::printf(
            "planner_host: level=info robot=goes part=\"%s\" stretch=%s waited_s=%.2f "
            "clearance_m=%.2f "
            "total_waited_s=%.1f\n",
            part.c_str(), stretch, waited, c.clearance_m, gate.total_waited_s());
        std::fflush(stdout);
      }
    }
    // The window reaching into the new stretch goes to safety_mcu before the controller has the
    // jobs: until then the window holds where the sent jobs end (send_plan), which is true only
    // while the controller has nothing beyond.
    const std::size_t first_unsent = next_job;
    next_job = end;
    sent_end_s = plan.job_end_s.empty() ? plan.path.duration_s() : plan.job_end_s[end - 1];
    send_plan(now_us);
    for (std::size_t k = first_unsent; k < end; ++k) {
      if (client.send(plan.jobs[k]) != hw::MotionStatusCode::kOk) {
        fail("cannot send the motion job: " + client.last_error());
        return;
      }
    }
    set_status("moving " + part);
  }

  void on_status(const hw::MotionStatus& s) {
    if (!active || s.job_id < first_id || s.job_id >= first_id + plan.jobs.size()) return;
    const std::size_t k = s.job_id - first_id;
    if (s.state == hw::JobState::kRunning || s.state == hw::JobState::kDone) {
      started_end_s = std::max(
          started_end_s, k < plan.job_end_s.size() ? plan.job_end_s[k] : plan.path.duration_s());
    }
    if (s.state == hw::JobState::kRunning) {
      if (s.joint_count == robot.joint_count) {
        measured_us = tracking::monotonic_us();
        tracker.update(s.q, measured_us);
        progress_s = tracker.progress_s();
      } else {
        progress_s = std::max(progress_s, k == 0 ? 0.0 : plan.job_end_s[k - 1]);
      }
    } else if (s.state == hw::JobState::kDone) {
      progress_s = plan.job_end_s[k];
      done_jobs = std::max(done_jobs, k + 1);
      {
        std::lock_guard<std::mutex> lock(mutex);
        for (std::size_t j = 0; j < s.joint_count && j < q.size(); ++j) q[j] = s.q[j];
      }
      if (plan.jobs[k].type == hw::JobType::kPick) push(InputKind::kRobotPicked, part, "");
      if (k + 1 == plan.jobs.size()) {
        push(InputKind::kRobotDone, part, "");
        active = false;
        rest_known = true;
        set_status("idle");
      }
    } else if (s.state == hw::JobState::kAborted || s.state == hw::JobState::kRejected) {
      fail(std::string("job ") + std::to_string(s.job_id) + " " + hw::to_string(s.state) + ": " + s.message);
    }
  }

  // Windows run at the path's full rate from the robot's progress: safety_mcu matches the
  // measured state along the plan's path at any path rate in [0, 1] (docs/safety.md
  // "Roll-out"), so a held, ramping or braking robot keeps its plan, while a window slowed to a
  // modelled rate would be outrun by a controller that ramps sooner than modelled.
  void send_plan(std::uint64_t now_us) {
    protocol::RobotPlan rp;
    motion::PlanWindowConfig window;
    window.end_s = sent_end_s;  // the controller has no motion beyond the jobs sent
    if (active && measured_us != 0 && now_us - measured_us < kMeasuredFreshUs) {
      const double ahead = std::min(0.1, static_cast<double>(now_us - measured_us) * 1e-6);
      const double progress = tracker.progress_s() + tracker.measured_rate() * ahead;
      (void)motion::robot_plan_window(plan.path, progress, now_us, plan_id, window, &rp);
    } else if (active) {
      (void)motion::robot_plan_window(plan.path, progress_s, now_us, plan_id, window, &rp);
    } else if (rest_known) {
      if (!idle_hold_id) ++plan_id;
      idle_hold_id = true;
      motion::TimedPath rest;
      rest.joint_count = robot.joint_count;
      rest.t_s = {0.0};
      {
        std::lock_guard<std::mutex> lock(mutex);
        rest.q = {q};
      }
      rest.qd = {hw::JointArray{}};
      (void)motion::robot_plan_window(rest, 0.0, now_us, plan_id, {}, &rp);
    } else {
      rp.plan_id = plan_id;
      rp.start_time_us = now_us;
      rp.joint_count = static_cast<std::uint8_t>(robot.joint_count);
      rp.waypoint_count = 0;
    }
    // The part the gripper carries (issue 19 §2): a sphere about the tool point that holds all
    // of it, from a second before the pick ends (the plan window reaches that far ahead, so the
    // roll-out that sweeps the lift already knows) until the place ends (jobs: move, pick, move,
    // place, move).
    const double progress_now = std::max(progress_s, tracker.progress_s());
    const bool holding = plan.job_end_s.size() >= 4 && progress_now >= plan.job_end_s[1] - 1.0 &&
                         progress_now <= plan.job_end_s[3];
    if (config.declare_payload && active && holding && plan.held_extent_m > 0) {
      rp.payload_count = 1;
      rp.payload[0] = protocol::PayloadCapsule{};
      rp.payload[0].radius = static_cast<float>(plan.held_extent_m + 0.005);
    }
    if (safety != nullptr) (void)safety->send(rp, now_us);
  }

  void run() {
    using clock = std::chrono::steady_clock;
    auto last = clock::now();
    auto next_plan = last, next_connect = last;
    const auto plan_period = std::chrono::duration<double>(config.timings.robot_plan_period_s);
    while (!stop) {
      const auto now = clock::now();
      if (!client.connected() && now >= next_connect) {
        next_connect = now + std::chrono::seconds(1);
        if (client.connect(config.endpoints.motion.host, config.endpoints.motion.port, 500) == hw::MotionStatusCode::kOk) {
          std::printf("planner_host: level=info robot=connected motion=%s\n", config.endpoints.motion.str().c_str());
          std::fflush(stdout);
        }
        if (active && !client.connected()) fail("the controller's motion channel is gone");
      }
      connected_flag = client.connected();
      if (!active && client.connected()) {
        RobotRequest r;
        bool have = false;
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (!queue.empty()) {
            r = queue.front();
            queue.pop_front();
            have = true;
          }
        }
        if (have) {
          begin(r);
          last = clock::now();  // the planning time is no motion of the controller's
        }
      }
      if (client.connected()) {
        hw::MotionStatus st;
        const auto code = client.receive(20, &st);
        if (code == hw::MotionStatusCode::kOk) on_status(st);
        if (code == hw::MotionStatusCode::kDisconnected) {
          client.close();
          if (active) fail("the controller closed the motion channel");
        }
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      const double dt = std::chrono::duration<double>(clock::now() - last).count();
      last = clock::now();
      if (active) {
        double target = 0;
        if (safety != nullptr) {
          if (const auto s = safety->latest()) {
            if (s->status.mode == protocol::SafetyMode::kRun) target = 1;
            if (s->status.mode == protocol::SafetyMode::kSlow) target = s->status.speed_override_pct / 100.0;
          }
        }
        // The controller ramps its path rate towards what safety_mcu allows, not in one step.
        const double step = dt / config.timings.controller_ramp_s;
        path_rate = target > path_rate ? std::min(target, path_rate + step)
                                       : std::max(target, path_rate - step);
        const bool measured = measured_us != 0 && tracking::monotonic_us() - measured_us < kMeasuredFreshUs;
        if (!measured) {
          progress_s = motion::modelled_progress(progress_s, path_rate, dt,
                                                 std::min(sent_end_s, started_end_s));
        }
        hw::JointArray qn{};
        if (plan.path.sample(progress_s, &qn)) {
          std::lock_guard<std::mutex> lock(mutex);
          q = qn;
        }
      }
      if (active) advance(tracking::monotonic_us());
      if (clock::now() >= next_plan) {
        next_plan = clock::now() + std::chrono::duration_cast<clock::duration>(plan_period);
        send_plan(tracking::monotonic_us());
      }
    }
  }
  std::atomic<bool> connected_flag{false};
};

RobotDriver::RobotDriver(const CellConfig& config, const planning::Manifest& manifest, SafetyLink* safety)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.config = config;
  m.safety = safety;
  std::string error;
  if (!motion::load_cell_layout(config.file, &m.layout, &error)) throw std::runtime_error("robot: " + error);
  if (!safety::load_robot_model(config.robot_file, &m.robot, &error)) throw std::runtime_error("robot: " + error);
  motion::apply_base(m.layout, &m.robot);
  m.scene = motion::CellScene::create(m.layout, manifest, m.robot, {}, &error);
  if (!m.scene) throw std::runtime_error("robot: collision scene: " + error);
  m.planner = std::make_unique<motion::MotionPlanner>(m.robot, *m.scene, motion::MotionConfig{});
  for (std::size_t j = 0; j < m.layout.home_joint_count; ++j) m.q[j] = m.layout.home_q_rad[j];
}

RobotDriver::~RobotDriver() {
  impl_->stop = true;
  if (impl_->thread.joinable()) impl_->thread.join();
}

void RobotDriver::set_people(std::function<protocol::HumanSpheres()> latest) {
  impl_->people = std::move(latest);
}

void RobotDriver::start() {
  impl_->thread = std::thread([this] { impl_->run(); });
}

void RobotDriver::submit(const RobotRequest& request) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->queue.push_back(request);
}

std::vector<RobotEvent> RobotDriver::take_events() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::vector<RobotEvent> out;
  out.swap(impl_->events);
  return out;
}

std::vector<std::array<double, 2>> RobotDriver::link_polyline() const {
  hw::JointArray q{};
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    q = impl_->q;
  }
  safety::JointVector jq{};
  for (std::size_t i = 0; i < jq.size() && i < q.size(); ++i) jq[i] = q[i];
  safety::RobotPose pose;
  safety::forward_kinematics(impl_->robot, jq, &pose);
  std::vector<std::array<double, 2>> out;
  for (std::size_t i = 0; i < pose.capsule_count; ++i) {
    if (i == 0) out.push_back({pose.capsules[i].a.x(), pose.capsules[i].a.y()});
    out.push_back({pose.capsules[i].b.x(), pose.capsules[i].b.y()});
  }
  return out;
}

std::vector<double> RobotDriver::posture() const {
  // The robot's joints only: q has room for the largest robot (safety::kMaxRobotJoints).
  const auto n = static_cast<std::ptrdiff_t>(std::min(impl_->robot.joint_count, impl_->q.size()));
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return {impl_->q.begin(), impl_->q.begin() + n};
}

bool RobotDriver::connected() const { return impl_->connected_flag; }

std::string RobotDriver::status_line() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->status;
}

}  // namespace hybridcell::cell
