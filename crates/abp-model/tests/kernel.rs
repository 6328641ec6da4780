//! The sparse SIMD likelihood kernels against faer's dense matrix product and against
//! each other, at class counts that exercise the 32-class register blocks, the vector
//! tail and the scalar tail; and the linear-domain rows against `f64::exp`.

use abp_core::{ClassSpace, ContactSet, Identity, JointClass, LocationAxis};
use abp_model::{HistogramModel, HistogramParams, linear_likelihood_row};
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use proptest::prelude::*;

fn model_and_test(
    n_loc: usize,
    samples: usize,
    channels: usize,
    bins: usize,
    seed: u64,
    taps: usize,
) -> (HistogramModel, ContactSet) {
    let space = ClassSpace::new(
        vec![LocationAxis::new("x", "mm", 0.0, 1.0, n_loc).unwrap()],
        Identity::labelled("object", ["a", "b"]).unwrap(),
    )
    .unwrap();
    let n = space.len();
    let per = samples * channels;
    // A deterministic, class-dependent signal (no RNG needed: proptest varies the shape).
    let value = |t: usize, i: usize| {
        let x = (t as f64 * 0.618 + i as f64 * 0.37 + seed as f64 * 0.11).sin();
        x * 3.0 + (t % n) as f64 * 0.05
    };
    let train_values = (0..3 * n * per).map(|i| value(i / per, i % per)).collect();
    let train_classes = (0..3 * n).map(|t| JointClass(t % n)).collect();
    let train = ContactSet::new(samples, channels, train_values, train_classes).unwrap();
    let params = HistogramParams {
        bins,
        epsilon: 1e-6,
        ..Default::default()
    }
    .check()
    .unwrap();
    let model = HistogramModel::train(&space, &train, &params).unwrap();
    let test_values = (0..taps * per)
        .map(|i| value(i / per + 7919, i % per) * 1.3)
        .collect();
    let test = ContactSet::new(samples, channels, test_values, vec![JointClass(0); taps]).unwrap();
    (model, test)
}

/// The dense form of [P000 Eq. 2]: `counts [taps, channels*bins] x table / (samples*channels)`.
fn dense(model: &HistogramModel, set: &ContactSet) -> Vec<f64> {
    let (n, bins, channels) = (model.n_classes(), model.bins(), model.channels());
    let width = bins * channels;
    let per = model.samples() * channels;
    let mut counts = vec![0.0; set.len() * width];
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
    let mut out = vec![0.0; set.len() * n];
    matmul(
        MatMut::from_row_major_slice_mut(&mut out, set.len(), n),
        Accum::Replace,
        MatRef::from_row_major_slice(&counts, set.len(), width),
        MatRef::from_row_major_slice(model.log_table(), width, n),
        1.0 / per as f64,
        Par::Seq,
    );
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Batch rows equal single-contact rows bit for bit and faer's dense GEMM within
    /// 1e-12 relative (only the summation order differs).
    #[test]
    fn sparse_kernels_agree_with_each_other_and_with_the_dense_product(
        n_loc in 1usize..70,
        samples in 1usize..12,
        channels in 1usize..5,
        bins in 2usize..40,
        seed in 0u64..1000,
        taps in 1usize..80,
    ) {
        let (model, test) = model_and_test(n_loc, samples, channels, bins, seed, taps);
        let matrix = model.likelihood_matrix(&test).unwrap();
        let reference = dense(&model, &test);
        for t in 0..test.len() {
            let single = model.log_likelihood(test.contact(t)).unwrap();
            prop_assert_eq!(matrix.row(t), &single[..], "tap {}", t);
        }
        for (a, b) in matrix.as_slice().iter().zip(&reference) {
            prop_assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{} vs {}", a, b);
        }
    }

    /// The fused linear rows equal the matrix rows put through `linear_likelihood_row`,
    /// and `exp(ll - max)` of `f64::exp` within the f32 rounding.
    #[test]
    fn linear_rows_are_the_exponentiated_matrix(
        n_loc in 1usize..70,
        bins in 2usize..40,
        seed in 0u64..1000,
        taps in 1usize..80,
    ) {
        let (model, test) = model_and_test(n_loc, 5, 3, bins, seed, taps);
        let n = model.n_classes();
        let matrix = model.likelihood_matrix(&test).unwrap();
        let linear = model.linear_likelihood_rows(&test).unwrap();
        prop_assert_eq!(linear.len(), test.len() * n);
        let mut row = vec![0.0f32; n];
        for t in 0..test.len() {
            let max = linear_likelihood_row(matrix.row(t), &mut row, t).unwrap();
            prop_assert_eq!(&linear[t * n..(t + 1) * n], &row[..]);
            for (&ll, &v) in matrix.row(t).iter().zip(&row) {
                let want = (ll - max).exp();
                let want = if want < 1e-300 { 0.0 } else { want as f32 };
                prop_assert!((v - want).abs() <= want * 1.2e-7, "{} vs {}", v, want);
            }
        }
    }
}

#[test]
fn solid_size_rows_match_the_dense_product() {
    // 200 x 2 = 400 classes, 12 channels x 50 samples, 100 bins: the shape of the SOLID
    // data, with every class block full.
    let (model, test) = model_and_test(200, 50, 12, 100, 3, 70);
    let matrix = model.likelihood_matrix(&test).unwrap();
    let reference = dense(&model, &test);
    let worst = matrix
        .as_slice()
        .iter()
        .zip(&reference)
        .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
        .fold(0.0, f64::max);
    assert!(worst < 1e-13, "worst relative difference {worst:e}");
}
