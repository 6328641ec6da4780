#!/usr/bin/env python3
"""Would a float32 belief change the SOLID sweep's results? (issue 16, item 2)

Runs the vectorised numpy reference (`solid_numpy.py`, same method as abp's
replay Monte Carlo) twice per seed on one dataset, with a float64 and with a
float32 belief, from identically seeded random streams, so the two runs draw
the same starts and the same taps until their decisions part: a paired
comparison. For every steering configuration (theta_loc) and identity
threshold (theta_id) it prints the mean contacts and identity error of both,
their difference in units of the float64 run's standard error, and the share
of trials whose decision (contacts, identity or location) differs.

Usage: belief_precision.py DATASET_DIR [--trials N] [--seeds 1,2,3]
       [--theta-loc 1,0.5,0] [--max-contacts 100]

numpy only. Exit status 0 whatever the outcome: it reports, it does not judge.
"""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import solid_numpy as ref  # noqa: E402


def prepare(dataset, bins=100, eps=1e-16):
    axes, n_id, values = ref.read_manifest(os.path.join(dataset, "manifest.ron"))
    classes = [a[3] for a in axes]
    n_classes = int(np.prod(classes)) * n_id
    load = lambda split, what: np.load(os.path.join(dataset, split, what))  # noqa: E731
    train_cls = ref.joint_classes(load("train", "labels.npy"), classes, n_id)
    test_cls = ref.joint_classes(load("test", "labels.npy"), classes, n_id)
    log_table, lo, scale = ref.train(load("train", "taps.npy"), train_cls, n_classes, bins, eps)
    lik = ref.likelihood_rows(load("test", "taps.npy"), log_table, lo, scale, bins)
    counts, by_class = ref.replay_index(test_cls, n_classes, dataset)
    fixation = ref.fixation_classes(axes)
    return lik, by_class, counts, classes, n_id, values, fixation


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset")
    p.add_argument("--trials", type=int, default=5000)
    p.add_argument("--seeds", type=ref.floats, default=[1, 2, 3])
    p.add_argument("--theta-loc", type=ref.floats, default=[1.0, 0.5, 0.0])
    p.add_argument("--max-contacts", type=int, default=100)
    args = p.parse_args()
    lik, by_class, counts, classes, n_id, values, fixation = prepare(args.dataset)
    theta_id = ref.PAPER_THETA_ID
    worst, changed, cells, degenerate = 0.0, [], 0, {np.float64: 0, np.float32: 0}
    print("seed theta_loc theta_id | contacts f64 f32 (diff/SE) | id error f64 f32 (diff/SE) | trials changed")
    for seed in [int(s) for s in args.seeds]:
        runs = {}
        for dtype in (np.float64, np.float32):
            rng = np.random.default_rng(seed)
            runs[dtype] = []
            for theta_loc in sorted(set(args.theta_loc), reverse=True):
                r = ref.run_steering(lik, by_class, counts, classes, n_id, values, fixation,
                                     theta_loc, theta_id, args.trials, args.max_contacts, rng,
                                     belief_dtype=dtype)
                degenerate[dtype] += r["degenerate"]
                runs[dtype].append((theta_loc, r["per_trial"]))
        for (theta_loc, a), (_, b) in zip(runs[np.float64], runs[np.float32]):
            (ta, ia, ma, ea), (tb, ib, mb, eb) = a, b
            for k, th in enumerate(theta_id):
                se_t = ta[:, k].std(ddof=1) / np.sqrt(len(ta)) or 1e-12
                se_e = ea[:, k].std(ddof=1) / np.sqrt(len(ea)) or 1e-12
                dt = (tb[:, k].mean() - ta[:, k].mean()) / se_t
                de = (eb[:, k].mean() - ea[:, k].mean()) / se_e
                diff = np.mean((ta[:, k] != tb[:, k]) | (ia[:, k] != ib[:, k]) | (ma[:, k] != mb[:, k]))
                worst = max(worst, abs(dt), abs(de))
                changed.append(diff)
                cells += 1
                print(f"{seed:4d} {theta_loc:9.2f} {th:8.2f} | {ta[:, k].mean():6.2f} {tb[:, k].mean():6.2f} ({dt:+.2f}) "
                      f"| {ea[:, k].mean():.4f} {eb[:, k].mean():.4f} ({de:+.2f}) | {100 * diff:.2f} %")
    print(f"\n{cells} (seed, theta_loc, theta_id) cells of {args.trials} paired trials: "
          f"largest |difference| {worst:.2f} standard errors; trials whose decision changed "
          f"{100 * np.mean(changed):.3f} % on average, {100 * max(changed):.2f} % at most; "
          f"zero normalisers (abp: DegenerateBelief) float64 {degenerate[np.float64]}, "
          f"float32 {degenerate[np.float32]}")


if __name__ == "__main__":
    main()
