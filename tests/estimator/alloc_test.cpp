// The per-sample path (Estimate, SetContacts) never allocates. Every global operator new is
// replaced and counted while armed; with WBE_TEST_WRAP_MALLOC the malloc family is wrapped at
// link time too (Eigen allocates with malloc), see CMakeLists.txt.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>

#include "estimator_test_util.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};

void Count() {
  if (g_armed.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}

void* Allocate(std::size_t n) {
  Count();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}

void* AllocateAligned(std::size_t n, std::align_val_t align) {
  Count();
  const auto a = static_cast<std::size_t>(align);
  void* p = std::aligned_alloc(a, (n + a - 1) / a * a);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}

/// Counts allocations made by `f`.
template <typename F>
long Allocations(F&& f) {
  g_allocations = 0;
  g_armed = true;
  f();
  g_armed = false;
  return g_allocations.load();
}
}  // namespace

void* operator new(std::size_t n) { return Allocate(n); }
void* operator new[](std::size_t n) { return Allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  Count();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  Count();
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new(std::size_t n, std::align_val_t a) { return AllocateAligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return AllocateAligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#if defined(WBE_TEST_WRAP_MALLOC)
extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void __real_free(void*);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
void* __real_memalign(std::size_t, std::size_t);
void* __wrap_malloc(std::size_t n) {
  Count();
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t n, std::size_t s) {
  Count();
  return __real_calloc(n, s);
}
void* __wrap_realloc(void* p, std::size_t n) {
  Count();
  return __real_realloc(p, n);
}
void __wrap_free(void* p) { __real_free(p); }
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) {
  Count();
  return __real_aligned_alloc(a, n);
}
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) {
  Count();
  return __real_posix_memalign(p, a, n);
}
void* __wrap_memalign(std::size_t a, std::size_t n) {
  Count();
  return __real_memalign(a, n);
}
}
#endif

namespace wbe::core::test {
namespace {

TEST(EstimatorAllocations, CounterSeesAllocations) {
  // The counter works: a vector and an Eigen dynamic vector are both seen.
  EXPECT_GT(Allocations([] {
              std::vector<int> v(10);
              (void)v;
            }),
            0);
#if defined(WBE_TEST_WRAP_MALLOC)
  EXPECT_GT(Allocations([] {
              VecX v = VecX::Zero(64);
              (void)v;
            }),
            0);
#endif
}

TEST(EstimatorAllocations, EstimateAndSetContactsNeverAllocate) {
  const Model& model = Icub(4);
  std::mt19937 rng(121);
  const std::vector<Contact> five = WrenchContacts(model, kFiveContacts);
  std::vector<Contact> multi = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  multi.push_back({model.FrameIndexOf("l_hand"), ContactKind::kForce, Vec3::UnitZ()});
  multi.push_back({model.FrameIndexOf("l_forearm"), ContactKind::kForceDirection,
                   Vec3(0.3, -0.5, 0.8).normalized()});
  std::vector<Contact> ill = WrenchContacts(model, {"root_link", "r_hand", "l_sole", "r_sole"});
  ill.push_back({model.FrameIndexOf("l_hand"), ContactKind::kForce, Vec3::UnitZ()});
  ill.push_back({model.FrameIndexOf("l_forearm"), ContactKind::kForce, Vec3::UnitZ()});

  struct Mode {
    const char* name;
    EstimatorOptions options;
  };
  std::vector<Mode> modes;
  modes.push_back({"input derivatives, IMU at the base", OptionsWithFrames(kFiveContacts)});
  {
    EstimatorOptions o = OptionsWithFrames(kFiveContacts);
    o.derivatives = DerivativeSource::kEstimate;
    o.imu_frame = model.FrameIndexOf("head_imu_0");
    o.ft.assign(model.sensors().size(), FtPreprocessing{});
    for (FtPreprocessing& p : o.ft) {
      p.use_calibration = true;
      p.use_saturation = true;
      p.saturation = Vec6::Constant(1e4);
      p.temperature_coefficient = Vec6::Constant(0.01);
      p.lowpass_cutoff_hz = 30.0;
    }
    modes.push_back({"derivative estimate, head IMU, full preprocessing", o});
  }
  for (Mode& mode : modes) {
    SCOPED_TRACE(mode.name);
    Estimator estimator(model, mode.options);
    EstimatorInput in = estimator.MakeInput();
    EstimatorOutput out = estimator.MakeOutput();
    const State state = RandomState(model, rng);
    const Truth truth = MakeTruth(model, state, five, rng);
    FillInput(state, truth.readings, &in);
    std::fill(in.ft_time.begin(), in.ft_time.end(), 0.0);
    EstimatorInput faulty = in;
    faulty.ft[0][2] = std::numeric_limits<double>::quiet_NaN();
    EstimatorInput rejected = in;
    rejected.q[0] = std::numeric_limits<double>::quiet_NaN();
    EstimatorInput overridden = in;
    overridden.contacts_override = multi;
    EstimatorInput bad_override = in;
    bad_override.contacts_override = ill;
    Status s1 = Status::kOk, s2 = Status::kOk, s3 = Status::kOk, s4 = Status::kOk;
    Status s5 = Status::kOk, s6 = Status::kOk, s7 = Status::kOk, s8 = Status::kOk;
    const long n = Allocations([&] {
      for (int k = 0; k < 3; ++k) {
        in.t = faulty.t = k * 0.001;
        s1 = estimator.Estimate(in, &out);
        s2 = estimator.Estimate(faulty, &out);
        s3 = estimator.Estimate(rejected, &out);
        s4 = estimator.Estimate(overridden, &out);
        s5 = estimator.Estimate(bad_override, &out);
        s6 = estimator.SetContacts(multi);
        s7 = estimator.SetContacts(ill);
        s8 = estimator.SetContacts(five);
        estimator.ResetFilters();
      }
    });
    EXPECT_EQ(n, 0);
    EXPECT_EQ(s1, Status::kOk);
    EXPECT_EQ(s2, Status::kOk);
    EXPECT_EQ(s3, Status::kNonFinite);
    EXPECT_EQ(s4, Status::kOk);
    EXPECT_EQ(s5, Status::kIllPosed);
    EXPECT_EQ(s6, Status::kOk);
    EXPECT_EQ(s7, Status::kIllPosed);
    EXPECT_EQ(s8, Status::kOk);
    // And the last estimate is still right (input derivatives only: the filter was reset).
    if (mode.options.derivatives == DerivativeSource::kInput) {
      ASSERT_EQ(estimator.Estimate(in, &out), Status::kOk);
      EXPECT_LT(MaxAbs(out.joint_torques - truth.tau), 1e-9);
    }
  }
}

}  // namespace
}  // namespace wbe::core::test
