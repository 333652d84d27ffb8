#include "modbus_io_module.hpp"

#include <modbus.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <stdexcept>
#include <string>

namespace hybridcell::display::test {
namespace {

// Waits up to 50 ms for `fd` to become readable, so the thread notices stop_ quickly.
bool readable(int fd) {
  fd_set set;
  FD_ZERO(&set);
  FD_SET(fd, &set);
  timeval tv{0, 50'000};
  return select(fd + 1, &set, nullptr, nullptr, &tv) > 0;
}

}  // namespace

ModbusIoModule::ModbusIoModule(int inputs, std::uint16_t port) {
  ctx_ = modbus_new_tcp("127.0.0.1", port);
  map_ = modbus_mapping_new(0, inputs, 0, 0);
  if (ctx_ == nullptr || map_ == nullptr) throw std::runtime_error("modbus test module: no memory");
  listen_fd_ = modbus_tcp_listen(ctx_, 1);
  if (listen_fd_ < 0) {
    throw std::runtime_error(std::string("modbus test module: cannot listen: ") +
                             modbus_strerror(errno));
  }
  sockaddr_in addr{};
  socklen_t len = sizeof addr;
  getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  thread_ = std::thread([this] { serve(); });
}

ModbusIoModule::~ModbusIoModule() {
  stop_ = true;
  thread_.join();
  modbus_close(ctx_);
  if (listen_fd_ >= 0) close(listen_fd_);
  modbus_mapping_free(map_);
  modbus_free(ctx_);
}

void ModbusIoModule::set_input(int address, bool on) {
  std::lock_guard lock(mutex_);
  map_->tab_input_bits[address] = on ? 1 : 0;
}

void ModbusIoModule::serve() {
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  while (!stop_) {
    if (!readable(listen_fd_)) continue;
    int fd = listen_fd_;
    if (modbus_tcp_accept(ctx_, &fd) < 0) continue;
    while (!stop_) {
      if (!readable(modbus_get_socket(ctx_))) continue;
      const int n = modbus_receive(ctx_, query);
      if (n < 0) break;  // the client closed: wait for the next one
      if (n == 0) continue;
      ++requests_;
      std::lock_guard lock(mutex_);
      modbus_reply(ctx_, query, n, map_);  // an address beyond the map gets an exception reply
    }
    close(modbus_get_socket(ctx_));
    modbus_set_socket(ctx_, -1);
  }
}

}  // namespace hybridcell::display::test
