#include "hybridcell/display/display_server.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <boost/asio/post.hpp>

#include "hybridcell/model/assembly.hpp"
#include "sessions.hpp"

namespace hybridcell::display {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

detail::MeshFiles mesh_files(const model::Assembly* assembly) {
  detail::MeshFiles m;
  if (assembly == nullptr) return m;
  m.manifest = assembly->source;
  for (const model::Part& p : assembly->parts) m.entries.push_back({p.name, p.mesh_file});
  return m;
}

}  // namespace

DisplayServer::Impl::Impl(DisplayServerConfig cfg)
    : config(std::move(cfg)), files(config.web_root, mesh_files(config.assembly)) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(config.bind_address, ec);
  if (ec)
    throw std::runtime_error("display: bind address \"" + config.bind_address +
                             "\" is not an IP address");
  const tcp::endpoint endpoint(address, config.port);
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("display: cannot listen on " + config.bind_address + ":" +
                             std::to_string(config.port) + ": " + ec.message());
  }
  port = acceptor_.local_endpoint().port();
  do_accept();
  thread_ = std::thread([this] { ioc_.run(); });
}

DisplayServer::Impl::~Impl() {
  asio::post(ioc_, [this] {
    boost::system::error_code ignored;
    acceptor_.close(ignored);
    for (const auto& weak : clients_) {
      if (auto s = weak.lock()) s->close();
    }
  });
  // Give the close frames a moment to leave, then stop whatever is still pending.
  asio::post(ioc_, [this] { ioc_.stop(); });
  if (thread_.joinable()) thread_.join();
  clients_.clear();
}

void DisplayServer::Impl::do_accept() {
  acceptor_.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted) return;  // acceptor closed: shutting down
    if (!ec) {
      std::make_shared<detail::HttpSession>(std::move(socket), *this)->run();
    } else {
      log("display level=warn event=accept_failed reason=\"" + ec.message() + "\"");
    }
    do_accept();
  });
}

void DisplayServer::Impl::publish(const DisplayState& state) {
  // Numbering and posting under one lock keeps the I/O thread's order equal to sequence order
  // when several threads publish.
  std::lock_guard lock(publish_mutex_);
  std::shared_ptr<const std::string> text;
  if (state.sequence == 0) {
    DisplayState numbered = state;
    numbered.sequence = next_sequence_++;
    text = std::make_shared<const std::string>(to_json(numbered));
  } else {
    text = std::make_shared<const std::string>(to_json(state));
  }
  asio::post(ioc_, [this, text] {
    latest_ = text;
    for (const auto& weak : clients_) {
      if (auto s = weak.lock()) s->send(text, true);
    }
  });
}

void DisplayServer::Impl::log(std::string_view line) const {
  if (config.log) {
    config.log(line);
  } else {
    std::fprintf(stderr, "%.*s\n", static_cast<int>(line.size()), line.data());
  }
}

void DisplayServer::Impl::add_client(const std::shared_ptr<detail::WsSession>& session) {
  clients_.push_back(session);
}

void DisplayServer::Impl::remove_client(const detail::WsSession* session) {
  std::erase_if(clients_, [session](const auto& weak) {
    const auto s = weak.lock();
    return !s || s.get() == session;
  });
}

DisplayServer::DisplayServer(DisplayServerConfig config)
    : impl_(std::make_unique<Impl>(std::move(config))) {}
DisplayServer::~DisplayServer() = default;

void DisplayServer::publish(const DisplayState& state) { impl_->publish(state); }
std::uint16_t DisplayServer::port() const { return impl_->port; }

std::string DisplayServer::url() const {
  const auto& host = impl_->config.bind_address;
  const bool v6 = host.find(':') != std::string::npos;
  return "http://" + (v6 ? "[" + host + "]" : host) + ":" + std::to_string(impl_->port) + "/";
}

std::optional<std::string> DisplayServer::mesh_url(std::string_view part_name) const {
  return impl_->files.mesh_url(part_name);
}

DisplayServerCounters DisplayServer::counters() const {
  const auto& c = impl_->counters;
  return {c.http_requests.load(), c.http_errors.load(),      c.ws_clients.load(),
          c.ws_malformed.load(),  c.control_accepted.load(), c.control_refused.load(),
          c.states_dropped.load()};
}

}  // namespace hybridcell::display
