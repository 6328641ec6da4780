#!/usr/bin/env python3
"""Is the per-contact kernel within 2x of its bound? (issue 16, item 2)

Runs the criterion benches `contact_1000` of abp-filter several times
(`cargo bench -p abp-filter --bench filter -- contact_1000/`), reads each
run's estimates from `target/criterion/contact_1000/<bench>/new/estimates.json`,
and prints every bench's mean ± standard deviation (range) over the runs and,
for each contact bench, its ratio to the random row read of the same run and
in how many runs it is within 2x (docs/performance.md, "Status at the end of
session 10", says what each bench measures).

Usage: contact_ratio.py [--runs 6] [--measurement-time 3] [--binary PATH]

With --binary, runs a bench executable built earlier (for example a copy of
target/release/deps/filter-* from another commit) instead of `cargo bench`,
so two builds can be measured alternately. Python 3 standard library only.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GROUP = os.path.join(ROOT, "target", "criterion", "contact_1000")
BOUND = "read_row_only"
CONTACTS = ["loop_contact", "loop_contact_no_move", "loop_contact_no_move_prefetched",
            "loop_contact_diagonal"]
ORDER = [
    "stream_row",
    BOUND,
    "loop_contact_cached_rows",
    "loop_contact_no_move_cached_rows",
    *CONTACTS,
]


def one_run(args):
    flags = ["contact_1000/", "--warm-up-time", "1",
             "--measurement-time", str(args.measurement_time), "--noplot"]
    if args.binary:
        cmd = [args.binary, "--bench", *flags]
    else:
        cmd = ["cargo", "bench", "-q", "-p", "abp-filter", "--bench", "filter", "--", *flags]
    try:
        done = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True)
    except OSError as e:
        sys.exit(f"{cmd[0]}: cannot be run ({e})")
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr.strip()}")
    ns = {}
    for name in ORDER:
        path = os.path.join(GROUP, name, "new", "estimates.json")
        try:
            with open(path) as f:
                ns[name] = json.load(f)["mean"]["point_estimate"]
        except (OSError, KeyError, ValueError) as e:
            sys.exit(f"{path}: no criterion estimate ({e})")
    return ns


def spread(xs):
    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
    return f"{statistics.mean(xs):8.0f} ± {sd:5.0f} ({min(xs):.0f}-{max(xs):.0f})"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=6)
    p.add_argument("--measurement-time", type=float, default=3.0)
    p.add_argument("--binary", default=None)
    args = p.parse_args()
    if args.runs < 1:
        sys.exit("--runs must be at least 1")
    runs = []
    for k in range(args.runs):
        runs.append(one_run(args))
        print(f"run {k + 1}/{args.runs}: " + ", ".join(f"{n} {runs[-1][n]:.0f} ns" for n in ORDER),
              file=sys.stderr)
    print(f"contact_1000 over {len(runs)} runs, ns (mean ± standard deviation (range)):")
    for name in ORDER:
        print(f"  {name:34s} {spread([r[name] for r in runs])}")
    print(f"ratio to {BOUND} of the same run:")
    for name in CONTACTS:
        ratios = [r[name] / r[BOUND] for r in runs]
        within = sum(x <= 2.0 for x in ratios)
        print(f"  {name:34s} {statistics.mean(ratios):.2f}x ({min(ratios):.2f}-{max(ratios):.2f}), "
              f"within 2x in {within} of {len(ratios)}")


if __name__ == "__main__":
    main()
