#!/usr/bin/env python3
"""Scans the solver core (mpc/) and the generated solver sources for constructs that the
firmware's fixed-memory rules forbid: heap use, heap containers, exceptions, RTTI, and
dynamically sized Eigen types. Comments and string literals are ignored. Exits 1 and lists
every hit when one is found."""

import os
import re
import sys

FORBIDDEN = [
    (r"\bnew\b", "new expression"),
    (r"\bdelete\b", "delete expression"),
    (r"\b(malloc|calloc|realloc|free|alloca)\s*\(", "C heap call"),
    (r"\bstd::(vector|string|function|map|unordered_map|set|list|deque|queue|shared_ptr|unique_ptr)\b",
     "heap-using standard type"),
    (r"\b(make_unique|make_shared)\b", "smart pointer"),
    (r"\b(throw|try|catch)\b", "exception"),
    (r"\b(dynamic_cast|typeid)\b", "RTTI"),
    (r"\bDynamic\b", "dynamically sized Eigen type"),
    (r"\b(MatrixXd|VectorXd|MatrixXf|VectorXf|RowVectorXd|ArrayXd|ArrayXXd)\b", "dynamically sized Eigen type"),
    (r"#\s*include\s*<(vector|string|functional|map|memory|unordered_map|list|deque|iostream)>",
     "heap-using standard header"),
]

# Deleted special members ("= delete;") are not delete expressions.
ALLOWED = [re.compile(r"=\s*delete\s*;")]


def strip_comments_and_strings(text):
    out = []
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            out.append("\n" * text.count("\n", i, n if j < 0 else j))
            i = n if j < 0 else j + 2
        elif text[i] == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            out.append('""')
            i = j + 1
        elif text[i] == "'":
            j = i + 1
            while j < n and text[j] != "'":
                j += 2 if text[j] == "\\" else 1
            out.append("' '")
            i = j + 1
        else:
            out.append(text[i])
            i += 1
    return "".join(out)


def files_under(paths):
    for path in paths:
        if os.path.isdir(path):
            for root, _dirs, names in os.walk(path):
                for name in sorted(names):
                    if name.endswith((".hpp", ".cpp", ".h", ".cc")):
                        yield os.path.join(root, name)
        else:
            yield path


def main(paths):
    hits = []
    scanned = 0
    for path in files_under(paths):
        scanned += 1
        with open(path, "r", encoding="utf-8") as f:
            code = strip_comments_and_strings(f.read())
        for lineno, line in enumerate(code.splitlines(), 1):
            if any(a.search(line) for a in ALLOWED):
                continue
            for pattern, what in FORBIDDEN:
                if re.search(pattern, line):
                    hits.append("%s:%d: %s: %s" % (path, lineno, what, line.strip()))
    for h in hits:
        print(h)
    print("%d files scanned, %d forbidden constructs" % (scanned, len(hits)))
    return 1 if hits or scanned == 0 else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
