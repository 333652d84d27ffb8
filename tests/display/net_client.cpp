#include "net_client.hpp"

#include <stdexcept>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

namespace hybridcell::display::test {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

tcp::endpoint loopback(std::uint16_t port) { return {asio::ip::make_address("127.0.0.1"), port}; }

// Runs the io_context until `done` or the timeout; cancels what is still pending.
void run_until(asio::io_context& ioc, const bool& done, std::chrono::milliseconds timeout,
               tcp::socket& s) {
  ioc.restart();
  ioc.run_for(timeout);
  if (!done) {
    beast::error_code ignored;
    s.cancel(ignored);
    ioc.restart();
    ioc.run();
  }
}

}  // namespace

HttpReply http_get(std::uint16_t port, const std::string& target, const std::string& method) {
  asio::io_context ioc;
  beast::tcp_stream stream(ioc);
  HttpReply reply;
  beast::error_code ec;
  stream.socket().connect(loopback(port), ec);
  if (ec) return reply;
  http::request<http::empty_body> req(http::string_to_verb(method), target, 11);
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  req.keep_alive(false);
  http::write(stream, req, ec);
  if (ec) return reply;
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64u * 1024u * 1024u);
  parser.skip(method == "HEAD");
  http::read(stream, buffer, parser, ec);
  if (ec) return reply;
  const auto& res = parser.get();
  reply.status = res.result_int();
  reply.body = res.body();
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    reply.headers[name] = std::string(f.value());
  }
  return reply;
}

std::string raw_exchange(std::uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds timeout) {
  asio::io_context ioc;
  tcp::socket s(ioc);
  beast::error_code ec;
  s.connect(loopback(port), ec);
  if (ec) return {};
  asio::write(s, asio::buffer(bytes), ec);
  std::string out;
  std::array<char, 4096> chunk{};
  bool done = false;
  std::function<void(beast::error_code, std::size_t)> on_read = [&](beast::error_code e,
                                                                    std::size_t n) {
    out.append(chunk.data(), n);
    if (e) {
      done = true;
      return;
    }
    s.async_read_some(asio::buffer(chunk), on_read);
  };
  s.async_read_some(asio::buffer(chunk), on_read);
  run_until(ioc, done, timeout, s);
  return out;
}

struct WsClient::Impl {
  asio::io_context ioc;
  websocket::stream<tcp::socket> ws{ioc};
  beast::flat_buffer buffer;
  // A read outlives a receive() that timed out: cancelling it would leave the stream unusable
  // (Beast), and on a loaded machine a slow answer is not a dead peer.
  bool read_pending = false;
  bool read_done = false;
  beast::error_code read_result;
};

WsClient::WsClient(std::uint16_t port, const std::string& target, const std::string& origin)
    : impl_(std::make_unique<Impl>()) {
  impl_->ws.next_layer().connect(loopback(port));
  if (!origin.empty()) {
    impl_->ws.set_option(websocket::stream_base::decorator(
        [origin](websocket::request_type& req) { req.set(http::field::origin, origin); }));
  }
  websocket::response_type res;
  beast::error_code ec;
  impl_->ws.handshake(res, "127.0.0.1:" + std::to_string(port), target, ec);
  if (ec) {
    throw std::runtime_error("WebSocket handshake failed: HTTP " +
                             std::to_string(res.result_int()) + " " + ec.message());
  }
}

WsClient::~WsClient() {
  beast::error_code ignored;
  impl_->ws.next_layer().close(ignored);
}

void WsClient::send(const std::string& text) {
  beast::error_code ec;
  impl_->ws.text(true);
  impl_->ws.write(asio::buffer(text), ec);
  if (ec) closed_ = true;
}

std::optional<std::string> WsClient::receive(std::chrono::milliseconds timeout) {
  if (closed_) return std::nullopt;
  Impl& m = *impl_;
  if (!m.read_pending) {
    m.buffer.clear();
    m.read_pending = true;
    m.read_done = false;
    m.ws.async_read(m.buffer, [&m](beast::error_code e, std::size_t) {
      m.read_done = true;
      m.read_result = e;
    });
  }
  m.ioc.restart();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!m.read_done && std::chrono::steady_clock::now() < deadline) m.ioc.run_one_until(deadline);
  if (!m.read_done) return std::nullopt;  // still pending: the next receive() goes on waiting
  m.read_pending = false;
  if (m.read_result) {
    closed_ = true;
    return std::nullopt;
  }
  return beast::buffers_to_string(m.buffer.data());
}

}  // namespace hybridcell::display::test
