// The operator display's embedded HTTP + WebSocket server (Boost.Beast on one I/O thread).
//
// Serves a fixed set of files: the page (index.html, app.js, app.css from `web_root`) and the
// mesh files of the assembly's parts (model::Assembly), byte for byte, under /meshes/<file name>.
// Nothing else on disk is reachable: a request path is looked up in that table, never joined to a
// directory, so path traversal cannot reach a file. /ws upgrades to a WebSocket that receives
// every published state.
//
// Bad input from a browser or any other client: a malformed or oversized request gets 400/413/431
// and the connection closes; unknown paths 404; other methods than GET/HEAD 405; a malformed
// WebSocket message is logged and ignored; an oversized one closes that connection. None of
// these touch other clients or the publisher.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "hybridcell/display/display_state.hpp"

namespace hybridcell::model {
struct Assembly;  // hybridcell/model/assembly.hpp
}

namespace hybridcell::display {

enum class ControlKind : std::uint8_t { kAcknowledge, kResetRequest };

// A control action a browser asked for. Only delivered when DisplayServerConfig::allow_control.
struct ControlAction {
  ControlKind kind = ControlKind::kAcknowledge;
  std::string alert_id;  // acknowledged alert; empty for a reset request
  std::string client;    // "address:port" of the browser
};

struct DisplayServerConfig {
  std::string bind_address = "127.0.0.1";  // loopback only unless the cell screen is remote
  std::uint16_t port = 0;                  // 0 = any free port; see DisplayServer::port()
  std::filesystem::path web_root;          // holds index.html, app.js, app.css (the build output)
  // The loaded assembly whose parts' mesh files are served (each must lie in the folder of the
  // manifest it was loaded from). Read only while the DisplayServer constructor runs; null: none.
  const model::Assembly* assembly = nullptr;
  bool allow_control = false;  // read-only by default: control messages are refused and logged
  std::size_t max_request_bytes = 8 * 1024;  // header limit; GET requests carry no body
  std::size_t max_ws_message_bytes = 4 * 1024;
  std::size_t max_clients = 32;       // further WebSocket upgrades get 503
  std::size_t max_queued_states = 4;  // per slow client; older unsent states are dropped
  double idle_timeout_s = 30;         // an HTTP connection that sends nothing is closed
  std::function<void(const ControlAction&)> on_control;  // called on the I/O thread
  std::function<void(std::string_view line)> log;        // default: one line to stderr
};

struct DisplayServerCounters {
  std::uint64_t http_requests = 0;
  std::uint64_t http_errors = 0;  // 4xx/5xx answered
  std::uint64_t ws_clients = 0;   // currently connected
  std::uint64_t ws_malformed = 0;
  std::uint64_t control_accepted = 0;
  std::uint64_t control_refused = 0;
  std::uint64_t states_dropped = 0;  // unsent states replaced by newer ones for slow clients
};

class DisplayServer {
 public:
  // Loads the web files and the assembly's mesh files, binds and starts the I/O thread.
  // Throws std::runtime_error naming the problem: missing web file, unreadable mesh file, a mesh
  // outside the manifest's folder, address in use, bad bind address.
  explicit DisplayServer(DisplayServerConfig config);
  ~DisplayServer();  // closes every connection and joins the I/O thread
  DisplayServer(const DisplayServer&) = delete;
  DisplayServer& operator=(const DisplayServer&) = delete;

  // Serialises the state and sends it to every connected browser; new browsers get the latest
  // state on connect. Thread-safe, never blocks on the network; cost: one to_json() plus a
  // queue push per client on the I/O thread. Sets `sequence` if it is 0.
  void publish(const DisplayState& state);

  [[nodiscard]] std::uint16_t port() const;
  [[nodiscard]] std::string url() const;  // "http://<bind_address>:<port>/"
  // URL of a part's mesh, e.g. "/meshes/main_fan.stl"; nullopt for a part the assembly lacks.
  [[nodiscard]] std::optional<std::string> mesh_url(std::string_view part_name) const;
  [[nodiscard]] DisplayServerCounters counters() const;  // thread-safe snapshot

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace hybridcell::display
