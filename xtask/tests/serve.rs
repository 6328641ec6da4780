//! `cargo xtask serve` driven from this (separate) process over stdio and loopback TCP:
//! a session decides, bad messages get errors naming the field, a dropped client
//! leaves the server serving others. (The Python suite checks the numbers against
//! `abp.Session`; `crates/abp-py/tests/test_bridge.py`.)

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};

use abp_core::{ContactSet, Identity, JointClass, LocationAxis};
use abp_data::{Dataset, Manifest, TapDtype};
use serde_json::{Value, json};

const SAMPLES: usize = 6;
const CHANNELS: usize = 2;

/// A dataset of 4 locations x 2 identities whose channel levels encode the class.
fn write_dataset(dir: &Path) -> Vec<f64> {
    let axes = vec![LocationAxis::new("x", "mm", 0.0, 1.0, 4).unwrap()];
    let identity = Identity::labelled("rod", ["a", "b"]).unwrap();
    let mut values = Vec::new();
    let mut classes = Vec::new();
    for rep in 0..4 {
        for n in 0..8 {
            for j in 0..SAMPLES {
                values.push(n as f64 + 0.1 * ((rep + j) % 3) as f64);
                values.push((n % 2) as f64 * 3.0 + 0.05 * j as f64);
            }
            classes.push(JointClass(n));
        }
    }
    let first = values[..SAMPLES * CHANNELS].to_vec();
    let set = ContactSet::new(SAMPLES, CHANNELS, values, classes).unwrap();
    let manifest = Manifest {
        name: "serve-test".into(),
        channels: CHANNELS,
        samples: SAMPLES,
        sample_rate_hz: 100.0,
        location: axes,
        identity,
        description: None,
        sensor: None,
        provenance: None,
    };
    Dataset::new(manifest, set.clone(), set)
        .unwrap()
        .write(dir, TapDtype::F64)
        .unwrap();
    first
}

fn tap_json(values: &[f64]) -> Value {
    json!(values.chunks(CHANNELS).collect::<Vec<_>>())
}

fn serve(args: &[&str], dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("serve")
        .args(args)
        .args(["--dataset", dir.to_str().unwrap(), "--bins", "8"])
        .env("RUST_LOG", "warn")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

struct Client<W: Write, R: BufRead> {
    w: W,
    r: R,
}

impl<W: Write, R: BufRead> Client<W, R> {
    fn line(&mut self, line: &str) -> Value {
        writeln!(self.w, "{line}").unwrap();
        self.w.flush().unwrap();
        let mut reply = String::new();
        assert!(self.r.read_line(&mut reply).unwrap() > 0, "server closed");
        serde_json::from_str(&reply).unwrap()
    }

    fn send(&mut self, msg: Value) -> Value {
        self.line(&msg.to_string())
    }
}

/// A full exchange on one client: hello, bad messages, a session that decides.
fn exchange<W: Write, R: BufRead>(c: &mut Client<W, R>, tap: &[f64]) {
    let early = c.send(json!({"op": "contact", "session": "s", "tap": tap_json(tap)}));
    assert_eq!(early["field"], "op", "{early}");
    let hello = c.send(json!({"op": "hello", "version": 1}));
    assert_eq!(hello["protocol"], "abp-bridge");
    assert_eq!(hello["tapper"]["n_classes"], 8);
    let ok = c.send(
        json!({"op": "configure", "session": "s", "policy": "passive", "theta_id": [0.5, 0.9]}),
    );
    assert_eq!(ok["op"], "configured", "{ok}");
    for (line, field) in [
        ("{not json".to_string(), Value::Null),
        (json!({"op": "contact", "session": "s", "tap": [[1.0, 2.0]]}).to_string(), json!("tap")),
        (json!({"op": "contact", "session": "nope", "tap": tap_json(tap)}).to_string(), json!("session")),
        (json!({"op": "configure", "session": "t", "policy": "passive", "theta_id": 1.5}).to_string(), json!("theta_id")),
        (json!({"op": "configure", "session": "t", "policy": "passive", "theta_id": 0.5, "speed": 1}).to_string(), json!("speed")),
        (json!({"op": "configure", "session": "t", "policy": "passive", "theta_id": 0.5, "sigma": 1.0}).to_string(), json!("sigma")),
        (json!({"op": "configure", "session": "t", "policy": "fixation", "theta_id": 0.5, "stride": 2}).to_string(), json!("stride")),
    ] {
        let reply = c.line(&line);
        assert_eq!(reply["op"], "error", "{line} -> {reply}");
        assert_eq!(reply["field"], field, "{line} -> {reply}");
    }
    let mut step = Value::Null;
    for _ in 0..100 {
        step = c.send(json!({"op": "contact", "session": "s", "tap": tap_json(tap), "id": 9}));
        assert_eq!(step["op"], "step", "{step}");
        assert_eq!(step["id"], 9);
        if step["done"] == true {
            break;
        }
    }
    assert_eq!(step["done"], true);
    assert_eq!(step["map_identity"], 0, "the tap is of identity a: {step}");
}

#[test]
fn serve_over_stdio() {
    let dir = tempfile::tempdir().unwrap();
    let tap = write_dataset(&dir.path().join("d"));
    let mut child = serve(&["--stdio"], &dir.path().join("d"));
    let mut c = Client {
        w: child.stdin.take().unwrap(),
        r: BufReader::new(child.stdout.take().unwrap()),
    };
    exchange(&mut c, &tap);
    assert_eq!(c.send(json!({"op": "bye"}))["op"], "bye");
    assert!(child.wait().unwrap().success());
}

#[test]
fn serve_over_tcp_survives_a_dropped_client() {
    let dir = tempfile::tempdir().unwrap();
    let tap = write_dataset(&dir.path().join("d"));
    let mut child = serve(&["--listen", "127.0.0.1:0"], &dir.path().join("d"));
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    let addr = first.trim().rsplit(' ').next().unwrap().to_string();
    {
        let mut dropped = TcpStream::connect(&addr).unwrap();
        dropped
            .write_all(b"{\"op\":\"hello\",\"version\":1}\n{\"op\":\"configure\",\"sess")
            .unwrap();
    }
    let stream = TcpStream::connect(&addr).unwrap();
    let mut c = Client {
        w: stream.try_clone().unwrap(),
        r: BufReader::new(stream),
    };
    exchange(&mut c, &tap);
    assert!(child.try_wait().unwrap().is_none(), "the server died");
    child.kill().unwrap();
    child.wait().unwrap();
}
