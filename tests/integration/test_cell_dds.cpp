// Issue 25: the whole cell with its skeleton Kinects on sensor PCs. scripts/demo_full_cell.sh
// --dds runs one sensor_node per Kinect of the cell's sensor file; sim_world sends each Kinect's
// frames to its own node only (--sensor-to), the nodes publish them on Cyclone DDS in their own
// clocks, and planner_host (--dds-domain) subscribes, corrects the clocks and fuses. The assembly
// must complete with the ground truth holding, and every frame the tracker fused must have come
// over DDS: the tracker's frame count equals the sum of what the DDS input forwarded. The control
// points' depth scans travel the same way: a scan_node per control point answers the host's
// requests (planner_host --dds-scans).
#include <cstddef>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "cell_run.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::cell::test;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

// The summary line planner_host prints at its end, parsed; null when there is none.
nlohmann::json summary_of(const CellRunResult& r) {
  const std::size_t at = r.host_out.rfind("\nsummary ");
  if (at == std::string::npos) return nullptr;
  const std::size_t from = at + 9;
  const std::size_t end = r.host_out.find('\n', from);
  return nlohmann::json::parse(r.host_out.substr(from, end == std::string::npos ? end : end - from),
                               nullptr, false);
}

}  // namespace

TEST_GROUP(CellOverDds){};

TEST(CellOverDds,
     TheAssemblyCompletesWithEveryKinectOnItsOwnSensorNodeAndEveryFusedFrameCameOverDds) {
  CellRunOptions o;
  o.scenario = "4";  // a person reaching into the path: the safety stop must work over DDS too
  o.start_after = "SHELL";
  o.run_for_s = 200;  // 75 s measured on 2 cores
  o.dds = true;
  const CellRunResult r = run_cell(o);
  LONGS_EQUAL_TEXT(0, r.host_exit, r.describe().c_str());  // the product is complete
  CHECK_TEXT(r.verify_exit == 0, ("ground truth violated\n" + r.describe()).c_str());
  CHECK_TEXT(r.replay_exit == 0, ("replay differs\n" + r.describe()).c_str());
  CHECK_TEXT(!decisions(r, "safety_stop").empty(), r.describe().c_str());

  const nlohmann::json s = summary_of(r);
  CHECK_TEXT(s.is_object() && s.contains("dds_sensors"),
             ("no DDS summary\n" + r.describe()).c_str());
  const nlohmann::json& sensors = s["dds_sensors"];
  LONGS_EQUAL_TEXT(6, sensors.size(), r.describe().c_str());  // the sim cell's six Kinects
  long long over_dds = 0;
  for (const nlohmann::json& n : sensors) {
    const std::string who = "sensor " + n.value("sensor", nlohmann::json()).dump() + "\n";
    CHECK_TEXT(n.value("frames", 0LL) > 1000, (who + r.describe()).c_str());  // 30 Hz, > 60 s
    CHECK_TEXT(n.value("refused", -1LL) == 0, (who + r.describe()).c_str());
    STRCMP_EQUAL_TEXT("alive", n.value("health", std::string()).c_str(),
                      (who + r.describe()).c_str());
    over_dds += n.value("frames", 0LL);
  }
  const long long fused = s["tracker"].value("frames", -1LL);
  CHECK_TEXT(fused > 0, r.describe().c_str());
  // Nothing reached the tracker but through the nodes (sim_world sent the host no frame itself).
  LONGS_EQUAL_TEXT(over_dds, fused, r.describe().c_str());

  // The control points' scans came through their scan_nodes (planner_host --dds-scans, which
  // then never opens the scan channel itself): each node answered requests.
  for (const char* cp : {"cp1", "cp2"}) {
    const std::string out = slurp(r.dir + "/cell/scan_node_" + cp + ".out");
    const std::size_t at = out.rfind("answered=");
    CHECK_TEXT(at != std::string::npos,
               (std::string(cp) + " scan_node: no summary\n" + out).c_str());
    CHECK_TEXT(std::strtol(out.c_str() + at + 9, nullptr, 10) > 0,
               (std::string(cp) + " scan_node answered nothing\n" + out).c_str());
  }
}
