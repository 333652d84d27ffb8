// The end of an MCAP file: Data End, the summary section and the Footer (spec "Summary Section",
// "Footer"). Every summary group gets a Summary Offset so readers find it without scanning.
#include <zlib.h>

#include "hybridcell/recording/mcap_writer.hpp"
#include "mcap_records.hpp"

namespace hybridcell::recording {

McapStatus McapWriter::write_summary() {
  std::vector<std::uint8_t> end;
  mcap::Encoder d(&end);
  d.begin_record(mcap::kDataEnd);
  d.u32(data_crc_);  // CRC-32 of every byte before this record, magic included
  d.end_record();
  if (const McapStatus s = put(end); s != McapStatus::kOk) return s;

  const std::uint64_t summary_start = offset_;
  std::vector<std::uint8_t> b;
  mcap::Encoder e(&b);
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](std::uint8_t opcode,
                         const std::vector<std::vector<std::uint8_t>>& records) {
    if (records.empty()) return;
    const std::uint64_t start = summary_start + b.size();
    for (const auto& r : records) b.insert(b.end(), r.begin(), r.end());
    groups.push_back({opcode, start, summary_start + b.size() - start});
  };
  group(mcap::kSchema, schemas_);
  group(mcap::kChannel, channels_);
  std::vector<std::uint8_t> stats;
  mcap::Encoder st(&stats);
  st.begin_record(mcap::kStatistics);
  st.u64(message_count_);
  st.u16(static_cast<std::uint16_t>(schemas_.size()));
  st.u32(static_cast<std::uint32_t>(channels_.size()));
  st.u32(0);  // attachments
  st.u32(metadata_count_);
  st.u32(static_cast<std::uint32_t>(chunk_indexes_.size()));
  st.u64(start_ns_);
  st.u64(end_ns_);
  st.channel_map(channel_counts_);
  st.end_record();
  group(mcap::kStatistics, {stats});
  group(mcap::kChunkIndex, chunk_indexes_);
  group(mcap::kMetadataIndex, metadata_indexes_);

  const std::uint64_t summary_offset_start = summary_start + b.size();
  for (const Group& g : groups) {
    e.begin_record(mcap::kSummaryOffset);
    e.u8(g.opcode);
    e.u64(g.start);
    e.u64(g.length);
    e.end_record();
  }
  // The length is written out, not patched: the summary CRC covers the summary section and the
  // footer up to (not including) the CRC field, its length included.
  e.u8(mcap::kFooter);
  e.u64(8 + 8 + 4);
  e.u64(summary_start);
  e.u64(summary_offset_start);
  e.u32(static_cast<std::uint32_t>(crc32(0, b.data(), static_cast<uInt>(b.size()))));
  b.insert(b.end(), std::begin(mcap::kMagic), std::end(mcap::kMagic));
  return put(b);
}

}  // namespace hybridcell::recording
