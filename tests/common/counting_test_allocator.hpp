// Counts what goes through one of CppUTest's allocators (its new/delete and malloc overloads)
// and forwards to the allocator it replaces: install it with setCurrentNewAllocator() and the
// like, read `count`, restore the previous allocator. The C-level count is alloc_counter.hpp's.
// Header-only, test-only; include it after the other headers, as CppUTest's own.
#pragma once

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

namespace hybridcell::test {

class CountingTestAllocator : public TestMemoryAllocator {
 public:
  explicit CountingTestAllocator(TestMemoryAllocator* real)
      : TestMemoryAllocator(real->name(), real->alloc_name(), real->free_name()), real_(real) {}
  TestMemoryAllocator* actualAllocator() override { return real_->actualAllocator(); }
  char* alloc_memory(size_t size, const char* file, size_t line) override {
    ++count;
    return real_->alloc_memory(size, file, line);
  }
  void free_memory(char* memory, size_t size, const char* file, size_t line) override {
    real_->free_memory(memory, size, file, line);
  }
  TestMemoryAllocator* real_allocator() const { return real_; }
  long count = 0;

 private:
  TestMemoryAllocator* real_;
};

}  // namespace hybridcell::test
