#!/usr/bin/env python3
"""Compare the CSVs of two sweep output folders cell by cell, in standard errors.

    python3 bench/compare_csv.py BASELINE_DIR NEW_DIR

For every CSV present in both folders: identical bytes, or per changed numeric cell
`mean_X` the move |new - old| in units of the pair's standard error
sqrt(se_old^2 + se_new^2) (`se_X` columns; a cell without an `se_` partner is
reported in absolute terms). Prints how many cells moved and the largest move.
Standard library only.
"""
import csv
import math
import os
import sys


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main(base, new):
    worst_all = 0.0
    for name in sorted(os.listdir(base)):
        if not name.endswith(".csv") or not os.path.exists(os.path.join(new, name)):
            continue
        a_path, b_path = os.path.join(base, name), os.path.join(new, name)
        if open(a_path, "rb").read() == open(b_path, "rb").read():
            print(f"{name}: byte-identical")
            continue
        a, b = rows(a_path), rows(b_path)
        if len(a) != len(b) or (a and a[0].keys() != b[0].keys()):
            print(f"{name}: DIFFERENT SHAPE ({len(a)} vs {len(b)} rows)")
            continue
        cells = moved = 0
        worst, worst_at, other = 0.0, None, 0
        for i, (ra, rb) in enumerate(zip(a, b)):
            for key in ra:
                if ra[key] == rb[key]:
                    continue
                try:
                    va, vb = float(ra[key]), float(rb[key])
                except ValueError:
                    print(f"{name}: row {i} {key}: {ra[key]!r} -> {rb[key]!r}")
                    continue
                cells += 1
                se_key = "se_" + key[5:] if key.startswith("mean_") else None
                if se_key and se_key in ra:
                    se = math.hypot(float(ra[se_key]), float(rb[se_key]))
                    z = abs(va - vb) / se if se > 0 else math.inf
                    moved += 1
                    if z > worst:
                        worst, worst_at = z, (i, key, va, vb)
                else:
                    other += 1
        print(
            f"{name}: {cells} numeric cells differ, {moved} of them means with a standard error; "
            f"largest move {worst:.2f} SE" + (f" (row {worst_at[0]}, {worst_at[1]}: {worst_at[2]} -> {worst_at[3]})" if worst_at else "")
            + (f"; {other} other cells (standard errors, counts) differ" if other else "")
        )
        worst_all = max(worst_all, worst)
    print(f"largest move overall: {worst_all:.2f} SE")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
