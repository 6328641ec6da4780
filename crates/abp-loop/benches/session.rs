//! Criterion benches of one online-session step on the paper 000 task size
//! (20 x 10 locations x 5 identities = 1,000 joint classes; contacts of
//! 50 samples x 12 channels, a 100-bin histogram model): the Rust side of the
//! Python and bridge round-trip targets.

use std::hint::black_box;
use std::sync::Arc;

use abp_core::{ClassSpace, Contact, ContactSet, JointClass};
use abp_loop::{SessionParams, TapperSession};
use abp_model::{HistogramModel, HistogramParams};
use abp_policy::{FixationParams, FixationPoint};
use criterion::{Criterion, criterion_group, criterion_main};

const SAMPLES: usize = 50;
const CHANNELS: usize = 12;

fn space() -> ClassSpace {
    abp_testkit::solid_space()
}

/// A deterministic contact of class `c`, variant `k`.
fn contact(c: usize, k: usize) -> Vec<f64> {
    (0..SAMPLES * CHANNELS)
        .map(|j| ((c * 31 + j * 7 + k * 13) % 97) as f64 / 97.0 + (c % 5) as f64)
        .collect()
}

fn model(space: &ClassSpace) -> HistogramModel {
    let (mut values, mut classes) = (Vec::new(), Vec::new());
    for c in 0..space.len() {
        for k in 0..2 {
            values.extend(contact(c, k));
            classes.push(JointClass(c));
        }
    }
    let train = ContactSet::new(SAMPLES, CHANNELS, values, classes).unwrap();
    HistogramModel::train(space, &train, &HistogramParams::default().check().unwrap()).unwrap()
}

fn benches(c: &mut Criterion) {
    let space = space();
    let model = Arc::new(model(&space));
    // Passive (theta_loc = 1): the session never asks for a move, so every
    // iteration is one observe on a growing belief.
    let session = || {
        let policy =
            FixationPoint::new(space.location(), &FixationParams::new([10.0, 2.0], 1.0)).unwrap();
        let mut params = SessionParams::new([0.999_999]);
        params.max_contacts = u32::MAX;
        TapperSession::new(Arc::clone(&model), Box::new(policy), params).unwrap()
    };
    let tap = Contact::new(SAMPLES, CHANNELS, contact(517, 3)).unwrap();
    let row = model.log_likelihood(tap.as_ref()).unwrap();

    let mut s = session();
    c.bench_function("session observe (contact, 1,000 classes)", |b| {
        b.iter(|| {
            if s.is_done() || s.contacts() > 50 {
                s.reset();
            }
            black_box(s.observe(black_box(tap.as_ref())).unwrap())
        })
    });
    let mut s = session();
    c.bench_function("session observe_log_likelihood (1,000 classes)", |b| {
        b.iter(|| {
            if s.is_done() || s.contacts() > 50 {
                s.reset();
            }
            black_box(s.observe_log_likelihood(black_box(&row)).unwrap())
        })
    });
}

criterion_group!(session_benches, benches);
criterion_main!(session_benches);
