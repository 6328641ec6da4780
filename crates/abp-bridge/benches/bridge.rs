//! One bridge message handled in process (parse, score, update, reply) at SOLID size:
//! 1,000 joint classes (20 x 10 locations x 5 identities), 50 samples x 12 channels.
//! The loopback-TCP round trip is measured by `crates/abp-py/bench/speed.py`.

use std::hint::black_box;

use abp_bridge::{Connection, Served};
use abp_core::{ClassSpace, ContactSet, Identity, JointClass, LocationAxis, stream_rng};
use abp_model::{HistogramModel, HistogramParams};
use criterion::{Criterion, criterion_group, criterion_main};
use rand::RngExt;

const SAMPLES: usize = 50;
const CHANNELS: usize = 12;

fn benches(c: &mut Criterion) {
    let space = ClassSpace::new(
        vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ],
        Identity::labelled("rod", ["4", "6", "8", "10", "12"]).unwrap(),
    )
    .unwrap();
    let mut rng = stream_rng(7, &[1]);
    let n_taps = space.len() * 10;
    let values: Vec<f64> = (0..n_taps * SAMPLES * CHANNELS)
        .map(|_| rng.random_range(-1.0..1.0))
        .collect();
    let classes = (0..n_taps).map(|t| JointClass(t % space.len())).collect();
    let train = ContactSet::new(SAMPLES, CHANNELS, values, classes).unwrap();
    let params = HistogramParams::default().check().unwrap();
    let served = Served::from_model(
        HistogramModel::train(&space, &train, &params).unwrap(),
        "bench",
    );
    let mut conn = Connection::new(&served);
    let mut out = Vec::new();
    for line in [
        r#"{"op":"hello","version":1}"#,
        r#"{"op":"configure","session":"s","policy":"passive","theta_id":0.999999,"max_contacts":4000000000}"#,
    ] {
        out.clear();
        conn.handle(line.as_bytes(), &mut out);
        assert!(
            !out.starts_with(br#"{"op":"error""#),
            "{}",
            String::from_utf8_lossy(&out)
        );
    }
    let tap: Vec<Vec<f64>> = (0..SAMPLES)
        .map(|j| train.contact(3).values()[j * CHANNELS..(j + 1) * CHANNELS].to_vec())
        .collect();
    let line = format!(
        r#"{{"op":"contact","session":"s","tap":{}}}"#,
        serde_json::to_string(&tap).unwrap()
    );
    // The timed message must be a real step, not an error reply.
    out.clear();
    conn.handle(line.as_bytes(), &mut out);
    assert!(
        out.starts_with(br#"{"op":"step""#),
        "{}",
        String::from_utf8_lossy(&out)
    );
    c.bench_function("bridge contact message, 1k classes, 50 x 12 tap", |b| {
        b.iter(|| {
            out.clear();
            conn.handle(black_box(line.as_bytes()), &mut out);
            black_box(&out);
        })
    });
}

criterion_group!(bridge, benches);
criterion_main!(bridge);
