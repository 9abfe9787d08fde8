#pragma once
/// The MCAP container's byte layout (format version 0): opcodes, the magic, and little-endian
/// field encoders and decoders shared by McapWriter and McapReader. Written from the published
/// specification; docs/recording.md says which parts wbe writes and reads.

#include <array>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace wbe::service::mcap {

/// The 8 bytes at the start and at the end of every MCAP file.
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

/// Record opcodes.
enum class Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// Opcode byte + u64 content length.
inline constexpr std::size_t kRecordPrefix = 9;
/// A Footer record's content: summary_start, summary_offset_start, summary_crc.
inline constexpr std::size_t kFooterContent = 8 + 8 + 4;

/// Appends little-endian fields to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>* out) : out_(out) {}
  void U8(std::uint8_t v) { out_->push_back(v); }
  void U16(std::uint16_t v) { Le(v); }
  void U32(std::uint32_t v) { Le(v); }
  void U64(std::uint64_t v) { Le(v); }
  void Bytes(const void* data, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    out_->insert(out_->end(), p, p + size);
  }
  /// u32 length + bytes.
  void String(std::string_view s) {
    U32(static_cast<std::uint32_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  /// u32 byte length + (key, value) string pairs, in key order.
  void StringMap(const std::map<std::string, std::string>& map) {
    std::uint32_t size = 0;
    for (const auto& [k, v] : map) {
      size += static_cast<std::uint32_t>(8 + k.size() + v.size());
    }
    U32(size);
    for (const auto& [k, v] : map) {
      String(k);
      String(v);
    }
  }
  /// Starts a record: opcode and a length placeholder; returns the position to close.
  std::size_t Begin(Op op) {
    U8(static_cast<std::uint8_t>(op));
    const std::size_t at = out_->size();
    U64(0);
    return at;
  }
  /// Writes the content length of the record started at `at`.
  void End(std::size_t at) {
    const std::uint64_t length = out_->size() - at - 8;
    for (int i = 0; i < 8; ++i) {
      (*out_)[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(length >> (8 * i));
    }
  }
  [[nodiscard]] std::size_t size() const { return out_->size(); }

 private:
  template <typename T>
  void Le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      out_->push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
  }
  std::vector<std::uint8_t>* out_;
};

/// Reads little-endian fields from a byte range; a read past the end sets failed() and returns
/// zeros, so a caller checks once after a record.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
  std::uint8_t U8() { return Le<std::uint8_t>(); }
  std::uint16_t U16() { return Le<std::uint16_t>(); }
  std::uint32_t U32() { return Le<std::uint32_t>(); }
  std::uint64_t U64() { return Le<std::uint64_t>(); }
  std::string_view String() {
    const std::uint32_t n = U32();
    return std::string_view(reinterpret_cast<const char*>(Take(n)), failed_ ? 0 : n);
  }
  std::map<std::string, std::string> StringMap() {
    std::map<std::string, std::string> map;
    const std::uint32_t n = U32();
    if (failed_ || n > remaining()) {
      failed_ = true;
      return map;
    }
    ByteReader inner(p_, n);
    p_ += n;
    while (inner.remaining() > 0 && !inner.failed()) {
      const std::string_view k = inner.String();
      const std::string_view v = inner.String();
      map.emplace(std::string(k), std::string(v));
    }
    failed_ = failed_ || inner.failed();
    return map;
  }
  /// `n` bytes, or nullptr (and failed()) when fewer remain.
  const std::uint8_t* Take(std::uint64_t n) {
    if (failed_ || n > remaining()) {
      failed_ = true;
      return nullptr;
    }
    const std::uint8_t* at = p_;
    p_ += n;
    return at;
  }
  [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  [[nodiscard]] bool failed() const { return failed_; }
  [[nodiscard]] const std::uint8_t* position() const { return p_; }

 private:
  template <typename T>
  T Le() {
    const std::uint8_t* b = Take(sizeof(T));
    if (b == nullptr) {
      return 0;
    }
    T v = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      v = static_cast<T>(v | (static_cast<T>(b[i]) << (8 * i)));
    }
    return v;
  }
  const std::uint8_t* p_;
  const std::uint8_t* end_;
  bool failed_ = false;
};

/// CRC-32 (the ISO-HDLC polynomial MCAP uses) of `size` bytes, continuing `crc` (zlib).
std::uint32_t Crc32(std::uint32_t crc, const void* data, std::size_t size);

}  // namespace wbe::service::mcap
