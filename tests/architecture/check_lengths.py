#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 surfgrasp contributors
"""Function lengths in src/ and include/ (docs/architecture.md: about 60 lines, 100 at most).

Finds each function body at namespace or class scope (lambdas and local classes count as part of
the function that holds them) and counts its lines, from the line of its opening brace to the
line of its closing one. Prints every function over LIMIT (file, line, length) and exits 1 when
there is one; with --report, also lists the longest and the count over 60.

    check_lengths.py SOURCE_DIR [--limit N] [--report]
"""
import argparse
import re
import sys
from pathlib import Path

SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b")
CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|try)\b")


def strip(text: str) -> str:
    """The text with comments, strings and character literals blanked (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            k = text.find("(", i)
            delim = ")" + text[i + 2:k] + '"'
            j = text.find(delim, k)
            j = n if j < 0 else j + len(delim)
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            # A digit separator (1'000) is not a character literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j + 1, n) - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    # Preprocessor lines (and their continuations) blanked too.
    lines, directive = "".join(out).split("\n"), False
    for k, l in enumerate(lines):
        if directive or l.lstrip().startswith("#"):
            directive = l.rstrip().endswith("\\")
            lines[k] = ""
    return "\n".join(lines)


def functions(text: str):
    """(first line, line count) of each function body at namespace or class scope."""
    code = strip(text)
    stack = []  # "scope" | "function" | "other", with the function's first line
    head_start = 0
    line = 1
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c in ";":
            if not any(k == "function" for k, _ in stack):
                head_start = i + 1
        elif c == "{":
            inside = any(k == "function" for k, _ in stack)
            head = code[head_start:i]
            if inside:
                stack.append(("other", line))
            elif SCOPE.search(head) and "(" not in head.split("=")[0]:
                stack.append(("scope", line))
            elif "(" in head and "=" not in head.replace("==", "").replace("operator=", "") \
                    and not CONTROL.match(head):
                stack.append(("function", line))
            else:
                stack.append(("other", line))
            if not inside:
                head_start = i + 1
        elif c == "}":
            if not stack:
                continue
            kind, start = stack.pop()
            if kind == "function":
                yield start, line - start + 1
            if not any(k == "function" for k, _ in stack):
                head_start = i + 1


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("--limit", type=int, default=100)
    ap.add_argument("--report", action="store_true")
    a = ap.parse_args()
    root = Path(a.root).resolve()
    found = []
    for d in ("src", "include/surfgrasp"):
        for p in sorted((root / d).rglob("*")):
            if p.suffix in (".hpp", ".cpp", ".h"):
                for start, length in functions(p.read_text(encoding="utf-8")):
                    found.append((length, str(p.relative_to(root)), start))
    found.sort(reverse=True)
    over = [f for f in found if f[0] > a.limit]
    for length, path, start in over:
        print(f"{path}:{start}: a function of {length} lines (at most {a.limit})")
    if a.report:
        print(f"{len(found)} functions; {sum(f[0] > 60 for f in found)} over 60 lines; the longest:")
        for length, path, start in found[:15]:
            print(f"  {length:4d}  {path}:{start}")
    if not found:
        print("no function found: is SOURCE_DIR the repository?")
        return 1
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
