#!/usr/bin/env python3
"""The libraries in lib/ are layers, bottom to top in lib/CMakeLists.txt's order: a folder includes only
headers of its own and of the folders before it, so that no arrow runs back up (docs/reference.md, "Layout").
Prints every include that breaks it and exits 1; standard library only."""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LIB = os.path.join(ROOT, "lib")


def main():
    cmake = open(os.path.join(LIB, "CMakeLists.txt")).read()
    order = re.findall(r"add_subdirectory\((\w+)\)", cmake)
    folders = sorted(d for d in os.listdir(LIB) if os.path.isdir(os.path.join(LIB, d)))
    missing = set(folders) - set(order)
    if missing:
        print(f"FAIL: lib/ folders not in lib/CMakeLists.txt's order: {sorted(missing)}")
        return 1
    rank = {name: i for i, name in enumerate(order)}
    bad = []
    for folder in order:
        for name in sorted(os.listdir(os.path.join(LIB, folder))):
            if not name.endswith((".h", ".cpp")):
                continue
            path = os.path.join(LIB, folder, name)
            for number, line in enumerate(open(path), 1):
                m = re.match(r'\s*#include "(\w+)/', line)
                if m and m.group(1) in rank and rank[m.group(1)] > rank[folder]:
                    bad.append(f"lib/{folder}/{name}:{number}: includes {m.group(1)}/, a layer above {folder}")
    for b in bad:
        print("FAIL:", b)
    if not bad:
        print(f"layers in order: {' < '.join(order)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
