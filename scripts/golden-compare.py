#!/usr/bin/env python3
"""Compares two property-runner golden records (vfix_property_runner --golden FILE) exactly:
words that are not numbers must be identical; numbers must agree to --tol (absolute, scaled by
max(1, |value|)). Prints how many numbers differ at all and the largest difference; exit 1 on
the first mismatch beyond the tolerance, 0 otherwise. Trajectory CSVs: golden-compare-csv.py.

    scripts/golden-compare.py OLD NEW [--tol 1e-12]
"""
import argparse
import math
import sys


def number(word):
    try:
        return float(word)
    except ValueError:
        return None


def compare(old_path, new_path, tol):
    differing = 0
    worst = 0.0
    numbers = 0
    with open(old_path) as fo, open(new_path) as fn:
        for line_no, (lo, ln) in enumerate(zip(fo, fn), start=1):
            wo = lo.split()
            wn = ln.split()
            if len(wo) != len(wn):
                return f"{new_path}:{line_no}: {len(wn)} fields, expected {len(wo)}", differing, worst, numbers
            for a, b in zip(wo, wn):
                x, y = number(a), number(b)
                if x is None or y is None:
                    if a != b:
                        return f"{new_path}:{line_no}: '{b}', expected '{a}'", differing, worst, numbers
                    continue
                numbers += 1
                if a == b or (math.isnan(x) and math.isnan(y)):
                    continue
                differing += 1
                d = abs(x - y) / max(1.0, abs(x)) if math.isfinite(x) and math.isfinite(y) else math.inf
                worst = max(worst, d)
                if d > tol:
                    return f"{new_path}:{line_no}: {b}, expected {a} (difference {d:.3g})", differing, worst, numbers
        if fo.readline() or fn.readline():
            return f"{new_path}: line count differs from {old_path}", differing, worst, numbers
    return None, differing, worst, numbers


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--tol", type=float, default=1e-12)
    args = ap.parse_args()
    error, differing, worst, numbers = compare(args.old, args.new, args.tol)
    print(f"{args.new}: {numbers} numbers, {differing} not bit-identical, largest relative difference {worst:.3g}")
    if error:
        print("MISMATCH " + error)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
