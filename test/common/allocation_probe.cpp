#include "allocation_probe.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

// GCC sees the replaced operator new inlined next to free() and warns; the pairing is ours.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_count{0};
std::atomic<std::size_t> g_largest{0};
}  // namespace

namespace tandem::testing {
long allocation_count() {
  return g_count.load();
}
std::size_t largest_allocation() {
  return g_largest.load();
}
void reset_largest_allocation() {
  g_largest = 0;
}
}  // namespace tandem::testing

// The other forms (array, nothrow) forward to these by default.
void* operator new(std::size_t size) {
  g_count.fetch_add(1, std::memory_order_relaxed);
  std::size_t seen = g_largest.load(std::memory_order_relaxed);
  while (size > seen && !g_largest.compare_exchange_weak(seen, size, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
