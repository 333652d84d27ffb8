// kuka_sim's Modbus TCP server: one libmodbus context, several client sockets multiplexed
// with select(), the fieldbus map in a libmodbus mapping guarded by mapping_mutex_.
#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "hybridcell/hw/fieldbus_map.hpp"
#include "hybridcell/sim/kuka_sim.hpp"

namespace hybridcell::sim {

namespace mm = hw::modbus_map;

bool KukaSim::start_modbus(std::string* error) {
  const std::string port = std::to_string(config_.modbus_port);
  in_addr peer{};
  if (config_.command_peer != "any" &&
      inet_pton(AF_INET, config_.command_peer.c_str(), &peer) != 1) {
    *error = "kuka_sim: command peer '" + config_.command_peer + "' is not an IPv4 address";
    return false;
  }
  mb_ctx_ = modbus_new_tcp(config_.modbus_address.c_str(), config_.modbus_port);
  mapping_ = modbus_mapping_new_start_address(0, 0, 0, 0, mm::kCommandAddress, mm::kCommandCount,
                                              mm::kStateAddress, mm::kStateCount);
  if (mb_ctx_ == nullptr || mapping_ == nullptr) {
    *error = "kuka_sim: cannot create the Modbus server context";
    return false;
  }
  mb_listen_ = modbus_tcp_listen(mb_ctx_, config_.max_modbus_clients);
  if (mb_listen_ < 0) {
    *error = "kuka_sim: cannot listen for Modbus on " + config_.modbus_address + ":" + port + ": " +
             modbus_strerror(errno);
    return false;
  }
  sockaddr_in addr{};
  socklen_t len = sizeof(addr);
  getsockname(mb_listen_, reinterpret_cast<sockaddr*>(&addr), &len);
  modbus_port_ = ntohs(addr.sin_port);
  // The state block starts valid (CRC included) so a client's first read is well-formed.
  publish_modbus(model_.report(), false);
  return true;
}

void KukaSim::close_modbus() {
  if (mb_listen_ >= 0) ::close(mb_listen_);
  mb_listen_ = -1;
  if (mapping_ != nullptr) modbus_mapping_free(mapping_);
  mapping_ = nullptr;
  if (mb_ctx_ != nullptr) modbus_free(mb_ctx_);
  mb_ctx_ = nullptr;
}

void KukaSim::publish_modbus(const hw::ControllerReport& r, bool wrong_crc) {
  mm::StateBlock block{};
  mm::encode_state(r, &block);
  if (wrong_crc) block[mm::kStateCrc] ^= 0x5A5A;
  std::lock_guard lock(mapping_mutex_);
  std::copy(block.begin(), block.end(), mapping_->tab_input_registers);
}

void KukaSim::modbus_loop() {
  std::vector<int> clients;
  std::vector<bool> may_write;  // per client: connected from the command peer
  in_addr command_peer{};
  const bool any_peer = config_.command_peer == "any";
  if (!any_peer && inet_pton(AF_INET, config_.command_peer.c_str(), &command_peer) != 1) {
    command_peer.s_addr = htonl(INADDR_LOOPBACK);  // start() rejected it already; fail closed
  }
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  const int header = modbus_get_header_length(mb_ctx_);
  auto close_all = [&clients, &may_write] {
    for (int fd : clients) ::close(fd);
    clients.clear();
    may_write.clear();
  };
  while (running_.load()) {
    if (drop_modbus_clients_.exchange(false)) close_all();
    fd_set rd;
    FD_ZERO(&rd);
    FD_SET(mb_listen_, &rd);
    int max_fd = mb_listen_;
    for (int fd : clients) {
      FD_SET(fd, &rd);
      max_fd = std::max(max_fd, fd);
    }
    timeval tv{0, 20000};
    if (select(max_fd + 1, &rd, nullptr, nullptr, &tv) <= 0) continue;
    const ActiveFault fault = fault_now();
    if (FD_ISSET(mb_listen_, &rd)) {
      sockaddr_in from{};
      socklen_t from_len = sizeof from;
      const int fd =
          accept4(mb_listen_, reinterpret_cast<sockaddr*>(&from), &from_len, SOCK_CLOEXEC);
      if (fd >= 0) {
        const bool refuse = fault.kind == Fault::kDisconnect ||
                            static_cast<int>(clients.size()) >= config_.max_modbus_clients;
        if (refuse) {
          ::close(fd);
        } else {
          // A controller answers each request at once. With Nagle's algorithm on, an answer
          // sent late (after the client's timeout) holds the next answer back until the client
          // acknowledges, so every answer after it arrives one request late.
          const int one = 1;
          setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
          clients.push_back(fd);
          may_write.push_back(any_peer || from.sin_addr.s_addr == command_peer.s_addr);
          if (!may_write.back() && log_ != nullptr) {
            char peer[INET_ADDRSTRLEN] = "?";
            inet_ntop(AF_INET, &from.sin_addr, peer, sizeof peer);
            std::fprintf(log_, "kuka_sim event=modbus_client peer=%s writes=refused\n", peer);
            std::fflush(log_);
          }
        }
      }
    }
    for (std::size_t i = 0; i < clients.size();) {
      const int fd = clients[i];
      if (!FD_ISSET(fd, &rd)) {
        ++i;
        continue;
      }
      modbus_set_socket(mb_ctx_, fd);
      const int rc = modbus_receive(mb_ctx_, query);
      if (rc < 0) {  // peer closed, or a frame libmodbus rejects: drop that client only
        ::close(fd);
        clients.erase(clients.begin() + static_cast<std::ptrdiff_t>(i));
        may_write.erase(may_write.begin() + static_cast<std::ptrdiff_t>(i));
        continue;
      }
      const bool writer = may_write[i];
      ++i;
      // The MBAP header's unit id (its last byte): libmodbus' TCP server answers every unit.
      if (rc == 0 || query[header - 1] != config_.modbus_unit_id) continue;
      if (fault.kind == Fault::kStall) continue;
      if (fault.kind == Fault::kSlow) {
        std::this_thread::sleep_for(std::chrono::milliseconds(fault.ms));
      }
      const std::uint8_t function = query[header];
      const bool writes = function == MODBUS_FC_WRITE_MULTIPLE_REGISTERS ||
                          function == MODBUS_FC_WRITE_SINGLE_REGISTER ||
                          function == MODBUS_FC_WRITE_AND_READ_REGISTERS;
      if (writes && !writer) {  // not the configured peer: the command block stays untouched
        rejected_writes_.fetch_add(1);
        modbus_reply_exception(mb_ctx_, query, MODBUS_EXCEPTION_ILLEGAL_FUNCTION);
        continue;
      }
      mm::CommandBlock cmd_block{};
      {
        std::lock_guard lock(mapping_mutex_);
        modbus_reply(mb_ctx_, query, rc, mapping_);
        std::copy(mapping_->tab_registers, mapping_->tab_registers + mm::kCommandCount,
                  cmd_block.begin());
      }
      if (writes) {
        safety::StopCommand cmd;
        accept_command(cmd, mm::decode_command(cmd_block, &cmd) == hw::MapStatus::kOk);
      }
    }
  }
  close_all();
}

}  // namespace hybridcell::sim
