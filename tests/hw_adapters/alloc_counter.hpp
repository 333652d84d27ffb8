// Counts heap allocations made by the calling thread while a CountAllocations is alive, by
// interposing malloc/calloc/realloc for the whole test executable (glibc's __libc_* do the
// work). Include from exactly one translation unit of a suite. Other threads are not counted,
// so a simulator serving in the background does not disturb the count.
#pragma once

#include <cstddef>

// AddressSanitizer and ThreadSanitizer own malloc themselves (an interposer would also run
// before TSan's runtime is up); under them the counter is off (kCountingAllocations false) and
// the allocation assertions are skipped.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HC_TEST_COUNT_ALLOCATIONS 0
#else
#define HC_TEST_COUNT_ALLOCATIONS 1
#endif

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
}

namespace hybridcell::test {
inline constexpr bool kCountingAllocations = HC_TEST_COUNT_ALLOCATIONS != 0;
inline thread_local bool t_counting = false;
inline thread_local long t_allocations = 0;

struct CountAllocations {
  CountAllocations() {
    t_allocations = 0;
    t_counting = true;
  }
  ~CountAllocations() { t_counting = false; }
  long count() const { return t_allocations; }
};
}  // namespace hybridcell::test

#if HC_TEST_COUNT_ALLOCATIONS
extern "C" void* malloc(std::size_t n) {
  if (hybridcell::test::t_counting) ++hybridcell::test::t_allocations;
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  if (hybridcell::test::t_counting) ++hybridcell::test::t_allocations;
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (hybridcell::test::t_counting) ++hybridcell::test::t_allocations;
  return __libc_realloc(p, n);
}
#endif
