// WebSocket side of the display server over real loopback sockets: published states reach every
// browser, late browsers get the latest state, control needs explicit enabling, bad messages
// are ignored and logged.
#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/display/display_server.hpp"
#include "net_client.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::display;
using test::WsClient;
using namespace std::chrono_literals;

namespace {

struct Recorder {
  std::mutex mutex;
  std::vector<std::string> lines;
  std::vector<ControlAction> actions;
  bool logged(const std::string& needle) {
    std::lock_guard lock(mutex);
    for (const auto& l : lines) {
      if (l.find(needle) != std::string::npos) return true;
    }
    return false;
  }
};

DisplayServerConfig config_for(Recorder& r, bool allow_control) {
  DisplayServerConfig c;
  c.web_root = HC_DISPLAY_WEB_ROOT;
  c.allow_control = allow_control;
  c.log = [&r](std::string_view l) {
    std::lock_guard lock(r.mutex);
    r.lines.emplace_back(l);
  };
  c.on_control = [&r](const ControlAction& a) {
    std::lock_guard lock(r.mutex);
    r.actions.push_back(a);
  };
  return c;
}

DisplayState state_with(const std::string& text, SafetyMode mode) {
  DisplayState s;
  s.instruction = {4, 22, text, "SHROUD", "", ""};
  s.safety.mode = mode;
  s.safety.min_separation_m = 0.4;
  s.safety.required_separation_m = 0.62;
  s.safety.reason = "human inside the required separation";
  s.top_view.human_spheres = {{0.6, -0.5, 0.12}};
  s.top_view.robot_links = {{{0, 0}, {0.4, -0.1}}};
  return s;
}

nlohmann::json receive_json(WsClient& c) {
  const auto text = c.receive(3000ms);
  CHECK_TRUE_TEXT(text.has_value(), "no message within 3 s");
  return nlohmann::json::parse(*text);
}

// Sends until the server has registered the client: a publish right after the handshake may
// otherwise race with the session's registration on the I/O thread.
void wait_for_clients(const DisplayServer& server, std::uint64_t n) {
  for (int i = 0; i < 200 && server.counters().ws_clients < n; ++i)
    std::this_thread::sleep_for(5ms);
  LONGS_EQUAL(n, server.counters().ws_clients);
}

}  // namespace

TEST_GROUP(DisplayServerWebSocket) { Recorder rec; };

TEST(DisplayServerWebSocket, DeliversAPublishedStateToEveryConnectedBrowserAsJson) {
  DisplayServer server(config_for(rec, false));
  WsClient a(server.port(), "/ws");
  WsClient b(server.port(), "/ws");
  wait_for_clients(server, 2);
  server.publish(state_with("Place SHROUD on MAIN FAN", SafetyMode::kStop));
  for (WsClient* c : {&a, &b}) {
    const auto j = receive_json(*c);
    STRCMP_EQUAL("state", j["type"].get<std::string>().c_str());
    STRCMP_EQUAL("Place SHROUD on MAIN FAN", j["instruction"]["text"].get<std::string>().c_str());
    STRCMP_EQUAL("STOP", j["safety"]["mode"].get<std::string>().c_str());
    DOUBLES_EQUAL(0.62, j["safety"]["required_separation_m"].get<double>(), 1e-12);
    DOUBLES_EQUAL(0.12, j["top_view"]["human_spheres"][0]["r_m"].get<double>(), 1e-12);
    CHECK_TRUE(j["sequence"].get<std::uint64_t>() > 0);
  }
}

TEST(DisplayServerWebSocket, SendsTheLatestStateToABrowserThatConnectsLater) {
  DisplayServer server(config_for(rec, false));
  server.publish(state_with("first", SafetyMode::kRun));
  server.publish(state_with("second", SafetyMode::kRun));
  std::this_thread::sleep_for(50ms);
  WsClient late(server.port(), "/ws");
  const auto j = receive_json(late);
  STRCMP_EQUAL("second", j["instruction"]["text"].get<std::string>().c_str());
}

TEST(DisplayServerWebSocket, PublishesFromManyThreadsWithoutLosingTheLastState) {
  DisplayServer server(config_for(rec, false));
  WsClient c(server.port(), "/ws");
  wait_for_clients(server, 1);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&server, t] {
      for (int i = 0; i < 50; ++i)
        server.publish(state_with("t" + std::to_string(t), SafetyMode::kRun));
    });
  }
  for (auto& t : threads) t.join();
  std::uint64_t last = 0;
  int received = 0;
  while (auto text = c.receive(300ms)) {
    const auto seq = nlohmann::json::parse(*text)["sequence"].get<std::uint64_t>();
    CHECK_TRUE(seq > last);  // in order; a slow client may skip states but never goes back
    last = seq;
    ++received;
  }
  CHECK_TRUE(received >= 1);
  LONGS_EQUAL(200, last);
}

TEST(DisplayServerWebSocket, RefusesAndLogsControlMessagesWhenReadOnly) {
  DisplayServer server(config_for(rec, false));
  WsClient c(server.port(), "/ws");
  c.send(R"({"type":"control","action":"acknowledge","alert_id":"cp1-wrong-part-19"})");
  const auto j = receive_json(c);
  STRCMP_EQUAL("control_refused", j["type"].get<std::string>().c_str());
  c.send(R"({"type":"control","action":"reset_request"})");
  STRCMP_EQUAL("control_refused", receive_json(c)["type"].get<std::string>().c_str());
  LONGS_EQUAL(0, rec.actions.size());
  LONGS_EQUAL(2, server.counters().control_refused);
  CHECK_TRUE(rec.logged("event=control_refused"));
  CHECK_TRUE(rec.logged("action=reset_request"));
}

TEST(DisplayServerWebSocket, DeliversAndLogsEveryControlActionWhenEnabled) {
  DisplayServer server(config_for(rec, true));
  WsClient c(server.port(), "/ws");
  c.send(R"({"type":"control","action":"acknowledge","alert_id":"cp1-wrong-part-19"})");
  STRCMP_EQUAL("control_accepted", receive_json(c)["type"].get<std::string>().c_str());
  c.send(R"({"type":"control","action":"reset_request"})");
  STRCMP_EQUAL("control_accepted", receive_json(c)["type"].get<std::string>().c_str());
  std::lock_guard lock(rec.mutex);
  LONGS_EQUAL(2, rec.actions.size());
  CHECK_TRUE(rec.actions[0].kind == ControlKind::kAcknowledge);
  STRCMP_EQUAL("cp1-wrong-part-19", rec.actions[0].alert_id.c_str());
  CHECK_TRUE(rec.actions[1].kind == ControlKind::kResetRequest);
  STRCMP_CONTAINS("127.0.0.1:", rec.actions[0].client.c_str());
  bool ack = false, reset = false;
  for (const auto& l : rec.lines) {
    ack = ack || l.find("event=control_accepted client=127.0.0.1") != std::string::npos;
    reset = reset || l.find("action=reset_request") != std::string::npos;
  }
  CHECK_TRUE(ack && reset);
}

TEST(DisplayServerWebSocket, IgnoresAndLogsMalformedMessagesAndStaysConnected) {
  DisplayServer server(config_for(rec, true));
  WsClient c(server.port(), "/ws");
  for (const char* bad :
       {"not json {", "[1,2,3]", R"({"type":"control","action":"format_disk"})",
        R"({"type":"control","action":"acknowledge"})", R"({"type":42})",
        "{\"type\":\"control\",\"action\":\"acknowledge\",\"alert_id\":\"\\u0000\x01\"}"}) {
    c.send(bad);
  }
  c.send(R"({"type":"control","action":"reset_request"})");
  const auto j = receive_json(c);  // the first reply is for the one valid message
  STRCMP_EQUAL("control_accepted", j["type"].get<std::string>().c_str());
  CHECK_TRUE(server.counters().ws_malformed >= 5);
  CHECK_TRUE(rec.logged("event=ws_message_ignored"));
  CHECK_TRUE(rec.logged("reason=\"not JSON\""));
}

TEST(DisplayServerWebSocket, ClosesOnlyTheConnectionThatSendsAnOversizedMessage) {
  DisplayServer server(config_for(rec, false));
  WsClient good(server.port(), "/ws");
  WsClient bad(server.port(), "/ws");
  bad.send(std::string(10000, 'x'));
  CHECK_FALSE(bad.receive(2000ms).has_value());
  server.publish(state_with("still here", SafetyMode::kRun));
  STRCMP_EQUAL("still here", receive_json(good)["instruction"]["text"].get<std::string>().c_str());
  CHECK_TRUE(rec.logged("message larger than 4096 bytes"));
}

TEST(DisplayServerWebSocket, RefusesCrossOriginUpgradesAndOtherPaths) {
  DisplayServer server(config_for(rec, true));
  CHECK_THROWS(std::runtime_error, WsClient(server.port(), "/ws", "http://evil.example"));
  CHECK_THROWS(std::runtime_error, WsClient(server.port(), "/meshes/main_fan.stl"));
  WsClient same(server.port(), "/ws", "http://127.0.0.1:" + std::to_string(server.port()));
  server.publish(state_with("ok", SafetyMode::kRun));
  CHECK_TRUE(same.receive(3000ms).has_value());
  CHECK_TRUE(rec.logged("cross-origin WebSocket refused"));
}

TEST(DisplayServerWebSocket, RefusesBrowsersBeyondTheClientLimit) {
  auto c = config_for(rec, false);
  c.max_clients = 1;
  DisplayServer server(c);
  WsClient first(server.port(), "/ws");
  wait_for_clients(server, 1);
  CHECK_THROWS(std::runtime_error, WsClient(server.port(), "/ws"));
}
