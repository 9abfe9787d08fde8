/// The consolidated <prefix>estimate and the per-topic rates of `wbe serve`
/// (service/dds/serve_estimate.hpp, service/serve_config.hpp, docs/serve_performance.md) and
/// which thread runs the cycle (dds.cycle), in process; `wbe serve --rt` as the built program.
/// Domains 170..179.

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "service/config.hpp"
#include "service/dds/serve_estimate.hpp"
#include "service/serve_config.hpp"
#include "tests/dds/dds_test_util.hpp"
#include "tests/dds/service_fixture.hpp"
#include "tests/service/test_util.hpp"
#include "wbe/yaml/strict_yaml.hpp"

namespace wbe::service::dds {
namespace {

using testing::TakeOne;
using testing::WaitFor;

/// Stamps [ms] of every sample a keep-all reader got, in arrival order.
template <class T>
std::vector<long long> Stamps(const Reader<T>& reader) {
  std::vector<long long> stamps;
  Sample<T> sample;
  dds_sample_info_t info{};
  while (reader.Take(&sample, &info) == 1) {
    stamps.push_back(std::llround(1e3 * SecondsOf(sample->header)));
  }
  return stamps;
}

class ServeEstimateTest : public testing::ServiceFixture {
 protected:
  QosSpec KeepAll() const {
    QosSpec q = OutputQos(config_.dds);
    q.depth = 1000;
    return q;
  }
};

TEST_F(ServeEstimateTest, TheEstimateCarriesWhatThePerTopicOutputsCarryWithTheInputStamp) {
  StartService(170, "left_arm", 1000);
  ASSERT_FALSE(HasFatalFailure());
  const Topics& topics = service_->topics();
  Reader<msg::Estimate> estimate(*participant_, topics.estimate, KeepAll());
  Reader<msg::JointState> torques(*participant_, topics.joint_torques, KeepAll());
  Reader<msg::JointState> arm(*participant_, topics.ExternalTorques("left_arm"), KeepAll());
  const core::Model& model = testing::TheDefaultRobot().model;
  const std::string hand = "l_hand";
  Reader<msg::WrenchStamped> contact(*participant_, topics.Contact(hand), KeepAll());
  ASSERT_TRUE(WaitFor([&] {
    return estimate.matched() == 1 && torques.matched() == 1 && arm.matched() == 1 &&
           contact.matched() == 1;
  })) << "no writer on " << topics.Contact(hand);
  q_.assign(names_.size(), 0.1);
  GoodStep(1);
  GoodStep(2);

  for (int k = 1; k <= 2; ++k) {
    Sample<msg::Estimate> e;
    Sample<msg::JointState> t, a;
    Sample<msg::WrenchStamped> w;
    ASSERT_TRUE(TakeOne(estimate, &e));
    ASSERT_TRUE(TakeOne(torques, &t));
    ASSERT_TRUE(TakeOne(arm, &a));
    ASSERT_TRUE(TakeOne(contact, &w));
    const StampParts stamp = ToStamp(0.001 * k);
    EXPECT_EQ(e->header.stamp.sec, stamp.sec);
    EXPECT_EQ(e->header.stamp.nanosec, stamp.nanosec);
    EXPECT_EQ(e->sample, static_cast<std::uint64_t>(k));
    EXPECT_TRUE(e->valid);
    EXPECT_TRUE(e->imu_fresh);
    const auto nq = static_cast<std::uint32_t>(model.nq());
    ASSERT_EQ(e->joint_torques._length, nq);
    ASSERT_EQ(e->external_joint_torques._length, nq);
    ASSERT_EQ(e->joint_valid._length, nq);
    ASSERT_EQ(t->effort._length, nq);
    // joint_torques: the same numbers in the same (model) order.
    double largest = 0.0;
    for (std::uint32_t j = 0; j < nq; ++j) {
      EXPECT_STREQ(t->name._buffer[j], model.joints()[j].name.c_str());
      EXPECT_EQ(e->joint_torques._buffer[j], t->effort._buffer[j]) << model.joints()[j].name;
      EXPECT_TRUE(e->joint_valid._buffer[j]) << model.joints()[j].name;
      largest = std::max(largest, std::abs(e->joint_torques._buffer[j]));
    }
    EXPECT_GT(largest, 0.1);  // a bent robot under gravity: not a message of zeros
    // The left arm's tau_e at its joints' model indices.
    for (std::uint32_t i = 0; i < a->effort._length; ++i) {
      const auto index = model.FindJoint(a->name._buffer[i]);
      ASSERT_TRUE(index.has_value()) << a->name._buffer[i];
      EXPECT_EQ(e->external_joint_torques._buffer[*index], a->effort._buffer[i]);
    }
    // Every sensor healthy, named in the model's order.
    ASSERT_EQ(e->sensors._length, model.sensors().size());
    ASSERT_EQ(e->sensor_health._length, model.sensors().size());
    for (std::uint32_t s = 0; s < e->sensors._length; ++s) {
      EXPECT_STREQ(e->sensors._buffer[s], model.sensors()[s].name.c_str());
      EXPECT_EQ(e->sensor_health._buffer[s], 0u);
    }
    // The contacts: the service's active ones, each wrench as on contacts/<frame>.
    std::map<std::string, int> frames;
    ASSERT_EQ(e->contact_frames._length, e->contact_wrenches._length);
    for (std::uint32_t c = 0; c < e->contact_frames._length; ++c) {
      frames[e->contact_frames._buffer[c]] = static_cast<int>(c);
    }
    ASSERT_EQ(frames.count(hand), 1u);
    const msg::Wrench& ew = e->contact_wrenches._buffer[frames[hand]];
    EXPECT_EQ(ew.force.x, w->wrench.force.x);
    EXPECT_EQ(ew.force.z, w->wrench.force.z);
    EXPECT_EQ(ew.torque.y, w->wrench.torque.y);
  }
}

TEST_F(ServeEstimateTest, RatesWriteEveryNthSampleAndRateZeroCreatesNoWriter) {
  configure_ = [](Config* c) {
    c->dds.output_rates = {{"joint_torques", 500.0, {}}, {"contacts", 0.0, {}},
                           {"estimate", 250.0, {}}};
  };
  StartService(171, "left_arm", 1000);
  ASSERT_FALSE(HasFatalFailure());
  const Topics& topics = service_->topics();
  Reader<msg::Estimate> estimate(*participant_, topics.estimate, KeepAll());
  Reader<msg::JointState> torques(*participant_, topics.joint_torques, KeepAll());
  Reader<msg::JointState> arm(*participant_, topics.ExternalTorques("left_arm"), KeepAll());
  Reader<msg::WrenchStamped> contact(*participant_, topics.Contact("l_hand"),
                                     KeepAll());
  ASSERT_TRUE(WaitFor(
      [&] { return estimate.matched() == 1 && torques.matched() == 1 && arm.matched() == 1; }));
  for (int k = 1; k <= 8; ++k) {
    GoodStep(k);
  }
  // Every sample's setpoints arrived, so every earlier write has (one writer, in order, but
  // across writers only eventually): wait for the full-rate tau_e, then count.
  std::vector<long long> tau;
  ASSERT_TRUE(WaitFor([&] {
    for (const long long t : Stamps(arm)) {
      tau.push_back(t);
    }
    return tau.size() == 8;
  }));
  std::vector<long long> t, e;
  ASSERT_TRUE(WaitFor([&] {
    for (const long long s : Stamps(torques)) {
      t.push_back(s);
    }
    for (const long long s : Stamps(estimate)) {
      e.push_back(s);
    }
    return t.size() >= 4 && e.size() >= 2;
  }));
  EXPECT_EQ(t, (std::vector<long long>{1, 3, 5, 7}));
  EXPECT_EQ(e, (std::vector<long long>{1, 5}));
  EXPECT_EQ(contact.matched(), 0);  // rate 0: no writer at all
}

/// Service::Run with either dds.cycle: every step estimated once, in order, with the same
/// torques for the same inputs whichever thread ran it (the first sample on the service's
/// thread, the steady state's on the receive thread with the listener), and a command answered
/// while the cycles run. The test thread reads nothing of the service's until Run has returned:
/// what it sees comes over DDS.
class ServeCycleTest : public ServeEstimateTest,
                       public ::testing::WithParamInterface<DdsCycle> {};

TEST_P(ServeCycleTest, RunEstimatesEveryStepInOrderAndAnswersCommands) {
  const DdsCycle cycle = GetParam();
  configure_ = [cycle](Config* c) { c->dds.cycle = cycle; };
  StartService(cycle == DdsCycle::kListener ? 173 : 174, "left_arm", 1000);
  ASSERT_FALSE(HasFatalFailure());
  const Topics& topics = service_->topics();
  Reader<msg::Estimate> estimate(*participant_, topics.estimate, KeepAll());
  ASSERT_TRUE(WaitFor([&] { return estimate.matched() == 1; }));
  q_.assign(names_.size(), 0.1);

  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::thread runner([&] {
    try {
      service_->Run(stop);
    } catch (...) {
      failure = std::current_exception();
    }
  });
  constexpr int kSteps = 40;
  std::vector<long long> stamps;
  std::vector<std::vector<double>> torques;
  const auto take = [&] {
    Sample<msg::Estimate> e;
    dds_sample_info_t info{};
    while (estimate.Take(&e, &info) == 1) {
      stamps.push_back(std::llround(1e3 * SecondsOf(e->header)));
      torques.emplace_back(e->joint_torques._buffer,
                           e->joint_torques._buffer + e->joint_torques._length);
    }
  };
  for (int k = 1; k <= kSteps; ++k) {
    PublishStep(k);
    // One step at a time, as a plant at its rate: the next sample only after this estimate.
    ASSERT_TRUE(WaitFor([&] {
      take();
      return stamps.size() == static_cast<std::size_t>(k);
    })) << "step " << k << " was not estimated";
    if (k == kSteps / 2) {
      std::string set_mode = "set_mode", left_arm = "left_arm", off = "off";
      msg::Command c{};
      c.request_id = 42;
      c.command = set_mode.data();
      c.limb = left_arm.data();
      c.mode = off.data();
      ASSERT_EQ(commands_->Write(c), DDS_RETCODE_OK);
      Sample<msg::CommandReply> reply;
      ASSERT_TRUE(TakeOne(*replies_, &reply)) << "no reply while the cycles run";
      EXPECT_EQ(reply->request_id, 42u);
      EXPECT_TRUE(reply->success) << reply->reason;
    }
  }
  stop = true;
  runner.join();
  ASSERT_FALSE(failure) << "Run threw";

  std::vector<long long> expected;
  for (int k = 1; k <= kSteps; ++k) {
    expected.push_back(k);
  }
  EXPECT_EQ(stamps, expected);
  ASSERT_EQ(torques.size(), static_cast<std::size_t>(kSteps));
  for (int k = 1; k < kSteps; ++k) {
    ASSERT_EQ(torques[k].size(), torques[0].size());
    for (std::size_t j = 0; j < torques[0].size(); ++j) {
      // Still inputs, so the same torques; only rounding may differ.
      EXPECT_NEAR(torques[k][j], torques[0][j], 1e-12) << "step " << k + 1 << ", joint " << j;
    }
  }
  EXPECT_EQ(service_->counters().estimates, static_cast<std::uint64_t>(kSteps));
  EXPECT_EQ(service_->counters().estimator_errors, 0u);
  if (cycle == DdsCycle::kListener) {
    // The first sample starts the cycle on the service's thread; of the rest most run where they
    // arrive (one that comes while the service's thread holds the turn is left to it).
    EXPECT_GE(service_->counters().receive_thread_cycles, static_cast<std::uint64_t>(kSteps / 2));
    EXPECT_LT(service_->counters().receive_thread_cycles, static_cast<std::uint64_t>(kSteps));
  } else {
    EXPECT_EQ(service_->counters().receive_thread_cycles, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(Cycles, ServeCycleTest,
                         ::testing::Values(DdsCycle::kListener, DdsCycle::kWaitSet),
                         [](const ::testing::TestParamInfo<DdsCycle>& param) {
                           return std::string(param.param == DdsCycle::kListener ? "Listener"
                                                                                : "WaitSet");
                         });

TEST(ServeConfig, OutputRatesAndRealtimeAreReadStrictlyWithTheirLocation) {
  const auto load = [](const std::string& dds) {
    return LoadConfigFromString("dds:\n" + dds, "serve.yaml", ".");
  };
  const Config c = load(
      "  outputs:\n    joint_torques: {rate_hz: 100}\n    contacts: {rate_hz: 0}\n"
      "  realtime: {enabled: true, priority: 40, cpu: 1, lock_memory: false}\n");
  ASSERT_EQ(c.dds.output_rates.size(), 2u);
  EXPECT_EQ(c.dds.output_rates[0].topic, "joint_torques");
  EXPECT_EQ(c.dds.output_rates[0].rate_hz, 100.0);
  EXPECT_EQ(OutputEvery(c.dds, "joint_torques", 0.001), 10);
  EXPECT_EQ(OutputEvery(c.dds, "contacts", 0.001), 0);
  EXPECT_EQ(OutputEvery(c.dds, "estimate", 0.001), 1);
  EXPECT_TRUE(c.dds.realtime.enabled);
  EXPECT_EQ(c.dds.realtime.priority, 40);
  EXPECT_EQ(c.dds.realtime.cpu, 1);
  EXPECT_FALSE(c.dds.realtime.lock_memory);
  EXPECT_EQ(c.dds.cycle, DdsCycle::kListener);  // the default
  EXPECT_EQ(load("  cycle: waitset\n").dds.cycle, DdsCycle::kWaitSet);
  EXPECT_EQ(load("  cycle: listener\n").dds.cycle, DdsCycle::kListener);

  const auto error = [&](const std::string& dds) {
    try {
      (void)load(dds);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("  outputs:\n    setpoints: {rate_hz: 100}\n").find("serve.yaml:3:5: "
                                                                     "dds.outputs.setpoints"),
            std::string::npos);
  EXPECT_NE(error("  outputs:\n    estimate: {rate_hz: -1}\n").find("dds.outputs.estimate.rate_hz"),
            std::string::npos);
  EXPECT_NE(error("  outputs:\n    estimate: {}\n").find("expected rate_hz"), std::string::npos);
  EXPECT_NE(error("  realtime: {priority: 100}\n").find("dds.realtime.priority"),
            std::string::npos);
  EXPECT_NE(error("  realtime: {nice: 1}\n").find("dds.realtime.nice"), std::string::npos);
  EXPECT_NE(error("  cycle: polling\n")
                .find("serve.yaml:2:10: dds.cycle: expected one of listener, waitset; got 'polling'"),
            std::string::npos)
      << error("  cycle: polling\n");

  // A rate that does not divide the sample rate, or above it: refused where it was written.
  const Config odd = load("  outputs:\n    joint_torques: {rate_hz: 300}\n");
  try {
    (void)OutputEvery(odd.dds, "joint_torques", 0.001);
    ADD_FAILURE() << "300 Hz at 1 kHz was accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("serve.yaml:3:"), std::string::npos) << what;
    EXPECT_NE(what.find("dds.outputs.joint_torques.rate_hz"), std::string::npos) << what;
    EXPECT_NE(what.find("333.333 Hz or 250 Hz"), std::string::npos) << what;
  }
  const Config fast = load("  outputs:\n    joint_torques: {rate_hz: 2000}\n");
  EXPECT_THROW((void)OutputEvery(fast.dds, "joint_torques", 0.001), ConfigError);
}

/// `wbe serve --rt` with a CPU that does not exist: said once, and the service runs on until
/// SIGINT and stops cleanly. Memory locking is off (under AddressSanitizer mlockall would lock
/// its shadow memory) and the priority the lowest, so the test cannot starve the machine.
TEST(ServeRealtime, ARefusalIsSaidOnceAndTheServiceRunsOn) {
  const service::testing::TempDir dir;
  const std::string source = std::string(WBE_SOURCE_DIR) + "/config/";
  std::string text = yaml::ReadFile(source + "icub.yaml", "configuration");
  const std::size_t dds = text.find("\ndds:\n");
  ASSERT_NE(dds, std::string::npos);
  text.insert(dds + 6, "  realtime: {lock_memory: false}\n");
  const auto config = dir.Write("icub.yaml", text);
  (void)dir.Write("motors.yaml", yaml::ReadFile(source + "motors.yaml", "motors"));
  const auto run = service::testing::RunCommand(
      "timeout --preserve-status -s INT 6 " + service::testing::ShellQuote(WBE_EXE) + " serve --config " +
      service::testing::ShellQuote(config.string()) +
      " --rt --rt-priority 1 --cpu 1023 --domain 172");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  const std::string& err = run.err;
  const std::size_t first = err.find("real time:");
  ASSERT_NE(first, std::string::npos) << err;
  EXPECT_EQ(err.find("real time:", first + 1), std::string::npos) << err;
  EXPECT_NE(err.find("affinity to CPU 1023 refused"), std::string::npos) << err;
  EXPECT_EQ(err.find("memory locked"), std::string::npos) << err;
  EXPECT_NE(err.find("running on without what was refused"), std::string::npos) << err;
  EXPECT_NE(err.find("wbe serve: stopped"), std::string::npos) << err;
}

}  // namespace
}  // namespace wbe::service::dds
