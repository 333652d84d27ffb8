#include "text_fields.hpp"

#include <charconv>
#include <cmath>

namespace hybridcell::verify {

std::string_view Fields::value(std::string_view key) const {
  for (const auto& [k, v] : kv) {
    if (k == key) return v;
  }
  return {};
}

bool split_fields(std::string_view line, std::string_view tag,
                  std::initializer_list<std::string_view> keys, Fields* out, std::string* error) {
  out->kv.clear();
  if (line.substr(0, tag.size()) != tag ||
      (line.size() > tag.size() && line[tag.size()] != ' ' && line[tag.size()] != '\t')) {
    *error = "not a '" + std::string(tag) + "' line";
    return false;
  }
  line.remove_prefix(tag.size());
  while (!line.empty()) {
    const std::size_t start = line.find_first_not_of(" \t");
    if (start == std::string_view::npos) break;
    line.remove_prefix(start);
    const std::size_t end = line.find_first_of(" \t");
    const std::string_view tok = line.substr(0, end);
    line = end == std::string_view::npos ? std::string_view{} : line.substr(end);
    const std::size_t eq = tok.find('=');
    if (eq == std::string_view::npos || eq == 0) {
      *error = "token '" + std::string(tok) + "' is not key=value";
      return false;
    }
    const std::string_view k = tok.substr(0, eq);
    bool known = false;
    for (std::string_view e : keys) known = known || e == k;
    if (!known) {
      *error = "unknown key '" + std::string(k) + "'";
      return false;
    }
    for (const auto& kv : out->kv) {
      if (kv.first == k) {
        *error = "key '" + std::string(k) + "' repeated";
        return false;
      }
    }
    out->kv.emplace_back(k, tok.substr(eq + 1));
  }
  for (std::string_view e : keys) {
    bool found = false;
    for (const auto& kv : out->kv) found = found || kv.first == e;
    if (!found) {
      *error = "missing key '" + std::string(e) + "'";
      return false;
    }
  }
  return true;
}

bool parse_double(std::string_view s, double* out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *out);
  return r.ec == std::errc{} && r.ptr == end;
}

bool parse_u32(std::string_view s, std::uint32_t* out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  const auto r = std::from_chars(s.data(), end, *out);
  return r.ec == std::errc{} && r.ptr == end;
}

bool parse_doubles(std::string_view s, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t comma = s.find(',');
    const bool last = i + 1 == n;
    if (last != (comma == std::string_view::npos)) return false;
    if (!parse_double(s.substr(0, comma), &out[i]) || !std::isfinite(out[i])) return false;
    if (!last) s.remove_prefix(comma + 1);
  }
  return true;
}

}  // namespace hybridcell::verify
