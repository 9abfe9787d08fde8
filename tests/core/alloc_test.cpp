/// The cycle functions never touch the heap. The shared counter (tests/common/heap_counter.hpp)
/// replaces the global operator new and delete (every std:: container) and wraps the malloc
/// family at link time (Eigen's dynamic matrices call malloc directly); it counts only while
/// armed, on the arming thread. Each test arms it around the calls, then asserts zero.

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "common/heap_counter.hpp"
#include "test_util.hpp"
#include "wbe/core/dynamics.hpp"

namespace wbe::core {
namespace {

using wbe::test::HeapCounter;

TEST(HeapCounter, SeesNewDeleteAndEigen) {
  HeapCounter counter;
  counter.Arm();
  int* volatile p = new int(7);
  delete p;
  counter.Disarm();
  EXPECT_EQ(counter.allocations(), 1);
  EXPECT_EQ(counter.frees(), 1);

  counter.Arm();
  std::vector<double>* volatile v = new std::vector<double>(100, 1.0);
  delete v;
  counter.Disarm();
  EXPECT_EQ(counter.allocations(), 2);  // the vector object and its buffer
  EXPECT_EQ(counter.frees(), 2);

#ifdef WBE_TEST_WRAP_MALLOC
  static_assert(wbe::test::kCountsMalloc);
  // Called through volatile pointers: an optimising build may otherwise elide the pair.
  void* (*volatile do_malloc)(std::size_t) = std::malloc;
  void (*volatile do_free)(void*) = std::free;
  counter.Arm();
  void* volatile m = do_malloc(64);
  do_free(m);
  counter.Disarm();
  EXPECT_EQ(counter.allocations(), 1);
  EXPECT_EQ(counter.frees(), 1);

  // Eigen's dynamic storage goes through malloc, not operator new.
  counter.Arm();
  {
    VecX x = VecX::Constant(50, 2.0);
    volatile double sink = x.sum();
    (void)sink;
  }
  counter.Disarm();
  EXPECT_GE(counter.allocations(), 1);
  EXPECT_EQ(counter.allocations(), counter.frees());
#else
  GTEST_SKIP() << "wbe_core is not a static library: the malloc family is not wrapped, so "
                  "Eigen allocations inside the core are not seen (operator new still is)";
#endif
}

TEST(HeapCounter, SeesSetupAllocationsInsideTheCore) {
  const Model& model = test::CachedRobot("iCubGenova04");
  HeapCounter counter;
  counter.Arm();
  { const Data data(model); }
  counter.Disarm();
  EXPECT_GT(counter.allocations(), 0) << "Data's constructor allocates; the counter must see it";
}

/// Runs every cycle function once on fresh Data, armed from the very first call (the first
/// cycle must be real-time safe too). Statuses are recorded and checked after disarming, since
/// a failing gtest assertion allocates.
void ExpectCycleFunctionsDoNotAllocate(const Model& model) {
  Data data(model);
  const int n = model.nq();
  const VecX q = test::RandomVector(n, 1.0);
  const VecX dq = test::RandomVector(n, 1.0);
  const VecX ddq = test::RandomVector(n, 1.0);
  const BaseMotion base = test::RandomBaseMotion();
  VecX tau = VecX::Zero(n);
  VecX h = VecX::Zero(6 + n);
  MatX M = MatX::Zero(6 + n, 6 + n);
  Mat6X J = Mat6X::Zero(6, n);
  const FrameIndex hand = model.FrameIndexOf("r_hand");
  const FrameIndex sole = model.FrameIndexOf("l_sole");
  const std::array<ExternalWrench, 2> external{
      ExternalWrench{model.FrameIndexOf("r_sole"), test::RandomVector(6, 20.0)},
      ExternalWrench{hand, test::RandomVector(6, 5.0)}};
  std::vector<Vec6> readings(model.sensors().size());
  std::array<Status, 12> s{};
  Vec6 sink = Vec6::Zero();
  const VecX q_short = VecX::Zero(n - 1);
  VecX q_nan = q;
  q_nan[n / 2] = std::numeric_limits<double>::quiet_NaN();
  std::array<Status, 4> bad{};

  HeapCounter counter;
  counter.Arm();
  s[0] = ForwardKinematics(model, &data, q);
  s[1] = ForwardKinematics(model, &data, q, dq, ddq, base);
  const Transform X = FramePose(model, data, hand);
  sink += FrameVelocity(model, data, hand) + FrameProperAcceleration(model, data, sole);
  s[2] = FrameJacobian(model, data, hand, JacobianFrame::kLocal, J);
  s[3] = FrameJacobian(model, data, sole, JacobianFrame::kBaseAligned, J);
  s[4] = Rnea(model, &data, q, dq, ddq, base, external, tau);
  s[5] = Status::kOk;
  for (size_t i = 0; i < readings.size(); ++i) {
    const Status si = SensorWrench(model, data, static_cast<SensorIndex>(i), &readings[i]);
    s[5] = si != Status::kOk ? si : s[5];
  }
  s[6] = Rnea(model, &data, q, dq, ddq, base, {}, tau);
  s[7] = Crba(model, &data, q, M);
  s[8] = Bias(model, &data, q, dq, base.angular_velocity, h);
  // Rejected inputs must not allocate either (no error strings in the cycle).
  bad[0] = Rnea(model, &data, q_short, dq, ddq, base, external, tau);
  bad[1] = Rnea(model, &data, q_nan, dq, ddq, base, external, tau);
  bad[2] = ForwardKinematics(model, &data, q_nan);
  bad[3] = Crba(model, &data, q_short, M);
  counter.Disarm();

  EXPECT_EQ(counter.allocations(), 0) << "heap allocations inside the cycle functions";
  EXPECT_EQ(counter.frees(), 0) << "heap frees inside the cycle functions";
  for (int i = 0; i <= 8; ++i) {
    EXPECT_EQ(s[i], Status::kOk) << "call " << i << ": " << ToString(s[i]);
  }
  EXPECT_EQ(bad[0], Status::kBadSize);
  EXPECT_EQ(bad[1], Status::kNonFinite);
  EXPECT_EQ(bad[2], Status::kNonFinite);
  EXPECT_EQ(bad[3], Status::kBadSize);
  EXPECT_TRUE(X.R.allFinite() && sink.allFinite() && tau.allFinite() && M.allFinite());
}

TEST(NoAllocation, CycleFunctionsOnICubAllSensors) {
  ExpectCycleFunctionsDoNotAllocate(test::CachedRobot("iCubGenova04"));
}

TEST(NoAllocation, CycleFunctionsOnICubFromTheSole) {
  ExpectCycleFunctionsDoNotAllocate(test::CachedRobot("iCubGenova04", "l_sole"));
}

TEST(NoAllocation, CycleFunctionsOnICubNoSensors) {
  ExpectCycleFunctionsDoNotAllocate(test::CachedRobot("iCubGenova04", "", ""));
}

}  // namespace
}  // namespace wbe::core
