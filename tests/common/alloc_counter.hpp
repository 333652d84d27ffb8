// Counting allocations in tests, for the proofs that a cyclic path allocates nothing.
//
// CountAllocations counts C-level allocations (malloc, calloc, realloc; operator new and the
// libraries' own allocations arrive there too) while it is alive, made by the calling thread
// (the default: a simulator serving in the background does not disturb the count) or by every
// thread. A plain build interposes glibc's malloc family for the whole executable (the suite
// links hc_test_alloc); under AddressSanitizer or ThreadSanitizer, which own malloc, the
// sanitizer's allocation hook counts instead. One CountAllocations at a time.
//
// CppUTest's own allocators are counted by counting_test_allocator.hpp.
//
// Test-only; glibc.
#pragma once

#include <cstddef>

// Under the sanitizers the counts come from their hook; the suites that compare a this-thread
// count with zero only where malloc is interposed check kCountingAllocations.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HC_TEST_COUNT_ALLOCATIONS 0
#else
#define HC_TEST_COUNT_ALLOCATIONS 1
#endif

namespace hybridcell::test {

// True where glibc's malloc family is interposed (not under ASan or TSan).
inline constexpr bool kCountingAllocations = HC_TEST_COUNT_ALLOCATIONS != 0;

enum class CountedThreads { kThis, kAll };

class CountAllocations {
 public:
  explicit CountAllocations(CountedThreads threads = CountedThreads::kThis);
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  long count() const;  // allocations counted since construction
  void stop();         // ends counting before the destructor; count() keeps the total

 private:
  bool counting_ = true;
  long total_ = 0;
};

}  // namespace hybridcell::test
