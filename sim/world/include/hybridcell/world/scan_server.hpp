// The scan channel (docs/world.md): TCP, one text request per line, `SCAN <cp1|cp2> <frames>`
// (frames 1..20); the answer is `OK <n>` and n times `PCD <bytes>` + that many bytes of binary
// PCD, or `ERR <reason>`. Malformed requests get ERR and the connection stays open; a line
// longer than kMaxRequestLine closes it. Several clients (up to kMaxClients) are served at
// once, each on its own thread; a further one gets `ERR busy` and is closed.
//
// The renderer is called on a client's thread and must be thread-safe. The server never
// throws after start(); stop() (and the destructor) closes every connection and joins.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/world/scan_scene.hpp"

namespace hybridcell::world {

inline constexpr std::size_t kMaxRequestLine = 256;
inline constexpr int kMaxScanFrames = 20;
inline constexpr int kMaxClients = 4;

// Renders `frames` frames of control point `cp`; returns false with *error for an unknown cp.
using ScanRenderer = std::function<bool(const std::string& cp, int frames, std::vector<ScanFrame>* out,
                                        std::string* error)>;

// Parses one request line (without the newline). False with *error (the text after "ERR ").
bool parse_scan_request(const std::string& line, std::string* cp, int* frames, std::string* error);

class ScanServer {
 public:
  ScanServer(ScanRenderer renderer, std::function<void(const std::string&)> log);
  ~ScanServer();
  ScanServer(const ScanServer&) = delete;
  ScanServer& operator=(const ScanServer&) = delete;

  // Binds address:port (port 0: any free one, see port()). False with *error.
  bool start(const std::string& address, std::uint16_t port, std::string* error);
  void stop();
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] std::uint64_t requests() const { return requests_; }
  [[nodiscard]] std::uint64_t errors() const { return errors_; }

 private:
  void accept_loop();
  void serve(int fd);

  ScanRenderer renderer_;
  std::function<void(const std::string&)> log_;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<int> clients_{0};
  std::atomic<std::uint64_t> requests_{0}, errors_{0};
  std::thread acceptor_;
  struct Client {
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };
  std::vector<Client> clients_list_;  // accept thread only (and stop() after it is joined)
};

}  // namespace hybridcell::world
