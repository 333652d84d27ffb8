// libFuzzer target: the bytes a client sends the display's HTTP server, parsed by Boost.Beast
// with the server's limits (DisplayServerConfig::max_request_bytes), then routed the way
// HttpSession::answer routes them: the target up to '?' looked up in the FileTable. Requests
// may be pipelined. The only files a request can ever reach are the table's four page files.
#include <sys/stat.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include "file_table.hpp"
#include "hybridcell/display/display_server.hpp"

namespace beast = boost::beast;
namespace http = beast::http;
using hybridcell::display::detail::FileTable;
using hybridcell::display::detail::StaticFile;

namespace {

const std::size_t kMaxRequestBytes = hybridcell::display::DisplayServerConfig{}.max_request_bytes;
constexpr int kMaxPipelined = 8;

void write_file(const std::string& path, std::string_view text) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), f) != text.size()) std::abort();
  std::fclose(f);
}

const FileTable& table() {
  static const FileTable t = [] {
    static char d[] = "/tmp/hc_http_fuzz_XXXXXX";
    if (mkdtemp(d) == nullptr) std::abort();
    std::atexit([] { std::filesystem::remove_all(d); });
    const std::string dir(d);
    write_file(dir + "/index.html", "<!doctype html><title>cell</title>");
    write_file(dir + "/app.js", "console.log(1);");
    write_file(dir + "/app.css", "body{}");
    // A file beside the page that no request may reach.
    write_file(dir + "/secret.txt", "secret");
    return FileTable(dir, {});
  }();
  return t;
}

void route(const http::request<http::string_body>& req) {
  static const std::set<std::string_view> served = {"/", "/index.html", "/app.js", "/app.css"};
  const std::string_view target(req.target().data(), req.target().size());
  const std::string_view path = target.substr(0, target.find('?'));
  (void)beast::websocket::is_upgrade(req);
  const StaticFile* file = table().find(path);
  if (file == nullptr) return;
  if (served.count(path) == 0 || file->body == "secret") __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)table();
  std::size_t offset = 0;
  for (int n = 0; n < kMaxPipelined && offset < size; ++n) {
    http::request_parser<http::string_body> parser;
    parser.header_limit(static_cast<std::uint32_t>(kMaxRequestBytes));
    parser.body_limit(kMaxRequestBytes);
    parser.eager(true);
    beast::error_code ec;
    // Everything that arrived at once, as http::async_read hands it over. After need_more Beast
    // must get more bytes than before (it asserts so), and there are none: end of stream.
    while (!parser.is_done() && offset < size) {
      const std::size_t used = parser.put(boost::asio::buffer(data + offset, size - offset), ec);
      offset += used;
      if (ec == http::error::need_more) {
        ec = {};
        break;
      }
      if (ec) return 0;  // the server answers 400/413/431 and closes
    }
    if (!parser.is_done()) {
      parser.put_eof(ec);
      if (ec || !parser.is_done()) return 0;
    }
    if (offset > size) __builtin_trap();
    route(parser.release());
  }
  return 0;
}
