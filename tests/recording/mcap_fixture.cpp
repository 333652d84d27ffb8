// Writes an MCAP file of known content with McapWriter and, next to it, what it wrote (one JSON
// line per message: topic, log_time, publish_time, data) for check_mcap.mjs --expect.
//   mcap_fixture OUT.mcap OUT.expected.jsonl [SEED]
// Three channels on two schemas, 3000 messages with log times a little out of order (as threads
// record them), chunks of 16 KiB (so many chunks and message indexes), one metadata record.
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "hybridcell/recording/mcap_writer.hpp"

int main(int argc, char** argv) {
  using namespace hybridcell::recording;
  if (argc < 3) {
    std::fprintf(stderr, "usage: mcap_fixture OUT.mcap OUT.expected.jsonl [SEED]\n");
    return 2;
  }
  const unsigned seed = argc > 3 ? static_cast<unsigned>(std::strtoul(argv[3], nullptr, 10)) : 25U;
  std::printf("mcap_fixture: seed %u\n", seed);
  std::mt19937 rng(seed);
  McapWriter w;
  McapWriterConfig c;
  c.chunk_bytes = 16 * 1024;
  if (w.open(argv[1], c) != McapStatus::kOk) {
    std::fprintf(stderr, "mcap_fixture: %s\n", w.error().c_str());
    return 1;
  }
  std::FILE* expected = std::fopen(argv[2], "w");
  if (expected == nullptr) return 1;
  const std::uint16_t s1 = w.add_schema("test.Value", "jsonschema", R"({"type":"object"})");
  const std::uint16_t s2 = w.add_schema(
      "test.Text", "jsonschema", R"({"type":"object","properties":{"s":{"type":"string"}}})");
  const std::uint16_t ch[3] = {w.add_channel(s1, "/a", "json", {{"k", "v"}}),
                               w.add_channel(s2, "/b/text", "json"),
                               w.add_channel(s1, "/c", "json")};
  const char* topics[3] = {"/a", "/b/text", "/c"};
  if (w.add_metadata("fixture", {{"seed", std::to_string(seed)}}) != McapStatus::kOk) return 1;
  std::uniform_int_distribution<int> pick(0, 2), jitter(-3000, 3000), len(0, 200);
  const std::uint64_t t0 = 1'798'000'000'000'000'000ULL;  // 2026 in Unix ns
  for (int i = 0; i < 3000; ++i) {
    const int k = pick(rng);
    const std::uint64_t log_ns = t0 + static_cast<std::uint64_t>(i) * 1'000'000ULL +
                                 static_cast<std::uint64_t>(jitter(rng) + 3000);
    const std::uint64_t pub_ns = log_ns - 500'000U;
    const std::string data = "{\"i\":" + std::to_string(i) + ",\"s\":\"" +
                             std::string(static_cast<std::size_t>(len(rng)), 'x') + "\"}";
    if (w.write(ch[k], log_ns, pub_ns, data) != McapStatus::kOk) {
      std::fprintf(stderr, "mcap_fixture: %s\n", w.error().c_str());
      return 1;
    }
    const nlohmann::json line = {{"topic", topics[k]},
                                 {"log_time", std::to_string(log_ns)},
                                 {"publish_time", std::to_string(pub_ns)},
                                 {"data", data}};
    std::fprintf(expected, "%s\n", line.dump().c_str());
  }
  std::fclose(expected);
  if (w.close() != McapStatus::kOk) {
    std::fprintf(stderr, "mcap_fixture: %s\n", w.error().c_str());
    return 1;
  }
  std::printf("mcap_fixture: %llu messages in %u chunks\n",
              static_cast<unsigned long long>(w.message_count()), w.chunk_count());
  return 0;
}
