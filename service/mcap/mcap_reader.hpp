#pragma once
/// An MCAP reader (format version 0): the file is mapped and scanned record by record through
/// its data section, chunks decompressed (zstd, lz4, none) and their CRCs checked, so that an
/// unindexed file (no summary) and a truncated one (no footer, a cut record) are read as far
/// as they are valid; what could not be read is reported, not thrown. When the footer is
/// there, the summary is read too (its CRC checked) and its statistics compared with what the
/// scan found.
///
/// Setup: the constructor throws McapError when the file cannot be opened or does not start
/// with the MCAP magic and a header. Not thread-safe.

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "service/mcap/mcap_writer.hpp"

namespace wbe::service::mcap {

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding;
  std::string data;
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

/// One message; `data` points into the reader's buffers, valid during the callback.
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0;      ///< [ns]
  std::uint64_t publish_time = 0;  ///< [ns]
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// What a scan found.
struct ScanReport {
  std::uint64_t messages = 0;    ///< messages delivered
  std::uint64_t chunks = 0;      ///< chunks read
  bool complete = false;         ///< the data section ended with its data-end record
  bool has_summary = false;      ///< a footer and a summary section were found and read
  bool indexed = false;          ///< the summary has chunk indexes
  std::uint64_t valid_bytes = 0;  ///< the file is valid up to this offset
  /// Each problem found (a truncated record, a CRC mismatch, a message on an unknown channel,
  /// statistics that disagree with the scan), with its byte offset.
  std::vector<std::string> problems;
};

class McapReader {
 public:
  /// Setup: maps `path` and checks the magic and the header. Throws McapError.
  explicit McapReader(const std::string& path);
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  /// Reads the summary (when the footer is there) and then every message in file order,
  /// calling `on_message` with its channel (schemas and channels as they appear). Stops early
  /// when `on_message` returns false. Never throws for a malformed or cut file: it reports.
  ScanReport Scan(const std::function<bool(const Channel&, const Message&)>& on_message);

  [[nodiscard]] const std::string& profile() const { return profile_; }
  [[nodiscard]] const std::string& library() const { return library_; }
  /// Schemas and channels seen so far (the summary's, then the data section's), by id.
  [[nodiscard]] const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  [[nodiscard]] const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  /// The summary's statistics, when the file has them (after Scan).
  [[nodiscard]] const std::optional<Statistics>& statistics() const { return statistics_; }
  /// Metadata records seen (after Scan): name -> map.
  [[nodiscard]] const std::map<std::string, std::map<std::string, std::string>>& metadata()
      const {
    return metadata_;
  }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  /// One record of a section; false at a cut or malformed record (reported into `report`).
  bool ReadRecords(const std::uint8_t* begin, std::size_t size, std::uint64_t base, bool in_chunk,
                   const std::function<bool(const Channel&, const Message&)>& on_message,
                   ScanReport* report, bool* stop, bool* data_end);
  void ReadSummary(ScanReport* report);
  bool HandleSchema(const std::uint8_t* p, std::size_t n);
  bool HandleChannel(const std::uint8_t* p, std::size_t n);
  std::string At(std::uint64_t offset) const;

  std::string path_;
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  std::string profile_, library_;
  std::uint64_t data_start_ = 0;  ///< first record after the header
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::map<std::string, std::map<std::string, std::string>> metadata_;
  std::vector<std::uint8_t> chunk_;  ///< decompressed chunk
  void* zstd_ = nullptr;             ///< ZSTD_DCtx
};

}  // namespace wbe::service::mcap
