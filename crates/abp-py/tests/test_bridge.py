"""The JSON-lines bridge: `cargo xtask serve` in its own process, driven over stdio and
loopback TCP, with bad messages and a dropped client; its decisions equal abp.Session's."""

import json
import socket
import subprocess
import time

import numpy as np
import pytest

import abp
from conftest import xtask_binary
from test_session import replay_tapper, taps_at


@pytest.fixture(scope="module")
def xtask():
    """The xtask binary (conftest.xtask_binary)."""
    return xtask_binary()


class Stdio:
    def __init__(self, xtask, dataset_dir):
        self.proc = subprocess.Popen(
            [xtask, "serve", "--stdio", "--dataset", str(dataset_dir), "--bins", "10"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )

    def send_line(self, line):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        reply = self.proc.stdout.readline()
        assert reply, "the server closed stdout"
        return json.loads(reply)

    def send(self, **msg):
        return self.send_line(json.dumps(msg))

    def close(self):
        self.proc.stdin.close()
        assert self.proc.wait(timeout=60) == 0


class Tcp:
    def __init__(self, addr):
        self.sock = socket.create_connection(addr, timeout=60)
        self.file = self.sock.makefile("rw", encoding="utf-8", newline="\n")

    def send_line(self, line):
        self.file.write(line + "\n")
        self.file.flush()
        return json.loads(self.file.readline())

    def send(self, **msg):
        return self.send_line(json.dumps(msg))

    def close(self):
        self.file.close()
        self.sock.close()


@pytest.fixture
def tcp_server(xtask, dataset_dir):
    proc = subprocess.Popen(
        [xtask, "serve", "--listen", "127.0.0.1:0", "--dataset", str(dataset_dir), "--bins", "10"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )
    try:
        first = proc.stdout.readline().split()
        assert first[:3] == ["abp-bridge", "listening", "on"], first
        host, port = first[3].rsplit(":", 1)
        yield proc, (host, int(port))
    finally:
        proc.kill()
        proc.wait(timeout=60)


def tapper_run_over(client, dataset, seed, policy="fixation_noise"):
    """Configures and replays one session over the bridge; returns the step replies."""
    # The fixation point and relocation noise only where the policy reads them (an
    # option a policy does not read is an error naming it).
    steering = {"sigma": 1.0, "fixation": [2.5]} if policy == "fixation_noise" else {}
    reply = client.send(op="configure", session="s", policy=policy, theta_id=[0.6, 0.999],
                        seed=seed, max_contacts=15, id=1, **steering)
    assert reply["op"] == "configured" and reply["kind"] == "tapper" and reply["id"] == 1, reply

    class Remote:
        def observe(self, tap, moved=None):
            msg = {"op": "contact", "session": "s", "tap": np.asarray(tap).tolist()}
            if moved is not None:
                msg["moved"] = moved
            r = client.send(**msg)
            assert r["op"] == "step", r
            return r

    return replay_tapper(Remote(), dataset, start=0, identity=1)


def same_steps(bridge_steps, python_steps):
    assert len(bridge_steps) == len(python_steps)
    for b, p in zip(bridge_steps, python_steps):
        for key in ["contacts", "map_identity", "map_location", "done", "next_move", "decisions"]:
            assert b[key] == p[key], key
        np.testing.assert_array_equal(b["identity_marginal"], p["identity_marginal"])
        np.testing.assert_array_equal(b["location_marginal"], p["location_marginal"])


def test_stdio_session_equals_the_python_session(xtask, dataset_dir, noisy, tmp_path):
    noisy.write(tmp_path / "noisy")
    server = Stdio(xtask, tmp_path / "noisy")
    hello = server.send(op="hello", version=1)
    assert hello["protocol"] == "abp-bridge" and hello["version"] == 1
    assert hello["tapper"]["n_classes"] == noisy.n_classes
    assert hello["action"]["n_actions"] == noisy.n_loc
    for seed in [0, 7]:
        bridge = tapper_run_over(server, noisy, seed)
        session = abp.Session(abp.HistogramModel.fit(noisy, bins=10), policy="fixation_noise",
                              theta_id=[0.6, 0.999], sigma=1.0, fixation=[2.5], seed=seed, max_contacts=15)
        same_steps(bridge, replay_tapper(session, noisy, start=0, identity=1))
    assert server.send(op="reset", session="s")["op"] == "reset"
    assert server.send(op="close", session="s")["op"] == "closed"
    assert server.send(op="bye")["op"] == "bye"
    assert server.proc.wait(timeout=60) == 0


def test_info_gain_over_the_bridge_equals_the_python_session(xtask, noisy, tmp_path):
    noisy.write(tmp_path / "noisy")
    server = Stdio(xtask, tmp_path / "noisy")
    server.send(op="hello", version=1)
    bridge = tapper_run_over(server, noisy, 3, policy="info_gain")
    assert any(s["next_move"] for s in bridge[:-1])
    session = abp.Session(noisy, policy="info_gain", theta_id=[0.6, 0.999], seed=3,
                          max_contacts=15, bins=10)
    same_steps(bridge, replay_tapper(session, noisy, start=0, identity=1))
    r = server.send(op="configure", session="h", policy="info_gain_actions", theta_id=0.999,
                    initial=[0], max_contacts=8)
    assert r["kind"] == "action" and r["policy"] == "info_gain_actions"
    session = abp.Session(noisy, policy="info_gain_actions", theta_id=0.999, initial=[0],
                          max_contacts=8, bins=10)
    action, k = r["next_action"], 0
    while True:
        tap = taps_at(noisy, action, 1)[k % 3]
        b, p = server.send(op="contact", session="h", tap=tap.tolist()), session.observe(tap)
        assert (b["action"], b["next_action"], b["done"]) == (p["action"], p["next_action"], p["done"])
        np.testing.assert_array_equal(b["identity_marginal"], p["identity_marginal"])
        if b["done"]:
            break
        action, k = b["next_action"], k + 1
    server.close()


def test_info_gain_needs_the_training_split(xtask, model, tmp_path):
    model.save(tmp_path / "model.bin")
    proc = subprocess.Popen(
        [xtask, "serve", "--stdio", "--model", str(tmp_path / "model.bin")],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )
    server = Stdio.__new__(Stdio)
    server.proc = proc
    server.send(op="hello", version=1)
    r = server.send(op="configure", session="s", policy="info_gain", theta_id=0.9)
    assert r["op"] == "error" and r["field"] == "policy" and "training split" in r["message"], r
    server.close()


def test_action_session_over_the_bridge(xtask, dataset_dir, dataset):
    server = Stdio(xtask, dataset_dir)
    server.send(op="hello", version=1)
    r = server.send(op="configure", session="h", policy="random", theta_id=0.9, initial=[3], seed=2)
    assert r["kind"] == "action" and r["next_action"] == 3
    session = abp.Session(dataset, policy="random", theta_id=0.9, initial=[3], seed=2, bins=10)
    action = r["next_action"]
    while True:
        tap = taps_at(dataset, action, 0)[0]
        b = server.send(op="contact", session="h", tap=tap.tolist())
        p = session.observe(tap)
        assert (b["action"], b["next_action"], b["done"]) == (p["action"], p["next_action"], p["done"])
        np.testing.assert_array_equal(b["identity_marginal"], p["identity_marginal"])
        if b["done"]:
            break
        action = b["next_action"]
    server.close()


def test_bad_messages_get_errors_naming_the_field_and_the_session_carries_on(xtask, dataset_dir, dataset):
    server = Stdio(xtask, dataset_dir)
    tap = dataset.test_taps[0].tolist()
    early = server.send(op="configure", session="a", policy="passive", theta_id=0.9)
    assert early["op"] == "error" and early["field"] == "op"
    assert server.send(op="hello", version=2)["field"] == "version"
    assert server.send(op="hello", version=1)["op"] == "hello"
    assert server.send(op="configure", session="a", policy="passive", theta_id=0.999)["op"] == "configured"
    for line, field in [
        ("this is not json", None),
        ("[1, 2, 3]", None),
        ('{"op": "contact", "session": "a", "tap": [[1, 2]', None),
        (json.dumps({"session": "a"}), "op"),
        (json.dumps({"op": "dance"}), "op"),
        (json.dumps({"op": "contact", "session": "zz", "tap": tap}), "session"),
        (json.dumps({"op": "contact", "session": "a"}), "tap"),
        (json.dumps({"op": "contact", "session": "a", "tap": tap[:2]}), "tap"),
        (json.dumps({"op": "contact", "session": "a", "tap": [r[:1] for r in tap]}), "tap"),
        (json.dumps({"op": "contact", "session": "a", "tap": "loud"}), "tap"),
        (json.dumps({"op": "contact", "session": "a", "tap": tap, "colour": 1}), "colour"),
        (json.dumps({"op": "contact", "session": "a", "log_likelihood": [0.0]}), "log_likelihood"),
        (json.dumps({"op": "contact", "session": "a", "tap": tap, "moved": [1]}), "moved"),
        (json.dumps({"op": "moved", "session": "a", "move": [1, 2]}), "move"),
        (json.dumps({"op": "configure", "session": "b", "policy": "passive", "theta_id": 2}), "theta_id"),
        (json.dumps({"op": "configure", "session": "b", "policy": "passive", "theta_id": [0.9, 0.5]}), "theta_id"),
        (json.dumps({"op": "configure", "session": "b", "policy": "passive"}), "theta_id"),
        (json.dumps({"op": "configure", "session": "b", "policy": "fly", "theta_id": 0.9}), "policy"),
        (json.dumps({"op": "configure", "session": "b", "policy": "fixation", "theta_id": 0.9, "fixation": [50]}), "fixation"),
        (json.dumps({"op": "configure", "session": "b", "policy": "fixation_noise", "theta_id": 0.9}), "sigma"),
        (json.dumps({"op": "configure", "session": "b", "policy": "passive", "theta_id": 0.9, "max_contacts": -1}), "max_contacts"),
        (json.dumps({"op": "configure", "session": "b", "policy": "random", "theta_id": 0.9, "initial": [99]}), "initial"),
        (json.dumps({"op": "close", "session": "b"}), "session"),
    ]:
        reply = server.send_line(line)
        assert reply["op"] == "error", (line, reply)
        assert reply["field"] == field, (line, reply)
        assert reply["message"]
    # the session is untouched by all of that
    step = server.send(op="contact", session="a", tap=tap, id="last")
    assert step["op"] == "step" and step["contacts"] == 1 and step["id"] == "last"
    server.close()


def test_tcp_serves_clients_and_survives_a_dropped_one(tcp_server, dataset):
    proc, addr = tcp_server
    tap = dataset.test_taps[0].tolist()
    # A client that drops mid-message.
    dropped = socket.create_connection(addr, timeout=60)
    dropped.sendall(b'{"op":"hello","version":1}\n{"op":"configure","session":"x","pol')
    dropped.close()
    # A client that drops after configuring, without reading its replies.
    rude = socket.create_connection(addr, timeout=60)
    rude.sendall(b'{"op":"hello","version":1}\n' + json.dumps(
        {"op": "contact", "session": "x", "tap": tap}).encode() + b"\n")
    rude.close()
    time.sleep(0.2)
    assert proc.poll() is None, "the server died"
    # Two clients at once, each with its own sessions.
    a, b = Tcp(addr), Tcp(addr)
    for c in (a, b):
        assert c.send(op="hello", version=1)["op"] == "hello"
        assert c.send(op="configure", session="s", policy="passive", theta_id=0.999)["op"] == "configured"
    assert a.send_line("garbage")["op"] == "error"
    ra = a.send(op="contact", session="s", tap=tap)
    rb = b.send(op="contact", session="s", tap=tap)
    assert ra["contacts"] == rb["contacts"] == 1
    assert ra["identity_marginal"] == rb["identity_marginal"]
    assert a.send(op="bye")["op"] == "bye"
    a.close()
    assert b.send(op="contact", session="s", tap=tap)["contacts"] == 2
    b.close()
    assert proc.poll() is None


def test_listen_refuses_a_non_loopback_address(xtask, dataset_dir):
    out = subprocess.run(
        [xtask, "serve", "--listen", "0.0.0.0:0", "--dataset", str(dataset_dir)],
        capture_output=True, text=True, timeout=120,
    )
    assert out.returncode != 0 and "loopback" in out.stderr


def test_serve_a_saved_model(xtask, tmp_path, dataset, model):
    model.save(tmp_path / "m.bin")
    proc = subprocess.Popen(
        [xtask, "serve", "--stdio", "--model", str(tmp_path / "m.bin")],
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
    )
    out, _ = proc.communicate(
        json.dumps({"op": "hello", "version": 1}) + "\n"
        + json.dumps({"op": "configure", "session": "s", "policy": "passive", "theta_id": 0.9}) + "\n"
        + json.dumps({"op": "contact", "session": "s", "tap": dataset.test_taps[0].tolist()}),  # no newline: dropped
        timeout=60,
    )
    replies = [json.loads(l) for l in out.splitlines()]
    assert [r["op"] for r in replies] == ["hello", "configured"]
    assert replies[0]["action"] is None
    assert proc.returncode == 0
