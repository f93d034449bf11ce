#!/usr/bin/env python3
"""Compares two trajectory CSVs column by column, by name, with an RFC 4180 reader: the
columns of OLD must all be in NEW with the same words and numbers (to --tol, relative to
max(1, |value|)); timing columns (solve_us, cycle_us) are skipped, and columns only NEW has
are listed. Exit 1 on the first mismatch.

    scripts/golden-compare-csv.py OLD NEW [--tol 0]
"""
import argparse
import csv
import math
import sys

TIMING = {"solve_us", "cycle_us"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--tol", type=float, default=0.0)
    args = ap.parse_args()
    with open(args.old, newline="") as fo, open(args.new, newline="") as fn:
        old, new = csv.reader(fo), csv.reader(fn)
        ho, hn = next(old), next(new)
        missing = [c for c in ho if c not in hn]
        if missing:
            print(f"MISMATCH {args.new}: columns missing: {missing}")
            return 1
        pick = [(i, hn.index(c)) for i, c in enumerate(ho) if c not in TIMING]
        rows = numbers = differing = 0
        worst = 0.0
        columns_differing = set()
        for line, (ro, rn) in enumerate(zip(old, new), start=2):
            rows += 1
            for i, j in pick:
                a, b = ro[i], rn[j]
                if a == b:
                    numbers += 1
                    continue
                try:
                    x, y = float(a), float(b)
                except ValueError:
                    print(f"MISMATCH {args.new}:{line}: {ho[i]} '{b}', expected '{a}'")
                    return 1
                numbers += 1
                differing += 1
                columns_differing.add(ho[i])
                d = abs(x - y) / max(1.0, abs(x)) if math.isfinite(x) and math.isfinite(y) else math.inf
                worst = max(worst, d)
                if d > args.tol:
                    print(f"MISMATCH {args.new}:{line}: {ho[i]} {b}, expected {a} (difference {d:.3g})")
                    return 1
        if next(old, None) is not None or next(new, None) is not None:
            print(f"MISMATCH {args.new}: the row count differs")
            return 1
    extra = [c for c in hn if c not in ho]
    print(f"{args.new}: {rows} rows, {numbers} cells compared ({', '.join(sorted(TIMING))} skipped), "
          f"{differing} not identical (in {sorted(columns_differing)}), largest relative difference {worst:.3g}; "
          f"new columns: {extra}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
