#!/usr/bin/python3
"""The longest functions of the C++ tree: every function (and lambda outside a function) longer
than --max lines, from its signature's first line to its closing brace; exits 1 when there is one.

  scripts/function_lengths.py [--max 60] [--top N] [PATH ...]   (default: src include)

It reads the code as clang-format writes it (.clang-format): a function body's brace follows a
space (`) {`, `const {`), a braced initializer's follows its name (`x_{0}`), so it needs no
compiler. Comments, strings and preprocessor lines are skipped.
"""
import argparse
import os
import re
import subprocess
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCOPE_WORDS = re.compile(r"\b(namespace|class|struct|union|enum|extern)\b")


def code_only(text):
    """`text` with comments, string and character literals and preprocessor lines blanked, line
    breaks kept (so line numbers stay)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c == "/" and text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
        elif c == "/" and text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        elif c == "#" and text[text.rfind("\n", 0, i) + 1:i].strip() == "":
            j = i
            while True:  # a directive goes on over escaped line ends
                k = text.find("\n", j)
                if k < 0 or not text[j:k].rstrip().endswith("\\"):
                    break
                out.append("\n")
                j = k + 1
            i = n if k < 0 else k
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(first line, last line, signature) of every function outside another function."""
    text = code_only(open(path, encoding="utf-8", errors="replace").read())
    found, stack = [], []  # stack: "scope", "function" or "block" per open brace
    line, start_line, preceding, parens = 1, None, "", 0
    for i, c in enumerate(text):
        if c == "\n":
            line += 1
        in_function = "function" in stack
        if not in_function and not c.isspace() and start_line is None and c not in ";{}":
            start_line = line
        if c == "(":
            parens += 1
        elif c == ")":
            parens -= 1
        if c == "{":
            glued = i > 0 and (text[i - 1].isalnum() or text[i - 1] in "_>")
            if in_function or parens > 0 or glued:
                kind = "block"
            elif SCOPE_WORDS.search(preceding) and "(" not in preceding:
                kind = "scope"
            elif ")" in preceding:
                kind = "function"
                found.append([start_line or line, None, " ".join(preceding.split())])
            else:
                kind = "block"
            stack.append(kind)
            if not in_function:
                preceding, start_line = "", None
        elif c == "}":
            kind = stack.pop() if stack else "block"
            if kind == "function":
                found[-1][1] = line
            if not in_function or kind == "function":
                preceding, start_line = "", None
        elif c == ";" and not in_function and parens == 0:
            preceding, start_line = "", None
        elif not in_function:
            preceding += c
    return [tuple(f) for f in found if f[1] is not None]


def cxx_files(paths):
    listed = subprocess.run(["git", "ls-files", "--", *paths], cwd=REPO, capture_output=True, text=True, check=True)
    return [f for f in listed.stdout.split() if f.endswith((".cpp", ".h"))]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--max", type=int, default=60)
    parser.add_argument("--top", type=int, default=0, help="also list the N longest")
    parser.add_argument("paths", nargs="*", default=["src", "include"])
    args = parser.parse_args()
    rows = []
    for f in cxx_files(args.paths):
        for first, last, signature in functions(os.path.join(REPO, f)):
            rows.append((last - first + 1, f, first, signature[:100]))
    rows.sort(key=lambda r: -r[0])
    for length, f, first, signature in rows[:args.top]:
        print("%4d  %s:%d  %s" % (length, f, first, signature))
    over = [r for r in rows if r[0] > args.max]
    if over:
        print("function_lengths: %d function(s) over %d lines:" % (len(over), args.max))
        for length, f, first, signature in over:
            print("  %s:%d  %d lines  %s" % (f, first, length, signature))
        return 1
    print("function_lengths: %d functions in %d files, none over %d lines" % (len(rows), len(cxx_files(args.paths)), args.max))
    return 0


if __name__ == "__main__":
    sys.exit(main())
