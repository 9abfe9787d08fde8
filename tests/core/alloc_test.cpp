/// The cycle functions never touch the heap. This binary replaces the global operator new and
/// delete (every std:: container), and tests/core/CMakeLists.txt wraps the malloc family at link
/// time (Eigen's dynamic matrices call malloc directly), with counters that only count while a
/// thread-local flag is armed. Each test arms the counter around the calls, then asserts zero.

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include "test_util.hpp"
#include "wbe/core/dynamics.hpp"

#ifdef WBE_TEST_WRAP_MALLOC
extern "C" {
void* __real_malloc(size_t size);
void* __real_calloc(size_t count, size_t size);
void* __real_realloc(void* ptr, size_t size);
void __real_free(void* ptr);
void* __real_aligned_alloc(size_t alignment, size_t size);
int __real_posix_memalign(void** out, size_t alignment, size_t size);
void* __real_memalign(size_t alignment, size_t size);
}
#endif

namespace {

thread_local int t_armed = 0;
thread_local long t_allocations = 0;
thread_local long t_frees = 0;

void CountAllocation() {
  if (t_armed != 0) {
    ++t_allocations;
  }
}
void CountFree(const void* p) {
  if (t_armed != 0 && p != nullptr) {
    ++t_frees;
  }
}

void* RawMalloc(size_t size) {
#ifdef WBE_TEST_WRAP_MALLOC
  return __real_malloc(size);
#else
  return std::malloc(size);
#endif
}
void* RawAligned(size_t alignment, size_t size) {
  void* p = nullptr;
  const size_t a = alignment < sizeof(void*) ? sizeof(void*) : alignment;
#ifdef WBE_TEST_WRAP_MALLOC
  return __real_posix_memalign(&p, a, size) == 0 ? p : nullptr;
#else
  return posix_memalign(&p, a, size) == 0 ? p : nullptr;
#endif
}
void RawFree(void* p) {
#ifdef WBE_TEST_WRAP_MALLOC
  __real_free(p);
#else
  std::free(p);
#endif
}

void* CountedNew(size_t size) {
  CountAllocation();
  void* p = RawMalloc(size == 0 ? 1 : size);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}
void* CountedNewAligned(size_t size, std::align_val_t alignment) {
  CountAllocation();
  void* p = RawAligned(static_cast<size_t>(alignment), size == 0 ? 1 : size);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}
void CountedDelete(void* p) noexcept {
  CountFree(p);
  RawFree(p);
}

}  // namespace

#ifdef WBE_TEST_WRAP_MALLOC
extern "C" {
void* __wrap_malloc(size_t size) {
  CountAllocation();
  return __real_malloc(size);
}
void* __wrap_calloc(size_t count, size_t size) {
  CountAllocation();
  return __real_calloc(count, size);
}
void* __wrap_realloc(void* ptr, size_t size) {
  CountAllocation();
  return __real_realloc(ptr, size);
}
void __wrap_free(void* ptr) {
  CountFree(ptr);
  __real_free(ptr);
}
void* __wrap_aligned_alloc(size_t alignment, size_t size) {
  CountAllocation();
  return __real_aligned_alloc(alignment, size);
}
int __wrap_posix_memalign(void** out, size_t alignment, size_t size) {
  CountAllocation();
  return __real_posix_memalign(out, alignment, size);
}
void* __wrap_memalign(size_t alignment, size_t size) {
  CountAllocation();
  return __real_memalign(alignment, size);
}
}
#endif

void* operator new(size_t size) { return CountedNew(size); }
void* operator new[](size_t size) { return CountedNew(size); }
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  try {
    return CountedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t size, const std::nothrow_t&) noexcept {
  try {
    return CountedNew(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(size_t size, std::align_val_t alignment) {
  return CountedNewAligned(size, alignment);
}
void* operator new[](size_t size, std::align_val_t alignment) {
  return CountedNewAligned(size, alignment);
}
void* operator new(size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return CountedNewAligned(size, alignment);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  try {
    return CountedNewAligned(size, alignment);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { CountedDelete(p); }
void operator delete[](void* p) noexcept { CountedDelete(p); }
void operator delete(void* p, size_t) noexcept { CountedDelete(p); }
void operator delete[](void* p, size_t) noexcept { CountedDelete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { CountedDelete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { CountedDelete(p); }
void operator delete(void* p, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  CountedDelete(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  CountedDelete(p);
}

namespace wbe::core {
namespace {

/// Counts heap traffic on this thread between Arm() and Disarm().
class HeapCounter {
 public:
  void Arm() {
    t_allocations = 0;
    t_frees = 0;
    t_armed = 1;
  }
  void Disarm() {
    t_armed = 0;
    allocations_ = t_allocations;
    frees_ = t_frees;
  }
  ~HeapCounter() { t_armed = 0; }
  long allocations() const { return allocations_; }
  long frees() const { return frees_; }

 private:
  long allocations_ = 0;
  long frees_ = 0;
};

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
