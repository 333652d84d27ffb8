// Gravity and support (issue 23) on the gearbox: the clips lie on the cover, so no admitted
// sequence may put a clip in before the cover, and the oracle calls a clip brought early a
// process error; without gravity (the planner before issue 23) geometry alone admits it. The
// cover drops in along gravity, and identical parts are named as interchangeable.
#include "hybridcell/planning/instructions.hpp"
#include "hybridcell/planning/precedence.hpp"
#include "hybridcell/planning/synthetic.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::planning;

namespace {

struct Gearbox {
  Manifest m = make_gearbox_assembly();
  PlanResult plan;
  std::unique_ptr<FeasibilityOracle> oracle;
  explicit Gearbox(bool gravity) {
    PlannerConfig c = config_from(m);
    c.use_gravity = gravity;
    Planner planner(m, c);
    plan = planner.plan();
    CHECK_TEXT(plan.status == PlanStatus::kComplete, plan.message.c_str());
    oracle = std::make_unique<FeasibilityOracle>(static_cast<int>(m.parts.size()), plan.before,
                                                 (PartMask{1} << m.parts.size()) - 1);
  }
  PartMask mask(const std::vector<std::string>& names) const {
    PartMask s = 0;
    for (const auto& n : names) s |= bit(m.find(n));
    return s;
  }
  // Admitted sequences in which some clip goes in before the cover.
  int clip_before_cover() const {
    int bad = 0;
    for (const auto& seq : oracle->enumerate_sequences(100000)) {
      bool cover = false;
      for (int p : seq) {
        cover = cover || p == m.find("COVER");
        if (!cover && m.parts[static_cast<std::size_t>(p)].name.rfind("CLIP", 0) == 0) {
          ++bad;
          break;
        }
      }
    }
    return bad;
  }
};

const std::vector<std::string> kBelowCover = {"HOUSING", "SHAFT A", "SHAFT B", "GEAR A", "GEAR B"};

}  // namespace

TEST_GROUP(Gravity){};

TEST(Gravity, EveryGearboxPartRestsStablyInItsAssembledPose) {
  const Manifest m = make_gearbox_assembly();
  const std::vector<PartSupport> s = analyse_support(m, m.find("HOUSING"), {});
  for (std::size_t i = 0; i < m.parts.size(); ++i) CHECK_TEXT(s[i].stable, m.parts[i].name.c_str());
  const auto& clip = s[static_cast<std::size_t>(m.find("CLIP 3"))];
  LONGS_EQUAL(1, clip.supporters.size());
  LONGS_EQUAL(m.find("COVER"), clip.supporters[0]);
  const auto& cover = s[static_cast<std::size_t>(m.find("COVER"))];
  LONGS_EQUAL(1, cover.supporters.size());  // the wall tops; the shafts end below it
}

TEST(Gravity, NoAdmittedSequencePutsAClipBeforeTheCover) {
  const Gearbox g(true);
  LONGS_EQUAL(0, g.clip_before_cover());
  // The shafts and gears in any order, then the cover, then the clips in any order.
  DOUBLES_EQUAL(24.0 * 24.0, g.oracle->count_sequences(), 0.0);
  const int cover = g.m.find("COVER");
  for (int i = 1; i <= 4; ++i) {
    const int clip = g.m.find("CLIP " + std::to_string(i));
    LONGS_EQUAL(1, g.plan.rests_on[static_cast<std::size_t>(clip)].size());
    CHECK(g.oracle->predecessors(clip) & bit(cover));
  }
}

TEST(Gravity, EveryAdmittedSequencePlacesEachPartWhereItRestsStably) {
  const Gearbox with(true);
  const FloatingCount f = count_floating_sequences(with.m, with.plan.before, with.plan.base, {});
  LONGS_EQUAL(576, f.sequences);
  LONGS_EQUAL(0, f.floating);
  const Gearbox without(false);
  const FloatingCount g =
      count_floating_sequences(without.m, without.plan.before, without.plan.base, {});
  CHECK(g.floating > 0);
}

TEST(Gravity, AClipBroughtBeforeTheCoverIsAProcessErrorNotAnImprovement) {
  const Gearbox g(true);
  const PartMask in = g.mask(kBelowCover);
  CHECK(g.oracle->classify(in, g.m.find("COVER"), g.m.find("CLIP 1"), true) ==
        Deviation::kProcessError);
  CHECK(g.oracle->classify(in | g.mask({"COVER"}), g.m.find("CLIP 1"), g.m.find("CLIP 2"), true) ==
        Deviation::kImprovement);
}

TEST(Gravity, WithoutGravityGeometryAloneAdmitsFloatingClips) {
  const Gearbox g(false);  // what the planner did before issue 23
  CHECK(g.clip_before_cover() > 0);
  CHECK(g.oracle->classify(g.mask(kBelowCover), g.m.find("COVER"), g.m.find("CLIP 1"), true) ==
        Deviation::kImprovement);
}

TEST(Gravity, TheCoverDropsInAlongGravity) {
  const Gearbox g(true);
  const int cover = g.m.find("COVER");
  std::vector<int> seq = {g.plan.base};
  for (int p : lowest_first_order(g.plan.parts, g.plan.before)) seq.push_back(p);
  const InstructionSet set = make_instructions(g.m, g.plan, seq);
  for (const DisplayStep& d : set.display) {
    if (d.part != cover) continue;
    DOUBLES_EQUAL(-1.0, d.insertion_direction.z(), 1e-9);
    return;
  }
  FAIL("no display step for the cover");
}

TEST(Gravity, AFloatingPartIsRefusedUnlessTheManifestDeclaresItHeld) {
  Manifest m = make_gearbox_assembly();
  m.parts[static_cast<std::size_t>(m.find("CLIP 2"))].pose.translate(Eigen::Vector3d(0, 0, 0.02));
  {
    Planner planner(m, config_from(m));
    const PlanResult r = planner.plan();
    CHECK(r.status == PlanStatus::kInvalidGeometry);
    STRCMP_CONTAINS("part 'CLIP 2' (meshes/clip.stl): rests on no part below it",
                    r.message.c_str());
  }
  m.parts[static_cast<std::size_t>(m.find("CLIP 2"))].held = "human";
  Planner planner(m, config_from(m));
  const PlanResult r = planner.plan();
  CHECK_TEXT(r.status == PlanStatus::kComplete, r.message.c_str());
  CHECK(r.rests_on[static_cast<std::size_t>(m.find("CLIP 2"))].empty());
}

TEST(Gravity, APartWhoseCentreOfMassOverhangsItsSupportIsUnstable) {
  Manifest m = make_gearbox_assembly();
  // CLIP 4 moved out so that only its inner quarter lies on the cover's corner.
  m.parts[static_cast<std::size_t>(m.find("CLIP 4"))].pose.translate(
      Eigen::Vector3d(0.025, 0.025, 0));
  const std::vector<PartSupport> s = analyse_support(m, m.find("HOUSING"), {});
  const auto& clip = s[static_cast<std::size_t>(m.find("CLIP 4"))];
  LONGS_EQUAL(1, clip.supporters.size());
  CHECK_FALSE(clip.stable);
}

TEST(Gravity, IdenticalPartsAreNamedAsInterchangeableWithoutLookAlikeHints) {
  const Gearbox g(true);
  std::vector<int> seq = {g.plan.base};
  for (int p : lowest_first_order(g.plan.parts, g.plan.before)) seq.push_back(p);
  const InstructionSet set = make_instructions(g.m, g.plan, seq);
  std::vector<std::string> picks;
  for (const Instruction& i : set.steps) {
    if (i.verb != "Pick up") continue;
    picks.push_back(i.text);
    if (i.text.find("SHAFT") != std::string::npos || i.text.find("CLIP") != std::string::npos)
      CHECK_TEXT(i.warnings.empty(), i.warnings.empty() ? "" : i.warnings.front().c_str());
  }
  const auto has = [&](const std::string& t) {
    return std::find(picks.begin(), picks.end(), t) != picks.end();
  };
  CHECK(has("Pick up any of the 2 SHAFTS"));
  CHECK(has("Pick up the last SHAFT"));
  CHECK(has("Pick up any of the 4 CLIPS"));
  CHECK(has("Pick up any of the 3 remaining CLIPS"));
  CHECK(has("Pick up the last CLIP"));
  CHECK(has("Pick up GEAR A"));
  bool place = false;
  for (const Instruction& i : set.steps)
    place = place || i.text == "Place the CLIP on ASSEMBLY TABLE";
  CHECK(place);
}
