/// `wbe serve` with online F/T offset tracking, in-process (service/dds/serve_offsets.hpp):
/// rt/wbe/ft_offsets carries one WrenchStamped per sensor with the input's stamp and the
/// tracker's offsets, built without allocating; the status lists them; save_offsets writes a
/// file that loads back bit for bit; the offset commands' refusals say why. The end-to-end
/// check over a plant is dds.offsets_serve (tests/dds/offsets_serve_test.py). Domains 161..163.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/dds/serve.hpp"
#include "service/offset_tracking_config.hpp"
#include "tests/common/heap_counter.hpp"
#include "tests/dds/dds_test_util.hpp"
#include "tests/dds/service_fixture.hpp"

namespace wbe::service::dds {
namespace {

namespace fs = std::filesystem;

class ServeOffsetsTest : public testing::ServiceFixture {
 protected:
  /// The service with tracking on (offsets file `file`, none when empty) and ft_offsets
  /// written every sample (`rate_hz` 1000 at the 1 ms sample period).
  void Start(int domain, const fs::path& file) {
    configure_ = [file](Config* c) {
      c->estimator.offset_tracking.options.enabled = true;
      c->estimator.offset_tracking.offsets_file = file.string();
      OutputRate rate;
      rate.topic = "ft_offsets";
      rate.rate_hz = 1000.0;
      c->dds.output_rates.push_back(rate);
    };
    StartService(domain, "left_arm", 16);
    if (HasFatalFailure()) {
      return;
    }
    QosSpec qos = OutputQos(config_.dds);
    qos.depth = 1000;
    offsets_ = std::make_unique<Reader<msg::WrenchStamped>>(*participant_,
                                                            service_->topics().ft_offsets, qos);
    ASSERT_TRUE(testing::WaitFor([&] { return offsets_->matched() == 1; }));
  }

  /// A command's reply, copied out of its sample.
  struct Reply {
    bool success = false;
    std::string reason, result;
  };

  /// Sends command `name` (mode `mode`) and waits for its reply.
  Reply Command(std::uint64_t id, std::string name, std::string mode = "") {
    msg::Command c{};
    c.request_id = id;
    c.command = name.data();
    std::string empty;
    c.limb = empty.data();
    c.mode = mode.data();
    Sample<msg::CommandReply> reply;
    EXPECT_EQ(commands_->Write(c), DDS_RETCODE_OK);
    dds_sample_info_t info{};
    const bool got = SpinUntil([&] { return replies_->Take(&reply, &info) == 1; });
    EXPECT_TRUE(got) << name;
    if (!got) {
      return {};
    }
    EXPECT_EQ(reply->request_id, id);
    const auto text = [](const char* s) { return std::string(s != nullptr ? s : ""); };
    return {reply->success, text(reply->reason), text(reply->result)};
  }

  fs::path Dir() {
    const fs::path dir = fs::temp_directory_path() /
                         ("wbe_serve_offsets_" + std::string(::testing::UnitTest::GetInstance()
                                                                 ->current_test_info()
                                                                 ->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
  }

  std::unique_ptr<Reader<msg::WrenchStamped>> offsets_;
};

TEST_F(ServeOffsetsTest, PublishesEverySensorsOffsetWithTheInputStampWithoutAllocating) {
  Start(161, {});
  ASSERT_TRUE(service_->offset_tracking());
  std::vector<std::string> sensors;
  for (const core::FtSensor& sensor : testing::TheDefaultRobot().model.sensors()) {
    sensors.push_back(sensor.name);
  }
  int k = 0;
  for (; k < 3; ++k) {
    GoodStep(k + 1);
  }
  for (int i = 0; i < 5; ++i) {
    const std::uint64_t before = service_->counters().estimates;
    PublishStep(++k);
    test::HeapCounter counter;
    counter.Arm();
    const bool done = SpinUntil([&] { return service_->counters().estimates == before + 1; });
    counter.Disarm();
    ASSERT_TRUE(done);
    EXPECT_EQ(counter.allocations(), 0) << "step " << k;
  }
  // Every estimated sample: one message per sensor, in model order, stamped with its input.
  Sample<msg::WrenchStamped> m;
  dds_sample_info_t info{};
  std::vector<msg::WrenchStamped> got;
  std::vector<std::string> frames;
  ASSERT_TRUE(testing::WaitFor([&] {
    while (offsets_->Take(&m, &info) == 1) {
      got.push_back(*m);
      frames.emplace_back(m->header.frame_id);
    }
    return got.size() >= static_cast<std::size_t>(k) * sensors.size();
  }));
  ASSERT_EQ(got.size(), static_cast<std::size_t>(k) * sensors.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    const int step = static_cast<int>(i / sensors.size()) + 1;
    const StampParts stamp = ToStamp(0.001 * step);
    EXPECT_EQ(frames[i], sensors[i % sensors.size()]) << i;
    EXPECT_EQ(got[i].header.stamp.sec, stamp.sec) << i;
    EXPECT_EQ(got[i].header.stamp.nanosec, stamp.nanosec) << i;
  }
  // The last ones are the tracker's offsets now, exactly.
  const std::vector<core::Vec6> now = service_->offsets();
  ASSERT_EQ(now.size(), sensors.size());
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const msg::Wrench& w = got[got.size() - sensors.size() + s].wrench;
    const core::Vec6 published(w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y,
                               w.torque.z);
    EXPECT_EQ(published, now[s]) << sensors[s];
  }
  // The status: every sensor, tracking, the same offsets.
  now_ += std::chrono::seconds(1);
  Sample<msg::EstimatorStatus> status;
  ASSERT_TRUE(SpinUntil([&] {
    return status_->Take(&status, &info) == 1 && status->ft_offsets._length == sensors.size() &&
           status->estimates >= static_cast<std::uint64_t>(k);
  }));
  for (std::size_t s = 0; s < sensors.size(); ++s) {
    const msg::FtOffsetStatus& o = status->ft_offsets._buffer[s];
    EXPECT_EQ(std::string(o.name), sensors[s]);
    EXPECT_EQ(std::string(o.status), "tracking") << sensors[s];
    EXPECT_EQ(o.offset.force.z, now[s][2]) << sensors[s];
    EXPECT_EQ(o.offset.torque.x, now[s][3]) << sensors[s];
  }
}

TEST_F(ServeOffsetsTest, SaveOffsetsWritesAFileThatLoadsBackBitForBit) {
  const fs::path file = Dir() / "ft_offsets.yaml";
  Start(162, file);
  for (int k = 1; k <= 5; ++k) {
    GoodStep(k);
  }
  Reply reply = Command(1, "save_offsets");
  ASSERT_TRUE(reply.success) << reply.reason;
  EXPECT_NE(reply.result.find("saved: " + file.string()), std::string::npos)
      << reply.result;
  const std::vector<core::Vec6> loaded =
      LoadOffsetsFile(file, testing::TheDefaultRobot().model);
  EXPECT_EQ(loaded, service_->offsets());
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));

  reply = Command(2, "freeze_offsets", "sideways");
  EXPECT_FALSE(reply.success);
  EXPECT_NE(reply.reason.find("'sideways'"), std::string::npos) << reply.reason;
  reply = Command(3, "freeze_offsets");
  EXPECT_TRUE(reply.success) << reply.reason;
  const std::vector<core::Vec6> frozen = service_->offsets();
  // Samples the tracker would learn from: another pose, so another innovation.
  q_.assign(names_.size(), 0.3);
  for (int k = 6; k <= 8; ++k) {
    GoodStep(k);
  }
  EXPECT_EQ(service_->offsets(), frozen);
  reply = Command(4, "freeze_offsets", "off");
  EXPECT_TRUE(reply.success) << reply.reason;
  for (int k = 9; k <= 11; ++k) {
    GoodStep(k);
  }
  EXPECT_NE(service_->offsets(), frozen) << "the same samples move the offsets when not frozen";
  // reset_offsets: back to the start's (no file at the start: the configuration's, zeros).
  reply = Command(5, "reset_offsets");
  ASSERT_TRUE(reply.success) << reply.reason;
  for (const core::Vec6& v : service_->offsets()) {
    EXPECT_EQ(v, core::Vec6::Zero());
  }
}

TEST_F(ServeOffsetsTest, TheOffsetCommandsSayWhyTheyCannotRun) {
  Start(163, {});  // tracking on, no offsets file
  GoodStep(1);
  Reply reply = Command(1, "save_offsets");
  EXPECT_FALSE(reply.success);
  EXPECT_NE(reply.reason.find("no offsets file configured"), std::string::npos)
      << reply.reason;
  EXPECT_THROW(service_->SaveOffsets(), ConfigError);
}

TEST_F(ServeOffsetsTest, TheOffsetCommandsAreRefusedWhenTrackingIsOff) {
  StartService(164, "left_arm", 16);  // the default configuration: tracking off
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_FALSE(service_->offset_tracking());
  std::uint64_t id = 0;
  for (const char* name : {"freeze_offsets", "reset_offsets", "save_offsets"}) {
    Reply reply = Command(++id, name);
    EXPECT_FALSE(reply.success) << name;
    EXPECT_NE(reply.reason.find("offset tracking is off"), std::string::npos)
        << reply.reason;
  }
  EXPECT_TRUE(service_->offsets().empty());
}

}  // namespace
}  // namespace wbe::service::dds
