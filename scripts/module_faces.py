#!/usr/bin/env python3
"""Checks that modules use only what another module offers: a header under
src/<module>/detail/ is that module's own, so no file outside src/<module>/
includes it, and no public header (one outside a detail/ folder) includes a
detail header of another module.

    scripts/module_faces.py            # list the violations
    scripts/module_faces.py --check    # exit 1 when there is one

Python 3 standard library only.
"""

import argparse
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def module_of(rel):
    """The module of a path under src/ (src/optim/x.cpp -> optim), or None."""
    parts = rel.split("/")
    return parts[1] if len(parts) > 2 and parts[0] == "src" else None


def violations():
    out = []
    for base in ("src", "apps"):
        for folder, dirs, files in os.walk(os.path.join(ROOT, base)):
            dirs.sort()
            for f in sorted(files):
                if not f.endswith((".cpp", ".hpp", ".h", ".in")):
                    continue
                path = os.path.join(folder, f)
                rel = os.path.relpath(path, ROOT).replace(os.sep, "/")
                with open(path, encoding="utf-8") as fh:
                    text = fh.read()
                mine = module_of(rel)
                for inc in INCLUDE.findall(text):
                    parts = inc.split("/")
                    if len(parts) < 3 or parts[1] != "detail":
                        continue
                    owner = parts[0]
                    if owner != mine:
                        out.append("%s includes %s, internal to %s" % (rel, inc, owner))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 on a violation")
    args = parser.parse_args()
    found = violations()
    for v in found:
        print(v)
    if not found:
        print("module_faces.py: every module uses only what the others offer")
    return 1 if args.check and found else 0


if __name__ == "__main__":
    sys.exit(main())
