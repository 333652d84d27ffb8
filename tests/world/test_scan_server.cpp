// The scan channel over real TCP: PCD frames in which planner_host/parts finds the part placed
// at control point 2, and no longer finds it once the robot took it; bad requests get ERR.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/scan_io.hpp"
#include "hybridcell/parts/segmentation.hpp"
#include "hybridcell/world/scan_server.hpp"
#include "world_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::world;

namespace {

// A blocking line client with a 20 s receive timeout (a scan renders in well under a second).
class Client {
 public:
  explicit Client(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    timeval tv{20, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    ::inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    connected_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~Client() { ::close(fd_); }
  bool connected() const { return connected_; }
  void send(const std::string& s) { (void)!::send(fd_, s.data(), s.size(), MSG_NOSIGNAL); }
  // "" when the server closed the connection.
  std::string line() {
    std::string out;
    for (char c; ::recv(fd_, &c, 1, 0) == 1;) {
      if (c == '\n') return out;
      out += c;
    }
    return out;
  }
  std::string bytes(std::size_t n) {
    std::string out(n, '\0');
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::recv(fd_, out.data() + got, n - got, 0);
      if (r <= 0) break;
      got += static_cast<std::size_t>(r);
    }
    out.resize(got);
    return out;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

struct World {
  PartsWorld parts{test::shipped_config(), 3};
  ScanScene scene{test::shipped_config(), 3};
  ScanServer server{[this](const std::string& cp, int frames, std::vector<ScanFrame>* out, std::string* error) {
                      *out = scene.render(cp, frames, parts.snapshot(), nullptr, 11);
                      *error = "unknown control point";
                      return !out->empty();
                    },
                    [](const std::string&) {}};
  World() {
    std::string error;
    CHECK_TRUE_TEXT(server.start("127.0.0.1", 0, &error), error.c_str());
  }
};

// One SCAN request; the frames' point clouds (frames x the control point's sensors) as sim/parts
// reads PCD files.
std::vector<parts::ScanFile> scan(Client& c, const std::string& cp, int frames) {
  c.send("SCAN " + cp + " " + std::to_string(frames) + "\n");
  const std::string ok = c.line();
  const WorldConfig& config = test::shipped_config();
  const int n = frames * static_cast<int>((cp == "cp1" ? config.cp1 : config.cp2).sensors.size());
  STRCMP_EQUAL(("OK " + std::to_string(n)).c_str(), ok.c_str());
  std::vector<parts::ScanFile> out;
  for (int i = 0; i < n; ++i) {
    const std::string head = c.line();
    CHECK(head.rfind("PCD ", 0) == 0);
    const std::string body = c.bytes(std::stoul(head.substr(4)));
    const std::string path = "/tmp/hc_world_scan_" + std::to_string(::getpid()) + ".pcd";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(body.data(), 1, body.size(), f);
    std::fclose(f);
    out.push_back(parts::load_scan(path));
    std::remove(path.c_str());
    CHECK_TRUE_TEXT(out.back().ok(), out.back().error.c_str());
  }
  return out;
}

// Identifies every cluster inside control point 2's region as the cell would; returns the names.
std::vector<std::string> parts_at_cp2(const parts::ScanFile& s, const std::vector<parts::PartModel>& models,
                                      std::vector<Eigen::Vector3d>* centroids) {
  const ControlPointConfig& cp = test::shipped_config().cp2;
  parts::SegmentationConfig sc = parts::segmentation_for_range((cp.sensors.front().position_m - cp.surface_m).norm());
  sc.use_roi = true;
  sc.roi_min = cp.region_min_m - Eigen::Vector3d(0.05, 0.05, 0.05);
  sc.roi_max = cp.region_max_m;
  const parts::Segmentation seg = parts::segment_scene(s.points, s.sensor_origin, sc);
  std::vector<std::string> names;
  if (!seg.ok()) return names;
  for (const parts::Points& c : seg.clusters) {
    const parts::Identification id = parts::identify_cluster(c, s.sensor_origin, models, parts::IdentifyConfig{});
    names.push_back(id.part);
    centroids->push_back(parts::centroid(c));
  }
  return names;
}

}  // namespace

TEST_GROUP(ScanServer){};

TEST(ScanServer, FramesShowThePartPlacedAtControlPoint2AndNotAfterTheRobotTookIt) {
  World w;
  std::string error;
  CHECK_TRUE(w.parts.take("FIRST COMPRESSOR", &error));
  CHECK_TRUE(w.parts.put_at_cp2("FIRST COMPRESSOR", *w.parts.cp2_default_pose("FIRST COMPRESSOR"), &error));
  const Eigen::Vector3d centre = w.parts.centre_of(*w.parts.find("FIRST COMPRESSOR"));
  // Candidates: the part and its look-alikes (12, 13, 14 and 16 blades).
  const parts::PartSet set = parts::load_manifest(test::shipped_config().manifest_path);
  const parts::ModelBuild models =
      parts::build_models(set, {"FIRST COMPRESSOR", "SECOND COMPRESSOR", "THIRD COMPRESSOR", "EXHAUST TURBINE"}, 4000);
  CHECK_TRUE_TEXT(models.error.empty(), models.error.c_str());

  Client c(w.server.port());
  CHECK_TRUE(c.connected());
  const std::vector<parts::ScanFile> frames = scan(c, "cp2", 2);
  LONGS_EQUAL(2, frames.size());
  CHECK((frames[0].sensor_origin - test::shipped_config().cp2.sensors.front().position_m).norm() < 1e-5);
  std::vector<Eigen::Vector3d> centroids;
  const std::vector<std::string> found = parts_at_cp2(frames[0], models.models, &centroids);
  bool seen = false;
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (found[i] == "FIRST COMPRESSOR" && (centroids[i] - centre).head<2>().norm() < 0.05) seen = true;
  }
  CHECK_TRUE_TEXT(seen, ("clusters: " + std::to_string(found.size()) + (found.empty() ? "" : " first " + found[0])).c_str());

  CHECK_TRUE(w.parts.robot_take("FIRST COMPRESSOR", &error));
  centroids.clear();
  const std::vector<std::string> after = parts_at_cp2(scan(c, "cp2", 1)[0], models.models, &centroids);
  for (const std::string& n : after) CHECK(n != "FIRST COMPRESSOR");
}

TEST(ScanServer, AScanOfTheBinHoldsAFrameOfEachBinSensorFromItsViewpoint) {
  World w;
  Client c(w.server.port());
  const std::vector<parts::ScanFile> frames = scan(c, "cp1", 2);
  const auto& sensors = test::shipped_config().cp1.sensors;
  CHECK_TRUE(sensors.size() >= 2);
  LONGS_EQUAL(2 * sensors.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    CHECK((frames[i].sensor_origin - sensors[i % sensors.size()].position_m).norm() < 1e-5);
    CHECK(frames[i].points.size() > 10000);
  }
}

TEST(ScanServer, AnswersBadRequestsWithErrAndKeepsTheConnection) {
  World w;
  Client c(w.server.port());
  CHECK_TRUE(c.connected());
  for (const char* bad : {"HELLO", "SCAN cp3 2", "SCAN cp1 0", "SCAN cp1 21", "SCAN cp1 two", "SCAN cp1 2 extra", "SCAN"}) {
    c.send(std::string(bad) + "\n");
    const std::string reply = c.line();
    CHECK_TRUE_TEXT(reply.rfind("ERR ", 0) == 0, (std::string(bad) + " -> " + reply).c_str());
  }
  (void)scan(c, "cp1", 1);  // still served
  CHECK(w.server.errors() >= 7);
}

TEST(ScanServer, ClosesAConnectionThatSendsAnEndlessLine) {
  World w;
  Client c(w.server.port());
  c.send(std::string(kMaxRequestLine + 100, 'S'));
  CHECK(c.line().rfind("ERR ", 0) == 0);
  STRCMP_EQUAL("", c.line().c_str());  // closed
}

TEST(ScanServer, ParsesOnlyWellFormedRequests) {
  std::string cp, error;
  int frames = 0;
  CHECK_TRUE(parse_scan_request("SCAN cp2 20", &cp, &frames, &error));
  STRCMP_EQUAL("cp2", cp.c_str());
  LONGS_EQUAL(20, frames);
  CHECK_FALSE(parse_scan_request("scan cp2 1", &cp, &frames, &error));
  CHECK_FALSE(parse_scan_request("SCAN cp2 1.5", &cp, &frames, &error));
  CHECK_FALSE(parse_scan_request("SCAN cp2 -1", &cp, &frames, &error));
}
