//! Allocation-free numeric kernels over belief-sized slices, written in
//! fixed-width chunks with one accumulator per lane so LLVM can vectorise them.

use crate::exp::exp_nonpos;

/// Lanes per chunk (independent accumulators).
const LANES: usize = 8;

/// Sum of `xs` (lane-wise partial sums, then a fixed-order reduction).
pub(crate) fn sum(xs: &[f64]) -> f64 {
    let (chunks, tail) = xs.as_chunks::<LANES>();
    let mut acc = [0.0; LANES];
    for c in chunks {
        for k in 0..LANES {
            acc[k] += c[k];
        }
    }
    reduce(acc) + tail.iter().sum::<f64>()
}

/// Multiplies every entry of `xs` by `factor`.
pub(crate) fn scale(xs: &mut [f64], factor: f64) {
    for x in xs {
        *x *= factor;
    }
}

/// Index and value of the largest entry; ties go to the lowest index.
/// `(0, -inf)` for an empty slice; NaN entries are never chosen.
pub(crate) fn argmax(xs: &[f64]) -> (usize, f64) {
    let mut best = (0, f64::NEG_INFINITY);
    for (i, &x) in xs.iter().enumerate() {
        if x > best.1 {
            best = (i, x);
        }
    }
    best
}

/// `out[n] = prior[n] * lik[n]`; returns the sum of `out`. All slices have one length.
pub(crate) fn weigh_linear(prior: &[f64], lik: &[f64], out: &mut [f64]) -> f64 {
    for ((o, &p), &l) in out.iter_mut().zip(prior).zip(lik) {
        *o = p * l;
    }
    sum(out)
}

/// `out[n] = prior[n] * lik[n]` with a single-precision row; returns the sum of `out`.
pub(crate) fn weigh_linear_f32(prior: &[f64], lik: &[f32], out: &mut [f64]) -> f64 {
    for ((o, &p), &l) in out.iter_mut().zip(prior).zip(lik) {
        *o = p * f64::from(l);
    }
    sum(out)
}

/// Smallest and largest entries of `xs` (`+inf`, `-inf` if empty) and a probe
/// that is NaN iff some entry is NaN or infinite.
pub(crate) fn range_and_probe(xs: &[f64]) -> (f64, f64, f64) {
    let (chunks, tail) = xs.as_chunks::<LANES>();
    let mut low = [f64::INFINITY; LANES];
    let mut high = [f64::NEG_INFINITY; LANES];
    let mut probe = [0.0; LANES];
    for c in chunks {
        for k in 0..LANES {
            let v = c[k];
            low[k] = if v < low[k] { v } else { low[k] };
            high[k] = if v > high[k] { v } else { high[k] };
            probe[k] += v * 0.0;
        }
    }
    let mut min = low
        .into_iter()
        .fold(f64::INFINITY, |m, v| if v < m { v } else { m });
    let mut max = high
        .into_iter()
        .fold(f64::NEG_INFINITY, |m, v| if v > m { v } else { m });
    let mut nan = reduce(probe);
    for &v in tail {
        min = if v < min { v } else { min };
        max = if v > max { v } else { max };
        nan += v * 0.0;
    }
    (min, max, nan)
}

/// `out[n] = prior[n] * exp(log_lik[n] - shift)`; returns the sum of `out`.
/// `shift` must be at least every `log_lik[n]` (the row maximum), so the exp
/// arguments are non-positive ([`exp_nonpos`]). All slices have one length.
pub(crate) fn weigh_log(prior: &[f64], log_lik: &[f64], shift: f64, out: &mut [f64]) -> f64 {
    // A plain element-wise loop (no reduction) so the loop vectoriser takes it.
    for ((o, &p), &l) in out.iter_mut().zip(prior).zip(log_lik) {
        *o = p * exp_nonpos(l - shift);
    }
    sum(out)
}

/// Pairwise reduction of lane sums in a fixed order.
fn reduce(acc: [f64; LANES]) -> f64 {
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_match_naive_loops() {
        let xs: Vec<f64> = (0..21).map(|i| (i as f64 * 0.37).sin()).collect();
        let naive: f64 = xs.iter().sum();
        assert!((sum(&xs) - naive).abs() < 1e-14);
        assert_eq!(argmax(&[1.0, 3.0, 3.0, 2.0]), (1, 3.0));
        assert_eq!(argmax(&[]), (0, f64::NEG_INFINITY));
        let prior = vec![0.5; 21];
        let lik: Vec<f64> = xs.iter().map(|x| x + 1.0).collect();
        let mut out = vec![0.0; 21];
        let total = weigh_linear(&prior, &lik, &mut out);
        assert!((total - 0.5 * (naive + 21.0)).abs() < 1e-13);
        let (min, max, probe) = range_and_probe(&xs);
        assert_eq!(min, xs.iter().copied().fold(f64::INFINITY, f64::min));
        assert_eq!(max, xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
        assert_eq!(probe, 0.0);
        let total = weigh_log(&prior, &xs, max, &mut out);
        let naive: f64 = xs.iter().map(|x| 0.5 * (x - max).exp()).sum();
        assert!((total - naive).abs() < 1e-14);
    }

    #[test]
    fn probes_catch_non_finite_entries_in_chunks_and_tails() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for at in [3, 19] {
                let mut xs = vec![1.0; 20];
                xs[at] = bad;
                assert!(range_and_probe(&xs).2.is_nan());
            }
        }
        let mut xs = vec![1.0; 20];
        xs[17] = -2.0;
        assert_eq!(range_and_probe(&xs).0, -2.0);
    }
}
