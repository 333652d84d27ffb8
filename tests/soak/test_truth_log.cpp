// The ground-truth log: the true body of a pose, and the line format written and read back.
#include <cmath>
#include <string>

#include "hybridcell/verify/truth_log.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

humans::Pose standing_pose() {
  humans::Pose p{};
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = Eigen::Vector3d(0.0, 0.0, 1.0);
  p[hw::index(hw::Joint::kHead)] = {0, 0, 1.65};
  p[hw::index(hw::Joint::kWristRight)] = {0.5, 0, 1.0};
  p[hw::index(hw::Joint::kHandRight)] = {0.58, 0, 1.0};
  return p;
}

}  // namespace

TEST_GROUP(TruthLog){};

TEST(TruthLog, BodyHasOneCapsulePerBonePlusTheHead) {
  const verify::BodyCapsules c = verify::body_capsules(standing_pose());
  LONGS_EQUAL(20, c.size());
  DOUBLES_EQUAL(1.65, c[19].a.z(), 1e-12);
  DOUBLES_EQUAL(0.10, c[19].radius_m, 1e-12);
}

TEST(TruthLog, HandCapsuleReachesTheFingertipsFromTheWrist) {
  const verify::BodyCapsules c = verify::body_capsules(standing_pose());
  // Bone 10 is WristRight-HandRight: mid palm 8 cm out, fingertips a hand length (19 cm).
  DOUBLES_EQUAL(0.69, c[10].b.x(), 1e-9);
}

TEST(TruthLog, WrittenLineParsesBackToTheSameCapsules) {
  const verify::BodyCapsules c = verify::body_capsules(standing_pose());
  std::string line;
  verify::append_truth_line(1234.5, 7, c.data(), c.size(), &line);
  CHECK(line.back() == '\n');
  line.pop_back();
  verify::TruthSample s;
  std::string error;
  CHECK_TRUE_TEXT(verify::parse_truth_line(line, &s, &error), error.c_str());
  DOUBLES_EQUAL(1234.5, s.t_s, 1e-9);
  LONGS_EQUAL(7, s.person);
  LONGS_EQUAL(20, s.capsules.size());
  DOUBLES_EQUAL(c[10].b.x(), s.capsules[10].b.x(), 1e-4);
  DOUBLES_EQUAL(c[0].radius_m, s.capsules[0].radius_m, 1e-4);
}

TEST(TruthLog, MalformedLineIsRejectedWithItsLineNumber) {
  const std::string text =
      "# truth of one worker\n"
      "truth t=1.000000 person=0 capsules=0,0,1,0,0,1.5,0.16\n"
      "truth t=1.033000 person=0 capsules=0,0,1,0,0,nan,0.16\n";
  verify::TruthLog log;
  std::string error;
  CHECK_FALSE(verify::parse_truth_log(text, &log, &error));
  STRCMP_CONTAINS("line 3", error.c_str());
}

TEST(TruthLog, UnknownKeyMissingKeyAndBadRadiusAreErrors) {
  verify::TruthSample s;
  std::string error;
  CHECK_FALSE(
      verify::parse_truth_line("truth t=1 person=0 capsules=0,0,0,0,0,0,0.1 x=1", &s, &error));
  STRCMP_CONTAINS("unknown key", error.c_str());
  CHECK_FALSE(verify::parse_truth_line("truth t=1 capsules=0,0,0,0,0,0,0.1", &s, &error));
  STRCMP_CONTAINS("missing key 'person'", error.c_str());
  CHECK_FALSE(verify::parse_truth_line("truth t=1 person=0 capsules=0,0,0,0,0,0,-0.1", &s, &error));
  STRCMP_CONTAINS("radius", error.c_str());
  CHECK_FALSE(verify::parse_truth_line("truth t=1 person=0 capsules=0,0,0,0,0,0", &s, &error));
  CHECK_FALSE(verify::parse_truth_line("kuka t=1 person=0 capsules=0,0,0,0,0,0,0.1", &s, &error));
}

TEST(TruthLog, TimeThatDoesNotIncreaseForAPersonIsAnError) {
  const std::string text =
      "truth t=2.0 person=0 capsules=0,0,1,0,0,1.5,0.16\n"
      "truth t=1.5 person=1 capsules=0,0,1,0,0,1.5,0.16\n"
      "truth t=2.0 person=0 capsules=0,0,1,0,0,1.5,0.16\n";
  verify::TruthLog log;
  std::string error;
  CHECK_FALSE(verify::parse_truth_log(text, &log, &error));
  STRCMP_CONTAINS("line 3: time does not increase for person 0", error.c_str());
}

TEST(TruthLog, EmptyLogIsAnError) {
  verify::TruthLog log;
  std::string error;
  CHECK_FALSE(verify::parse_truth_log("# nothing\n\n", &log, &error));
  STRCMP_CONTAINS("no truth samples", error.c_str());
}
