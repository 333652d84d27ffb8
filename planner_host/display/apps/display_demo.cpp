// display_demo: serves the operator display and cycles through an instruction, a wrong-part
// alarm, a pose correction and a safety stop with jet-engine data, printing the URL to open.
//
//   display_demo [--port 8080] [--bind 127.0.0.1] [--period-s 5] [--cycles 0] [--allow-control]
//                [--web-root DIR] [--manifest FILE]
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <thread>

#include "demo_states.hpp"
#include "hybridcell/display/display_server.hpp"
#include "hybridcell/model/manifest.hpp"

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop = true; }

std::filesystem::path exe_dir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : exe.parent_path();
}

[[noreturn]] void usage(std::string_view why) {
  std::fprintf(stderr,
               "display_demo: %.*s\nusage: display_demo [--port N] [--bind ADDR] [--period-s S] "
               "[--cycles N] [--allow-control] [--web-root DIR] [--manifest FILE]\n",
               static_cast<int>(why.size()), why.data());
  std::exit(2);
}

double number(int argc, char** argv, int& i, double lo, double hi) {
  if (i + 1 >= argc) usage(std::string(argv[i]) + " needs a value");
  const std::string text = argv[++i];
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi)) {
    usage(std::string(argv[i - 1]) + " must be a number in [" + std::to_string(lo) + ", " +
          std::to_string(hi) + "]");
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hybridcell::display;
  DisplayServerConfig config;
  config.port = 8080;
  config.web_root = exe_dir() / ".." / "share" / "hybridcell" / "display";
  std::filesystem::path manifest = HC_DEFAULT_MANIFEST;
  double period_s = 5;
  long cycles = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--port")
      config.port = static_cast<std::uint16_t>(number(argc, argv, i, 0, 65535));
    else if (a == "--period-s")
      period_s = number(argc, argv, i, 0.1, 3600);
    else if (a == "--cycles")
      cycles = static_cast<long>(number(argc, argv, i, 0, 1e6));
    else if (a == "--allow-control")
      config.allow_control = true;
    else if (a == "--bind" && i + 1 < argc)
      config.bind_address = argv[++i];
    else if (a == "--web-root" && i + 1 < argc)
      config.web_root = argv[++i];
    else if (a == "--manifest" && i + 1 < argc)
      manifest = argv[++i];
    else
      usage("unknown or incomplete argument " + std::string(a));
  }
  config.on_control = [](const ControlAction& a) {
    std::printf("control from %s: %s %s\n", a.client.c_str(),
                a.kind == ControlKind::kAcknowledge ? "acknowledge" : "reset request",
                a.alert_id.c_str());
    std::fflush(stdout);
  };
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  hybridcell::model::Assembly assembly;
  std::string error;
  if (!hybridcell::model::load_assembly(manifest.string(), &assembly, &error)) {
    std::fprintf(stderr, "display_demo: %s\n", error.c_str());
    return 1;
  }
  config.assembly = &assembly;
  try {
    DisplayServer server(config);
    const auto states = demo_states(manifest, server);
    std::printf("display_demo: open %s (%s); Ctrl-C to stop\n", server.url().c_str(),
                config.allow_control ? "control enabled" : "read-only");
    std::fflush(stdout);
    for (long cycle = 0; !g_stop && (cycles == 0 || cycle < cycles); ++cycle) {
      for (const auto& named : states) {
        if (g_stop) break;
        std::printf("display_demo: showing %s\n", named.name.c_str());
        std::fflush(stdout);
        server.publish(named.state);
        const auto until =
            std::chrono::steady_clock::now() + std::chrono::duration<double>(period_s);
        while (!g_stop && std::chrono::steady_clock::now() < until) {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "display_demo: %s\n", e.what());
    return 1;
  }
  return 0;
}
