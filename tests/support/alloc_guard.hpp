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
// Every replaceable form, so that no allocation reaches another allocator's delete (AddressSanitizer
// checks that new and delete pair up).
namespace surfgrasp::test::detail {
inline void* counted_alloc(std::size_t n, std::size_t align) noexcept {
  if (allocation_counting()) ++allocation_counter();
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  return std::aligned_alloc(align, (n + align - 1) / align * align);
}
}  // namespace surfgrasp::test::detail

void* operator new(std::size_t n) {
  if (void* p = surfgrasp::test::detail::counted_alloc(n, 0)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = surfgrasp::test::detail::counted_alloc(n, 0)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  if (void* p = surfgrasp::test::detail::counted_alloc(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  if (void* p = surfgrasp::test::detail::counted_alloc(n, static_cast<std::size_t>(a))) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return surfgrasp::test::detail::counted_alloc(n, 0);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return surfgrasp::test::detail::counted_alloc(n, 0);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return surfgrasp::test::detail::counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return surfgrasp::test::detail::counted_alloc(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
#endif
