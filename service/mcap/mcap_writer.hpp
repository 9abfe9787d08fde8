#pragma once
/// An MCAP writer (format version 0, written to the published specification): the magic and
/// header, schemas and channels in the data section, messages in chunks (zstd, lz4 or none)
/// each followed by its per-channel message indexes, the data-end record with the data
/// section's CRC, and a summary section (schemas, channels, statistics, metadata and chunk
/// indexes, with summary offsets) whose CRC the footer carries.
///
/// Setup: the constructor, AddSchema, AddChannel, AddMetadata and Close may throw McapError
/// (naming the file). Write buffers into the open chunk; when the chunk is full it is
/// compressed and written (file I/O: not for a real-time thread; service/mcap/recorder.hpp
/// moves it off one). Not thread-safe.

#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace wbe::service::mcap {

/// A container problem (I/O, a bad id, a malformed file), with the file named.
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd, kLz4 };
/// The chunk record's compression name: "", "zstd" or "lz4".
std::string_view CompressionName(Compression c);

struct WriterOptions {
  std::string profile = "ros2";  ///< the header's profile
  std::string library = "wbe";   ///< the header's library
  Compression compression = Compression::kZstd;
  int zstd_level = 3;
  std::size_t chunk_size = 1 << 20;  ///< uncompressed bytes of records per chunk (target)
};

/// What a file holds, as its Statistics record says.
struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;  ///< [ns] smallest log_time
  std::uint64_t message_end_time = 0;    ///< [ns] largest log_time
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

class McapWriter {
 public:
  /// Setup: creates `path` and writes the magic and the header. Throws McapError.
  McapWriter(const std::string& path, WriterOptions options);
  /// Closes the file if Close was not called (errors are then lost: call Close).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Setup: a schema (e.g. "sensor_msgs/msg/JointState", "ros2msg", its text); returns its id
  /// (from 1).
  std::uint16_t AddSchema(std::string_view name, std::string_view encoding,
                          std::string_view data);
  /// Setup: a channel on `schema_id` (0: none); returns its id (from 0).
  std::uint16_t AddChannel(std::uint16_t schema_id, std::string_view topic,
                           std::string_view message_encoding,
                           const std::map<std::string, std::string>& metadata);
  /// Setup: a Metadata record (e.g. rosbag2's), indexed in the summary.
  void AddMetadata(std::string_view name, const std::map<std::string, std::string>& metadata);

  /// One message; log_time and publish_time in ns. Throws McapError on a bad channel or a
  /// write error.
  void Write(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time,
             std::uint64_t publish_time, const std::uint8_t* data, std::size_t size);

  /// Setup: writes the last chunk, the data end, the summary and the footer, and closes.
  void Close();

  [[nodiscard]] const Statistics& statistics() const { return stats_; }
  /// Bytes written to the file so far.
  [[nodiscard]] std::uint64_t bytes_written() const { return offset_; }

 private:
  struct ChunkIndexEntry {
    std::uint64_t start_time, end_time, chunk_start, chunk_length;
    std::map<std::uint16_t, std::uint64_t> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
  };
  void Emit(const std::vector<std::uint8_t>& bytes, bool data_section);
  void FlushChunk();
  [[noreturn]] void Fail(const std::string& what) const;

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;
  std::vector<std::uint8_t> schemas_, channels_;
  std::vector<std::uint8_t> metadata_index_;
  std::vector<std::uint8_t> chunk_;       ///< the open chunk's uncompressed records
  std::vector<std::uint8_t> compressed_;  ///< scratch
  std::vector<std::uint8_t> scratch_;     ///< scratch for one record
  /// Per channel: (log_time, offset in the open chunk) of its messages.
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> index_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  bool chunk_empty_ = true;
  std::vector<ChunkIndexEntry> chunk_indexes_;
  std::uint16_t next_schema_ = 1;
  Statistics stats_;
  void* zstd_ = nullptr;  ///< ZSTD_CCtx
  bool closed_ = false;
};

}  // namespace wbe::service::mcap
