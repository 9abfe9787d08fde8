// The counting operator new/delete and malloc wrappers behind heap_counter.hpp.

#include "common/heap_counter.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

#ifdef WBE_TEST_WRAP_MALLOC
extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t count, std::size_t size);
void* __real_realloc(void* ptr, std::size_t size);
void __real_free(void* ptr);
void* __real_aligned_alloc(std::size_t alignment, std::size_t size);
int __real_posix_memalign(void** out, std::size_t alignment, std::size_t size);
void* __real_memalign(std::size_t alignment, std::size_t size);
}
#endif

namespace {

thread_local bool t_armed = false;
thread_local long t_allocations = 0;
thread_local long t_frees = 0;

void CountAllocation() {
  if (t_armed) {
    ++t_allocations;
  }
}

void CountFree(const void* p) {
  if (t_armed && p != nullptr) {
    ++t_frees;
  }
}

void* RawMalloc(std::size_t size) {
#ifdef WBE_TEST_WRAP_MALLOC
  return __real_malloc(size);
#else
  return std::malloc(size);
#endif
}

void* RawAligned(std::size_t alignment, std::size_t size) {
  void* p = nullptr;
  const std::size_t a = alignment < sizeof(void*) ? sizeof(void*) : alignment;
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

void* CountedNew(std::size_t size) {
  CountAllocation();
  void* p = RawMalloc(size == 0 ? 1 : size);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}

void* CountedNewAligned(std::size_t size, std::align_val_t alignment) {
  CountAllocation();
  void* p = RawAligned(static_cast<std::size_t>(alignment), size == 0 ? 1 : size);
  if (p == nullptr) {
    throw std::bad_alloc();
  }
  return p;
}

/// The nothrow forms: nullptr instead of std::bad_alloc.
template <typename New>
void* NoThrow(New&& allocate) noexcept {
  try {
    return allocate();
  } catch (...) {
    return nullptr;
  }
}

void CountedDelete(void* p) noexcept {
  CountFree(p);
  RawFree(p);
}

}  // namespace

namespace wbe::test {

HeapCounter::~HeapCounter() { t_armed = false; }

void HeapCounter::Arm() {
  t_allocations = 0;
  t_frees = 0;
  t_armed = true;
}

void HeapCounter::Disarm() {
  t_armed = false;
  allocations_ = t_allocations;
  frees_ = t_frees;
}

}  // namespace wbe::test

#ifdef WBE_TEST_WRAP_MALLOC
extern "C" {
void* __wrap_malloc(std::size_t size) {
  CountAllocation();
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t count, std::size_t size) {
  CountAllocation();
  return __real_calloc(count, size);
}
void* __wrap_realloc(void* ptr, std::size_t size) {
  CountAllocation();
  return __real_realloc(ptr, size);
}
void __wrap_free(void* ptr) {
  CountFree(ptr);
  __real_free(ptr);
}
void* __wrap_aligned_alloc(std::size_t alignment, std::size_t size) {
  CountAllocation();
  return __real_aligned_alloc(alignment, size);
}
int __wrap_posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  CountAllocation();
  return __real_posix_memalign(out, alignment, size);
}
void* __wrap_memalign(std::size_t alignment, std::size_t size) {
  CountAllocation();
  return __real_memalign(alignment, size);
}
}
#endif

void* operator new(std::size_t size) { return CountedNew(size); }
void* operator new[](std::size_t size) { return CountedNew(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return NoThrow([&] { return CountedNew(size); });
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return NoThrow([&] { return CountedNew(size); });
}
void* operator new(std::size_t size, std::align_val_t alignment) {
  return CountedNewAligned(size, alignment);
}
void* operator new[](std::size_t size, std::align_val_t alignment) {
  return CountedNewAligned(size, alignment);
}
void* operator new(std::size_t size, std::align_val_t alignment, const std::nothrow_t&) noexcept {
  return NoThrow([&] { return CountedNewAligned(size, alignment); });
}
void* operator new[](std::size_t size, std::align_val_t alignment,
                     const std::nothrow_t&) noexcept {
  return NoThrow([&] { return CountedNewAligned(size, alignment); });
}
void operator delete(void* p) noexcept { CountedDelete(p); }
void operator delete[](void* p) noexcept { CountedDelete(p); }
void operator delete(void* p, std::size_t) noexcept { CountedDelete(p); }
void operator delete[](void* p, std::size_t) noexcept { CountedDelete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { CountedDelete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { CountedDelete(p); }
void operator delete(void* p, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete[](void* p, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { CountedDelete(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  CountedDelete(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  CountedDelete(p);
}
