"""Replay: read a dataset, fit the histogram model, run fixation-policy sessions over
replayed test contacts, print each decision and the contacts it used.

    python examples/python/replay.py [DATASET_DIR] [--trials N] [--theta 0.9] [--seed S]

DATASET_DIR defaults to datasets/build/rl-1d (`cargo xtask dataset build rl-1d`).
"""

import argparse

import numpy as np

import abp


def replay(dataset, model, session, rng, location, identity):
    """One trial: the sensor starts at flat `location`; every step takes a random test tap of
    (current location, identity) and executes the requested move, clamped to the grid."""
    axes = dataset.location_axes
    sizes = [a[4] for a in axes]
    coords = list(np.unravel_index(location, sizes)) if axes else []
    labels = dataset.test_labels
    session.reset()
    moved = None
    while True:
        match = np.all(labels == [*coords, identity], axis=1)
        rows = np.flatnonzero(match)
        if len(rows) == 0:
            raise SystemExit(f"no test tap at location {coords}, identity {identity}")
        step = session.observe(dataset.test_taps[rng.choice(rows)], moved=moved)
        if step["done"]:
            return step
        moved = None
        if step["next_move"] is not None:
            target = [min(max(c + d, 0), n - 1) for c, d, n in zip(coords, step["next_move"], sizes)]
            moved = [t - c for t, c in zip(target, coords)]
            coords = target


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset", nargs="?", default="datasets/build/rl-1d")
    p.add_argument("--trials", type=int, default=5)
    p.add_argument("--theta", type=float, default=0.9)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()

    dataset = abp.read_dataset(args.dataset)
    print(dataset)
    model = abp.HistogramModel.fit(dataset)
    session = abp.Session(model, policy="fixation", theta_id=args.theta, seed=args.seed)
    rng = np.random.default_rng(args.seed)
    labels = dataset.identity_labels
    for trial in range(args.trials):
        location = int(rng.integers(dataset.n_loc))
        identity = int(rng.integers(dataset.n_id))
        step = replay(dataset, model, session, rng, location, identity)
        d = step["decision"]
        verdict = "right" if d["identity"] == identity else "wrong"
        print(
            f"trial {trial}: true {labels[identity]!r} from location {location}; decided "
            f"{labels[d['identity']]!r} ({verdict}) at theta_id {d['threshold']} after "
            f"{d['contacts']} contacts{' (cap)' if d['capped'] else ''}, MAP location {d['location']}"
        )


if __name__ == "__main__":
    main()
