// Every job the planner writes for the jet engine fits the shipped KR C4 package (kuka/): at
// most the KRL's HC_MAX_POINTS points, one EthernetKRL message within BUFFSIZE, and a whole
// transfer within the KRL ring plus the EthernetKRL memory (issue 22 part 1). Prints the
// figures: points and bytes per job.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "hybridcell/sim/eki_config.hpp"
#include "motion_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {
long krl_dat_number(const std::string& name) {
  std::ifstream in(HC_SOURCE_DIR "/kuka/KRC/R1/Program/hybridcell/HC_CHANNEL.DAT");
  std::stringstream s;
  s << in.rdbuf();
  std::smatch m;
  const std::string text = s.str();
  return std::regex_search(text, m, std::regex(name + "=(\\d+)")) ? std::stol(m[1]) : -1;
}
}  // namespace

TEST_GROUP(JobsFitKuka) { test::MotionCell c; };

TEST(JobsFitKuka, EveryJetEngineTransferFitsTheKrlRingAndTheEthernetKrlLimits) {
  sim::EkiConfig eki;
  std::string err;
  CHECK_TRUE_TEXT(sim::load_eki_config(sim::default_eki_config_file(), &eki, &err), err.c_str());
  const long max_points = krl_dat_number("HC_MAX_POINTS");
  const long ring = krl_dat_number("HC_RING_SIZE");
  CHECK_TRUE(max_points > 0 && ring > 0);
  std::vector<std::string> order;
  for (const planning::PartSpec& p : c.manifest.parts) {
    if (p.in_product) order.push_back(p.name);
  }
  const std::string base = c.manifest.base.empty() ? order.front() : c.manifest.base;
  std::erase(order, base);
  std::size_t jobs = 0, over_64 = 0, most_points = 0, fewest_points = 1u << 30, most_bytes = 0;
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::vector<std::string> assembled{base};
    assembled.insert(assembled.end(), order.begin(), order.begin() + static_cast<long>(i));
    motion::MotionPlanner planner(c.robot, *c.scene, motion::MotionConfig{});
    motion::TransferPlan plan;
    const motion::MotionResult r = planner.plan_transfer(c.request(order[i], assembled), &plan);
    CHECK_TEXT(r.ok(), (order[i] + ": " + r.reason).c_str());
    std::size_t transfer_points = 0;
    for (const hw::MotionJob& j : plan.jobs) {
      const std::size_t bytes = hw::encode_job(j).size() + 1;  // with its newline
      ++jobs;
      over_64 += j.points.size() > 64 ? 1 : 0;
      most_points = std::max(most_points, j.points.size());
      fewest_points = std::min(fewest_points, j.points.size());
      most_bytes = std::max(most_bytes, bytes);
      transfer_points += j.points.size();
      CHECK_TRUE(static_cast<long>(j.points.size()) <= max_points);
      CHECK_TRUE(bytes <= eki.buffsize_bytes);
    }
    // Sent at once (planner_host's robot driver): the ring and the EthernetKRL memory hold it.
    CHECK_TRUE(transfer_points <= static_cast<std::size_t>(ring) + eki.buffering_limit);
  }
  std::printf(
      "\n%zu jobs: %zu..%zu points (%zu above 64), largest %.1f kB; ring %ld, "
      "BUFFERING %zu, BUFFSIZE %zu\n",
      jobs, fewest_points, most_points, over_64, static_cast<double>(most_bytes) / 1000.0, ring,
      eki.buffering_limit, eki.buffsize_bytes);
}
