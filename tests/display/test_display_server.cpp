// The display server over real loopback sockets: files, refusals, WebSocket state delivery and
// the read-only rule.
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/display/display_server.hpp"
#include "hybridcell/model/manifest.hpp"
#include "net_client.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
using test::http_get;
using test::raw_exchange;
using test::WsClient;
using namespace std::chrono_literals;

namespace {

struct LogSink {
  std::mutex mutex;
  std::vector<std::string> lines;
  void add(std::string_view l) {
    std::lock_guard lock(mutex);
    lines.emplace_back(l);
  }
  bool contains(const std::string& needle) {
    std::lock_guard lock(mutex);
    for (const auto& l : lines) {
      if (l.find(needle) != std::string::npos) return true;
    }
    return false;
  }
};

// The jet engine, loaded once for all tests (the host loads it once and hands it on the same way).
const hybridcell::model::Assembly& jet_engine() {
  static const hybridcell::model::Assembly a = [] {
    hybridcell::model::Assembly loaded;
    std::string error;
    if (!hybridcell::model::load_assembly(HC_SOURCE_DIR "/data/jet_engine/manifest.json", &loaded,
                                          &error)) {
      throw std::runtime_error(error);
    }
    return loaded;
  }();
  return a;
}

DisplayServerConfig config_for(LogSink& sink) {
  DisplayServerConfig c;
  c.web_root = HC_DISPLAY_WEB_ROOT;
  c.assembly = &jet_engine();
  c.log = [&sink](std::string_view l) { sink.add(l); };
  return c;
}

DisplayState sample_state() {
  DisplayState s;
  s.instruction = {3, 22, "Place MAIN FAN on FRONT SHROUD SAFETY", "MAIN FAN", "", ""};
  s.alerts = {{Severity::kAlarm, "a1", "Wrong part"}};
  s.safety.mode = SafetyMode::kSlow;
  s.safety.min_separation_m = 0.7;
  s.safety.required_separation_m = 0.6;
  s.safety.reason = "human near";
  s.top_view.human_spheres = {{1.0, -1.0, 0.2}};
  return s;
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

TEST_GROUP(DisplayServerHttp) {
  LogSink sink;
  std::unique_ptr<DisplayServer> server;
  void setup() override { server = std::make_unique<DisplayServer>(config_for(sink)); }
  void teardown() override { server.reset(); }
};

TEST(DisplayServerHttp, ServesThePageTheBundleAndTheStyleSheet) {
  const auto page = http_get(server->port(), "/");
  LONGS_EQUAL(200, page.status);
  STRCMP_CONTAINS("text/html", page.headers.at("content-type").c_str());
  STRCMP_CONTAINS("<script src=\"/app.js\"></script>", page.body.c_str());
  const auto bundle = http_get(server->port(), "/app.js?v=1");
  LONGS_EQUAL(200, bundle.status);
  STRCMP_CONTAINS("javascript", bundle.headers.at("content-type").c_str());
  CHECK_TRUE(bundle.body.size() > 100000);  // three.js is inside, not fetched from a CDN
  CHECK_TRUE(bundle.body.find("hybridcell-display/1") != std::string::npos);
  CHECK_TRUE(bundle.body.find("https://cdn") == std::string::npos);
  LONGS_EQUAL(200, http_get(server->port(), "/app.css").status);
  STRCMP_CONTAINS("default-src 'self'", page.headers.at("content-security-policy").c_str());
}

TEST(DisplayServerHttp, AnswersHeadWithTheLengthAndNoBody) {
  const auto head = http_get(server->port(), "/app.js", "HEAD");
  LONGS_EQUAL(200, head.status);
  CHECK_TRUE(head.body.empty());
  CHECK_TRUE(std::stoul(head.headers.at("content-length")) > 100000);
}

TEST(DisplayServerHttp, ServesTheMeshesTheManifestNames) {
  const auto url = server->mesh_url("MAIN FAN");
  CHECK_TRUE(url.has_value());
  STRCMP_EQUAL("/meshes/main_fan.stl", url->c_str());
  const auto mesh = http_get(server->port(), *url);
  LONGS_EQUAL(200, mesh.status);
  CHECK_TRUE(mesh.body == file_bytes(HC_SOURCE_DIR "/data/jet_engine/meshes/main_fan.stl"));
  CHECK_FALSE(server->mesh_url("NO SUCH PART").has_value());
}

TEST(DisplayServerHttp, AnswersUnknownPathsWith404) {
  LONGS_EQUAL(404, http_get(server->port(), "/nothing-here").status);
  LONGS_EQUAL(404, http_get(server->port(), "/meshes/").status);
  LONGS_EQUAL(404, http_get(server->port(), "/meshes/unknown.stl").status);
  CHECK_TRUE(sink.contains("status=404"));
}

TEST(DisplayServerHttp, RefusesPathTraversalInMeshUrls) {
  for (const char* target :
       {"/meshes/../manifest.json", "/meshes/..%2fmanifest.json",
        "/meshes/%2e%2e/%2e%2e/CMakeLists.txt", "/../../../etc/passwd", "/meshes//etc/passwd",
        "/meshes/main_fan.stl/../../manifest.json", "/meshes/main_fan.stl%00.txt",
        "/%2e%2e/data/jet_engine/manifest.json"}) {
    const auto reply = http_get(server->port(), target);
    LONGS_EQUAL_TEXT(404, reply.status, target);
    CHECK_TEXT(reply.body.find("parts") == std::string::npos, target);
  }
  const auto raw = raw_exchange(server->port(), "GET ../../etc/passwd HTTP/1.1\r\nHost: x\r\n\r\n");
  CHECK_TRUE(raw.rfind("HTTP/1.1 404", 0) == 0 || raw.rfind("HTTP/1.1 400", 0) == 0);
  CHECK_TRUE(raw.find("root:") == std::string::npos);
}

TEST(DisplayServerHttp, AnswersMalformedRequestsWith400AndGoesOnServing) {
  const auto reply = raw_exchange(server->port(), "THIS IS NOT HTTP\r\n\r\n");
  CHECK_TRUE(reply.rfind("HTTP/1.1 400", 0) == 0);
  const auto binary =
      raw_exchange(server->port(), std::string("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03", 11));
  CHECK_TRUE(binary.empty() || binary.rfind("HTTP/1.1 400", 0) == 0);
  LONGS_EQUAL(200, http_get(server->port(), "/").status);
  CHECK_TRUE(sink.contains("malformed request"));
}

TEST(DisplayServerHttp, RefusesOversizedHeadersWith431AndBodiesWith413) {
  const std::string big(20000, 'a');
  const auto header =
      raw_exchange(server->port(), "GET / HTTP/1.1\r\nHost: x\r\nX-Big: " + big + "\r\n\r\n");
  CHECK_TRUE(header.rfind("HTTP/1.1 431", 0) == 0);
  const auto body = raw_exchange(
      server->port(), "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\n" + big);
  CHECK_TRUE(body.rfind("HTTP/1.1 413", 0) == 0);
}

TEST(DisplayServerHttp, RefusesMethodsOtherThanGetAndHead) {
  const auto reply = raw_exchange(
      server->port(), "DELETE /app.js HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  CHECK_TRUE(reply.rfind("HTTP/1.1 405", 0) == 0);
  LONGS_EQUAL(200, http_get(server->port(), "/app.js").status);
}

TEST(DisplayServerHttp, ClosesAConnectionThatSendsHalfARequestAndStops) {
  DisplayServerConfig c = config_for(sink);
  c.idle_timeout_s = 0.3;
  DisplayServer quick(c);
  const auto start = std::chrono::steady_clock::now();
  const auto reply = raw_exchange(quick.port(), "GET / HTTP/1.1\r\nHost:", 5000ms);
  CHECK_TRUE(reply.empty());
  CHECK_TRUE(std::chrono::steady_clock::now() - start < 3s);
}

TEST_GROUP(DisplayServerConfigErrors) { LogSink sink; };

TEST(DisplayServerConfigErrors, NamesAMissingWebFile) {
  auto c = config_for(sink);
  c.web_root = "/nonexistent/web";
  try {
    DisplayServer s(c);
    FAIL("a missing web root must be refused");
  } catch (const std::runtime_error& e) {
    STRCMP_CONTAINS("/nonexistent/web/index.html", e.what());
  }
}

TEST(DisplayServerConfigErrors, RefusesAManifestWhoseMeshLiesOutsideItsFolder) {
  // The assembly as the loader gives it; the display judges the mesh paths it names.
  hybridcell::model::Assembly evil;
  evil.source = "/tmp/hc_display_test_manifest/manifest.json";
  evil.parts.resize(1);
  evil.parts[0].name = "EVIL";
  evil.parts[0].mesh_file = "../../etc/passwd";
  auto c = config_for(sink);
  c.assembly = &evil;
  try {
    DisplayServer s(c);
    FAIL("a mesh outside the manifest folder must be refused");
  } catch (const std::runtime_error& e) {
    STRCMP_CONTAINS("outside", e.what());
  }
  evil.parts[0].mesh_file = "no such mesh.stl";
  try {
    DisplayServer s(c);
    FAIL("a mesh file name that needs escaping must be refused");
  } catch (const std::runtime_error& e) {
    STRCMP_CONTAINS("characters other than", e.what());
  }
}

TEST(DisplayServerConfigErrors, NamesABadBindAddressAndAPortInUse) {
  auto c = config_for(sink);
  c.bind_address = "not-an-address";
  CHECK_THROWS(std::runtime_error, DisplayServer{c});
  DisplayServer first(config_for(sink));
  c = config_for(sink);
  c.port = first.port();
  try {
    DisplayServer second(c);
    FAIL("a port in use must be refused");
  } catch (const std::runtime_error& e) {
    STRCMP_CONTAINS("cannot listen on 127.0.0.1", e.what());
  }
}

TEST_GROUP(DisplayStateJson){};

TEST(DisplayStateJson, WritesNonFiniteNumbersAsNullSoTheBrowserCanStillParseIt) {
  DisplayState s = sample_state();
  s.safety.min_separation_m = std::nan("");
  s.top_view.human_spheres = {{INFINITY, 0, 0.1}};
  s.instruction.text = "bad utf-8 \xff here";
  const auto j = nlohmann::json::parse(to_json(s));
  CHECK_TRUE(j["safety"]["min_separation_m"].is_null());
  CHECK_TRUE(j["top_view"]["human_spheres"][0]["x_m"].is_null());
  STRCMP_EQUAL("SLOW", j["safety"]["mode"].get<std::string>().c_str());
  STRCMP_EQUAL("alarm", j["alerts"][0]["severity"].get<std::string>().c_str());
  STRCMP_EQUAL("hybridcell-display/1", j["schema"].get<std::string>().c_str());
  // No speech given: the instruction text is spoken.
  STRCMP_EQUAL(j["instruction"]["text"].get<std::string>().c_str(),
               j["instruction"]["speech"].get<std::string>().c_str());
}
