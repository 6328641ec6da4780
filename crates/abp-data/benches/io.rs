//! Dataset I/O at SOLID size (paper 000 Sec. IV): 1,000 joint classes (20 x 10 locations
//! x 5 identities), 50 samples x 12 channels, 10 training taps per class (6 M values),
//! 2 test taps per class.

use std::hint::black_box;

use abp_core::{ContactSet, Identity, JointClass, LocationAxis};
use abp_data::{Dataset, Manifest, TapDtype, checksum, inspect};
use criterion::{Criterion, criterion_group, criterion_main};

const SAMPLES: usize = 50;
const CHANNELS: usize = 12;

fn solid() -> Dataset {
    let manifest = Manifest {
        name: "solid-bench".into(),
        channels: CHANNELS,
        samples: SAMPLES,
        sample_rate_hz: 50.0,
        location: vec![
            LocationAxis::new("x", "mm", 0.0, 1.0, 20).unwrap(),
            LocationAxis::new("y", "mm", 0.0, 0.4, 10).unwrap(),
        ],
        identity: Identity::labelled("rod", ["4", "6", "8", "10", "12"]).unwrap(),
        description: None,
        sensor: None,
        provenance: None,
    };
    let n = manifest.class_space().unwrap().len();
    let set = |per_class: usize| {
        let classes: Vec<JointClass> = (0..n * per_class).map(|t| JointClass(t % n)).collect();
        let values = (0..classes.len() * SAMPLES * CHANNELS)
            .map(|v| ((v % 977) as f32 * 0.37).sin() as f64)
            .collect();
        ContactSet::new(SAMPLES, CHANNELS, values, classes).unwrap()
    };
    Dataset::new(manifest, set(10), set(2)).unwrap()
}

fn io(c: &mut Criterion) {
    let ds = solid();
    let root = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("solid_12k_taps");
    group.sample_size(10);
    for dtype in [TapDtype::F32, TapDtype::F64] {
        let dir = root.path().join(format!("{dtype:?}"));
        // Written once before any bench, so `cargo bench -- read_F32` alone finds it.
        ds.write(&dir, dtype).unwrap();
        group.bench_function(format!("write_{dtype:?}"), |b| {
            b.iter(|| ds.write(&dir, dtype).unwrap())
        });
        group.bench_function(format!("read_{dtype:?}"), |b| {
            b.iter(|| black_box(Dataset::read(&dir).unwrap()))
        });
        group.bench_function(format!("checksum_{dtype:?}"), |b| {
            b.iter(|| black_box(checksum(&dir).unwrap()))
        });
    }
    let dir = root.path().join("F32");
    group.bench_function("inspect_F32", |b| b.iter(|| black_box(inspect(&dir))));
    group.finish();
}

criterion_group!(benches, io);
criterion_main!(benches);
