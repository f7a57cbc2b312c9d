#!/usr/bin/env python3
"""Fails when a statement of the C++ sources makes two random draws whose order C++ leaves
unspecified, e.g. Vec2(n(rng), n(rng)) (GCC draws y first, clang x: the run would depend on the
compiler). Such draws go through drawVec2 (model/include/ferro/model/random_draws.hpp) or
separate statements. Usage: check_draw_order.py SOURCE_DIR (the C++ files git tracks there), or
check_draw_order.py --files FILE... (tests/support/unsequenced_draws.txt shows it catches them)"""
import os
import re
import subprocess
import sys

# A draw: a call on a generator named like one (rng, rng_, floor_rng, random_, engine_), or
# OpenCV's cv::RNG methods.
DRAW = re.compile(r"\b\w+\((?:\w*rng\w*|random_|engine_?)\)|\.gaussian\(|\.uniform\(")
STATEMENT = re.compile(r"[^;{}]*;")


def main(argv):
    if len(argv) > 2 and argv[1] == "--files":
        root, files = ".", argv[2:]
    else:
        root = argv[1]
        files = subprocess.check_output(["git", "-C", root, "ls-files", "*.cpp", "*.hpp"], text=True).split()
    found = []
    for name in files:
        with open(os.path.join(root, name), encoding="utf-8") as source:
            # Comments blanked out, lines kept: a comment may name a draw.
            text = re.sub(r"//[^\n]*", "", source.read())
        for m in STATEMENT.finditer(text):
            statement = m.group(0)
            # C++17 sequences the right of an assignment before its left: `a[i(rng)] ^= f(rng)` is fine.
            parts = re.split(r"(?<![=!<>])[-+*/%^|&]?=(?!=)", statement, maxsplit=1)
            if any(len(DRAW.findall(part)) >= 2 for part in parts):
                line = text.count("\n", 0, m.start() + len(statement) - len(statement.lstrip())) + 1
                found.append(f"{name}:{line}: {' '.join(statement.split())[:120]}")
    for f in found:
        print(f"two draws in one statement, their order unspecified: {f}")
    if found:
        print("sequence them (ferro/model/random_draws.hpp: drawVec2, or one draw per statement)")
        return 1
    print(f"check_draw_order.py: {len(files)} files, every draw sequenced")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
