// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once
// Counts heap allocations made through operator new while a guard is alive. Include in exactly
// one translation unit of a test executable with SURFGRASP_ALLOC_GUARD_DEFINE defined: that TU
// replaces the global operator new/delete. Not thread-safe by design: the tests that use it run
// single-threaded.

#include <cstddef>
#include <cstdlib>
#include <new>

namespace surfgrasp::test {

inline std::size_t& allocation_counter() {
  static std::size_t count = 0;
  return count;
}
inline bool& allocation_counting() {
  static bool on = false;
  return on;
}

/// Counts allocations between construction and count().
class AllocGuard {
 public:
  AllocGuard() : start_(allocation_counter()) { allocation_counting() = true; }
  ~AllocGuard() { allocation_counting() = false; }
  AllocGuard(const AllocGuard&) = delete;
  AllocGuard& operator=(const AllocGuard&) = delete;
  std::size_t count() const { return allocation_counter() - start_; }

 private:
  std::size_t start_;
};

}  // namespace surfgrasp::test

#if defined(SURFGRASP_ALLOC_GUARD_DEFINE)
void* operator new(std::size_t n) {
  if (surfgrasp::test::allocation_counting()) ++surfgrasp::test::allocation_counter();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (surfgrasp::test::allocation_counting()) ++surfgrasp::test::allocation_counter();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
