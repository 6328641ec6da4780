#!/usr/bin/env python3
"""Vectorised numpy reference of the SOLID sweep (paper 000 Secs. III-IV).

The way a researcher writes it in numpy: the histogram model of [P000 Eq. 1] trained
with array operations, the likelihoods of [P000 Eq. 2] of every test tap as one
matrix product, and a Monte Carlo that is vectorised over all trials at once,
one pass per steering configuration serving every identity threshold (the
trajectory up to the first crossing of a threshold does not depend on it).

Same method as abp's replay Monte Carlo (uniform starts, a recorded test tap
of the current class per contact, fixation point moves gated by theta_loc,
[P000 Eq. 10] shift with a uniform fill, up to `max_contacts` contacts), with numpy's
own random streams, so its numbers agree with abp's within their standard
errors, not bit for bit.

Usage: solid_numpy.py DATASET_DIR [--trials N] [--theta-loc 1,0.5,0]
       [--theta-id 0,0.1,...] [--fixation 10,1] [--seed S] [--max-contacts 100]
       [--bins 100] [--epsilon 1e-16] [--json]

numpy only (no scipy, no numba). Prints a timing breakdown; with --json, one
JSON object on the last line (read by `cargo xtask bench --compare-numpy`).
"""

import argparse
import json
import os
import re
import sys
import time

try:
    import numpy as np
except ImportError:  # the xtask reports this as "skipped"
    print("numpy is not installed (pip install numpy)", file=sys.stderr)
    sys.exit(3)

PAPER_THETA_ID = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99]


def floats(text):
    return [float(v) for v in text.split(",") if v.strip()]


def read_manifest(path):
    """The few fields of abp's manifest.ron the sweep needs (axes, identity values)."""
    text = open(path, encoding="utf-8").read()
    axes = [
        (m.group(1), float(m.group(2)), float(m.group(3)), int(m.group(4)))
        for m in re.finditer(
            r'\(name:\s*"([^"]*)",\s*unit:\s*"[^"]*",\s*origin:\s*([-\d.e]+),\s*step:\s*([-\d.e]+),\s*classes:\s*(\d+)\)',
            text,
        )
    ]
    ident = text[text.index("identity:") :]
    labels = re.search(r"labels:\s*\[([^\]]*)\]", ident).group(1)
    n_id = len(re.findall(r'"[^"]*"', labels))
    values = re.search(r"values:\s*Some\(\[([^\]]*)\]\)", ident)
    values = np.array(floats(values.group(1))) if values else None
    return axes, n_id, values


def joint_classes(labels, classes, n_id):
    """Flat joint class n = l * N_id + i of each row of labels.npy (location coords..., identity)."""
    loc = np.zeros(len(labels), dtype=np.int64)
    for a, c in enumerate(classes):
        loc = loc * c + labels[:, a]
    return loc * n_id + labels[:, -1]


def train(taps, cls, n_classes, bins, eps):
    """log P(b | c_n, k) of [P000 Eq. 1] as a [channels * bins, classes] table, and the bin edges."""
    _, samples, channels = taps.shape
    flat = taps.reshape(-1, channels).astype(np.float64)
    lo, hi = flat.min(0), flat.max(0)
    with np.errstate(divide="ignore"):
        scale = bins / (hi - lo)
    scale[~np.isfinite(scale) | (scale <= 0)] = 0.0
    b = bin_of(taps, lo, scale, bins)  # [T, samples, channels]
    key = (cls[:, None, None] * channels + np.arange(channels)) * bins + b
    counts = np.bincount(key.ravel(), minlength=n_classes * channels * bins)
    counts = counts.reshape(n_classes, channels * bins).astype(np.float64)
    per_class = np.bincount(cls, minlength=n_classes).astype(np.float64)
    log_table = np.log(counts + eps) - np.log(per_class * samples + bins * eps)[:, None]
    return np.ascontiguousarray(log_table.T), lo, scale


def bin_of(taps, lo, scale, bins):
    b = ((taps.astype(np.float64) - lo) * scale).astype(np.int64)
    return np.minimum(b, bins - 1)


def likelihood_rows(taps, log_table, lo, scale, bins):
    """[P000 Eq. 2] for every test tap (one matrix product), then exp(ll - max) in float32."""
    n_taps, samples, channels = taps.shape
    b = bin_of(taps, lo, scale, bins)
    key = (np.arange(n_taps)[:, None, None] * channels + np.arange(channels)) * bins + b
    counts = np.bincount(key.ravel(), minlength=n_taps * channels * bins)
    counts = counts.reshape(n_taps, channels * bins).astype(np.float64)
    ll = counts @ log_table / (samples * channels)
    lik = np.exp(ll - ll.max(1, keepdims=True))
    lik[lik < 1e-300] = 0.0
    lik = lik.astype(np.float32)
    lik[lik < np.finfo(np.float32).tiny] = 0.0
    return lik


def run_steering(lik, by_class, counts, classes, n_id, values, fixation, theta_loc, theta_id,
                 trials, max_contacts, rng, belief_dtype=np.float64):
    """One steering configuration, all trials at once, every threshold from one pass.

    `belief_dtype` is the precision of the belief (float64 as abp; float32 for
    bench/belief_precision.py's paired comparison)."""
    n_loc = int(np.prod(classes))
    n = n_loc * n_id
    strides = np.array([int(np.prod(classes[a + 1 :])) for a in range(len(classes))])
    top = np.array(classes) - 1
    fix = np.array(fixation)
    n_thr = len(theta_id)
    thr = np.array(theta_id)

    loc = rng.integers(0, n_loc, trials)
    ident = rng.integers(0, n_id, trials)
    start = loc.copy()
    coords = (loc[:, None] // strides) % np.array(classes)  # [trials, axes]
    belief = np.full((trials, n), 1.0 / n, dtype=belief_dtype)
    # Per threshold: contacts, MAP identity, MAP location, true location, decided?
    d_taps = np.zeros((trials, n_thr), dtype=np.int64)
    d_id = np.zeros((trials, n_thr), dtype=np.int64)
    d_map = np.zeros((trials, n_thr), dtype=np.int64)
    d_true = np.zeros((trials, n_thr), dtype=np.int64)
    decided = np.zeros((trials, n_thr), dtype=bool)
    active = np.arange(trials)
    degenerate = 0
    # Target location of every location class after a shift by each move: computed per step.
    loc_coords = (np.arange(n_loc)[:, None] // strides) % np.array(classes)  # [n_loc, axes]

    for t in range(1, max_contacts + 1):
        b = belief[active]
        c = loc[active] * n_id + ident[active]
        taps = by_class[c, (rng.random(len(active)) * counts[c]).astype(np.int64)]
        b *= lik[taps]
        total = b.sum(1, keepdims=True)
        degenerate += int((total == 0).sum())  # abp: FilterError::DegenerateBelief
        b /= total
        b3 = b.reshape(len(active), n_loc, n_id)
        id_marg = b3.sum(1)
        loc_marg = b3.sum(2)
        max_id = id_marg.max(1)
        fire = (max_id[:, None] > thr) & ~decided[active]
        if fire.any():
            rows, cols = np.nonzero(fire)
            a = active[rows]
            d_taps[a, cols] = t
            d_id[a, cols] = id_marg.argmax(1)[rows]
            d_map[a, cols] = loc_marg.argmax(1)[rows]
            d_true[a, cols] = loc[a]
            decided[a, cols] = True
        done = decided[active].all(1)
        belief[active] = b
        if t == max_contacts:
            break
        keep = ~done
        active, b, loc_marg = active[keep], b[keep], loc_marg[keep]
        if len(active) == 0:
            break
        # Move decision [P000 Eq. 8] and fixation move [P000 Eq. 9], clamped by the workspace.
        if theta_loc < 1.0:
            moving = loc_marg.max(1) > theta_loc
            if moving.any():
                m = active[moving]
                map_coords = (loc_marg[moving].argmax(1)[:, None] // strides) % np.array(classes)
                reach = np.clip(coords[m] + (fix - map_coords), 0, top)
                delta = reach - coords[m]
                coords[m] = reach
                loc[m] = reach @ strides
                # [P000 Eq. 10]: P'(x) = P(x - delta), uniform 1/N where x - delta is off the grid.
                src = loc_coords[None, :, :] - delta[:, None, :]
                inside = ((src >= 0) & (src <= top)).all(2)
                src_flat = np.where(inside, src @ strides, 0)
                b3 = belief[m].reshape(len(m), n_loc, n_id)
                shifted = np.take_along_axis(b3, src_flat[:, :, None], 1)
                fill = np.asarray(1.0 / n, dtype=belief_dtype)
                shifted = np.where(inside[:, :, None], shifted, fill).reshape(len(m), n)
                belief[m] = shifted / shifted.sum(1, keepdims=True)
    # Thresholds never crossed get the MAP decision at the cap.
    open_ = ~decided
    if open_.any():
        b3 = belief.reshape(trials, n_loc, n_id)
        rows, cols = np.nonzero(open_)
        d_taps[rows, cols] = max_contacts
        d_id[rows, cols] = b3.sum(1).argmax(1)[rows]
        d_map[rows, cols] = b3.sum(2).argmax(1)[rows]
        d_true[rows, cols] = loc[rows]
    err_id = (
        np.abs(values[ident][:, None] - values[d_id])
        if values is not None
        else (ident[:, None] != d_id).astype(np.float64)
    )
    return {
        "mean_taps": d_taps.mean(0).tolist(),
        "mean_err_id": err_id.mean(0).tolist(),
        "capped": open_.sum(0).tolist(),
        "start": start,
        "per_trial": (d_taps, d_id, d_map, err_id),
        "degenerate": degenerate,
    }


def replay_index(test_cls, n_classes, dataset):
    """Per joint class, its number of test taps and their indices (the replay draws from them)."""
    counts = np.bincount(test_cls, minlength=n_classes)
    if (counts == 0).any():
        sys.exit(f"{dataset}: the test split misses joint class {int(np.argmin(counts))}")
    order = np.argsort(test_cls, kind="stable")
    by_class = np.zeros((n_classes, counts.max()), dtype=np.int64)
    offsets = np.concatenate([[0], np.cumsum(counts)[:-1]])
    for c in range(n_classes):
        by_class[c, : counts[c]] = order[offsets[c] : offsets[c] + counts[c]]
    return counts, by_class


def fixation_classes(axes, fixation_mm=None):
    """The fixation point as a class per axis; by default abp's `default_fixation`
    (half the first axis, a quarter of the second)."""
    if fixation_mm is None:
        fixation_mm = [ax[1] + (0.25 if a == 1 else 0.5) * ax[2] * ax[3] for a, ax in enumerate(axes)]
    return [
        min(max(int(np.floor((v - ax[1]) / ax[2] + 1e-9)), 0), ax[3] - 1)
        for v, ax in zip(fixation_mm, axes)
    ]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset")
    p.add_argument("--trials", type=int, default=5000)
    p.add_argument("--theta-loc", type=floats, default=[1.0, 0.5, 0.0])
    p.add_argument("--theta-id", type=floats, default=PAPER_THETA_ID)
    p.add_argument("--fixation", type=floats, default=None)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--max-contacts", type=int, default=100)
    p.add_argument("--bins", type=int, default=100)
    p.add_argument("--epsilon", type=float, default=1e-16)
    p.add_argument("--json", action="store_true")
    args = p.parse_args()

    t0 = time.perf_counter()
    axes, n_id, values = read_manifest(os.path.join(args.dataset, "manifest.ron"))
    classes = [a[3] for a in axes]
    n_classes = int(np.prod(classes)) * n_id
    train_taps = np.load(os.path.join(args.dataset, "train", "taps.npy"))
    train_cls = joint_classes(np.load(os.path.join(args.dataset, "train", "labels.npy")), classes, n_id)
    test_taps = np.load(os.path.join(args.dataset, "test", "taps.npy"))
    test_cls = joint_classes(np.load(os.path.join(args.dataset, "test", "labels.npy")), classes, n_id)
    t_load = time.perf_counter()
    log_table, lo, scale = train(train_taps, train_cls, n_classes, args.bins, args.epsilon)
    t_train = time.perf_counter()
    lik = likelihood_rows(test_taps, log_table, lo, scale, args.bins)
    t_lik = time.perf_counter()

    counts, by_class = replay_index(test_cls, n_classes, args.dataset)
    fixation = fixation_classes(axes, args.fixation)
    rng = np.random.default_rng(args.seed)
    results = []
    theta_id = sorted(set(args.theta_id))
    for theta_loc in sorted(set(args.theta_loc), reverse=True):
        r = run_steering(lik, by_class, counts, classes, n_id, values, fixation, theta_loc,
                         theta_id, args.trials, args.max_contacts, rng)
        r.pop("start")
        r.pop("per_trial")
        r.pop("degenerate")
        r["theta_loc"] = theta_loc
        results.append(r)
    t_mc = time.perf_counter()

    timings = {
        "load_s": t_load - t0,
        "train_s": t_train - t_load,
        "likelihood_s": t_lik - t_train,
        "monte_carlo_s": t_mc - t_lik,
        "total_s": t_mc - t0,
    }
    for r in results:
        print(f"theta_loc={r['theta_loc']}: mean taps " +
              " ".join(f"{v:.2f}" for v in r["mean_taps"]) +
              "; err id " + " ".join(f"{v:.3f}" for v in r["mean_err_id"]))
    print("numpy " + np.__version__ + ": " + ", ".join(f"{k} {v:.2f}" for k, v in timings.items()))
    if args.json:
        print(json.dumps({"timings": timings, "theta_id": theta_id, "results": results,
                          "numpy": np.__version__}))


if __name__ == "__main__":
    main()
