#include "hybridcell/planning/collision.hpp"
#include "hybridcell/planning/removal.hpp"
#include "jet_engine_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;
using hc_test::jet_engine;

namespace {

// Independent of the planner's stored paths: a fresh scene, and each part must come off
// the parts placed before it along a straight line (all jet-engine moves are straight).
int independent_replay(const Manifest& m, const std::vector<int>& sequence) {
  std::vector<const Mesh*> meshes;
  std::vector<Eigen::Isometry3d> poses;
  for (const PartSpec& p : m.parts) {
    meshes.push_back(&p.mesh);
    poses.push_back(p.pose);
  }
  CollisionScene scene(meshes, poses, m.contact_tolerance_m);
  RemovalConfig c;
  c.use_motion_planning = false;
  std::vector<int> present;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    if (!present.empty() && directional_removal(scene, {sequence[i]}, present, c).outcome !=
                                RemovalOutcome::kRemovable) {
      return static_cast<int>(i);
    }
    present.push_back(sequence[i]);
  }
  return -1;
}

}  // namespace

TEST_GROUP(JetEnginePlan){};

TEST(JetEnginePlan, CompletesWithTheFrontShroudSafetyAsBase) {
  const auto& je = jet_engine();
  CHECK(je.plan.status == PlanStatus::kComplete);
  LONGS_EQUAL(je.id("FRONT SHROUD SAFETY"), je.plan.base);
  LONGS_EQUAL(10, je.plan.parts.size());
  CHECK(je.plan.unknown.empty());
  // The bin look-alike is never planned.
  for (int p : je.plan.parts) CHECK(p != je.id("THIRD COMPRESSOR"));
}

TEST(JetEnginePlan, ConstraintsAdmitThePaperSequence) {
  const auto& je = jet_engine();
  CHECK(je.oracle->admits(je.ids(hc_test::kPaperSequence)));
}

TEST(JetEnginePlan, ConstraintsAdmitThePapersAcceptedSwap) {
  const auto& je = jet_engine();
  CHECK(je.oracle->admits(je.ids(hc_test::kAcceptedSwap)));
}

TEST(JetEnginePlan, ConstraintsRejectACompressorAfterTheRearBearing) {
  const auto& je = jet_engine();
  CHECK_FALSE(je.oracle->admits(je.ids(hc_test::kCompressorAfterRearBearing)));
  // And the geometry agrees: the replay fails exactly where the compressor should go in.
  LONGS_EQUAL(8, independent_replay(je.manifest, je.ids(hc_test::kCompressorAfterRearBearing)));
}

TEST(JetEnginePlan, TheDefaultSequenceIsThePapersElevenSteps) {
  const auto& je = jet_engine();
  CHECK(je.oracle->default_sequence() == je.ids(hc_test::kPaperSequence));
}

TEST(JetEnginePlan, EverySequenceThePlannerEmitsReplaysWithoutCollision) {
  auto& je = jet_engine();
  const auto all = je.oracle->enumerate_sequences(1000);
  CHECK(all.size() >= 2);
  DOUBLES_EQUAL(static_cast<double>(all.size()), je.oracle->count_sequences(), 0.0);
  for (const auto& s : all) {
    LONGS_EQUAL(-1, je.planner->replay(s, je.plan));
    LONGS_EQUAL(-1, independent_replay(je.manifest, s));
  }
}

TEST(JetEnginePlan, ReplayCatchesAnInfeasibleOrder) {
  auto& je = jet_engine();
  // The cover first: everything after it is blocked at once.
  std::vector<int> s = je.ids(hc_test::kPaperSequence);
  std::rotate(s.begin() + 1, s.end() - 1, s.end());
  CHECK(je.planner->replay(s, je.plan) >= 0);
}

TEST(JetEnginePlan, IsDeterministicForAFixedSeed) {
  const auto& je = jet_engine();
  Planner again(je.manifest, config_from(je.manifest));
  const PlanResult r = again.plan();
  CHECK(r.before == je.plan.before);
  CHECK(r.layers == je.plan.layers);
  LONGS_EQUAL(je.plan.k_used, r.k_used);
}

TEST(JetEnginePlan, ReportsProgress) {
  const auto& je = jet_engine();
  Planner p(je.manifest, config_from(je.manifest));
  int calls = 0;
  bool saw_refinement = false;
  (void)p.plan([&](const Progress& pr) {
    ++calls;
    saw_refinement = saw_refinement || std::string(pr.phase) == "refinement";
    CHECK(pr.budget_left_s <= je.manifest.planning.time_budget_s);
  });
  CHECK(calls > 10);
  CHECK(saw_refinement);
}

TEST(JetEnginePlan, AnExhaustedBudgetLeavesPartsUnknownNotInfeasible) {
  const auto& je = jet_engine();
  PlannerConfig c = config_from(je.manifest);
  c.time_budget_s = 1e-6;
  Planner p(je.manifest, c);
  const PlanResult r = p.plan();
  CHECK(r.status == PlanStatus::kUnknown);
  CHECK(r.before.empty());
  LONGS_EQUAL(10, r.unknown.size());
  // The message names the budget that ran out (issue 23), never "infeasible".
  STRCMP_CONTAINS("(planning.time_budget_s)", r.message.c_str());
  CHECK(r.message.find("infeasible") == std::string::npos);
}

TEST_GROUP(JetEngineOracle){};

TEST(JetEngineOracle, AfterTheRearBearingNoCompressorCanGoIn) {
  const auto& je = jet_engine();
  // The SECOND COMPRESSOR was left out: the rear bearing may not go in, and had it been forced
  // in, the assembly could not be completed.
  const PartMask without_second =
      je.mask({"FRONT SHROUD SAFETY", "MAIN FAN", "SHROUD", "FRONT SHAFT", "FIRST COMPRESSOR",
               "REAR SHAFT", "SHELL"});
  CHECK_FALSE(je.oracle->may_insert(without_second, je.id("REAR BEARING")));
  const PartMask forced = without_second | bit(je.id("REAR BEARING"));
  CHECK_FALSE(je.oracle->may_insert(forced, je.id("SECOND COMPRESSOR")));
  CHECK_FALSE(je.oracle->completable_after(forced, je.id("SECOND COMPRESSOR")));
  CHECK_FALSE(je.oracle->completable_after(forced, je.id("EXHAUST TURBINE")));
}

TEST(JetEngineOracle, ThePapersExamplesClassifyAsInSection62) {
  const auto& je = jet_engine();
  const auto prefix = [&](std::size_t n) {
    return je.mask(std::vector<std::string>(
        hc_test::kPaperSequence.begin(), hc_test::kPaperSequence.begin() + static_cast<long>(n)));
  };
  // 6.2.1: after the rear bearing the human brings a compressor instead of the turbine.
  const PartMask after_bearing = prefix(9);
  CHECK(je.oracle->classify(after_bearing, je.id("EXHAUST TURBINE"), je.id("THIRD COMPRESSOR"),
                            true) == Deviation::kProcessError);
  CHECK(je.oracle->classify(after_bearing, je.id("EXHAUST TURBINE"), je.id("SECOND COMPRESSOR"),
                            true) == Deviation::kProcessError);
  // 6.2.2: the first compressor instead of the front shaft is an improvement.
  CHECK(je.oracle->classify(prefix(3), je.id("FRONT SHAFT"), je.id("FIRST COMPRESSOR"), true) ==
        Deviation::kImprovement);
  // After the accepted improvement the replanned sequence continues with the front shaft.
  const PartMask improved = prefix(3) | bit(je.id("FIRST COMPRESSOR"));
  const std::vector<int> rest = je.oracle->default_sequence(improved);
  LONGS_EQUAL(7, rest.size());
  LONGS_EQUAL(je.id("FRONT SHAFT"), rest.front());
  // 6.2.3: the right part in the wrong pose is an adjustment.
  CHECK(je.oracle->classify(prefix(3), je.id("FRONT SHAFT"), je.id("FRONT SHAFT"), false) ==
        Deviation::kAdjustment);
  CHECK(je.oracle->classify(prefix(3), je.id("FRONT SHAFT"), je.id("FRONT SHAFT"), true) ==
        Deviation::kAsPlanned);
}
