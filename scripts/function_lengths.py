#!/usr/bin/env python3
"""Lists C++ function bodies longer than a limit (default 150 lines).

    scripts/function_lengths.py [--max N] DIR...

A body is a brace block that opens after ')' (optionally followed by const, override, noexcept,
a trailing return type or a constructor's initialiser list) outside any other function body; its
length counts the lines from the signature's line to the closing brace. Comments, strings and
character literals are skipped. Exit 1 when a body is over the limit, so CI can keep the rule.
"""
import os
import re
import sys


def strip(text):
    """Comments and literals blanked out (newlines kept, so line numbers stay)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


BODY_BEFORE = re.compile(r"(\)\s*(const|override|noexcept|final|mutable|\s)*(->\s*[\w:<>,\s*&]+)?|\)\s*:\s*[^;{}]*\)|\)\s*:\s*[^;{}]*\})\s*$")


def functions(path):
    text = strip(open(path, encoding="utf-8", errors="replace").read())
    depth, start, start_depth, results = 0, None, 0, []
    for i, c in enumerate(text):
        if c == "{":
            if start is None:
                head = text[max(0, i - 400):i]
                if BODY_BEFORE.search(head) and not re.search(r"(=|\breturn)\s*$", head):
                    # The signature's line: back to the line holding the matching '('.
                    j, level = i - 1, 0
                    k = head.rfind(")")
                    pos = max(0, i - 400) + k
                    while pos >= 0:
                        if text[pos] == ")":
                            level += 1
                        elif text[pos] == "(":
                            level -= 1
                            if level == 0:
                                break
                        pos -= 1
                    start, start_depth = text.count("\n", 0, max(pos, 0)) + 1, depth
            depth += 1
        elif c == "}":
            depth -= 1
            if start is not None and depth == start_depth:
                end = text.count("\n", 0, i) + 1
                results.append((start, end))
                start = None
    return results


def main(argv):
    limit = 150
    if len(argv) > 2 and argv[1] == "--max":
        limit = int(argv[2])
        argv = argv[2:]
    over = []
    for root in argv[1:]:
        for dirpath, _, names in os.walk(root):
            for name in sorted(names):
                if name.endswith((".cpp", ".h", ".cc")):
                    path = os.path.join(dirpath, name)
                    for s, e in functions(path):
                        if e - s + 1 > limit:
                            over.append((e - s + 1, path, s))
    for length, path, line in sorted(over, reverse=True):
        print(f"{path}:{line}: {length} lines")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
