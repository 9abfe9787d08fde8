#include "service/mcap/mcap_writer.hpp"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "service/mcap/mcap_format.hpp"

namespace wbe::service::mcap {

std::uint32_t Crc32(std::uint32_t crc, const void* data, std::size_t size) {
  const auto* p = static_cast<const Bytef*>(data);
  while (size > 0) {
    const auto n = static_cast<uInt>(std::min<std::size_t>(size, 1U << 30));
    crc = static_cast<std::uint32_t>(crc32(crc, p, n));
    p += n;
    size -= n;
  }
  return crc;
}

std::string_view CompressionName(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      break;
  }
  return "";
}

McapWriter::McapWriter(const std::string& path, WriterOptions options)
    : path_(path), options_(std::move(options)) {
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr) {
    throw McapError(path + ": cannot create: " + std::strerror(errno));
  }
  if (options_.compression == Compression::kZstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) {
      Fail("cannot create a zstd context");
    }
  }
  chunk_.reserve(options_.chunk_size + (64U << 10));
  std::vector<std::uint8_t> head(kMagic.begin(), kMagic.end());
  ByteWriter w(&head);
  const std::size_t at = w.Begin(Op::kHeader);
  w.String(options_.profile);
  w.String(options_.library);
  w.End(at);
  Emit(head, true);
}

McapWriter::~McapWriter() {
  if (!closed_) {
    try {
      Close();
    } catch (const McapError&) {
      // Close() is the call that reports; a destructor cannot.
    }
  }
  if (zstd_ != nullptr) {
    ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_));
  }
  if (file_ != nullptr) {
    std::fclose(file_);
  }
}

void McapWriter::Fail(const std::string& what) const { throw McapError(path_ + ": " + what); }

void McapWriter::Emit(const std::vector<std::uint8_t>& bytes, bool data_section) {
  if (bytes.empty()) {
    return;
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
    Fail(std::string("write failed: ") + std::strerror(errno));
  }
  if (data_section) {
    data_crc_ = Crc32(data_crc_, bytes.data(), bytes.size());
  }
  offset_ += bytes.size();
}

std::uint16_t McapWriter::AddSchema(std::string_view name, std::string_view encoding,
                                    std::string_view data) {
  if (next_schema_ == std::numeric_limits<std::uint16_t>::max()) {
    Fail("too many schemas");
  }
  const std::uint16_t id = next_schema_++;
  scratch_.clear();
  ByteWriter w(&scratch_);
  const std::size_t at = w.Begin(Op::kSchema);
  w.U16(id);
  w.String(name);
  w.String(encoding);
  w.String(data);  // u32 length + bytes
  w.End(at);
  schemas_.insert(schemas_.end(), scratch_.begin(), scratch_.end());
  Emit(scratch_, true);
  ++stats_.schema_count;
  return id;
}

std::uint16_t McapWriter::AddChannel(std::uint16_t schema_id, std::string_view topic,
                                     std::string_view message_encoding,
                                     const std::map<std::string, std::string>& metadata) {
  if (schema_id >= next_schema_) {
    Fail("channel '" + std::string(topic) + "': unknown schema id " + std::to_string(schema_id));
  }
  if (index_.size() >= std::numeric_limits<std::uint16_t>::max()) {
    Fail("too many channels");
  }
  const auto id = static_cast<std::uint16_t>(index_.size());
  scratch_.clear();
  ByteWriter w(&scratch_);
  const std::size_t at = w.Begin(Op::kChannel);
  w.U16(id);
  w.U16(schema_id);
  w.String(topic);
  w.String(message_encoding);
  w.StringMap(metadata);
  w.End(at);
  channels_.insert(channels_.end(), scratch_.begin(), scratch_.end());
  Emit(scratch_, true);
  index_.emplace_back();
  index_.back().reserve(4096);
  ++stats_.channel_count;
  stats_.channel_message_counts[id] = 0;
  return id;
}

void McapWriter::AddMetadata(std::string_view name,
                             const std::map<std::string, std::string>& metadata) {
  FlushChunk();  // the metadata index points at the record: keep it outside chunks
  scratch_.clear();
  ByteWriter w(&scratch_);
  const std::size_t at = w.Begin(Op::kMetadata);
  w.String(name);
  w.StringMap(metadata);
  w.End(at);
  const std::uint64_t offset = offset_;
  Emit(scratch_, true);
  ByteWriter index(&metadata_index_);
  const std::size_t ia = index.Begin(Op::kMetadataIndex);
  index.U64(offset);
  index.U64(scratch_.size());
  index.String(name);
  index.End(ia);
  ++stats_.metadata_count;
}

void McapWriter::Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
                       std::uint64_t publish_time, const std::uint8_t* data, std::size_t size) {
  if (closed_) {
    Fail("write after close");
  }
  if (channel_id >= index_.size()) {
    Fail("message on unknown channel id " + std::to_string(channel_id));
  }
  const std::uint64_t offset = chunk_.size();
  ByteWriter w(&chunk_);
  w.U8(static_cast<std::uint8_t>(Op::kMessage));
  w.U64(2 + 4 + 8 + 8 + size);
  w.U16(channel_id);
  w.U32(sequence);
  w.U64(log_time);
  w.U64(publish_time);
  w.Bytes(data, size);
  index_[channel_id].emplace_back(log_time, offset);
  if (chunk_empty_) {
    chunk_start_time_ = chunk_end_time_ = log_time;
    chunk_empty_ = false;
  } else {
    chunk_start_time_ = std::min(chunk_start_time_, log_time);
    chunk_end_time_ = std::max(chunk_end_time_, log_time);
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time = stats_.message_end_time = log_time;
  } else {
    stats_.message_start_time = std::min(stats_.message_start_time, log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time);
  }
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
  if (chunk_.size() >= options_.chunk_size) {
    FlushChunk();
  }
}

void McapWriter::FlushChunk() {
  if (chunk_empty_) {
    return;
  }
  const std::uint32_t uncompressed_crc = Crc32(0, chunk_.data(), chunk_.size());
  const std::uint8_t* body = chunk_.data();
  std::size_t body_size = chunk_.size();
  if (options_.compression == Compression::kZstd) {
    compressed_.resize(ZSTD_compressBound(chunk_.size()));
    const std::size_t n =
        ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), compressed_.data(), compressed_.size(),
                          chunk_.data(), chunk_.size(), options_.zstd_level);
    if (ZSTD_isError(n) != 0U) {
      Fail(std::string("zstd: ") + ZSTD_getErrorName(n));
    }
    body = compressed_.data();
    body_size = n;
  } else if (options_.compression == Compression::kLz4) {
    compressed_.resize(LZ4F_compressFrameBound(chunk_.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(compressed_.data(), compressed_.size(),
                                             chunk_.data(), chunk_.size(), nullptr);
    if (LZ4F_isError(n) != 0U) {
      Fail(std::string("lz4: ") + LZ4F_getErrorName(n));
    }
    body = compressed_.data();
    body_size = n;
  }
  ChunkIndexEntry entry{};
  entry.start_time = chunk_start_time_;
  entry.end_time = chunk_end_time_;
  entry.chunk_start = offset_;
  entry.compressed_size = body_size;
  entry.uncompressed_size = chunk_.size();

  scratch_.clear();
  ByteWriter w(&scratch_);
  const std::size_t at = w.Begin(Op::kChunk);
  w.U64(chunk_start_time_);
  w.U64(chunk_end_time_);
  w.U64(chunk_.size());
  w.U32(uncompressed_crc);
  w.String(CompressionName(options_.compression));
  w.U64(body_size);
  w.Bytes(body, body_size);
  w.End(at);
  Emit(scratch_, true);
  entry.chunk_length = scratch_.size();

  // One message index per channel with messages in the chunk, ordered by log time.
  scratch_.clear();
  const std::uint64_t index_start = offset_;
  for (std::size_t c = 0; c < index_.size(); ++c) {
    auto& entries = index_[c];
    if (entries.empty()) {
      continue;
    }
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    entry.index_offsets[static_cast<std::uint16_t>(c)] = index_start + scratch_.size();
    const std::size_t ia = w.Begin(Op::kMessageIndex);
    w.U16(static_cast<std::uint16_t>(c));
    w.U32(static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, offset] : entries) {
      w.U64(time);
      w.U64(offset);
    }
    w.End(ia);
    entries.clear();
  }
  Emit(scratch_, true);
  entry.index_length = scratch_.size();
  chunk_indexes_.push_back(std::move(entry));
  ++stats_.chunk_count;
  chunk_.clear();
  chunk_empty_ = true;
}

void McapWriter::Close() {
  if (closed_) {
    return;
  }
  closed_ = true;
  FlushChunk();
  std::vector<std::uint8_t> bytes;
  ByteWriter w(&bytes);
  std::size_t at = w.Begin(Op::kDataEnd);
  w.U32(data_crc_);
  w.End(at);
  Emit(bytes, false);

  // Summary: groups of records, each found again through a Summary Offset record.
  const std::uint64_t summary_start = offset_;
  bytes.clear();
  struct Group {
    Op op;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](Op op, const std::vector<std::uint8_t>& records) {
    if (!records.empty()) {
      groups.push_back({op, summary_start + bytes.size(), records.size()});
      bytes.insert(bytes.end(), records.begin(), records.end());
    }
  };
  group(Op::kSchema, schemas_);
  group(Op::kChannel, channels_);
  std::vector<std::uint8_t> stats;
  {
    ByteWriter s(&stats);
    const std::size_t sa = s.Begin(Op::kStatistics);
    s.U64(stats_.message_count);
    s.U16(stats_.schema_count);
    s.U32(stats_.channel_count);
    s.U32(stats_.attachment_count);
    s.U32(stats_.metadata_count);
    s.U32(stats_.chunk_count);
    s.U64(stats_.message_start_time);
    s.U64(stats_.message_end_time);
    s.U32(static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
    for (const auto& [id, count] : stats_.channel_message_counts) {
      s.U16(id);
      s.U64(count);
    }
    s.End(sa);
  }
  group(Op::kStatistics, stats);
  group(Op::kMetadataIndex, metadata_index_);
  std::vector<std::uint8_t> chunk_index;
  {
    ByteWriter c(&chunk_index);
    for (const ChunkIndexEntry& e : chunk_indexes_) {
      const std::size_t ca = c.Begin(Op::kChunkIndex);
      c.U64(e.start_time);
      c.U64(e.end_time);
      c.U64(e.chunk_start);
      c.U64(e.chunk_length);
      c.U32(static_cast<std::uint32_t>(e.index_offsets.size() * 10));
      for (const auto& [id, offset] : e.index_offsets) {
        c.U16(id);
        c.U64(offset);
      }
      c.U64(e.index_length);
      c.String(CompressionName(options_.compression));
      c.U64(e.compressed_size);
      c.U64(e.uncompressed_size);
      c.End(ca);
    }
  }
  group(Op::kChunkIndex, chunk_index);
  const std::uint64_t summary_offset_start = summary_start + bytes.size();
  for (const Group& g : groups) {
    at = w.Begin(Op::kSummaryOffset);
    w.U8(static_cast<std::uint8_t>(g.op));
    w.U64(g.start);
    w.U64(g.length);
    w.End(at);
  }
  // Footer: its CRC covers the summary, the summary offsets and the footer up to the CRC.
  // (The length is written first, not patched after, since the CRC covers it.)
  w.U8(static_cast<std::uint8_t>(Op::kFooter));
  w.U64(kFooterContent);
  w.U64(summary_start);
  w.U64(summary_offset_start);
  const std::uint32_t summary_crc = Crc32(0, bytes.data(), bytes.size());
  w.U32(summary_crc);
  bytes.insert(bytes.end(), kMagic.begin(), kMagic.end());
  Emit(bytes, false);
  if (std::fflush(file_) != 0) {
    Fail(std::string("write failed: ") + std::strerror(errno));
  }
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) {
    Fail(std::string("close failed: ") + std::strerror(errno));
  }
}

}  // namespace wbe::service::mcap
