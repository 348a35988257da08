// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 surfgrasp contributors
#pragma once

/// @file
/// SURFGRASP_ASSERT: contract checks, on in Debug builds and in the tests
/// (SURFGRASP_ENABLE_ASSERTS), off otherwise. The default handler prints the failed condition
/// with fputs and aborts; define SURFGRASP_CUSTOM_ASSERT_HANDLER to route failures to a
/// `surfgrasp::assert_failed` that you link yourself.

#include <cstdio>
#include <cstdlib>

namespace surfgrasp {

#if defined(SURFGRASP_CUSTOM_ASSERT_HANDLER)
/// User-provided handler (declared here, defined by the user).
[[noreturn]] void assert_failed(const char* expr, const char* file, int line);
#else
namespace detail {
[[noreturn, gnu::cold, gnu::noinline]] inline void assert_failed(const char* expr, const char* file, int line) {
  char line_buf[16];
  std::snprintf(line_buf, sizeof line_buf, "%d", line);
  std::fputs("surfgrasp: assertion failed: ", stderr);
  std::fputs(expr, stderr);
  std::fputs(" at ", stderr);
  std::fputs(file, stderr);
  std::fputs(":", stderr);
  std::fputs(line_buf, stderr);
  std::fputs("\n", stderr);
  std::abort();
}
}  // namespace detail
using detail::assert_failed;
#endif

}  // namespace surfgrasp

#if !defined(NDEBUG) || defined(SURFGRASP_ENABLE_ASSERTS)
#define SURFGRASP_ASSERT(cond) \
  ((cond) ? static_cast<void>(0) : ::surfgrasp::assert_failed(#cond, __FILE__, __LINE__))
#else
#define SURFGRASP_ASSERT(cond) static_cast<void>(0)
#endif
