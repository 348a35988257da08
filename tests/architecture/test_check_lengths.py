#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""check_lengths.py measures what it claims: functions at namespace and class scope, with their
lambdas and local classes, and nothing else (scopes, initialisers, directives, comments, strings)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import check_lengths  # noqa: E402

SOURCE = r'''#include <vector>
#define TWICE(x) (2 * (x))
namespace a {
namespace {
struct S {
  int f() const {
    return 1;
  }
};
}  // namespace
const int table[] = {1, 2, 3};
template <class T>
T g(T x) noexcept {
  auto l = [](int y) {
    if (y) { return "{"; }
    return "}";  // }
  };
  struct Local { int h() { return 0; } };
  /* { */
  return x;
}
enum class E { one, two };
}  // namespace a
'''


def main() -> int:
    got = list(check_lengths.functions(SOURCE))
    want = [(6, 3), (13, 9)]
    if got != want:
        print(f"functions found: {got}, expected {want}")
        return 1
    print("ok:", got)
    return 0


if __name__ == "__main__":
    sys.exit(main())
