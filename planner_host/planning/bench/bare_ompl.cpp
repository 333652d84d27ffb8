#include "bare_ompl.hpp"

#include <fcl/narrowphase/collision.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/SE3StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <memory>

namespace hybridcell::planning::bench {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using Model = fcl::BVHModel<fcl::OBBRSSd>;

namespace {

// A world-frame copy of the mesh in its assembled pose (FCL transforms then only carry the
// search's displacement).
std::shared_ptr<Model> world_model(const PartSpec& part, double scale, Bounds& bounds) {
  auto model = std::make_shared<Model>();
  std::vector<fcl::Vector3d> pts;
  for (const Eigen::Vector3d& v : part.mesh.vertices) {
    pts.push_back(scale * (part.pose * v));
    bounds.add(pts.back());
  }
  std::vector<fcl::Triangle> tris;
  for (const auto& t : part.mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  model->beginModel();
  model->addSubModel(pts, tris);
  model->endModel();
  return model;
}

}  // namespace

BareRun bare_rrt_connect(const Manifest& manifest, int moving, unsigned seed, double budget_s) {
  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
  ompl::RNG::setSeed(seed == 0 ? 1 : seed);
  // OMPL.app plans in the model's own units, so its default metric, range and resolution are in
  // those: the baseline does the same.
  const double scale = manifest.units == "mm" ? 1000.0 : 1.0;
  Bounds mb;
  Bounds obb;
  const auto robot = world_model(manifest.parts[static_cast<std::size_t>(moving)], scale, mb);
  std::vector<std::shared_ptr<Model>> obstacles;
  for (std::size_t i = 0; i < manifest.parts.size(); ++i) {
    if (static_cast<int>(i) != moving)
      obstacles.push_back(world_model(manifest.parts[i], scale, obb));
  }
  const Eigen::Vector3d c = mb.centre();
  const double margin = 0.02 * scale;  // the removal stage's default margin_m
  auto space = std::make_shared<ob::SE3StateSpace>();
  ob::RealVectorBounds b(3);
  for (unsigned i = 0; i < 3; ++i) {
    b.setLow(i, obb.min[i] - mb.max[i] - 2.0 * margin);
    b.setHigh(i, obb.max[i] - mb.min[i] + 2.0 * margin);
  }
  space->setBounds(b);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker([&](const ob::State* s) {
    const auto* st = s->as<ob::SE3StateSpace::StateType>();
    const auto& r = st->rotation();
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.translate(c + Eigen::Vector3d(st->getX(), st->getY(), st->getZ()));
    d.rotate(Eigen::Quaterniond(r.w, r.x, r.y, r.z));
    d.translate(-c);
    const fcl::Transform3d tm(d.matrix());
    for (const auto& o : obstacles) {
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      fcl::collide(robot.get(), tm, o.get(), fcl::Transform3d::Identity(), request, result);
      if (result.isCollision()) return false;
    }
    return true;
  });
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<ob::SE3StateSpace> start(space);
  start->setXYZ(0, 0, 0);
  start->rotation().setIdentity();
  pdef->addStartState(start);
  auto goal = std::make_shared<ob::GoalStates>(si);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double t :
         {obb.max[axis] - mb.min[axis] + margin, obb.min[axis] - mb.max[axis] - margin}) {
      ob::ScopedState<ob::SE3StateSpace> g(space);
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      p[axis] = t;
      g->setXYZ(p.x(), p.y(), p.z());
      g->rotation().setIdentity();
      goal->addState(g);
    }
  }
  pdef->setGoal(goal);
  auto planner = std::make_shared<og::RRTConnect>(si);
  planner->setProblemDefinition(pdef);
  planner->setup();
  const auto t0 = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(budget_s));
  BareRun out;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
  if (out.solved) out.waypoints = pdef->getSolutionPath()->as<og::PathGeometric>()->getStateCount();
  return out;
}

}  // namespace hybridcell::planning::bench
