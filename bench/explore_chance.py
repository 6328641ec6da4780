#!/usr/bin/env python3
"""How often the exploration experiment's accuracy check fails by chance, and
where a policy lies against random's error-vs-contacts curve.

Standard library only. Reads the `results.csv` of exploration sweep folders
(`cargo xtask sweep palpation --seed N --out DIR`, or any `Explore(...)` config).

    python3 bench/explore_chance.py chance DIR...
        The shipped check "as accurate as random at every threshold (within 2 SE)"
        (crates/abp-experiment/src/experiments/explore/checks.rs: the policy fails
        at threshold t when its error exceeds random's by more than 2 SE of the
        difference) applied to pairs that are random by construction:
        random of run i (as the policy) against random of run j (as the
        reference) for the disjoint pairs (DIR1, DIR2), (DIR3, DIR4), ... and
        for every ordered pair of distinct runs (not independent: the same
        fraction, a smoother distribution), and every other policy of each
        run against that run's random (e.g. intrinsic, random without repeats).

    python3 bench/explore_chance.py compare DIR...
        Per run and policy: the failing thresholds, the contacts ratio at the
        top threshold, and at chosen thresholds the policy's error against
        random's error at the same mean contacts (random's curve interpolated
        linearly in contacts between its thresholds).
"""

import csv
import itertools
import math
import os
import sys
from collections import Counter, defaultdict


def read(folder):
    """{policy: [(theta, contacts, err, se_err)]} sorted by theta."""
    rows = defaultdict(list)
    with open(os.path.join(folder, "results.csv"), newline="") as f:
        for r in csv.DictReader(f):
            rows[r["policy"]].append(
                (
                    float(r["theta"]),
                    float(r["mean_contacts"]),
                    float(r["mean_err"]),
                    float(r["se_err"]),
                )
            )
    for v in rows.values():
        v.sort()
    return rows


def failing(policy, reference):
    """Thresholds where `policy` errs more than `reference` by over 2 SE (the shipped check)."""
    ref = {t: (e, s) for t, _, e, s in reference}
    out = []
    for t, _, e, s in policy:
        if t not in ref:
            continue
        re, rs = ref[t]
        if e > re + 2.0 * math.sqrt(rs * rs + s * s):
            out.append(t)
    return out


def summary(name, counts):
    n = len(counts)
    fails = sum(1 for c in counts if c > 0)
    p = fails / n if n else float("nan")
    se = math.sqrt(p * (1 - p) / n) if n else float("nan")
    dist = Counter(counts)
    print(f"{name}: {n} pairs, {fails} fail ({100 * p:.1f} % +/- {100 * se:.1f} % SE)")
    print("  failing thresholds per pair: " + ", ".join(f"{k}: {dist[k]}" for k in sorted(dist)))


def chance(folders):
    runs = [read(d) for d in folders]
    disjoint = [
        len(failing(runs[i + 1]["random"], runs[i]["random"]))
        for i in range(0, len(runs) - 1, 2)
    ]
    summary("random vs random, disjoint pairs of runs", disjoint)
    ordered = [
        len(failing(runs[j]["random"], runs[i]["random"]))
        for i, j in itertools.permutations(range(len(runs)), 2)
    ]
    summary("random vs random, every ordered pair (dependent)", ordered)
    where = Counter()
    for i, j in itertools.permutations(range(len(runs)), 2):
        where.update(failing(runs[j]["random"], runs[i]["random"]))
    print("  failing ordered pairs per threshold: " + ", ".join(f"{t:g}: {where[t]}" for t in sorted(where)))
    others = sorted({p for r in runs for p in r if p != "random"})
    for p in others:
        counts = [len(failing(r[p], r["random"])) for r in runs if p in r]
        summary(f"{p} vs random of the same run", counts)


def random_error_at(curve, contacts):
    """Random's error at `contacts` mean contacts: linear interpolation on its (contacts, error) curve."""
    pts = sorted({(c, e) for _, c, e, _ in curve})
    if contacts <= pts[0][0]:
        return pts[0][1]
    for (c0, e0), (c1, e1) in zip(pts, pts[1:]):
        if c0 <= contacts <= c1:
            return e0 if c1 == c0 else e0 + (e1 - e0) * (contacts - c0) / (c1 - c0)
    return pts[-1][1]


def compare(folders, shown=(0.5, 0.7, 0.9, 0.95, 0.999)):
    for d in folders:
        runs = read(d)
        rnd = runs["random"]
        top = rnd[-1]
        print(f"{d}: random at {top[0]:g}: {100 * top[2]:.2f} % in {top[1]:.2f} contacts")
        for p, rows in runs.items():
            if p == "random":
                continue
            fails = failing(rows, rnd)
            last = rows[-1]
            print(
                f"  {p}: {len(fails)} failing thresholds {[f'{t:g}' for t in fails]}; "
                f"contacts at {last[0]:g} {last[1] / top[1]:.2f}x, error {100 * last[2]:.2f} %"
            )
            for t, c, e, _ in rows:
                if t in shown:
                    r = next(x for x in rnd if x[0] == t)
                    print(
                        f"    {t:g}: {100 * e:.2f} % in {c:.2f} contacts; random at equal "
                        f"contacts {100 * random_error_at(rnd, c):.2f} %; random at {t:g} "
                        f"{100 * r[2]:.2f} % in {r[1]:.2f}"
                    )


def main(argv):
    if len(argv) < 3 or argv[1] not in ("chance", "compare"):
        print(__doc__)
        return 2
    {"chance": chance, "compare": compare}[argv[1]](argv[2:])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
