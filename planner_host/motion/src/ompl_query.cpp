#include "ompl_query.hpp"

#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <limits>
#include <mutex>

namespace hybridcell::motion::detail {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// A uniform sampler whose generator is seeded per query, so results do not depend on how many
// OMPL generators the process created before.
class SeededSampler : public ob::RealVectorStateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, unsigned seed) : ob::RealVectorStateSampler(space) {
    rng_.setLocalSeed(seed);
  }
};

void quiet_ompl_once() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); });
}

}  // namespace

bool plan_joint_path(const safety::RobotModel& robot,
                     const std::function<bool(const hw::JointArray&)>& valid,
                     const hw::JointArray& from, const hw::JointArray& to, const OmplQuery& query,
                     std::vector<hw::JointArray>* path, std::string* why) {
  quiet_ompl_once();
  path->clear();
  const auto n = static_cast<unsigned>(robot.joint_count);
  auto space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (unsigned j = 0; j < n; ++j) {
    bounds.setLow(j, robot.joints[j].min_rad);
    bounds.setHigh(j, robot.joints[j].max_rad);
  }
  space->setBounds(bounds);
  // Each sampler the planner allocates gets its own seed derived from the query's.
  auto counter = std::make_shared<unsigned>(0);
  const unsigned seed = query.seed;
  space->setStateSamplerAllocator([seed, counter](const ob::StateSpace* s) -> ob::StateSamplerPtr {
    return std::make_shared<SeededSampler>(s, seed * 7919u + (*counter)++);
  });
  og::SimpleSetup ss(space);
  const auto to_q = [n](const ob::State* st) {
    hw::JointArray q{};
    const auto* v = st->as<ob::RealVectorStateSpace::StateType>();
    for (unsigned j = 0; j < n; ++j) q[j] = v->values[j];
    return q;
  };
  ss.setStateValidityChecker([&](const ob::State* st) { return valid(to_q(st)); });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(query.resolution);
  ob::ScopedState<> start(space), goal(space);
  for (unsigned j = 0; j < n; ++j) {
    start[j] = from[j];
    goal[j] = to[j];
  }
  ss.setStartAndGoalStates(start, goal);
  const auto si = ss.getSpaceInformation();
  switch (query.kind) {
    case PlannerKind::kRRTConnect:
      ss.setPlanner(std::make_shared<og::RRTConnect>(si));
      break;
    case PlannerKind::kBiTRRT:
      ss.setPlanner(std::make_shared<og::BiTRRT>(si));
      break;
    case PlannerKind::kPRMstar: {
      // Any solution will do: stop at the first one instead of optimising for the whole budget.
      auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
      objective->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
      ss.setOptimizationObjective(objective);
      ss.setPlanner(std::make_shared<og::PRMstar>(si));
      break;
    }
  }
  const ob::PlannerStatus status = ss.solve(query.time_s);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    *why = std::string("OMPL found no path within ") + std::to_string(query.time_s) + " s (" +
           status.asString() + ")";
    return false;
  }
  const og::PathGeometric& p = ss.getSolutionPath();
  for (std::size_t i = 0; i < p.getStateCount(); ++i) path->push_back(to_q(p.getState(i)));
  return true;
}

}  // namespace hybridcell::motion::detail
