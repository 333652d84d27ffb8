// The counting allocator hooks of alloc_counter.hpp: glibc's malloc family interposed for the
// whole executable, or the sanitizers' allocation hook where they own malloc. A suite gets them by
// linking hc_test_alloc and using CountAllocations (which pulls this object in).
#include "alloc_counter.hpp"

#include <atomic>
#include <cstdlib>

namespace hybridcell::test {
namespace {

enum : int { kOff = 0, kThisThread = 1, kAllThreads = 2 };
std::atomic<int> g_mode{kOff};
std::atomic<long> g_count{0};
thread_local bool t_counted = false;  // the thread of a kThisThread counter

void count_one() {
  const int mode = g_mode.load(std::memory_order_relaxed);
  if (mode == kAllThreads || (mode == kThisThread && t_counted)) {
    g_count.fetch_add(1, std::memory_order_relaxed);
  }
}

}  // namespace

CountAllocations::CountAllocations(CountedThreads threads) {
  g_count.store(0);
  t_counted = threads == CountedThreads::kThis;
  g_mode.store(threads == CountedThreads::kAll ? kAllThreads : kThisThread);
}

CountAllocations::~CountAllocations() { stop(); }

void CountAllocations::stop() {
  if (!counting_) return;
  g_mode.store(kOff);
  t_counted = false;
  total_ = g_count.load();
  counting_ = false;
}

long CountAllocations::count() const { return counting_ ? g_count.load() : total_; }

}  // namespace hybridcell::test

// NOLINTBEGIN(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp,readability-identifier-naming)
#if HC_TEST_COUNT_ALLOCATIONS
// glibc's own allocator entry points, which the interposed family forwards to.
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

extern "C" void* malloc(std::size_t n) {
  hybridcell::test::count_one();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t size) {
  hybridcell::test::count_one();
  return __libc_calloc(n, size);
}
extern "C" void* realloc(void* p, std::size_t n) {
  hybridcell::test::count_one();
  return __libc_realloc(p, n);
}
#else
// From the sanitizers' allocator interface (sanitizer/allocator_interface.h, not shipped with
// g++ 12). An interposer compiled with TSan would even run before TSan's runtime is up.
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*,
                                                                             std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void count_malloc(const volatile void*, std::size_t) { hybridcell::test::count_one(); }
void ignore_free(const volatile void*) {}
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(count_malloc, ignore_free);
}  // namespace
#endif
// NOLINTEND(bugprone-reserved-identifier,cert-dcl37-c,cert-dcl51-cpp,readability-identifier-naming)
