//! Benchmarks of the histogram model at SOLID size (paper 000 Sec. IV): 1,000 joint classes
//! (20 x 10 locations x 5 identities), 50 samples x 12 channels, 100 bins, synthetic data.

use std::hint::black_box;

use abp_core::{ClassSpace, ContactSet, JointClass, stream_rng};
use abp_model::{HistogramModel, HistogramParams};
use criterion::{Criterion, criterion_group, criterion_main};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use rand::RngExt;

const SAMPLES: usize = 50;
const CHANNELS: usize = 12;
const TAPS_PER_CLASS: usize = 10;
/// Half-width of the uniform noise and decay (samples) of the synthetic taps: chosen
/// so a contact occupies as many `(channel, bin)` rows as the SOLID data do.
///
/// Measured with the default binning (100 bins over each channel's training range):
/// `datasets/build/solid-2d` test taps occupy 182 rows of 1,200 on average (5-95 %:
/// 124-228); the previous synthetic taps (noise 0.2, decay 10) 271 (249-293); these
/// (0.06, 6) 180 (158-202). The bench prints its own figure at start.
const NOISE: f64 = 0.06;
const DECAY: f64 = 6.0;

fn space() -> ClassSpace {
    abp_testkit::solid_space()
}

/// `TAPS_PER_CLASS` taps per class: a class-specific peak per channel decaying over
/// the samples, plus uniform noise.
fn synthetic(space: &ClassSpace, seed: u64) -> ContactSet {
    let mut profile_rng = stream_rng(7, &[0]);
    let peaks: Vec<f64> = (0..space.len() * CHANNELS)
        .map(|_| profile_rng.random_range(-1.0..1.0))
        .collect();
    let mut rng = stream_rng(7, &[seed]);
    let n_taps = space.len() * TAPS_PER_CLASS;
    let mut values = Vec::with_capacity(n_taps * SAMPLES * CHANNELS);
    let mut classes = Vec::with_capacity(n_taps);
    for t in 0..n_taps {
        let n = t % space.len();
        for j in 0..SAMPLES {
            let shape = (-(j as f64) / DECAY).exp();
            for k in 0..CHANNELS {
                values.push(peaks[n * CHANNELS + k] * shape + rng.random_range(-NOISE..NOISE));
            }
        }
        classes.push(JointClass(n));
    }
    ContactSet::new(SAMPLES, CHANNELS, values, classes).unwrap()
}

/// Mean number of distinct `(channel, bin)` rows a contact of `set` occupies.
fn mean_occupied(model: &HistogramModel, set: &ContactSet) -> f64 {
    let mut seen = vec![false; CHANNELS * model.bins()];
    let mut total = 0usize;
    for t in 0..set.len() {
        seen.fill(false);
        for sample in set.contact(t).values().chunks_exact(CHANNELS) {
            for (k, &v) in sample.iter().enumerate() {
                seen[k * model.bins() + model.bin_of(k, v)] = true;
            }
        }
        total += seen.iter().filter(|&&s| s).count();
    }
    total as f64 / set.len() as f64
}

/// The dense formulation the sparse kernel replaced: per-contact bin counts times the
/// whole table with faer's GEMM (counts precomputed: only the product is timed).
struct DenseCounts {
    rows: usize,
    width: usize,
    counts: Vec<f64>,
}

impl DenseCounts {
    fn new(model: &HistogramModel, set: &ContactSet) -> Self {
        let (bins, channels) = (model.bins(), model.channels());
        let width = bins * channels;
        let mut counts = vec![0.0; set.len() * width];
        let per = model.samples() * channels;
        for (row, contact) in counts
            .chunks_exact_mut(width)
            .zip(set.values().chunks_exact(per))
        {
            for sample in contact.chunks_exact(channels) {
                for (k, &v) in sample.iter().enumerate() {
                    row[k * bins + model.bin_of(k, v)] += 1.0;
                }
            }
        }
        Self {
            rows: set.len(),
            width,
            counts,
        }
    }

    fn product(&self, model: &HistogramModel, par: Par) -> Vec<f64> {
        let n = model.n_classes();
        let mut out = vec![0.0; self.rows * n];
        matmul(
            MatMut::from_row_major_slice_mut(&mut out, self.rows, n),
            Accum::Replace,
            MatRef::from_row_major_slice(&self.counts, self.rows, self.width),
            MatRef::from_row_major_slice(model.log_table(), self.width, n),
            1.0 / (model.samples() * model.channels()) as f64,
            par,
        );
        out
    }
}

fn benches(c: &mut Criterion) {
    let space = space();
    let train = synthetic(&space, 1);
    let test = synthetic(&space, 2);
    let params = HistogramParams::default().check().unwrap();
    let model = HistogramModel::train(&space, &train, &params).unwrap();
    eprintln!(
        "synthetic test taps occupy {:.1} of {} (channel, bin) rows on average",
        mean_occupied(&model, &test),
        CHANNELS * model.bins()
    );

    c.bench_function("likelihood_matrix 10k taps x 1k classes", |b| {
        b.iter(|| model.likelihood_matrix(black_box(&test)).unwrap())
    });
    c.bench_function(
        "linear_likelihood_rows 10k taps x 1k classes (matrix + table)",
        |b| b.iter(|| model.linear_likelihood_rows(black_box(&test)).unwrap()),
    );
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    c.bench_function("likelihood_matrix 10k taps x 1k classes, one thread", |b| {
        b.iter(|| one.install(|| model.likelihood_matrix(black_box(&test)).unwrap()))
    });
    let dense = DenseCounts::new(&model, &test);
    c.bench_function(
        "faer dense GEMM 10k taps x 1k classes (the previous kernel)",
        |b| b.iter(|| dense.product(&model, Par::rayon(0))),
    );
    c.bench_function("faer dense GEMM 10k taps x 1k classes, one thread", |b| {
        b.iter(|| dense.product(&model, Par::Seq))
    });
    let mut out = vec![0.0; model.n_classes()];
    c.bench_function("log_likelihood one contact x 1k classes", |b| {
        b.iter(|| {
            model
                .log_likelihood_into(black_box(test.contact(17)), &mut out)
                .unwrap();
            black_box(&out);
        })
    });
    // The same over 64 different contacts in turn (a replay: the table rows come from L3).
    let mut t = 0;
    c.bench_function(
        "log_likelihood one contact x 1k classes, contacts in turn",
        |b| {
            b.iter(|| {
                t = (t + 97) % test.len();
                model
                    .log_likelihood_into(black_box(test.contact(t)), &mut out)
                    .unwrap();
                black_box(&out);
            })
        },
    );
    c.bench_function("train 10k taps x 1k classes", |b| {
        b.iter(|| HistogramModel::train(&space, black_box(&train), &params).unwrap())
    });
}

criterion_group! {
    name = model;
    config = Criterion::default().sample_size(10);
    targets = benches
}
criterion_main!(model);
