#pragma once
/// Plain CDR (XCDR1), little-endian, as ROS 2 puts it on the wire and rosbag2 stores it: a
/// 4-byte encapsulation header (00 01 00 00), then each primitive aligned to its size (8 for
/// doubles) relative to the byte after the header, strings as u32 length (with the NUL) +
/// bytes + NUL, sequences as a u32 count + elements.
///
/// Cycle once sized: a CdrWriter appends to a vector whose capacity was reserved; a CdrReader
/// never allocates. Errors are flags, never throws.

#include <cstdint>
#include <cstring>
#include <string_view>
#include <vector>

namespace wbe::service::mcap {

inline constexpr std::uint8_t kCdrLittleEndian[4] = {0x00, 0x01, 0x00, 0x00};

class CdrWriter {
 public:
  /// Clears `out` and writes the encapsulation header.
  explicit CdrWriter(std::vector<std::uint8_t>* out) : out_(out) {
    out_->resize(4);  // (resize + stores: GCC 12 warns falsely on a range insert here)
    std::memcpy(out_->data(), kCdrLittleEndian, 4);
  }
  void I32(std::int32_t v) { Put(v); }
  void U32(std::uint32_t v) { Put(v); }
  void F64(double v) { Put(v); }
  void String(std::string_view s) {
    U32(static_cast<std::uint32_t>(s.size() + 1));
    out_->insert(out_->end(), s.begin(), s.end());
    out_->push_back(0);
  }
  void F64Seq(const double* v, std::uint32_t n) {
    U32(n);
    if (n > 0) {
      Align(8);
      Raw(v, n * sizeof(double));
    }
  }
  void F64Array(const double* v, std::uint32_t n) {
    for (std::uint32_t i = 0; i < n; ++i) {
      F64(v[i]);
    }
  }

 private:
  void Align(std::size_t n) {
    while ((out_->size() - 4) % n != 0) {
      out_->push_back(0);
    }
  }
  void Raw(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    out_->insert(out_->end(), b, b + n);
  }
  template <typename T>
  void Put(T v) {
    Align(sizeof(T));
    Raw(&v, sizeof(T));  // little-endian host (x86-64, aarch64)
  }
  std::vector<std::uint8_t>* out_;
};

class CdrReader {
 public:
  /// Checks the encapsulation header: little-endian plain CDR only (failed() otherwise).
  CdrReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
    if (size < 4 || data[0] != 0x00 || data[1] != 0x01) {
      failed_ = true;
    }
    at_ = 4;
  }
  std::int32_t I32() { return Get<std::int32_t>(); }
  std::uint32_t U32() { return Get<std::uint32_t>(); }
  double F64() { return Get<double>(); }
  /// A string without its NUL; points into the message.
  std::string_view String() {
    const std::uint32_t n = U32();
    if (failed_ || n == 0 || n > size_ - at_ || data_[at_ + n - 1] != 0) {
      failed_ = true;
      return {};
    }
    const std::string_view s(reinterpret_cast<const char*>(data_ + at_), n - 1);
    at_ += n;
    return s;
  }
  /// A sequence's count, checked against the bytes left (`element` bytes each at least).
  std::uint32_t Count(std::size_t element) {
    const std::uint32_t n = U32();
    if (failed_ || static_cast<std::uint64_t>(n) * element > size_ - at_) {
      failed_ = true;
      return 0;
    }
    return n;
  }
  /// Aligns for a sequence of doubles (its first element).
  void AlignF64() { Align(8); }
  [[nodiscard]] bool failed() const { return failed_; }
  [[nodiscard]] bool big_endian() const { return size_ >= 2 && data_[1] == 0x00; }

 private:
  void Align(std::size_t n) {
    const std::size_t pad = (n - (at_ - 4) % n) % n;
    if (pad > size_ - at_) {
      failed_ = true;
      return;
    }
    at_ += pad;
  }
  template <typename T>
  T Get() {
    if (failed_) {
      return T{};
    }
    Align(sizeof(T));
    if (failed_ || sizeof(T) > size_ - at_) {
      failed_ = true;
      return T{};
    }
    T v;
    std::memcpy(&v, data_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
  bool failed_ = false;
};

}  // namespace wbe::service::mcap
