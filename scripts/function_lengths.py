#!/usr/bin/env python3
"""Lists the C++ functions longer than a limit, so that a long function that
hides its stages is found by a check rather than by a reader.

    scripts/function_lengths.py                 # src/ and apps/, over 80 lines
    scripts/function_lengths.py --max 60 src/optim
    scripts/function_lengths.py --check         # exit 1 when any is over the limit
    scripts/function_lengths.py --check --allow scripts/function_lengths.allow

A function's length is the count of lines from the first line of its
declaration (its template<...> line, return type or name) to its closing brace.
Functions are found by brace matching on the text with comments, string and
character literals and preprocessor lines removed: a block at namespace or class
scope whose header ends in ')' (with const, noexcept, override, a trailing
return type or a constructor's initialiser list after it) is a function;
lambdas and local classes count towards the function that holds them. Tables
of data (initialisers such as `const X table[] = {...}`) are not functions and
are not counted. Tests (*_test.cpp) and micro-benchmarks (*_benchmark.cpp) are
left out unless --tests is given: their cases are lists of statements, not
stages. An --allow file names functions that may stay over the limit for now,
one `path name` a line (`#` starts a comment); --check reports them without
failing, and names an entry that is no longer over the limit so that it is
removed. Python 3 standard library only.
"""

import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXTENSIONS = (".cpp", ".hpp", ".h", ".cc", ".cxx")

# What may stand between a function's ')' and its '{'.
FUNCTION_TAIL = re.compile(
    r"\)\s*(?:const|noexcept(?:\s*\([^()]*\))?|override|final|mutable|&&|&|"
    r"->\s*[\w:<>,\s*&\[\]]+|requires\s+[^{;]+|\s)*$")
# A constructor's ') : member_(...)' initialiser list.
INIT_LIST = re.compile(r"\)\s*(?:noexcept\s*)?:[^:]")
CONTROL = re.compile(r"^(?:if|for|while|switch|catch|do|else)\b")
SCOPE = re.compile(r"\b(?:namespace|class|struct|union|extern)\b")
ENUM = re.compile(r"\benum\b")


def strip_code(text):
    """The text with comments, literals and preprocessor lines blanked out
    (newlines kept, so that offsets keep their line numbers)."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#" :
            j = i
            while j < n:  # the directive with its continuation lines
                k = text.find("\n", j)
                if k < 0:
                    k = n
                if k > 0 and text[k - 1] == "\\":
                    j = k + 1
                    continue
                break
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
            continue
        if c in " \t":
            out.append(c)
            i += 1
            continue
        line_start = c == "\n"
        if text.startswith("//", i):
            k = text.find("\n", i)
            k = n if k < 0 else k
            out.append(" " * (k - i))
            i = k
        elif text.startswith("/*", i):
            k = text.find("*/", i + 2)
            k = n if k < 0 else k + 2
            out.append(re.sub(r"[^\n]", " ", text[i:k]))
            i = k
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            k = n if end < 0 else end + len(m.group(1)) + 2
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:k]))
            i = k
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # digit separator 1'000
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def matching_brace(code, i):
    """The offset of the '}' that closes the '{' at offset i."""
    depth = 0
    for j in range(i, len(code)):
        if code[j] == "{":
            depth += 1
        elif code[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(code) - 1


def function_name(header):
    """The qualified name before the parameter list of a function header."""
    depth = 0
    for j in range(len(header) - 1, -1, -1):
        if header[j] == ")":
            depth += 1
        elif header[j] == "(":
            depth -= 1
            if depth == 0:
                if header[:j].rstrip().endswith("]"):  # a lambda: name what it is assigned to
                    m = re.search(r"([\w:]+)\s*=\s*\[[^\]]*\]\s*$", header[:j])
                    return (m.group(1) if m else "lambda")
                m = re.search(r"(operator\s*(?:\(\)|[^\w\s(]+)|[~\w:]+(?:<[^<>]*>)?)\s*$", header[:j])
                if m and not CONTROL.match(m.group(1)):
                    return m.group(1).strip()
    return None


def functions(code):
    """(first line, last line, name) of every function at namespace or class scope."""
    found = []
    starts = [0]  # offsets where the current scope's statements may begin

    def scan(begin, end):
        i = begin
        stmt = begin
        while i < end:
            c = code[i]
            if c in ";}":
                stmt = i + 1
            elif c == "{":
                header = code[stmt:i]
                flat = " ".join(header.split())
                if INIT_LIST.search(flat) and not FUNCTION_TAIL.search(flat) and re.search(r"[\w>]\s*$", flat):
                    i = matching_brace(code, i) + 1  # a member's brace initialiser
                    continue
                close = matching_brace(code, i)
                init = INIT_LIST.search(flat)
                if FUNCTION_TAIL.search(flat) or init:
                    name = function_name(flat[:init.start() + 1] if init else flat)
                    if name:
                        first = stmt + len(header) - len(header.lstrip())
                        found.append((code.count("\n", 0, first) + 1,
                                      code.count("\n", 0, close) + 1, name))
                elif SCOPE.search(flat) and not ENUM.search(flat) and "=" not in flat:
                    scan(i + 1, close)  # namespace or class body
                i = close + 1
                stmt = i
                continue
            i += 1

    scan(0, len(code))
    return found


def sources(paths, tests):
    for path in paths:
        if os.path.isfile(path):
            yield path
            continue
        for folder, dirs, files in os.walk(path):
            dirs[:] = sorted(d for d in dirs if not d.startswith(".") and d != "build")
            for f in sorted(files):
                if not f.endswith(EXTENSIONS):
                    continue
                if not tests and re.search(r"_(test|benchmark)\.cpp$", f):
                    continue
                yield os.path.join(folder, f)


def read_allow(path):
    try:
        with open(path, encoding="utf-8") as f:
            lines = [l.split("#", 1)[0].split() for l in f]
    except OSError as e:
        sys.exit("function_lengths.py: error: %s: %s" % (path, e.strerror))
    bad = [l for l in lines if l and len(l) != 2]
    if bad:
        sys.exit("function_lengths.py: error: %s: '%s' is not `path name`" % (path, " ".join(bad[0])))
    return {(l[0], l[1]) for l in lines if l}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("paths", nargs="*", help="files or folders (default: src and apps)")
    parser.add_argument("--max", type=int, default=80, help="the longest a function may be, lines (default 80)")
    parser.add_argument("--check", action="store_true", help="exit 1 when any function is longer than --max")
    parser.add_argument("--allow", help="file of `path name` lines that --check lets pass")
    parser.add_argument("--tests", action="store_true", help="include *_test.cpp and *_benchmark.cpp")
    args = parser.parse_args()
    if args.max < 1:
        sys.exit("function_lengths.py: error: --max must be at least 1")
    paths = args.paths or [os.path.join(ROOT, "src"), os.path.join(ROOT, "apps")]
    rows = []
    for path in sources(paths, args.tests):
        try:
            with open(path, encoding="utf-8") as f:
                code = strip_code(f.read())
        except OSError as e:
            sys.exit("function_lengths.py: error: %s: %s" % (path, e.strerror))
        for first, last, name in functions(code):
            length = last - first + 1
            if length > args.max:
                rows.append((length, os.path.relpath(path, ROOT), first, name))
    allowed = read_allow(args.allow) if args.allow else set()
    for length, path, line, name in sorted(rows, reverse=True):
        note = "  (allowed for now)" if (path, name) in allowed else ""
        print("%4d  %s:%d  %s%s" % (length, path, line, name, note))
    for path, name in sorted(allowed - {(p, n) for _, p, _, n in rows}):
        print("function_lengths.py: %s %s is allowed but not over %d lines: remove it from %s"
              % (path, name, args.max, args.allow))
    rows = [r for r in rows if (r[1], r[3]) not in allowed]
    if args.check and rows:
        print("function_lengths.py: %d function(s) over %d lines: split them into named steps"
              % (len(rows), args.max), file=sys.stderr)
        return 1
    if not rows:
        print("function_lengths.py: no function over %d lines%s" % (
            args.max, " but the %d allowed for now" % len(allowed) if allowed else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
