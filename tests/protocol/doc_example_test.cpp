// docs/protocol.md's worked example is the C++ encoder's output: the test reads the hex rows
// between the doc's worked-example markers and compares them byte for byte with encode() of
// the same message and key, so the document cannot drift from the code.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "hybridcell/protocol/frame.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::protocol;

namespace {

struct DocExample {
  std::vector<std::uint8_t> bytes;
  std::string error;  // empty: parsed
};

// Rows are "OFFSET  hh hh ...  # meaning"; each row's offset must continue the previous rows.
DocExample read_doc_example(const std::string& path) {
  DocExample ex;
  std::ifstream in(path);
  if (!in) {
    ex.error = "cannot read " + path;
    return ex;
  }
  bool inside = false;
  bool ended = false;
  for (std::string line; std::getline(in, line);) {
    if (line.find("<!-- worked-example:begin -->") != std::string::npos) {
      inside = true;
      continue;
    }
    if (line.find("<!-- worked-example:end -->") != std::string::npos) {
      ended = inside;
      break;
    }
    if (!inside || line.rfind("```", 0) == 0) continue;
    std::istringstream row(line.substr(0, line.find('#')));
    std::size_t offset = 0;
    if (!(row >> offset)) continue;  // a blank row
    if (offset != ex.bytes.size()) {
      ex.error = "row at offset " + std::to_string(offset) + " follows " +
                 std::to_string(ex.bytes.size()) + " bytes";
      return ex;
    }
    for (std::string hex; row >> hex;) {
      char* end = nullptr;
      const unsigned long b = std::strtoul(hex.c_str(), &end, 16);
      if (hex.size() != 2 || *end != '\0') {
        ex.error = "row at offset " + std::to_string(offset) + ": '" + hex + "' is not a byte";
        return ex;
      }
      ex.bytes.push_back(static_cast<std::uint8_t>(b));
    }
  }
  if (!ended) ex.error = "no worked-example markers in " + path;
  return ex;
}

Key example_key() {
  Key k;
  k.present = true;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(i);
  return k;
}

FrameHeader example_header() {
  FrameHeader h;
  h.source_id = 1;
  h.destination_id = 2;
  h.connection_id = 0x0123456789ABCDEFull;
  h.sequence = 1;
  h.timestamp_us = 1'000'000;
  h.echo_connection_id = 0xFEDCBA9876543210ull;
  return h;
}

HumanSpheres example_spheres() {
  HumanSpheres m;
  m.capture_time_us = 990'000;
  m.human_count = 1;
  Human& hu = m.humans[0];
  hu.id = 7;
  hu.state = TrackingState::kTracked;
  hu.sphere_count = 2;
  hu.spheres[0] = Sphere{0.5F, -0.25F, 1.0F, 0.125F, 200};
  hu.spheres[1] = Sphere{0.5F, -0.25F, 1.5F, 0.25F, 128};
  return m;
}

std::string hex_of(const std::vector<std::uint8_t>& v) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (std::uint8_t b : v) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

}  // namespace

TEST_GROUP(ProtocolDocExample) {
  DocExample doc = read_doc_example(HC_SOURCE_DIR "/docs/protocol.md");
};

TEST(ProtocolDocExample, TheDocHoldsAWorkedExampleBetweenItsMarkers) {
  STRCMP_EQUAL("", doc.error.c_str());
  // 40 header + 12 + 4 + 2 * 17 payload + 4 CRC + 32 tag.
  UNSIGNED_LONGS_EQUAL(126, doc.bytes.size());
}

TEST(ProtocolDocExample, TheEncoderWritesExactlyTheDocsBytes) {
  std::vector<std::uint8_t> buf(kMaxFrameSize);
  std::size_t n = 0;
  CHECK(encode(example_header(), Payload{example_spheres()}, example_key(), buf, &n) ==
        DecodeStatus::kOk);
  buf.resize(n);
  STRCMP_EQUAL(hex_of(doc.bytes).c_str(), hex_of(buf).c_str());
}

TEST(ProtocolDocExample, TheDecoderReadsTheDocsBytesBackAsTheSameMessage) {
  Frame f;
  CHECK(decode(doc.bytes, example_key(), &f) == DecodeStatus::kOk);
  UNSIGNED_LONGS_EQUAL(0xFEDCBA9876543210ull, f.header.echo_connection_id);
  UNSIGNED_LONGS_EQUAL(0x0123456789ABCDEFull, f.header.connection_id);
  const auto* hs = std::get_if<HumanSpheres>(&f.payload);
  CHECK(hs != nullptr);
  UNSIGNED_LONGS_EQUAL(990'000, hs->capture_time_us);
  UNSIGNED_LONGS_EQUAL(2, hs->humans[0].sphere_count);
  CHECK(hs->humans[0].spheres[1].z == 1.5F);
  CHECK(hs->humans[0].spheres[1].quality == 128);
}

TEST(ProtocolDocExample, TheDocsCrcIsTheLittleEndianCrc32cOfHeaderAndPayload) {
  const std::vector<std::uint8_t>& b = doc.bytes;
  CHECK(b.size() >= 94);
  const std::uint32_t stored = b[90] | (b[91] << 8) | (b[92] << 16) | (std::uint32_t{b[93]} << 24);
  UNSIGNED_LONGS_EQUAL(crc32c_portable(std::span(b.data(), 90)), stored);
}
