// kuka_sim's motion channel: a TCP server taking one XML message per line (motion_job.hpp),
// answering each job with its status and pushing every job state change to all clients.
//
// One thread serves every client, so nothing in it may wait on one client: sockets are
// non-blocking, each client has its own output queue that poll() drains as the client reads,
// and a client whose queue has not moved for motion_send_timeout_s (or outgrew
// motion_max_pending_bytes) is dropped. Before, each send retried for ~1 s in this loop, and
// every other client's position reports waited that long (issue 22 part 5).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "hybridcell/sim/kuka_sim.hpp"

namespace hybridcell::sim {
namespace {

using Clock = std::chrono::steady_clock;

struct Client {
  int fd = -1;
  std::string in;
  std::string out;                  // queued, not yet accepted by the kernel
  Clock::time_point stuck_since{};  // when `out` last stopped draining (valid while non-empty)
};

void close_client(Client* c) {
  if (c->fd >= 0) ::close(c->fd);
  c->fd = -1;
}

// Queues a line; the caller's loop writes it out. Never blocks.
void queue_line(Client* c, const std::string& line, Clock::time_point now) {
  if (c->fd < 0) return;
  if (c->out.empty()) c->stuck_since = now;
  c->out += line;
  c->out += '\n';
}

// Writes what the kernel takes now. False when the peer is gone.
bool flush(Client* c, Clock::time_point now) {
  while (!c->out.empty()) {
    const ssize_t n = ::send(c->fd, c->out.data(), c->out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c->out.erase(0, static_cast<std::size_t>(n));
      c->stuck_since = now;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      return true;
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      return false;
    }
  }
  return true;
}

}  // namespace

bool KukaSim::start_motion(std::string* error) {
  if (!load_eki_config(config_.eki_config_file, &eki_, error) || !check_codec_paths(eki_, error)) {
    *error = "kuka_sim: " + *error;
    return false;
  }
  const int port = config_.motion_port == kMotionPortFromEki ? eki_.port : config_.motion_port;
  motion_listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  setsockopt(motion_listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, config_.modbus_address.c_str(), &addr.sin_addr);
  if (motion_listen_ < 0 ||
      bind(motion_listen_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      listen(motion_listen_, 4) != 0) {
    *error = "kuka_sim: cannot listen for motion jobs on port " + std::to_string(port) + ": " +
             std::strerror(errno);
    close_motion();
    return false;
  }
  socklen_t len = sizeof(addr);
  getsockname(motion_listen_, reinterpret_cast<sockaddr*>(&addr), &len);
  motion_port_ = ntohs(addr.sin_port);
  return true;
}

void KukaSim::close_motion() {
  if (motion_listen_ >= 0) ::close(motion_listen_);
  motion_listen_ = -1;
}

std::optional<hw::MotionStatus> KukaSim::answer(const std::string& line) {
  hw::MotionStatus reply;
  reply.state = hw::JobState::kRejected;
  hw::MotionJob job;
  hw::MotionStatus status;
  hw::FaultRequest fault;
  std::string error;
  // The limits of the EthernetKRL file: a real controller could not hold more.
  const hw::MessageKind kind = line.size() > eki_.buffsize_bytes
                                   ? hw::MessageKind::kInvalid
                                   : hw::parse_message(line, &job, &status, &fault, &error);
  if (line.size() > eki_.buffsize_bytes) {
    reply.message = "message of " + std::to_string(line.size()) +
                    " bytes exceeds the BUFFSIZE Limit " + std::to_string(eki_.buffsize_bytes) +
                    " of " + eki_.file;
  } else if (kind == hw::MessageKind::kJob && job.points.size() > eki_.buffering_limit) {
    reply.job_id = job.id;
    reply.message = "job has " + std::to_string(job.points.size()) +
                    " points; the BUFFERING Limit of " + eki_.file + " holds " +
                    std::to_string(eki_.buffering_limit);
  } else if (kind == hw::MessageKind::kJob) {
    reply = submit(job);
  } else if (kind == hw::MessageKind::kFault) {
    Fault f{};
    if (parse_fault(fault.kind, &f)) {
      inject(f, fault.ms);
      return std::nullopt;  // a fault request has no answer
    }
    reply.message = "unknown fault kind '" + fault.kind + "'";
  } else {
    reply.message =
        kind == hw::MessageKind::kStatus ? "a controller takes jobs, not status" : error;
  }
  if (reply.joint_count == 0) {
    const hw::ControllerReport r = report();
    reply.joint_count = r.robot.joint_count;
    reply.q = r.robot.q;
  }
  return reply;
}

void KukaSim::motion_loop() {
  std::vector<Client> clients;
  const auto send_timeout = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(config_.motion_send_timeout_s));
  while (running_.load()) {
    std::vector<pollfd> fds{{motion_listen_, POLLIN, 0}};
    for (const Client& c : clients) {
      fds.push_back({c.fd, static_cast<short>(POLLIN | (c.out.empty() ? 0 : POLLOUT)), 0});
    }
    ::poll(fds.data(), fds.size(), 10);
    Clock::time_point now = Clock::now();
    if ((fds[0].revents & POLLIN) != 0) {
      const int fd = accept4(motion_listen_, nullptr, nullptr, SOCK_CLOEXEC | SOCK_NONBLOCK);
      if (fd >= 0) {
        const int one = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
        if (config_.motion_socket_buffer_bytes > 0) {
          setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &config_.motion_socket_buffer_bytes,
                     sizeof(config_.motion_socket_buffer_bytes));
        }
        clients.push_back({fd, {}, {}, now});
      }
    }
    for (std::size_t i = 0; i + 1 < fds.size(); ++i) {
      if ((fds[i + 1].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      Client& c = clients[i];
      char buf[4096];
      const ssize_t n = ::recv(c.fd, buf, sizeof(buf), MSG_DONTWAIT);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      if (n <= 0) {
        close_client(&c);
        continue;
      }
      c.in.append(buf, static_cast<std::size_t>(n));
      std::size_t nl = 0;
      while ((nl = c.in.find('\n')) != std::string::npos) {
        const std::string line = c.in.substr(0, nl);
        c.in.erase(0, nl + 1);
        const std::optional<hw::MotionStatus> reply = answer(line);
        if (reply) queue_line(&c, hw::encode_status(*reply), now);
      }
      if (c.in.size() > hw::kMaxMessageBytes) {  // no newline within the limit: drop the peer
        queue_line(&c,
                   "<Status job=\"0\" state=\"rejected\" gripper=\"open\" q=\"0\" "
                   "msg=\"line longer than the message limit\"/>",
                   now);
        (void)flush(&c, now);
        close_client(&c);
      }
    }
    std::vector<hw::MotionStatus> events;
    {
      std::lock_guard lock(events_mutex_);
      events.swap(pending_events_);
    }
    now = Clock::now();
    for (const hw::MotionStatus& e : events) {
      const std::string line = hw::encode_status(e);
      for (Client& c : clients) queue_line(&c, line, now);
    }
    for (Client& c : clients) {
      if (c.fd < 0) continue;
      if (!flush(&c, now)) {
        close_client(&c);
      } else if (!c.out.empty() && (now - c.stuck_since > send_timeout ||
                                    c.out.size() > config_.motion_max_pending_bytes)) {
        close_client(&c);
        slow_motion_clients_dropped_.fetch_add(1);
      }
    }
    std::erase_if(clients, [](const Client& c) { return c.fd < 0; });
  }
  for (Client& c : clients) close_client(&c);
}

}  // namespace hybridcell::sim
