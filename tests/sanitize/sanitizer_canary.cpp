// One deliberate fault for each check the sanitized variants are trusted with. run_variant.sh
// runs the ones of its sanitizer, under the same options and suppressions as the suites, before
// anything else, and fails when a fault goes unreported: a clean sanitized run only means
// something if the same run sees a planted bug.
//
// Usage: sanitizer_canary race|heap-overflow|use-after-free|undefined|leak
// Exit status: 0 when the fault ran unreported (the variant is blind), else the sanitizer's.
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <thread>

namespace {

int counter = 0;  // incremented by two threads without a lock

// noinline and volatile keep the compiler from proving the faults away at -O2.
[[gnu::noinline]] int race() {
  auto bump = [] {
    for (int i = 0; i < 10000; ++i) ++counter;
  };
  std::thread a(bump);
  std::thread b(bump);
  a.join();
  b.join();
  return 0;
}

[[gnu::noinline]] int heap_overflow() {
  volatile std::size_t size = 8;  // unknown to the compiler, so UBSan's object-size check
  char* p = new char[size];        // leaves this one to ASan
  volatile std::size_t index = 8;  // one past the end
  p[index] = 1;
  std::printf("%d\n", p[index]);
  delete[] p;
  return 0;
}

[[gnu::noinline]] int use_after_free() {
  int* p = new int(7);
  int* volatile alias = p;
  delete p;
  std::printf("%d\n", *alias);  // printed, so the read cannot be dropped as dead
  return 0;
}

[[gnu::noinline]] int undefined() {
  volatile int big = std::numeric_limits<int>::max();
  const int sum = big + 1;  // signed overflow
  std::printf("%d\n", sum);
  return 0;
}

void* volatile sink = nullptr;

[[gnu::noinline]] void lose_a_block() {
  sink = std::malloc(64);
  sink = nullptr;  // the only pointer to it is gone
}

[[gnu::noinline]] int leak() {
  lose_a_block();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: sanitizer_canary race|heap-overflow|use-after-free|undefined|leak\n");
    return 2;
  }
  const char* mode = argv[1];
  if (std::strcmp(mode, "race") == 0) return race();
  if (std::strcmp(mode, "heap-overflow") == 0) return heap_overflow();
  if (std::strcmp(mode, "use-after-free") == 0) return use_after_free();
  if (std::strcmp(mode, "undefined") == 0) return undefined();
  if (std::strcmp(mode, "leak") == 0) return leak();
  std::fprintf(stderr, "sanitizer_canary: unknown fault '%s'\n", mode);
  return 2;
}
