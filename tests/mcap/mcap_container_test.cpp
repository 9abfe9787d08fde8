/// The MCAP container: writer -> reader round trips, and the reader on cut, corrupted and
/// unindexed files (service/mcap/mcap_writer.hpp, mcap_reader.hpp).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "service/mcap/mcap_format.hpp"
#include "service/mcap/mcap_reader.hpp"
#include "service/mcap/mcap_writer.hpp"

namespace wbe::service::mcap {
namespace {

std::filesystem::path TempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("wbe_mcap_" + std::to_string(::getpid()) + "_" + name);
}

/// Message i of channel c: a deterministic payload of varying length.
std::vector<std::uint8_t> Payload(int c, int i) {
  std::vector<std::uint8_t> p(static_cast<std::size_t>(20 + (i * 7 + c) % 50));
  for (std::size_t k = 0; k < p.size(); ++k) {
    p[k] = static_cast<std::uint8_t>(i * 31 + c * 7 + static_cast<int>(k));
  }
  return p;
}

struct Written {
  int channels = 3;
  int per_channel = 3000;
};

/// Writes channels x per_channel messages, interleaved, log_time = 1 ms steps.
Written WriteSample(const std::filesystem::path& path, WriterOptions options) {
  Written w;
  McapWriter writer(path.string(), std::move(options));
  const std::uint16_t schema = writer.AddSchema("pkg/msg/T", "ros2msg", "int32 x\n");
  for (int c = 0; c < w.channels; ++c) {
    writer.AddChannel(schema, "/topic" + std::to_string(c), "cdr",
                      {{"offered_qos_profiles", "- depth: " + std::to_string(c)}});
  }
  writer.AddMetadata("rosbag2", {{"serialized_metadata", "x"}});
  for (int i = 0; i < w.per_channel; ++i) {
    for (int c = 0; c < w.channels; ++c) {
      const std::vector<std::uint8_t> p = Payload(c, i);
      writer.Write(static_cast<std::uint16_t>(c), static_cast<std::uint32_t>(i),
                   1'000'000'000ULL + 1'000'000ULL * static_cast<std::uint64_t>(i),
                   2'000'000'000ULL + static_cast<std::uint64_t>(i), p.data(), p.size());
    }
  }
  writer.Close();
  EXPECT_EQ(writer.statistics().message_count,
            static_cast<std::uint64_t>(w.channels * w.per_channel));
  return w;
}

/// Reads every message and checks it against Payload; returns how many were read.
std::uint64_t ReadAndCheck(const std::string& path, ScanReport* report) {
  McapReader reader(path);
  std::vector<int> next(8, 0);
  bool all_good = true;
  *report = reader.Scan([&](const Channel& channel, const Message& m) {
    const int c = channel.id;
    const int i = next[static_cast<std::size_t>(c)]++;
    const std::vector<std::uint8_t> p = Payload(c, i);
    const bool good = channel.topic == "/topic" + std::to_string(c) &&
                      m.sequence == static_cast<std::uint32_t>(i) &&
                      m.log_time == 1'000'000'000ULL + 1'000'000ULL * std::uint64_t(i) &&
                      m.publish_time == 2'000'000'000ULL + static_cast<std::uint64_t>(i) &&
                      m.size == p.size() && std::equal(p.begin(), p.end(), m.data);
    all_good = all_good && good;
    return true;
  });
  EXPECT_TRUE(all_good) << path;
  return report->messages;
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageBackWithTheSummary) {
  const auto path = TempPath("roundtrip.mcap");
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 16 << 10;  // many chunks
  const Written w = WriteSample(path, options);
  ScanReport report;
  EXPECT_EQ(ReadAndCheck(path.string(), &report),
            static_cast<std::uint64_t>(w.channels * w.per_channel));
  EXPECT_TRUE(report.problems.empty()) << report.problems.front();
  EXPECT_TRUE(report.complete);
  EXPECT_TRUE(report.has_summary);
  EXPECT_TRUE(report.indexed);
  EXPECT_GT(report.chunks, 5U);

  McapReader reader(path.string());
  (void)reader.Scan([](const Channel&, const Message&) { return true; });
  EXPECT_EQ(reader.profile(), "ros2");
  ASSERT_TRUE(reader.statistics().has_value());
  const Statistics& s = *reader.statistics();
  EXPECT_EQ(s.message_count, static_cast<std::uint64_t>(w.channels * w.per_channel));
  EXPECT_EQ(s.channel_count, 3U);
  EXPECT_EQ(s.schema_count, 1U);
  EXPECT_EQ(s.metadata_count, 1U);
  EXPECT_EQ(s.chunk_count, report.chunks);
  EXPECT_EQ(s.message_start_time, 1'000'000'000ULL);
  EXPECT_EQ(s.message_end_time, 1'000'000'000ULL + 1'000'000ULL * (w.per_channel - 1));
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(s.channel_message_counts.at(static_cast<std::uint16_t>(c)),
              static_cast<std::uint64_t>(w.per_channel));
  }
  EXPECT_EQ(reader.channels().at(2).metadata.at("offered_qos_profiles"), "- depth: 2");
  EXPECT_EQ(reader.schemas().at(1).data, "int32 x\n");
  EXPECT_EQ(reader.metadata().at("rosbag2").at("serialized_metadata"), "x");
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::kZstd, Compression::kLz4,
                                           Compression::kNone));

std::vector<char> ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const std::filesystem::path& path, const char* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data, static_cast<std::streamsize>(size));
}

TEST(McapReader, CutFilesAreReadAsFarAsTheyAreValid) {
  const auto path = TempPath("full.mcap");
  WriterOptions options;
  options.chunk_size = 8 << 10;
  WriteSample(path, options);
  const std::vector<char> bytes = ReadBytes(path);
  const auto cut = TempPath("cut.mcap");
  std::uint64_t previous = 0;
  // Cuts across the whole file, the summary and the footer included: never a crash, never a
  // wrong message, more messages the longer the file, and a problem reported for each cut.
  for (std::size_t length = 8 + 9 + 16; length < bytes.size(); length += 997) {
    WriteBytes(cut, bytes.data(), length);
    ScanReport report;
    const std::uint64_t n = ReadAndCheck(cut.string(), &report);
    EXPECT_GE(n, previous) << length;
    previous = n;
    EXPECT_FALSE(report.problems.empty()) << length;
    EXPECT_FALSE(report.has_summary) << length;
    EXPECT_LE(report.valid_bytes, length);
  }
  EXPECT_GT(previous, 8000U);  // nearly all, before the summary
  std::filesystem::remove(path);
  std::filesystem::remove(cut);
}

TEST(McapReader, ACorruptedChunkIsSkippedAndReported) {
  const auto path = TempPath("corrupt.mcap");
  WriterOptions options;
  options.chunk_size = 8 << 10;
  options.compression = Compression::kNone;  // a flipped byte then reaches the CRC check
  const Written w = WriteSample(path, options);
  std::vector<char> bytes = ReadBytes(path);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5A);
  WriteBytes(path, bytes.data(), bytes.size());
  McapReader reader(path.string());
  const ScanReport report = reader.Scan([](const Channel&, const Message&) { return true; });
  EXPECT_LT(report.messages, static_cast<std::uint64_t>(w.channels * w.per_channel));
  EXPECT_GT(report.messages, static_cast<std::uint64_t>(w.channels * w.per_channel) / 2);
  bool crc = false;
  for (const std::string& p : report.problems) {
    crc = crc || p.find("CRC mismatch") != std::string::npos;
  }
  EXPECT_TRUE(crc);
  std::filesystem::remove(path);
}

TEST(McapReader, AnUnindexedFileWithoutChunksIsRead) {
  // magic, header, schema, channel, two bare messages, data end, a footer without summary.
  std::vector<std::uint8_t> b(kMagic.begin(), kMagic.end());
  ByteWriter w(&b);
  std::size_t at = w.Begin(Op::kHeader);
  w.String("ros2");
  w.String("hand-made");
  w.End(at);
  at = w.Begin(Op::kSchema);
  w.U16(1);
  w.String("pkg/msg/T");
  w.String("ros2msg");
  w.String("int32 x\n");
  w.End(at);
  at = w.Begin(Op::kChannel);
  w.U16(7);
  w.U16(1);
  w.String("/t");
  w.String("cdr");
  w.StringMap({});
  w.End(at);
  for (std::uint32_t i = 0; i < 2; ++i) {
    at = w.Begin(Op::kMessage);
    w.U16(7);
    w.U32(i);
    w.U64(100 + i);
    w.U64(100 + i);
    w.U8(static_cast<std::uint8_t>(42 + i));
    w.End(at);
  }
  at = w.Begin(Op::kDataEnd);
  w.U32(0);
  w.End(at);
  at = w.Begin(Op::kFooter);
  w.U64(0);
  w.U64(0);
  w.U32(0);
  w.End(at);
  b.insert(b.end(), kMagic.begin(), kMagic.end());
  const auto path = TempPath("unindexed.mcap");
  WriteBytes(path, reinterpret_cast<const char*>(b.data()), b.size());
  McapReader reader(path.string());
  std::vector<int> values;
  const ScanReport report = reader.Scan([&](const Channel& c, const Message& m) {
    EXPECT_EQ(c.topic, "/t");
    values.push_back(m.data[0]);
    return true;
  });
  EXPECT_TRUE(report.problems.empty());
  EXPECT_TRUE(report.complete);
  EXPECT_FALSE(report.indexed);
  EXPECT_EQ(values, (std::vector<int>{42, 43}));
  EXPECT_EQ(reader.library(), "hand-made");
  std::filesystem::remove(path);
}

TEST(McapReader, NotAnMcapFileIsASetupErrorNamingTheFile) {
  const auto path = TempPath("not.mcap");
  WriteBytes(path, "{\"t\": 0}\n", 9);
  try {
    McapReader reader(path.string());
    FAIL() << "no error";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(McapWriter, AWriteOnAnUnknownChannelIsAnError) {
  const auto path = TempPath("bad_channel.mcap");
  McapWriter writer(path.string(), {});
  const std::uint8_t byte = 0;
  EXPECT_THROW(writer.Write(3, 0, 0, 0, &byte, 1), McapError);
  EXPECT_THROW(writer.AddChannel(9, "/x", "cdr", {}), McapError);
  writer.Close();
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace wbe::service::mcap
