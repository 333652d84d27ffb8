// Tokenising the verifier's log lines: "<tag> key=value key=value ...", single spaces or tabs.
// Internal to hc_verify. Strict: every key of the line must be expected, every expected key
// present once, so a line from a newer writer or a truncated one is an error, not a guess.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hybridcell::verify {

struct Fields {
  std::vector<std::pair<std::string_view, std::string_view>> kv;
  // The value of `key` (empty when absent; split_fields guarantees presence).
  std::string_view value(std::string_view key) const;
};

// False with `*error` when the line does not start with `tag`, a token lacks '=', a key is
// unknown or repeated, or an expected key is missing.
[[nodiscard]] bool split_fields(std::string_view line, std::string_view tag,
                                std::initializer_list<std::string_view> keys, Fields* out,
                                std::string* error);

// Whole-string numbers: no leading/trailing junk. Doubles may be non-finite only as parsed.
[[nodiscard]] bool parse_double(std::string_view s, double* out);
[[nodiscard]] bool parse_u32(std::string_view s, std::uint32_t* out);
// Exactly `n` comma-separated finite doubles.
[[nodiscard]] bool parse_doubles(std::string_view s, double* out, std::size_t n);

// Calls f(line) for each line of `text` (without '\n'; a trailing '\r' is stripped).
template <typename F>
void for_each_line(std::string_view text, F&& f) {
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    f(line);
    if (nl == std::string_view::npos) break;
    text.remove_prefix(nl + 1);
  }
}

}  // namespace hybridcell::verify
