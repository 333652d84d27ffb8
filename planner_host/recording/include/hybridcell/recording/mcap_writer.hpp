// An MCAP file writer written from the specification (https://mcap.dev/spec, format version 0):
// magic, Header, Schema/Channel records, Message records grouped in uncompressed Chunks (with
// the CRC-32 of their records), a Message Index per channel after each chunk, Metadata, Data End
// (with the data section's CRC-32), and a summary section (Schemas, Channels, Statistics, Chunk
// Indexes, Metadata Indexes, one Summary Offset per group) closed by the Footer (summary CRC-32)
// and the magic again. Readers that use the indexes (Foxglove, `mcap info`, ros2 bag's storage
// plugin) seek by them; a streaming reader needs none of them.
//
// Crash behaviour: records reach the file one chunk at a time, so a process that dies loses the
// open chunk (at most `chunk_bytes` of records or `chunk_span_ns` of log time) and leaves a file
// without summary, which streaming readers still read up to the last whole chunk.
// Not thread-safe (CellRecorder serialises). Memory: the open chunk (about chunk_bytes) plus one
// 16-byte index entry per message of that chunk and one chunk index per chunk of the file.
// Cost: one copy of each message into the chunk, one CRC-32 pass over the file's bytes.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace hybridcell::recording {

enum class McapStatus : std::uint8_t {
  kOk = 0,
  kIoError,    // the file could not be created or written (error() says which and why)
  kNotOpen,    // open() failed or was not called, or close() already ran
  kUnknownId,  // a channel's schema id, or a message's channel id, was never added
  kTooLarge,   // a string or message longer than the format's 32-bit length fields
};
[[nodiscard]] const char* to_string(McapStatus s);

struct McapWriterConfig {
  std::string profile;  // "" (none), or "ros1"/"ros2" when the schemas are theirs
  std::string library = "hybridcell recording";
  std::size_t chunk_bytes = 1u << 20;           // a chunk closes once its records reach this size
  std::uint64_t chunk_span_ns = 1'000'000'000;  // ... or span this much log time
};

using StringMap = std::map<std::string, std::string>;

class McapWriter {
 public:
  McapWriter() = default;
  ~McapWriter();  // closes an open file (summary and footer included)
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Creates (truncates) `path` and writes the magic and the Header. kIoError or kTooLarge;
  // kNotOpen when this writer was opened before (one file per writer).
  [[nodiscard]] McapStatus open(const std::string& path, const McapWriterConfig& config = {});
  // Ids start at 1 (schema id 0 means "no schema" in MCAP). 0 when the writer is not open.
  // encoding: "jsonschema", "ros2msg", ...; the record goes into the open chunk.
  [[nodiscard]] std::uint16_t add_schema(std::string_view name, std::string_view encoding,
                                         std::string_view data);
  // message_encoding: "json", "cdr", ...; schema_id 0 or one add_schema returned.
  [[nodiscard]] std::uint16_t add_channel(std::uint16_t schema_id, std::string_view topic,
                                          std::string_view message_encoding,
                                          const StringMap& metadata = {});
  // Times in nanoseconds (MCAP leaves the epoch to the writer; CellRecorder uses Unix time).
  // Sequence numbers count per channel from 1. kNotOpen, kUnknownId, kTooLarge, kIoError.
  [[nodiscard]] McapStatus write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                                 std::uint64_t publish_time_ns, std::string_view data);
  // A Metadata record (name and key/value pairs), indexed in the summary.
  [[nodiscard]] McapStatus add_metadata(std::string_view name, const StringMap& entries);
  // Closes the chunk and writes Data End, the summary and the footer. Idempotent.
  [[nodiscard]] McapStatus close();

  [[nodiscard]] bool is_open() const { return file_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }  // the first failure
  [[nodiscard]] std::uint64_t message_count() const { return message_count_; }
  [[nodiscard]] std::uint32_t chunk_count() const {
    return static_cast<std::uint32_t>(chunk_indexes_.size());
  }

 private:
  struct Index {  // one message in the open chunk
    std::uint64_t log_time_ns, offset;
  };
  McapStatus put(const std::vector<std::uint8_t>& bytes);  // to the file, into the data CRC
  McapStatus flush_chunk();
  McapStatus fail(McapStatus s, const std::string& why);
  McapStatus write_summary();

  std::FILE* file_ = nullptr;
  std::string path_, error_;
  McapWriterConfig config_;
  std::uint64_t offset_ = 0;    // bytes written so far
  std::uint32_t data_crc_ = 0;  // CRC-32 of every byte written before Data End
  std::vector<std::vector<std::uint8_t>> schemas_, channels_;  // their records, for the summary
  std::vector<std::uint32_t> sequence_;                        // per channel id - 1
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::vector<std::uint8_t> chunk_;  // records of the open chunk
  std::map<std::uint16_t, std::vector<Index>> chunk_messages_;
  std::uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::vector<std::vector<std::uint8_t>> chunk_indexes_, metadata_indexes_;  // summary records
  std::uint64_t message_count_ = 0, start_ns_ = 0, end_ns_ = 0;
  std::uint32_t metadata_count_ = 0;
};

}  // namespace hybridcell::recording
