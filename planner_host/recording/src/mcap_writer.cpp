#include "hybridcell/recording/mcap_writer.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "mcap_records.hpp"

namespace hybridcell::recording {
namespace {

using mcap::Encoder;

constexpr std::size_t kMaxField = std::numeric_limits<std::uint32_t>::max();

// MCAP's CRC is CRC-32 (ISO-HDLC, zlib's crc32), continued over several buffers.
std::uint32_t crc_update(std::uint32_t crc, const std::vector<std::uint8_t>& bytes) {
  return static_cast<std::uint32_t>(crc32(crc, bytes.data(), static_cast<uInt>(bytes.size())));
}

void put_map(Encoder& e, const StringMap& m) {
  const std::size_t at = e.begin_prefix();
  for (const auto& [k, v] : m) {
    e.str(k);
    e.str(v);
  }
  e.end_prefix(at);
}

bool too_long(const StringMap& m) {
  return std::any_of(m.begin(), m.end(), [](const auto& kv) {
    return kv.first.size() > kMaxField || kv.second.size() > kMaxField;
  });
}

}  // namespace

const char* to_string(McapStatus s) {
  switch (s) {
    case McapStatus::kOk:
      return "ok";
    case McapStatus::kIoError:
      return "i/o error";
    case McapStatus::kNotOpen:
      return "not open";
    case McapStatus::kUnknownId:
      return "unknown schema or channel id";
    case McapStatus::kTooLarge:
      return "field too large for MCAP";
  }
  return "?";
}

McapWriter::~McapWriter() { (void)close(); }

McapStatus McapWriter::fail(McapStatus s, const std::string& why) {
  if (error_.empty()) error_ = path_ + ": " + why;
  return s;
}

McapStatus McapWriter::put(const std::vector<std::uint8_t>& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size() ||
      std::fflush(file_) != 0) {
    return fail(McapStatus::kIoError,
                std::string("cannot write the recording: ") + std::strerror(errno));
  }
  data_crc_ = crc_update(data_crc_, bytes);
  offset_ += bytes.size();
  return McapStatus::kOk;
}

McapStatus McapWriter::open(const std::string& path, const McapWriterConfig& config) {
  if (!path_.empty()) return fail(McapStatus::kNotOpen, "open() called twice on one writer");
  path_ = path;
  config_ = config;
  if (config.profile.size() > kMaxField || config.library.size() > kMaxField)
    return fail(McapStatus::kTooLarge, "header field too long");
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr)
    return fail(McapStatus::kIoError,
                std::string("cannot create the recording: ") + std::strerror(errno));
  std::vector<std::uint8_t> b(std::begin(mcap::kMagic), std::end(mcap::kMagic));
  Encoder e(&b);
  e.begin_record(mcap::kHeader);
  e.str(config.profile);
  e.str(config.library);
  e.end_record();
  chunk_.reserve(config.chunk_bytes + 4096);
  const McapStatus s = put(b);
  if (s != McapStatus::kOk) {
    (void)std::fclose(file_);  // the write error is the one to report
    file_ = nullptr;
  }
  return s;
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding,
                                     std::string_view data) {
  if (file_ == nullptr || name.size() > kMaxField || encoding.size() > kMaxField ||
      data.size() > kMaxField || schemas_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    return 0;
  }
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);
  std::vector<std::uint8_t> r;
  Encoder e(&r);
  e.begin_record(mcap::kSchema);
  e.u16(id);
  e.str(name);
  e.str(encoding);
  e.str(data);  // Bytes with a uint32 length prefix: the same layout as a String
  e.end_record();
  chunk_.insert(chunk_.end(), r.begin(), r.end());  // before any message of a channel using it
  schemas_.push_back(std::move(r));
  return id;
}

std::uint16_t McapWriter::add_channel(std::uint16_t schema_id, std::string_view topic,
                                      std::string_view message_encoding,
                                      const StringMap& metadata) {
  if (file_ == nullptr || schema_id > schemas_.size() || topic.size() > kMaxField ||
      message_encoding.size() > kMaxField || too_long(metadata) ||
      channels_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    return 0;
  }
  const auto id = static_cast<std::uint16_t>(channels_.size() + 1);
  std::vector<std::uint8_t> r;
  Encoder e(&r);
  e.begin_record(mcap::kChannel);
  e.u16(id);
  e.u16(schema_id);
  e.str(topic);
  e.str(message_encoding);
  put_map(e, metadata);
  e.end_record();
  chunk_.insert(chunk_.end(), r.begin(), r.end());
  channels_.push_back(std::move(r));
  sequence_.push_back(0);
  channel_counts_[id] = 0;
  return id;
}

McapStatus McapWriter::write(std::uint16_t channel_id, std::uint64_t log_time_ns,
                             std::uint64_t publish_time_ns, std::string_view data) {
  if (file_ == nullptr) return McapStatus::kNotOpen;
  if (channel_id == 0 || channel_id > channels_.size()) return McapStatus::kUnknownId;
  if (data.size() > kMaxField) return McapStatus::kTooLarge;
  if (chunk_messages_.empty()) chunk_start_ns_ = chunk_end_ns_ = log_time_ns;
  chunk_start_ns_ = std::min(chunk_start_ns_, log_time_ns);
  chunk_end_ns_ = std::max(chunk_end_ns_, log_time_ns);
  start_ns_ = message_count_ == 0 ? log_time_ns : std::min(start_ns_, log_time_ns);
  end_ns_ = message_count_ == 0 ? log_time_ns : std::max(end_ns_, log_time_ns);
  chunk_messages_[channel_id].push_back({log_time_ns, chunk_.size()});
  Encoder e(&chunk_);
  e.begin_record(mcap::kMessage);
  e.u16(channel_id);
  e.u32(++sequence_[channel_id - 1U]);
  e.u64(log_time_ns);
  e.u64(publish_time_ns);
  e.raw(data);
  e.end_record();
  ++message_count_;
  ++channel_counts_[channel_id];
  if (chunk_.size() >= config_.chunk_bytes ||
      chunk_end_ns_ - chunk_start_ns_ >= config_.chunk_span_ns) {
    return flush_chunk();
  }
  return McapStatus::kOk;
}

// The Chunk record, then one Message Index per channel it holds, then its Chunk Index (kept for
// the summary). A chunk of schema and channel records only is written too (it has no index).
McapStatus McapWriter::flush_chunk() {
  if (chunk_.empty()) return McapStatus::kOk;
  std::vector<std::uint8_t> b;
  b.reserve(chunk_.size() + 128);
  Encoder e(&b);
  e.begin_record(mcap::kChunk);
  e.u64(chunk_start_ns_);
  e.u64(chunk_end_ns_);
  e.u64(chunk_.size());          // uncompressed_size
  e.u32(crc_update(0, chunk_));  // uncompressed_crc
  e.str("");                     // compression: none
  e.u64(chunk_.size());          // records, uint64 length prefix
  b.insert(b.end(), chunk_.begin(), chunk_.end());
  e.end_record();
  const std::uint64_t chunk_start = offset_, chunk_length = b.size();
  std::map<std::uint16_t, std::uint64_t> index_offsets;
  for (auto& [channel, entries] : chunk_messages_) {
    // Sorted by log time (threads record out of order by a few ms); stable keeps the file order
    // of equal times.
    std::stable_sort(entries.begin(), entries.end(),
                     [](const Index& a, const Index& x) { return a.log_time_ns < x.log_time_ns; });
    index_offsets[channel] = chunk_start + b.size();
    e.begin_record(mcap::kMessageIndex);
    e.u16(channel);
    const std::size_t at = e.begin_prefix();
    for (const Index& i : entries) {
      e.u64(i.log_time_ns);
      e.u64(i.offset);
    }
    e.end_prefix(at);
    e.end_record();
  }
  const std::uint64_t index_length = b.size() - chunk_length;  // all Message Index records
  const bool has_messages = !chunk_messages_.empty();
  const McapStatus s = put(b);
  if (s != McapStatus::kOk) return s;
  if (has_messages) {
    std::vector<std::uint8_t> ci;
    Encoder c(&ci);
    c.begin_record(mcap::kChunkIndex);
    c.u64(chunk_start_ns_);
    c.u64(chunk_end_ns_);
    c.u64(chunk_start);
    c.u64(chunk_length);
    c.channel_map(index_offsets);
    c.u64(index_length);
    c.str("");
    c.u64(chunk_.size());  // compressed_size: the same without compression
    c.u64(chunk_.size());
    c.end_record();
    chunk_indexes_.push_back(std::move(ci));
  }
  chunk_.clear();
  chunk_messages_.clear();
  return McapStatus::kOk;
}

McapStatus McapWriter::add_metadata(std::string_view name, const StringMap& entries) {
  if (file_ == nullptr) return McapStatus::kNotOpen;
  if (name.size() > kMaxField || too_long(entries)) return McapStatus::kTooLarge;
  // Outside chunks (the spec keeps Metadata in the data section proper): close the open chunk.
  if (const McapStatus s = flush_chunk(); s != McapStatus::kOk) return s;
  std::vector<std::uint8_t> r;
  Encoder e(&r);
  e.begin_record(mcap::kMetadata);
  e.str(name);
  put_map(e, entries);
  e.end_record();
  std::vector<std::uint8_t> idx;
  Encoder i(&idx);
  i.begin_record(mcap::kMetadataIndex);
  i.u64(offset_);
  i.u64(r.size());
  i.str(name);
  i.end_record();
  const McapStatus s = put(r);
  if (s != McapStatus::kOk) return s;
  metadata_indexes_.push_back(std::move(idx));
  ++metadata_count_;
  return McapStatus::kOk;
}

McapStatus McapWriter::close() {
  if (file_ == nullptr) return error_.empty() ? McapStatus::kOk : McapStatus::kIoError;
  McapStatus s = flush_chunk();
  if (s == McapStatus::kOk) s = write_summary();
  if (std::fclose(file_) != 0 && s == McapStatus::kOk)
    s = fail(McapStatus::kIoError, "cannot close the recording");
  file_ = nullptr;
  return s;
}

}  // namespace hybridcell::recording
