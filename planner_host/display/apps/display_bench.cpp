// display_bench: how long the display takes to get a state to the browsers.
// Measures to_json() of a realistic state and publish() -> WebSocket receipt latency over
// loopback with 1 and 8 clients at 50 Hz (the safety status rate the cell forwards).
//
//   display_bench [--json] [--states N] [--web-root DIR] [--manifest FILE]
// Target (docs/performance.md): p99 publish-to-browser latency below 50 ms with 8 clients.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "demo_states.hpp"
#include "hybridcell/display/display_server.hpp"
#include "hybridcell/model/manifest.hpp"

namespace {

using Clock = std::chrono::steady_clock;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;
using hybridcell::display::DisplayServer;
using hybridcell::display::DisplayServerConfig;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

struct LatencyResult {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  std::size_t received = 0, expected = 0;
};

// Each client thread reads until the server closes; receipt times are indexed by sequence.
// A fresh server per run, so no client sees a latest state left over from an earlier run.
LatencyResult measure(const DisplayServerConfig& config,
                      const hybridcell::display::DisplayState& base, int clients, int states) {
  DisplayServer server(config);
  std::vector<Clock::time_point> sent(static_cast<std::size_t>(states) + 1);
  std::vector<std::vector<Clock::time_point>> got(static_cast<std::size_t>(clients),
                                                  std::vector<Clock::time_point>(sent.size()));
  std::vector<std::thread> threads;
  std::atomic<int> ready{0};
  for (int c = 0; c < clients; ++c) {
    threads.emplace_back([&, c] {
      boost::asio::io_context ioc;
      websocket::stream<tcp::socket> ws(ioc);
      ws.next_layer().connect({boost::asio::ip::make_address("127.0.0.1"), server.port()});
      ws.handshake("127.0.0.1", "/ws");
      ++ready;
      beast::flat_buffer buf;
      for (;;) {
        beast::error_code ec;
        ws.read(buf, ec);
        if (ec) return;
        const auto now = Clock::now();
        const auto j = nlohmann::json::parse(beast::buffers_to_string(buf.data()), nullptr, false);
        buf.clear();
        const auto seq = j.value("sequence", std::uint64_t{0});
        if (seq > 0 && seq < sent.size()) got[static_cast<std::size_t>(c)][seq] = now;
        if (seq + 1 == sent.size()) return;
      }
    });
  }
  const auto give_up = Clock::now() + std::chrono::seconds(10);
  while (ready < clients || server.counters().ws_clients < static_cast<std::uint64_t>(clients)) {
    if (Clock::now() > give_up) {
      std::fprintf(stderr, "display_bench: %d clients did not connect within 10 s\n", clients);
      std::exit(1);  // client threads still block in read; exit without unwinding them
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  auto state = base;
  const auto period = std::chrono::milliseconds(20);
  auto next = Clock::now();
  for (int i = 1; i <= states; ++i) {
    state.sequence = static_cast<std::uint64_t>(i);
    state.safety.min_separation_m = 0.2 + 0.001 * i;  // every state differs, as live data does
    sent[static_cast<std::size_t>(i)] = Clock::now();
    server.publish(state);
    next += period;
    std::this_thread::sleep_until(next);
  }
  for (auto& t : threads) t.join();
  std::vector<double> ms;
  LatencyResult r;
  r.expected = static_cast<std::size_t>(clients) * static_cast<std::size_t>(states);
  for (const auto& g : got) {
    for (std::size_t i = 1; i < sent.size(); ++i) {
      if (g[i] == Clock::time_point{}) continue;
      ms.push_back(std::chrono::duration<double, std::milli>(g[i] - sent[i]).count());
    }
  }
  r.received = ms.size();
  r.p50_ms = percentile(ms, 0.5);
  r.p99_ms = percentile(ms, 0.99);
  r.max_ms = ms.empty() ? 0 : *std::max_element(ms.begin(), ms.end());
  return r;
}

std::filesystem::path exe_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  int states = 500;
  DisplayServerConfig config;
  config.web_root = exe_dir() / ".." / "share" / "hybridcell" / "display";
  std::filesystem::path manifest = HC_DEFAULT_MANIFEST;
  config.log = [](std::string_view) {};
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--json")
      json = true;
    else if (a == "--states" && i + 1 < argc)
      states = std::max(10, std::atoi(argv[++i]));
    else if (a == "--web-root" && i + 1 < argc)
      config.web_root = argv[++i];
    else if (a == "--manifest" && i + 1 < argc)
      manifest = argv[++i];
    else {
      std::fprintf(
          stderr,
          "usage: display_bench [--json] [--states N] [--web-root DIR] [--manifest FILE]\n");
      return 2;
    }
  }
  hybridcell::model::Assembly assembly;
  std::string error;
  if (!hybridcell::model::load_assembly(manifest.string(), &assembly, &error)) {
    std::fprintf(stderr, "display_bench: %s\n", error.c_str());
    return 1;
  }
  config.assembly = &assembly;
  try {
    DisplayServer server(config);
    const auto demo = hybridcell::display::demo_states(manifest, server);
    const auto& base = demo.back().state;  // the safety stop: the state that must arrive fast
    std::vector<double> us;
    std::size_t bytes = 0;
    for (int i = 0; i < 2000; ++i) {
      const auto t0 = Clock::now();
      bytes = hybridcell::display::to_json(base).size();
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    const auto one = measure(config, base, 1, states);
    const auto eight = measure(config, base, 8, states);
    std::printf("to_json: %zu bytes, median %.1f us, p99 %.1f us\n", bytes, percentile(us, 0.5),
                percentile(us, 0.99));
    for (const auto& [n, r] : {std::pair{1, one}, std::pair{8, eight}}) {
      std::printf(
          "%d client(s), %d states at 50 Hz: received %zu/%zu, latency p50 %.2f ms, p99 %.2f ms, "
          "max %.2f ms\n",
          n, states, r.received, r.expected, r.p50_ms, r.p99_ms, r.max_ms);
    }
    if (json) {
      nlohmann::json out = {{"bench", "display"},
                            {"state_bytes", bytes},
                            {"to_json_median_us", percentile(us, 0.5)},
                            {"to_json_p99_us", percentile(us, 0.99)},
                            {"states", states},
                            {"clients1_p50_ms", one.p50_ms},
                            {"clients1_p99_ms", one.p99_ms},
                            {"clients1_max_ms", one.max_ms},
                            {"clients8_p50_ms", eight.p50_ms},
                            {"clients8_p99_ms", eight.p99_ms},
                            {"clients8_max_ms", eight.max_ms},
                            {"clients8_received", eight.received},
                            {"clients8_expected", eight.expected},
                            {"target_p99_ms", 50.0}};
      std::printf("%s\n", out.dump().c_str());
    }
    return eight.p99_ms < 50.0 && eight.received == eight.expected ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "display_bench: %s\n", e.what());
    return 1;
  }
}
