"""Draws one session's belief trajectory (identity marginal per contact) with matplotlib.

    python examples/python/belief_trajectory.py [DATASET_DIR] [--out belief.png]

Skips quietly (exit 0) when matplotlib is not installed.
"""

import argparse
import sys

import numpy as np

import abp

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: skipping the plot")
    sys.exit(0)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset", nargs="?", default="datasets/build/rl-1d")
    p.add_argument("--out", default="belief.png")
    p.add_argument("--theta", type=float, default=0.99)
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()

    dataset = abp.read_dataset(args.dataset)
    model = abp.HistogramModel.fit(dataset)
    session = abp.Session(model, policy="passive", theta_id=args.theta, max_contacts=50)
    rng = np.random.default_rng(args.seed)
    truth = int(rng.integers(len(dataset.test_classes)))
    n_true = dataset.test_classes[truth]
    same = np.flatnonzero(np.asarray(dataset.test_classes) == n_true)
    history = []
    while True:
        step = session.observe(dataset.test_taps[rng.choice(same)])
        history.append(step["identity_marginal"])
        if step["done"]:
            break
    history = np.asarray(history)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for i, label in enumerate(dataset.identity_labels):
        ax.plot(np.arange(1, len(history) + 1), history[:, i], marker="o", label=label)
    ax.axhline(args.theta, color="grey", linestyle="--", label=f"theta_id {args.theta}")
    ax.set_xlabel("contact")
    ax.set_ylabel("P(identity | contacts)")
    ax.set_title(f"true: {dataset.describe_class(n_true)}")
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out} ({len(history)} contacts)")


if __name__ == "__main__":
    main()
