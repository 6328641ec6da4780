"""Speed figures of issue 13 (benchmarks, not tests; run on a release build):

1. `HistogramModel.log_likelihood_matrix` at SOLID size (10,000 taps x 1,000 classes,
   50 samples x 12 channels, 100 bins), from a numpy array and from a Dataset;
2. one `Session.observe` round trip from Python, 1,000 joint classes;
3. one bridge round trip over loopback TCP, 1,000 joint classes, and contacts per second
   from one client (`cargo xtask serve --listen`, release build).

    pip install ./crates/abp-py && cargo build --release -p xtask
    python crates/abp-py/bench/speed.py [--repeats 5]

Compare 1 with `cargo bench -p abp-model --bench model -- "likelihood_matrix 10k"`.
"""

import argparse
import json
import pathlib
import socket
import statistics
import subprocess
import tempfile
import time

import numpy as np

import abp

WORKSPACE = pathlib.Path(__file__).resolve().parents[3]
SAMPLES, CHANNELS, NX, NY, IDS = 50, 12, 20, 10, 5


def solid_size(seed):
    """10 taps per class of a class-specific decaying peak plus noise (as abp-model's bench)."""
    rng = np.random.default_rng(7)
    peaks = rng.uniform(-1, 1, size=(NX * NY * IDS, CHANNELS))
    rng = np.random.default_rng(seed)
    n = np.tile(np.arange(NX * NY * IDS), 10)
    shape = np.exp(-np.arange(SAMPLES) / 10.0)
    taps = peaks[n][:, None, :] * shape[None, :, None] + rng.uniform(-0.2, 0.2, (len(n), SAMPLES, CHANNELS))
    loc, ident = np.divmod(n, IDS)
    labels = np.stack([loc // NY, loc % NY, ident], axis=1)
    return taps, labels


def timed(f, repeats):
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        out.append(time.perf_counter() - t)
    return out


def fmt(xs, unit=1.0, suffix="s"):
    xs = [x * unit for x in xs]
    return f"median {statistics.median(xs):.3g} {suffix} (min {min(xs):.3g}, max {max(xs):.3g}, n={len(xs)})"


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repeats", type=int, default=5)
    args = p.parse_args()
    tr, trl = solid_size(1)
    te, tel = solid_size(2)
    ds = abp.Dataset.from_arrays(
        tr, trl, te, tel,
        location=[("x", "mm", 0.0, 1.0, NX), ("y", "mm", 0.0, 0.4, NY)],
        identity=[str(d) for d in (4, 6, 8, 10, 12)], name="solid-size",
    )
    model = abp.HistogramModel.fit(ds)
    taps = ds.test_taps
    model.log_likelihood_matrix(taps)
    print("1. log_likelihood_matrix 10k x 1k from a numpy array:", fmt(timed(lambda: model.log_likelihood_matrix(taps), args.repeats)))
    print("   log_likelihood_matrix 10k x 1k from the Dataset:   ", fmt(timed(lambda: model.log_likelihood_matrix(ds), args.repeats)))

    session = abp.Session(model, policy="passive", theta_id=0.999999, max_contacts=1_000_000)
    n = 2000
    for k in range(20):
        session.observe(taps[k])
    def observe(sess, f, x):
        if f(x)["done"]:  # a decided session starts a new trial
            sess.reset()

    per = timed(lambda: [observe(session, session.observe, taps[k]) for k in range(n)], args.repeats)
    print("2. Session.observe (tap, 1,000 classes), per call:", fmt([x / n for x in per], 1e6, "us"))
    rows = model.log_likelihood_matrix(taps[:n])
    s2 = abp.Session(model, policy="passive", theta_id=0.999999, max_contacts=1_000_000)
    per = timed(lambda: [observe(s2, s2.observe_log_likelihood, rows[k]) for k in range(n)], args.repeats)
    print("   Session.observe_log_likelihood, per call:     ", fmt([x / n for x in per], 1e6, "us"))

    with tempfile.TemporaryDirectory() as tmp:
        ds.write(pathlib.Path(tmp) / "d")
        server = subprocess.Popen(
            [str(WORKSPACE / "target" / "release" / "xtask"), "serve", "--listen", "127.0.0.1:0",
             "--dataset", str(pathlib.Path(tmp) / "d")],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )
        try:
            host, port = server.stdout.readline().split()[3].rsplit(":", 1)
            sock = socket.create_connection((host, int(port)))
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            f = sock.makefile("rwb")

            resets = [0]

            def send(line):
                f.write(line)
                f.flush()
                reply = f.readline()
                if b'"done":true' in reply:  # a decided session starts a new trial
                    resets[0] += 1
                    f.write(b'{"op":"reset","session":"s"}\n')
                    f.flush()
                    f.readline()
                return reply

            send(b'{"op":"hello","version":1}\n')
            send(b'{"op":"configure","session":"s","policy":"passive","theta_id":0.999999,"max_contacts":1000000}\n')
            lines = [(json.dumps({"op": "contact", "session": "s", "tap": taps[k].tolist()}) + "\n").encode() for k in range(n)]
            assert json.loads(send(lines[0]))["op"] == "step"
            resets[0] = 0
            per = timed(lambda: [send(l) for l in lines], args.repeats)
            # A decided trial costs one more (short) round trip, the `reset`.
            msgs = n + resets[0] / args.repeats
            print("3. bridge round trip over loopback TCP (1,000 classes, Python client incl. its JSON),"
                  f" per contact ({msgs / n:.2f} messages per contact with the resets):",
                  fmt([x / n for x in per], 1e6, "us"))
            print("   contacts per second from one client:", fmt([n / x for x in per], 1, "/s"))
        finally:
            server.kill()
            server.wait()


if __name__ == "__main__":
    main()
