#include "hybridcell/world/display_client.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>

namespace hybridcell::world {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;

constexpr std::size_t kMaxMessageBytes = 4 * 1024 * 1024;  // a state with a large top view fits
constexpr auto kRetry = std::chrono::milliseconds(500);
constexpr auto kReadSlice = std::chrono::milliseconds(200);  // how often the reader looks at stop

}  // namespace

struct DisplayClient::Impl {
  boost::asio::io_context ioc;
};

bool parse_ws_url(const std::string& url, WsUrl* out) {
  const std::string scheme = "ws://";
  if (url.rfind(scheme, 0) != 0) return false;
  const std::string rest = url.substr(scheme.size());
  const std::size_t slash = rest.find('/');
  const std::string authority = rest.substr(0, slash);
  const std::size_t colon = authority.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  char* end = nullptr;
  const long port = std::strtol(authority.c_str() + colon + 1, &end, 10);
  if (*end != '\0' || port < 1 || port > 65535) return false;
  out->host = authority.substr(0, colon);
  out->port = static_cast<std::uint16_t>(port);
  out->path = slash == std::string::npos ? "/ws" : rest.substr(slash);
  return true;
}

DisplayClient::DisplayClient(WsUrl url, std::function<void(const std::string&)> log)
    : url_(std::move(url)), log_(std::move(log)), impl_(std::make_unique<Impl>()) {
  thread_ = std::thread([this] { run(); });
}

DisplayClient::~DisplayClient() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void DisplayClient::send(const std::string& text) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (connected_ && outbox_.size() < 16) outbox_.push_back(text);
}

std::optional<DisplayView> DisplayClient::latest(std::uint64_t* count) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (count != nullptr) *count = count_;
  return latest_;
}

void DisplayClient::run() {
  bool announced_failure = false;
  while (!stop_) {
    try {
      boost::asio::io_context& ioc = impl_->ioc;
      ioc.restart();
      tcp::resolver resolver(ioc);
      websocket::stream<beast::tcp_stream> ws(ioc);
      const auto endpoints = resolver.resolve(url_.host, std::to_string(url_.port));
      beast::get_lowest_layer(ws).expires_after(std::chrono::seconds(2));
      beast::get_lowest_layer(ws).connect(endpoints);
      beast::get_lowest_layer(ws).expires_never();
      const std::string host = url_.host + ":" + std::to_string(url_.port);
      ws.set_option(websocket::stream_base::decorator([host](websocket::request_type& req) {
        req.set(beast::http::field::origin, "http://" + host);
        req.set(beast::http::field::user_agent, "sim_world");
      }));
      ws.read_message_max(kMaxMessageBytes);
      ws.handshake(host, url_.path);
      connected_ = true;
      announced_failure = false;
      log_("display_connected url=ws://" + host + url_.path);
      // Reads with a deadline so the thread sees stop_: an async read run in slices.
      beast::flat_buffer buffer;
      bool open = true;
      while (open && !stop_) {
        bool done = false;
        beast::error_code ec;
        ws.async_read(buffer, [&](beast::error_code e, std::size_t) {
          ec = e;
          done = true;
        });
        while (!done && !stop_) {
          ioc.restart();
          ioc.run_for(kReadSlice);
          std::vector<std::string> out;
          {
            std::lock_guard<std::mutex> lock(mutex_);
            out.swap(outbox_);
          }
          // One write may run beside the pending read (Beast allows one of each).
          for (const std::string& m : out) {
            beast::error_code wec;
            ws.text(true);
            ws.write(boost::asio::buffer(m), wec);
            if (wec) log_("display_send_failed reason=\"" + wec.message() + "\"");
          }
        }
        if (!done) {
          beast::get_lowest_layer(ws).cancel();
          ioc.restart();
          ioc.run_for(kReadSlice);
          break;
        }
        if (ec) {
          log_("display_disconnected reason=\"" + ec.message() + "\"");
          open = false;
          break;
        }
        if (!ws.got_text()) {
          ++malformed_;
          log_("display_message_ignored reason=\"binary message\"");
        } else {
          const std::string text = beast::buffers_to_string(buffer.data());
          DisplayView view;
          std::string error;
          if (parse_display_view(text, &view, &error)) {
            std::lock_guard<std::mutex> lock(mutex_);
            latest_ = std::move(view);
            ++count_;
          } else if (text.find("\"type\":\"state\"") != std::string::npos || text.find("\"type\"") == std::string::npos) {
            ++malformed_;
            log_("display_message_ignored reason=\"" + error.substr(0, 120) + "\"");
          }
        }
        buffer.consume(buffer.size());
      }
      connected_ = false;
      beast::error_code ignored;
      beast::get_lowest_layer(ws).socket().close(ignored);
    } catch (const std::exception& e) {
      connected_ = false;
      if (!announced_failure) log_("display_unreachable url=ws://" + url_.host + ":" + std::to_string(url_.port) + url_.path +
                                   " reason=\"" + e.what() + "\" (retrying)");
      announced_failure = true;
    }
    for (auto waited = std::chrono::milliseconds(0); waited < kRetry && !stop_; waited += std::chrono::milliseconds(50)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
}

}  // namespace hybridcell::world
