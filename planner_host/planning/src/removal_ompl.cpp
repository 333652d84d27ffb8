// The only translation unit of hc_planning that includes OMPL.
#include "hybridcell/planning/removal.hpp"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <queue>

namespace hybridcell::planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;

void seed_motion_planner(unsigned seed) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // OMPL warns when reseeded; results are reported
  ompl::RNG::setSeed(seed == 0 ? 1 : seed);
}

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kRotationWeight = 0.5;  // x the group's radius, see make_search

struct Frame {
  Eigen::Vector3d centre;  // the moving group's assembled box centre (rotation pivot)
  double radius{0};        // half its box diagonal: no point of the group is farther from centre
  Bounds obstacles;
  Bounds moving;
};

Displacement displacement(const Eigen::Vector3d& t, const Eigen::Quaterniond& q,
                          const Eigen::Vector3d& c) {
  Displacement d = Displacement::Identity();
  d.translate(c + t);
  d.rotate(q);
  d.translate(-c);
  return d;
}

// Goal poses: straight out along each axis, just past the obstacles' box plus margin.
std::vector<Eigen::Vector3d> goal_translations(const Frame& f, double margin) {
  std::vector<Eigen::Vector3d> goals;
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    up[axis] = f.obstacles.max[axis] - f.moving.min[axis] + margin;
    Eigen::Vector3d down = Eigen::Vector3d::Zero();
    down[axis] = f.obstacles.min[axis] - f.moving.max[axis] - margin;
    goals.push_back(up);
    goals.push_back(down);
  }
  return goals;
}

ob::RealVectorBounds state_bounds(const Frame& f, double margin) {
  ob::RealVectorBounds b(3);
  for (int i = 0; i < 3; ++i) {
    b.setLow(static_cast<unsigned>(i), f.obstacles.min[i] - f.moving.max[i] - 2.0 * margin);
    b.setHigh(static_cast<unsigned>(i), f.obstacles.max[i] - f.moving.min[i] + 2.0 * margin);
  }
  return b;
}

// Checks a motion at as many evenly spaced states as keep every point of the moving group from
// travelling more than `step` between two checks: the centre's travel plus the arc radius x angle
// bounds any point's. So the spacing is in metres whatever the metric weights, and follows the
// part's size. Discrete still: a wall thinner than `step` could be tunnelled, so the
// manifest's step must be smaller than the thinnest wall (docs/planning.md).
class SweepMotionValidator : public ob::MotionValidator {
 public:
  SweepMotionValidator(const ob::SpaceInformationPtr& si, bool se3, double radius, double step)
      : ob::MotionValidator(si), se3_(se3), radius_(radius), step_(step) {}

  // Bisection order: a blocked motion is usually found in a few checks.
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const int n = steps(s1, s2);
    bool free = si_->isValid(s2);
    ob::State* probe = si_->allocState();
    std::queue<std::pair<int, int>> open;  // (first, last) unchecked step indices in 1..n-1
    if (n > 1) open.emplace(1, n - 1);
    while (free && !open.empty()) {
      const auto [a, b] = open.front();
      open.pop();
      const int mid = (a + b) / 2;
      si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(mid) / n, probe);
      free = si_->isValid(probe);
      if (a < mid) open.emplace(a, mid - 1);
      if (mid < b) open.emplace(mid + 1, b);
    }
    si_->freeState(probe);
    free ? ++valid_ : ++invalid_;
    return free;
  }

  // In order from s1, to find the last free state.
  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const int n = steps(s1, s2);
    ob::State* probe = si_->allocState();
    int good = 0;
    while (good < n) {
      si_->getStateSpace()->interpolate(s1, s2, static_cast<double>(good + 1) / n, probe);
      if (!si_->isValid(probe)) break;
      ++good;
    }
    si_->freeState(probe);
    if (good == n) {
      ++valid_;
      return true;
    }
    last_valid.second = static_cast<double>(good) / n;
    if (last_valid.first != nullptr)
      si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
    ++invalid_;
    return false;
  }

 private:
  int steps(const ob::State* s1, const ob::State* s2) const {
    double sweep = 0.0;
    if (se3_) {
      const auto* a = s1->as<ob::SE3StateSpace::StateType>();
      const auto* b = s2->as<ob::SE3StateSpace::StateType>();
      sweep = std::hypot(a->getX() - b->getX(), a->getY() - b->getY(), a->getZ() - b->getZ());
      const auto& qa = a->rotation();
      const auto& qb = b->rotation();
      const double dot =
          std::min(1.0, std::abs(qa.w * qb.w + qa.x * qb.x + qa.y * qb.y + qa.z * qb.z));
      sweep += radius_ * 2.0 * std::acos(dot);
    } else {
      sweep = si_->distance(s1, s2);
    }
    return std::max(1, static_cast<int>(std::ceil(sweep / step_)));
  }

  bool se3_;
  double radius_;
  double step_;
};

// One search (translation or SE(3)) whose trees persist between time slices: RRT-Connect's
// solve() continues from the trees it has.
struct Search {
  bool se3{false};
  ob::StateSpacePtr space;
  ob::SpaceInformationPtr si;
  ob::ProblemDefinitionPtr pdef;
  std::shared_ptr<og::RRTConnect> planner;

  Displacement to_displacement(const ob::State* s, const Frame& f) const {
    if (se3) {
      const auto* st = s->as<ob::SE3StateSpace::StateType>();
      const auto& r = st->rotation();
      return displacement(Eigen::Vector3d(st->getX(), st->getY(), st->getZ()),
                          Eigen::Quaterniond(r.w, r.x, r.y, r.z), f.centre);
    }
    const auto* st = s->as<ob::RealVectorStateSpace::StateType>();
    return displacement(Eigen::Vector3d(st->values[0], st->values[1], st->values[2]),
                        Eigen::Quaterniond::Identity(), f.centre);
  }

  void set_translation(ob::State* s, const Eigen::Vector3d& t) const {
    if (se3) {
      auto* st = s->as<ob::SE3StateSpace::StateType>();
      st->setXYZ(t.x(), t.y(), t.z());
      st->rotation().setIdentity();
    } else {
      for (unsigned i = 0; i < 3; ++i)
        s->as<ob::RealVectorStateSpace::StateType>()->values[i] = t[static_cast<int>(i)];
    }
  }

  long states() const {
    ob::PlannerData data(si);
    planner->getPlannerData(data);
    return static_cast<long>(data.numVertices());
  }
};

std::unique_ptr<Search> make_search(bool se3, CollisionScene& scene, const std::vector<int>& moving,
                                    const std::vector<int>& obstacles, const Frame& f,
                                    const RemovalConfig& config) {
  auto s = std::make_unique<Search>();
  s->se3 = se3;
  const ob::RealVectorBounds b = state_bounds(f, config.margin_m);
  if (se3) {
    auto space = std::make_shared<ob::SE3StateSpace>();
    space->setBounds(b);
    // Unit-free metric: SO(3)'s distance is half the rotation angle, so weight w r makes a
    // rotation by a cost w/2 x the arc the group's farthest point sweeps, in the same metres as a
    // translation. w = 0.5 (a quarter of the farthest arc, about a typical point's) rather than 2
    // (the farthest arc): on alpha 1.5, seeds 1-4, 0.5 solved 4/4 in 5-20 s of CPU, 2 solved
    // 1/2 (and seed 2 not in 50 s). Check spacing does not depend on w (SweepMotionValidator).
    space->setSubspaceWeight(1, kRotationWeight * f.radius);
    s->space = space;
  } else {
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    space->setBounds(b);
    s->space = space;
  }
  s->si = std::make_shared<ob::SpaceInformation>(s->space);
  const Search* self = s.get();
  s->si->setStateValidityChecker([self, &scene, &moving, &obstacles, f](const ob::State* st) {
    return !scene.collides(moving, self->to_displacement(st, f), obstacles);
  });
  s->si->setMotionValidator(
      std::make_shared<SweepMotionValidator>(s->si, se3, f.radius, config.step_m));
  s->si->setup();
  s->pdef = std::make_shared<ob::ProblemDefinition>(s->si);
  ob::ScopedState<> start(s->space);
  s->set_translation(start.get(), Eigen::Vector3d::Zero());
  s->pdef->addStartState(start);
  auto goal = std::make_shared<ob::GoalStates>(s->si);
  for (const Eigen::Vector3d& t : goal_translations(f, config.margin_m)) {
    ob::ScopedState<> g(s->space);
    s->set_translation(g.get(), t);
    goal->addState(g);
  }
  s->pdef->setGoal(goal);
  s->planner = std::make_shared<og::RRTConnect>(s->si);
  s->planner->setProblemDefinition(s->pdef);
  s->planner->setup();
  return s;
}

std::string seconds(double s) {
  char buf[32];
  (void)std::snprintf(buf, sizeof buf, "%.3g", s);
  return buf;
}

}  // namespace

struct RemovalSearch::Impl {
  CollisionScene& scene;
  std::vector<int> moving;
  std::vector<int> obstacles;
  RemovalConfig config;
  Frame f;
  bool overlaps{false};
  std::unique_ptr<Search> searches[2];
  long slice{0};
  double searched_s{0};  // over all runs
  double budget_s{0};    // given, over all runs
};

RemovalSearch::RemovalSearch(CollisionScene& scene, std::vector<int> moving,
                             std::vector<int> obstacles, RemovalConfig config)
    : impl_(std::make_unique<Impl>(Impl{scene,
                                        std::move(moving),
                                        std::move(obstacles),
                                        std::move(config),
                                        {},
                                        false,
                                        {},
                                        0,
                                        0,
                                        0})) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // results are reported, not logged
  Impl& m = *impl_;
  m.f.moving = displaced_bounds(scene, m.moving, Displacement::Identity());
  m.f.centre = m.f.moving.centre();
  m.f.radius = 0.5 * m.f.moving.size().norm();
  m.f.obstacles = displaced_bounds(scene, m.obstacles, Displacement::Identity());
  if (m.obstacles.empty() || !m.f.obstacles.valid()) m.f.obstacles = m.f.moving;
  m.overlaps = scene.collides(m.moving, Displacement::Identity(), m.obstacles);
  if (m.overlaps) return;
  m.searches[0] = make_search(false, scene, m.moving, m.obstacles, m.f, m.config);
  m.searches[1] = make_search(true, scene, m.moving, m.obstacles, m.f, m.config);
}

RemovalSearch::~RemovalSearch() = default;

RemovalResult RemovalSearch::run(double budget_s) {
  Impl& m = *impl_;
  const RemovalConfig& config = m.config;
  RemovalResult r;
  if (m.overlaps) {
    r.note = "overlaps its neighbours in the assembled pose";
    return r;
  }
  // Interleaved slices counted in RRT-Connect iterations, not seconds, so that a seed repeats
  // the same search on a loaded machine (only the budget's end depends on the clock). They grow
  // (x1.5 a round, up to kMaxSlice) so a long budget is not spent on switching; translation gets
  // a third of SE(3)'s iterations (its space is small and saturates). A later run() goes on
  // from the trees and the slice size where the last one stopped.
  constexpr long kFirstSlice = 200;
  constexpr long kMaxSlice = 3000;
  if (m.slice == 0) m.slice = kFirstSlice;
  const auto t0 = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - t0).count(); };
  const auto bounded = [&](long iterations) {
    return ob::PlannerTerminationCondition([&elapsed, budget_s, left = iterations]() mutable {
      return --left < 0 || elapsed() >= budget_s;
    });
  };
  const Search* solved = nullptr;
  while (solved == nullptr && elapsed() < budget_s) {
    for (const auto& s : m.searches) {
      if (s->planner->solve(bounded(s->se3 ? m.slice : m.slice / 3)) ==
          ob::PlannerStatus::EXACT_SOLUTION) {
        solved = s.get();
        break;
      }
    }
    if (config.progress)
      config.progress(
          {m.searched_s + elapsed(), budget_s, m.searches[0]->states() + m.searches[1]->states()});
    m.slice = std::min(kMaxSlice, m.slice * 3 / 2);
  }
  m.searched_s += elapsed();
  m.budget_s += budget_s;
  r.search_s = m.searched_s;
  if (solved == nullptr) {
    r.note = "rrt-connect (translation and se3 interleaved) found no path within its budget of " +
             seconds(m.budget_s) +
             " s (planning.test_budget_s, deepened 4x a pass up to planning.time_budget_s); not "
             "proven impossible";
    return r;
  }
  auto* path = solved->pdef->getSolutionPath()->as<og::PathGeometric>();
  r.raw_waypoints = path->getStateCount();
  // Simplify and shortcut before the path is shown or sent: raw RRT paths wander and spin.
  og::PathSimplifier simplifier(solved->si);
  // Bounded by a count of simplifier steps (repeatable) and by simplify_budget_s.
  const auto s0 = Clock::now();
  simplifier.simplify(*path, ob::PlannerTerminationCondition([&, left = 50]() mutable {
    return --left < 0 ||
           std::chrono::duration<double>(Clock::now() - s0).count() >= config.simplify_budget_s;
  }));
  for (const ob::State* s : path->getStates()) r.path.push_back(solved->to_displacement(s, m.f));
  if (!path_is_free(m.scene, m.moving, r.path, m.obstacles, config.step_m)) {
    // The motion validator checks at the same spacing; a mismatch is a bug, not a path.
    r.path.clear();
    r.note = "the simplified path failed its replay at the check spacing";
    return r;
  }
  r.outcome = RemovalOutcome::kRemovable;
  r.method = solved->se3 ? RemovalMethod::kSe3Rrt : RemovalMethod::kTranslationRrt;
  return r;
}

RemovalResult rrt_removal(CollisionScene& scene, const std::vector<int>& moving,
                          const std::vector<int>& obstacles, const RemovalConfig& config) {
  return RemovalSearch(scene, moving, obstacles, config).run(config.test_budget_s);
}

}  // namespace hybridcell::planning
