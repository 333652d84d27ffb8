// A Modbus TCP I/O module for the tests: a libmodbus server on 127.0.0.1 (a free port, or the one
// given) with `inputs` discrete inputs the test sets, serving one client at a time on its own
// thread until destroyed. Throws std::runtime_error when it cannot listen.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>

struct _modbus;
struct _modbus_mapping_t;

namespace hybridcell::display::test {

class ModbusIoModule {
 public:
  explicit ModbusIoModule(int inputs = 8, std::uint16_t port = 0);
  ~ModbusIoModule();
  ModbusIoModule(const ModbusIoModule&) = delete;
  ModbusIoModule& operator=(const ModbusIoModule&) = delete;

  void set_input(int address, bool on);
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] std::uint64_t requests() const { return requests_; }

 private:
  void serve();

  _modbus* ctx_ = nullptr;
  _modbus_mapping_t* map_ = nullptr;
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::mutex mutex_;  // guards map_'s inputs
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> requests_{0};
  std::thread thread_;
};

}  // namespace hybridcell::display::test
