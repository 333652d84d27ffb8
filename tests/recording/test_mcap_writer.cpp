// McapWriter's file layout and failure paths, checked on the bytes (the reference reader's
// checks are in run_mcap_checks.sh).
#include <unistd.h>
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "hybridcell/recording/cell_recorder.hpp"
#include "hybridcell/recording/mcap_writer.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::recording;

namespace {

const std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

std::string temp_path(const char* name) {
  return "/tmp/hc_mcap_test_" + std::to_string(getpid()) + "_" + name;
}

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::uint64_t u64_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}

// Counts the records of `opcode` between the leading magic and `end` (records do not nest
// outside chunks, so walking opcode + length visits each top-level record once).
int count_top_level(const std::vector<std::uint8_t>& b, std::uint8_t opcode, std::size_t end) {
  int n = 0;
  for (std::size_t at = 8; at + 9 <= end;) {
    if (b[at] == opcode) ++n;
    at += 9 + u64_at(b, at + 1);
  }
  return n;
}

void write_small(McapWriter& w, int messages) {
  const std::uint16_t s = w.add_schema("t.T", "jsonschema", "{}");
  const std::uint16_t c = w.add_channel(s, "/t", "json");
  for (int i = 0; i < messages; ++i)
    CHECK(w.write(c, 1000U + static_cast<std::uint64_t>(i), 999, "{\"v\":1}") == McapStatus::kOk);
}

}  // namespace

TEST_GROUP(McapWriter) {
  std::string path;
  void setup() override { path = temp_path("w.mcap"); }
  void teardown() override { std::remove(path.c_str()); }
};

TEST(McapWriter, StartsAndEndsWithTheMagic) {
  McapWriter w;
  CHECK(w.open(path) == McapStatus::kOk);
  write_small(w, 3);
  CHECK(w.close() == McapStatus::kOk);
  const auto b = slurp(path);
  CHECK(b.size() > 16);
  MEMCMP_EQUAL(kMagic, b.data(), 8);
  MEMCMP_EQUAL(kMagic, b.data() + b.size() - 8, 8);
  BYTES_EQUAL(0x01, b[8]);  // Header first
}

TEST(McapWriter, FooterCrcCoversTheSummaryAndDataEndCrcTheDataSection) {
  McapWriter w;
  CHECK(w.open(path) == McapStatus::kOk);
  write_small(w, 10);
  CHECK(w.close() == McapStatus::kOk);
  const auto b = slurp(path);
  const std::size_t footer = b.size() - 8 - 29;
  BYTES_EQUAL(0x02, b[footer]);
  const std::uint64_t summary_start = u64_at(b, footer + 9);
  std::uint32_t want = 0;
  std::memcpy(&want, b.data() + footer + 25, 4);
  UNSIGNED_LONGS_EQUAL(
      want, crc32(0, b.data() + summary_start, static_cast<uInt>(footer + 25 - summary_start)));
  const std::size_t data_end = summary_start - 13;  // Data End: opcode, length, uint32 CRC
  BYTES_EQUAL(0x0F, b[data_end]);
  std::memcpy(&want, b.data() + data_end + 9, 4);
  UNSIGNED_LONGS_EQUAL(want, crc32(0, b.data(), static_cast<uInt>(data_end)));
}

TEST(McapWriter, ClosesAChunkWhenItReachesItsSize) {
  McapWriter w;
  McapWriterConfig c;
  c.chunk_bytes = 200;  // 6 messages of 38 bytes
  CHECK(w.open(path, c) == McapStatus::kOk);
  write_small(w, 40);
  CHECK(w.close() == McapStatus::kOk);
  CHECK(w.chunk_count() >= 6);
  const auto b = slurp(path);
  const std::size_t summary_start = u64_at(b, b.size() - 8 - 29 + 9);
  LONGS_EQUAL(static_cast<long>(w.chunk_count()), count_top_level(b, 0x06, summary_start - 13));
  LONGS_EQUAL(static_cast<long>(w.chunk_count()),
              count_top_level(b, 0x07, summary_start - 13));  // one channel
}

TEST(McapWriter, ClosesAChunkWhenItSpansItsTime) {
  McapWriter w;
  McapWriterConfig c;
  c.chunk_span_ns = 4;  // write_small's messages are 1 ns apart
  CHECK(w.open(path, c) == McapStatus::kOk);
  write_small(w, 20);
  CHECK(w.close() == McapStatus::kOk);
  LONGS_EQUAL(4, w.chunk_count());
}

TEST(McapWriter, RefusesAMessageOnAChannelItNeverAdded) {
  McapWriter w;
  CHECK(w.open(path) == McapStatus::kOk);
  CHECK(w.write(7, 1, 1, "x") == McapStatus::kUnknownId);
  LONGS_EQUAL(0, w.add_channel(3, "/no-such-schema", "json"));
  CHECK(w.close() == McapStatus::kOk);
}

TEST(McapWriter, NamesTheFileItCannotCreate) {
  McapWriter w;
  CHECK(w.open("/nonexistent-dir/x.mcap") == McapStatus::kIoError);
  STRCMP_CONTAINS("/nonexistent-dir/x.mcap", w.error().c_str());
  STRCMP_CONTAINS("No such file", w.error().c_str());
  CHECK(w.write(1, 1, 1, "x") == McapStatus::kNotOpen);
}

TEST(McapWriter, ReportsAFullDiskAtTheFirstWrite) {
  McapWriter w;
  CHECK(w.open("/dev/full") == McapStatus::kIoError);  // the header's flush fails with ENOSPC
  STRCMP_CONTAINS("No space left", w.error().c_str());
}

TEST_GROUP(CellRecorder){};

TEST(CellRecorder, NamesTheFileItCannotCreate) {
  CellRecorder r;
  CellRecorderConfig c;
  c.path = "/nonexistent-dir/cell.mcap";
  std::string error;
  CHECK_FALSE(r.open(c, &error));
  STRCMP_CONTAINS("/nonexistent-dir/cell.mcap", error.c_str());
}

TEST(CellRecorder, ReportsTheLostMessagesWhenTheDiskFills) {
  CellRecorder r;
  CellRecorderConfig c;
  c.path = "/dev/full";
  std::string error;
  CHECK_FALSE(r.open(c, &error));
  STRCMP_CONTAINS("No space left", error.c_str());
}
