#pragma once
// Counts heap allocations of a test program: it replaces the global operator new / delete.
// Include it in exactly ONE translation unit of a test executable (the replacement functions
// are ordinary definitions, which the language requires: they cannot be inline), then read
// navmc::test::allocations() before and after the code that must not allocate.

#include <atomic>
#include <cstdlib>
#include <new>

namespace navmc::test {
inline std::atomic<long long> g_allocations{0};
/// Allocations so far in this program.
inline long long allocations() { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace navmc::test

void* operator new(std::size_t n) {
  navmc::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
