#pragma once
/// A heap-allocation counter for the tests that prove a cycle function never allocates.
///
/// Linking the `wbe_test_heap_counter` object library (tests/common/CMakeLists.txt) into a test
/// binary replaces the global operator new/delete (every std:: container) and, when wbe_core is
/// a static library, wraps the malloc family at link time (Eigen's dynamic matrices call malloc
/// directly; WBE_TEST_WRAP_MALLOC is then defined). Counting happens only on the thread that
/// armed a HeapCounter, between Arm() and Disarm(). Link it into at most one target per binary.

#include <utility>

namespace wbe::test {

/// True when the malloc family is counted too, not only operator new.
#ifdef WBE_TEST_WRAP_MALLOC
inline constexpr bool kCountsMalloc = true;
#else
inline constexpr bool kCountsMalloc = false;
#endif

/// Counts heap allocations and frees on this thread between Arm() and Disarm().
class HeapCounter {
 public:
  HeapCounter() = default;
  HeapCounter(const HeapCounter&) = delete;
  HeapCounter& operator=(const HeapCounter&) = delete;
  ~HeapCounter();

  /// Zeroes this thread's counts and starts counting.
  void Arm();
  /// Stops counting and keeps the counts (read them only after this: a failing assertion
  /// allocates).
  void Disarm();
  [[nodiscard]] long allocations() const { return allocations_; }
  [[nodiscard]] long frees() const { return frees_; }

 private:
  long allocations_ = 0;
  long frees_ = 0;
};

/// The number of heap allocations `f()` makes on this thread.
template <typename F>
long Allocations(F&& f) {
  HeapCounter counter;
  counter.Arm();
  std::forward<F>(f)();
  counter.Disarm();
  return counter.allocations();
}

}  // namespace wbe::test
