#include "service/mcap/mcap_reader.hpp"

#include <fcntl.h>
#include <lz4frame.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <cerrno>
#include <cstring>

#include "service/mcap/mcap_format.hpp"

namespace wbe::service::mcap {

namespace {

std::string OpName(std::uint8_t op) {
  static const char* const kNames[] = {
      "?",          "header",          "footer",     "schema",   "channel",
      "message",    "chunk",           "message index", "chunk index", "attachment",
      "attachment index", "statistics", "metadata",  "metadata index", "summary offset",
      "data end"};
  return op < 16 ? kNames[op] : "opcode 0x" + std::to_string(op);
}

}  // namespace

McapReader::McapReader(const std::string& path) : path_(path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw McapError(path + ": cannot open: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    throw McapError(path + ": cannot stat: " + std::strerror(errno));
  }
  size_ = static_cast<std::size_t>(st.st_size);
  if (size_ > 0) {
    void* map = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (map == MAP_FAILED) {
      ::close(fd);
      throw McapError(path + ": cannot map: " + std::strerror(errno));
    }
    data_ = static_cast<const std::uint8_t*>(map);
  }
  ::close(fd);
  if (size_ < kMagic.size() || std::memcmp(data_, kMagic.data(), kMagic.size()) != 0) {
    if (data_ != nullptr) {
      ::munmap(const_cast<std::uint8_t*>(data_), size_);
    }
    throw McapError(path + ": not an MCAP file (no MCAP magic at the start)");
  }
  ByteReader r(data_ + kMagic.size(), size_ - kMagic.size());
  const std::uint8_t op = r.U8();
  const std::uint64_t length = r.U64();
  const std::uint8_t* content = r.Take(length);
  if (r.failed() || op != static_cast<std::uint8_t>(Op::kHeader)) {
    ::munmap(const_cast<std::uint8_t*>(data_), size_);
    throw McapError(path + ": not an MCAP file (no header record after the magic)");
  }
  ByteReader h(content, length);
  profile_ = std::string(h.String());
  library_ = std::string(h.String());
  data_start_ = kMagic.size() + kRecordPrefix + length;
  zstd_ = ZSTD_createDCtx();
}

McapReader::~McapReader() {
  if (zstd_ != nullptr) {
    ZSTD_freeDCtx(static_cast<ZSTD_DCtx*>(zstd_));
  }
  if (data_ != nullptr) {
    ::munmap(const_cast<std::uint8_t*>(data_), size_);
  }
}

std::string McapReader::At(std::uint64_t offset) const {
  return path_ + ": at byte " + std::to_string(offset) + ": ";
}

bool McapReader::HandleSchema(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n);
  Schema s;
  s.id = r.U16();
  s.name = std::string(r.String());
  s.encoding = std::string(r.String());
  s.data = std::string(r.String());
  if (r.failed()) {
    return false;
  }
  schemas_[s.id] = std::move(s);
  return true;
}

bool McapReader::HandleChannel(const std::uint8_t* p, std::size_t n) {
  ByteReader r(p, n);
  Channel c;
  c.id = r.U16();
  c.schema_id = r.U16();
  c.topic = std::string(r.String());
  c.message_encoding = std::string(r.String());
  c.metadata = r.StringMap();
  if (r.failed()) {
    return false;
  }
  channels_[c.id] = std::move(c);
  return true;
}

void McapReader::ReadSummary(ScanReport* report) {
  const std::size_t footer_record = kRecordPrefix + kFooterContent;
  if (size_ < data_start_ + footer_record + kMagic.size() ||
      std::memcmp(data_ + size_ - kMagic.size(), kMagic.data(), kMagic.size()) != 0) {
    report->problems.push_back(path_ + ": no footer (the file is cut or was not closed): read " +
                               "without its summary");
    return;
  }
  const std::uint64_t footer_at = size_ - kMagic.size() - footer_record;
  ByteReader f(data_ + footer_at, footer_record);
  if (f.U8() != static_cast<std::uint8_t>(Op::kFooter) || f.U64() != kFooterContent) {
    report->problems.push_back(At(footer_at) + "the record before the closing magic is not a "
                               "footer: read without the summary");
    return;
  }
  const std::uint64_t summary_start = f.U64();
  const std::uint64_t summary_offset_start = f.U64();
  const std::uint32_t summary_crc = f.U32();
  if (summary_start == 0) {
    return;  // a valid file without a summary
  }
  if (summary_start < data_start_ || summary_start > footer_at ||
      (summary_offset_start != 0 &&
       (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
    report->problems.push_back(At(footer_at) + "footer points outside the file: summary ignored");
    return;
  }
  if (summary_crc != 0) {
    const std::uint32_t crc =
        Crc32(0, data_ + summary_start, footer_at + kRecordPrefix + 16 - summary_start);
    if (crc != summary_crc) {
      report->problems.push_back(At(summary_start) + "summary CRC mismatch: summary ignored");
      return;
    }
  }
  const std::uint64_t end = summary_offset_start != 0 ? summary_offset_start : footer_at;
  ByteReader r(data_ + summary_start, end - summary_start);
  while (r.remaining() > 0) {
    const std::uint64_t at = summary_start + (r.position() - (data_ + summary_start));
    const std::uint8_t op = r.U8();
    const std::uint64_t length = r.U64();
    const std::uint8_t* p = r.Take(length);
    if (r.failed()) {
      report->problems.push_back(At(at) + "summary record runs past the summary");
      return;
    }
    bool ok = true;
    if (op == static_cast<std::uint8_t>(Op::kSchema)) {
      ok = HandleSchema(p, length);
    } else if (op == static_cast<std::uint8_t>(Op::kChannel)) {
      ok = HandleChannel(p, length);
    } else if (op == static_cast<std::uint8_t>(Op::kStatistics)) {
      ByteReader s(p, length);
      Statistics st;
      st.message_count = s.U64();
      st.schema_count = s.U16();
      st.channel_count = s.U32();
      st.attachment_count = s.U32();
      st.metadata_count = s.U32();
      st.chunk_count = s.U32();
      st.message_start_time = s.U64();
      st.message_end_time = s.U64();
      const std::uint32_t bytes = s.U32();
      for (std::uint32_t i = 0; i + 10 <= bytes && !s.failed(); i += 10) {
        const std::uint16_t id = s.U16();
        st.channel_message_counts[id] = s.U64();
      }
      ok = !s.failed();
      if (ok) {
        statistics_ = st;
      }
    } else if (op == static_cast<std::uint8_t>(Op::kChunkIndex)) {
      report->indexed = true;
    }
    if (!ok) {
      report->problems.push_back(At(at) + "malformed " + OpName(op) + " record in the summary");
    }
  }
  report->has_summary = true;
}

bool McapReader::ReadRecords(const std::uint8_t* begin, std::size_t size, std::uint64_t base,
                             bool in_chunk,
                             const std::function<bool(const Channel&, const Message&)>& on_message,
                             ScanReport* report, bool* stop, bool* data_end) {
  ByteReader r(begin, size);
  const std::string where = in_chunk ? " in the chunk at byte " + std::to_string(base) : "";
  while (r.remaining() > 0 && !*stop && !*data_end) {
    const std::uint64_t at = in_chunk ? base : base + (r.position() - begin);
    if (r.remaining() < kRecordPrefix) {
      report->problems.push_back(At(at) + "cut record header" + where + " (" +
                                 std::to_string(r.remaining()) + " bytes left)");
      return false;
    }
    const std::uint8_t op = r.U8();
    const std::uint64_t length = r.U64();
    if (length > r.remaining()) {
      report->problems.push_back(At(at) + OpName(op) + " record" + where + " of " +
                                 std::to_string(length) + " bytes is cut (" +
                                 std::to_string(r.remaining()) + " left): the rest is lost");
      return false;
    }
    const std::uint8_t* p = r.Take(length);
    bool ok = true;
    switch (static_cast<Op>(op)) {
      case Op::kSchema:
        ok = HandleSchema(p, length);
        break;
      case Op::kChannel:
        ok = HandleChannel(p, length);
        break;
      case Op::kMessage: {
        ByteReader m(p, length);
        Message message;
        message.channel_id = m.U16();
        message.sequence = m.U32();
        message.log_time = m.U64();
        message.publish_time = m.U64();
        message.size = m.remaining();
        message.data = m.Take(message.size);
        ok = !m.failed();
        if (!ok) {
          break;
        }
        const auto channel = channels_.find(message.channel_id);
        if (channel == channels_.end()) {
          report->problems.push_back(At(at) + "message" + where + " on unknown channel " +
                                     std::to_string(message.channel_id) + ": skipped");
          break;
        }
        ++report->messages;
        if (!on_message(channel->second, message)) {
          *stop = true;
        }
        break;
      }
      case Op::kChunk: {
        if (in_chunk) {
          ok = false;
          break;
        }
        ByteReader c(p, length);
        c.U64();  // message_start_time
        c.U64();  // message_end_time
        const std::uint64_t uncompressed_size = c.U64();
        const std::uint32_t crc = c.U32();
        const std::string compression(c.String());
        const std::uint64_t records_size = c.U64();
        const std::uint8_t* records = c.Take(records_size);
        if (c.failed()) {
          ok = false;
          break;
        }
        const std::uint8_t* plain = records;
        if (compression == "zstd" || compression == "lz4") {
          if (uncompressed_size > (std::uint64_t{1} << 34)) {
            report->problems.push_back(At(at) + "chunk claims " +
                                       std::to_string(uncompressed_size) + " bytes: skipped");
            break;
          }
          chunk_.resize(uncompressed_size);
          bool good = false;
          if (compression == "zstd") {
            const std::size_t n =
                ZSTD_decompressDCtx(static_cast<ZSTD_DCtx*>(zstd_), chunk_.data(), chunk_.size(),
                                    records, records_size);
            good = ZSTD_isError(n) == 0U && n == uncompressed_size;
          } else {
            LZ4F_dctx* dctx = nullptr;
            if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION)) == 0U) {
              std::size_t out_size = chunk_.size();
              std::size_t in_size = records_size;
              const std::size_t n =
                  LZ4F_decompress(dctx, chunk_.data(), &out_size, records, &in_size, nullptr);
              good = LZ4F_isError(n) == 0U && out_size == uncompressed_size;
              LZ4F_freeDecompressionContext(dctx);
            }
          }
          if (!good) {
            report->problems.push_back(At(at) + "chunk does not decompress (" + compression +
                                       "): its messages are skipped");
            break;
          }
          plain = chunk_.data();
        } else if (!compression.empty()) {
          report->problems.push_back(At(at) + "chunk compression '" + compression +
                                     "' is not supported: its messages are skipped");
          break;
        } else if (records_size != uncompressed_size) {
          ok = false;
          break;
        }
        if (crc != 0 && Crc32(0, plain, uncompressed_size) != crc) {
          report->problems.push_back(At(at) + "chunk CRC mismatch: its messages are skipped");
          break;
        }
        ++report->chunks;
        bool inner_end = false;
        ReadRecords(plain, uncompressed_size, at, true, on_message, report, stop, &inner_end);
        break;
      }
      case Op::kMetadata: {
        ByteReader m(p, length);
        std::string name(m.String());
        auto map = m.StringMap();
        ok = !m.failed();
        if (ok) {
          metadata_[name] = std::move(map);
        }
        break;
      }
      case Op::kDataEnd: {
        if (in_chunk) {
          ok = false;
          break;
        }
        ByteReader d(p, length);
        const std::uint32_t crc = d.U32();
        if (crc != 0 && Crc32(0, data_, at) != crc) {
          report->problems.push_back(At(at) + "data section CRC mismatch");
        }
        *data_end = true;
        break;
      }
      case Op::kFooter:
        if (!in_chunk) {
          *data_end = true;  // a file without a data-end record
        }
        break;
      default:
        break;  // indexes, attachments, statistics: not needed for a scan
    }
    if (!ok) {
      report->problems.push_back(At(at) + "malformed " + OpName(op) + " record" + where +
                                 ": the rest is not read");
      return false;
    }
    if (!in_chunk) {
      report->valid_bytes = base + (r.position() - begin);
    }
  }
  return true;
}

ScanReport McapReader::Scan(
    const std::function<bool(const Channel&, const Message&)>& on_message) {
  ScanReport report;
  ReadSummary(&report);
  report.valid_bytes = data_start_;
  bool stop = false;
  bool data_end = false;
  ReadRecords(data_ + data_start_, size_ - data_start_, data_start_, false, on_message, &report,
              &stop, &data_end);
  report.complete = data_end;
  if (!data_end && !stop) {
    report.problems.push_back(path_ + ": the data section ends at byte " +
                              std::to_string(report.valid_bytes) + " of " +
                              std::to_string(size_) + " without a data-end record");
  }
  if (!stop && statistics_ && statistics_->message_count != report.messages) {
    report.problems.push_back(path_ + ": the statistics count " +
                              std::to_string(statistics_->message_count) + " messages, " +
                              std::to_string(report.messages) + " were read");
  }
  return report;
}

}  // namespace wbe::service::mcap
