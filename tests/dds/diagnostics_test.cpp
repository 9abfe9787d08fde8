/// `wbe serve`'s ROS 2 diagnostics (service/dds/serve_diagnostics.hpp, docs/dds.md
/// "Diagnostics"): one DiagnosticArray per period on dds.diagnostics.topic, a status per input
/// and one for the estimator, whose levels follow what the service sees. The service's clock is
/// the fixture's fake; the tests report at 1 kHz, so that one report period (1 ms) is shorter
/// than the stale limit (2 periods) and the inputs stay fresh between reports.
/// Domains 226..229.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>

#include "service/dds/serve.hpp"
#include "service/dds/serve_diagnostics.hpp"
#include "service/dds/types.hpp"
#include "tests/dds/dds_test_util.hpp"
#include "tests/dds/service_fixture.hpp"

namespace wbe::service::dds {
namespace {

using testing::TakeOne;
using testing::TheDefaultRobot;
using testing::WaitFor;

/// One DiagnosticStatus as C++ values.
struct Status {
  int level = -1;
  std::string message, hardware_id;
  std::map<std::string, std::string> values;
};

class DiagnosticsTest : public testing::ServiceFixture {
 protected:
  void Start(int domain) {
    const std::function<void(Config*)> edit = configure_;
    configure_ = [edit](Config* c) {
      c->dds.diagnostics_rate_hz = 1000.0;
      if (edit) {
        edit(c);
      }
    };
    StartService(domain, "left_arm", 1);
    if (HasFatalFailure()) {
      return;
    }
    diagnostics_ = std::make_unique<Reader<msg::DiagnosticArray>>(
        *participant_, config_.dds.diagnostics_topic, StatusQos());
    ASSERT_TRUE(WaitFor([&] { return diagnostics_->matched() == 1; }));
  }

  /// Advances the service's clock past the next report, spins until it is written and reads
  /// it, by status name.
  std::map<std::string, Status> NextReport() {
    now_ += std::chrono::milliseconds(1);
    const std::uint64_t before = service_->counters().diagnostics_published;
    EXPECT_TRUE(SpinUntil([&] { return service_->counters().diagnostics_published > before; }));
    Sample<msg::DiagnosticArray> array;
    std::map<std::string, Status> out;
    // The newest of what arrived (keep-last 1).
    EXPECT_TRUE(WaitFor([&] {
      dds_sample_info_t info{};
      while (diagnostics_->Take(&array, &info) == 1) {
        out.clear();
        for (std::uint32_t i = 0; i < array->status._length; ++i) {
          const msg::DiagnosticStatus& s = array->status._buffer[i];
          Status& st = out[s.name];
          st.level = s.level;
          st.message = s.message;
          st.hardware_id = s.hardware_id;
          for (std::uint32_t k = 0; k < s.values._length; ++k) {
            st.values[s.values._buffer[k].key] = s.values._buffer[k].value;
          }
        }
      }
      return !out.empty();
    }));
    return out;
  }

  std::string Ft(std::size_t s) const {
    return "wbe: F/T " + TheDefaultRobot().model.sensors()[s].name;
  }

  std::unique_ptr<Reader<msg::DiagnosticArray>> diagnostics_;
};

constexpr int kOk = 0, kWarn = 1, kError = 2, kStale = 3;

TEST_F(DiagnosticsTest, EveryInputAndTheEstimatorReportStaleUntilSamplesComeThenOk) {
  Start(226);
  std::map<std::string, Status> report = NextReport();
  const std::size_t sensors = TheDefaultRobot().model.sensors().size();
  ASSERT_EQ(report.size(), 3 + sensors) << "joint states, IMU, estimator and each F/T sensor";
  for (const auto& [name, st] : report) {
    EXPECT_EQ(st.level, kStale) << name << ": " << st.message;
    EXPECT_EQ(st.hardware_id, TheDefaultRobot().model.robot_name()) << name;
  }
  EXPECT_EQ(report["wbe: joint states"].values["topic"], service_->topics().joint_states);
  EXPECT_EQ(report[Ft(0)].values["health"], "never_received");

  for (int k = 1; k <= 5; ++k) {
    GoodStep(k);
  }
  report = NextReport();
  for (const auto& [name, st] : report) {
    EXPECT_EQ(st.level, kOk) << name << ": " << st.message;
  }
  EXPECT_EQ(report["wbe: estimator"].values["estimates"], "5");
  EXPECT_EQ(report["wbe: estimator"].values["estimates valid"], "true");
  EXPECT_EQ(report["wbe: joint states"].values["received"], "5");
  EXPECT_EQ(report[Ft(0)].values["health"], "ok");
  EXPECT_EQ(report[Ft(0)].values["offset status"], "fixed");
  EXPECT_EQ(report[Ft(0)].values["offset force [N]"], "[0, 0, 0]");
  // The rate is over the report's period of the service's clock: 5 samples in 1 ms.
  EXPECT_NEAR(std::stod(report["wbe: estimator"].values["rate [Hz]"]), 5000.0, 1e-3);

  // No joint state for longer than dds.stale_periods: the inputs are stale.
  now_ += std::chrono::milliseconds(10);
  service_->Spin(std::chrono::milliseconds(1));
  ASSERT_TRUE(service_->counters().inputs_stale);
  report = NextReport();
  EXPECT_EQ(report["wbe: joint states"].level, kStale) << report["wbe: joint states"].message;
  EXPECT_EQ(report["wbe: estimator"].level, kStale) << report["wbe: estimator"].message;
}

TEST_F(DiagnosticsTest, ASaturatedSensorIsAnErrorAndItsSamplesAreCounted) {
  // Sensor 0 saturates at 0.5 N: the fixture's readings carry 1 N along z.
  const std::string sensor = TheDefaultRobot().model.sensors()[0].name;
  configure_ = [&](Config* c) {
    FtConfig ft;
    ft.sensor = sensor;
    ft.preprocessing.use_saturation = true;
    ft.preprocessing.saturation = core::Vec6::Constant(0.5);
    c->ft.push_back(ft);
  };
  Start(227);
  for (int k = 1; k <= 3; ++k) {
    GoodStep(k);
  }
  std::map<std::string, Status> report = NextReport();
  EXPECT_EQ(report[Ft(0)].level, kError) << report[Ft(0)].message;
  EXPECT_EQ(report[Ft(0)].values["health"], "saturated");
  EXPECT_EQ(report[Ft(0)].values["saturated samples"], "3");
  EXPECT_EQ(report[Ft(1)].level, kOk) << report[Ft(1)].message;
  EXPECT_EQ(report["wbe: estimator"].level, kError) << report["wbe: estimator"].message;
}

TEST_F(DiagnosticsTest, DroppedSamplesAreAWarningForTheirInput) {
  Start(228);
  GoodStep(1);
  // A joint state with one name too few is dropped.
  PublishSensors(2);
  PublishJoints(ToStamp(0.002), names_.size() - 1, names_.size() - 1);
  ASSERT_TRUE(SpinUntil([&] {
    std::uint64_t n = 0;
    for (const std::uint64_t d : service_->counters().dropped) {
      n += d;
    }
    return n > 0;
  }));
  GoodStep(3);
  std::map<std::string, Status> report = NextReport();
  EXPECT_EQ(report["wbe: joint states"].level, kWarn) << report["wbe: joint states"].message;
  EXPECT_EQ(report["wbe: joint states"].values["dropped"], "1");
  // The next report has nothing new: ok again.
  GoodStep(4);
  report = NextReport();
  EXPECT_EQ(report["wbe: joint states"].level, kOk) << report["wbe: joint states"].message;
}

TEST_F(DiagnosticsTest, RateZeroWritesNoDiagnostics) {
  configure_ = [](Config* c) { c->dds.diagnostics_rate_hz = 0.0; };
  StartService(229, "left_arm", 1);
  GoodStep(1);
  now_ += std::chrono::seconds(2);
  service_->Spin(std::chrono::milliseconds(1));
  EXPECT_EQ(service_->counters().diagnostics_published, 0u);
}

}  // namespace
}  // namespace wbe::service::dds
