//! Allocation-free numeric kernels over belief-sized slices, written in
//! fixed-width chunks with independent accumulators so LLVM can vectorise them
//! and the additions do not wait on one another.
//!
//! Each kernel is an `#[inline(always)]` body (`*_body`) run through
//! [`dispatch`], so it is compiled for AVX-512 and AVX2 as well and chosen at
//! run time; the bodies are also the scalar references of the tests.
//!
//! The sums are reassociated for speed (many partial sums, combined at the
//! end), so they differ from a left-to-right loop in the last bits (relative
//! ~1e-15 at 1,000 terms); each kernel keeps one fixed order, so its results
//! do not depend on the instruction set or the thread count.

use crate::exp::exp_nonpos;
use crate::simd::dispatch;

/// Independent accumulators of [`sum`]: four AVX-512 vectors (eight AVX2
/// ones), so a 1,000-entry sum is chains of 31 additions instead of 125.
const LANES: usize = 32;

/// Locations per block of the marginal kernels: each identity marginal is
/// summed in this many interleaved partial sums (location `l` goes to partial
/// `l mod BLOCK`), so a 200-location chain becomes 25 additions long.
const BLOCK: usize = 8;
const _: () = assert!(BLOCK == 8, "combine() folds eight partial sums");

/// Sum of `xs`: [`LANES`] partial sums (lane `k` adds the entries `32 c + k`
/// of the whole chunks), a fixed-order reduction, then the tail.
pub(crate) fn sum(xs: &[f64]) -> f64 {
    pulp::Arch::new().dispatch(Sum(xs))
}

/// [`sum`] on the baseline instruction set: the scalar reference of the tests.
#[cfg(test)]
pub(crate) fn sum_body(xs: &[f64]) -> f64 {
    use pulp::WithSimd;
    Sum(xs).with_simd(pulp::Scalar::new())
}

/// The lane sums of [`sum`] with explicit vectors (the loop and SLP
/// vectorisers leave an array of accumulators in narrow registers): four
/// AVX-512 vectors, eight AVX2 ones or 32 scalars hold the same 32 lane sums,
/// so every instruction set adds in one order and gives the same bits.
struct Sum<'a>(&'a [f64]);

impl pulp::WithSimd for Sum<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> f64 {
        const {
            assert!(
                LANES.is_multiple_of(S::F64_LANES),
                "whole vectors per chunk"
            )
        };
        let (chunks, tail) = self.0.as_chunks::<LANES>();
        let mut lanes = [0.0; LANES];
        let (acc, _) = S::as_mut_simd_f64s(&mut lanes);
        for c in chunks {
            let (v, _) = S::as_simd_f64s(c);
            for (a, &x) in acc.iter_mut().zip(v) {
                *a = simd.add_f64s(*a, x);
            }
        }
        fold_lanes(lanes, tail)
    }
}

/// The end of [`sum`]: its [`LANES`] lane sums folded pairwise (16, 8, 4, 2,
/// 1 apart), then the tail added in order.
#[inline(always)]
fn fold_lanes(mut lanes: [f64; LANES], tail: &[f64]) -> f64 {
    let mut width = LANES / 2;
    while width > 0 {
        for k in 0..width {
            lanes[k] += lanes[k + width];
        }
        width /= 2;
    }
    lanes[0] + tail.iter().sum::<f64>()
}

/// Multiplies every entry of `xs` by `factor`.
pub(crate) fn scale(xs: &mut [f64], factor: f64) {
    dispatch(
        #[inline(always)]
        || scale_body(xs, factor),
    )
}

#[inline(always)]
pub(crate) fn scale_body(xs: &mut [f64], factor: f64) {
    for x in xs {
        *x *= factor;
    }
}

/// Index and value of the largest entry; ties go to the lowest index.
/// `(0, -inf)` for an empty slice; NaN entries are never chosen.
///
/// The maximum in eight lanes (order-free: `max` is exact), then the first
/// entry equal to it: two branch-free passes instead of one compare-and-branch
/// per entry.
#[inline(always)]
pub(crate) fn argmax(xs: &[f64]) -> (usize, f64) {
    let (chunks, tail) = xs.as_chunks::<8>();
    let mut high = [f64::NEG_INFINITY; 8];
    for c in chunks {
        for k in 0..8 {
            high[k] = if c[k] > high[k] { c[k] } else { high[k] };
        }
    }
    let max = tail
        .iter()
        .chain(&high)
        .fold(f64::NEG_INFINITY, |m, &v| if v > m { v } else { m });
    match xs.iter().position(|&x| x == max) {
        Some(i) if max > f64::NEG_INFINITY => (i, max),
        _ => (0, f64::NEG_INFINITY),
    }
}

/// `out[n] = prior[n] * lik[n]`; returns the sum of `out` (by [`sum`]). All
/// slices have one length.
pub(crate) fn weigh_linear(prior: &[f64], lik: &[f64], out: &mut [f64]) -> f64 {
    dispatch(
        #[inline(always)]
        || weigh(prior, lik, out, |l| l),
    );
    sum(out)
}

/// `out[n] = prior[n] * lik[n]` with a single-precision row; returns the sum of
/// `out` (by [`sum`]).
///
/// The row usually comes from a table larger than the cache (a replayed
/// contact), so every one of its 64-byte lines is asked for first
/// ([`crate::prefetch::prefetch_lines`]): all its cache misses are then in
/// flight at once instead of as far ahead as the out-of-order window reaches
/// into the multiply loop (a random 4 KB row read 305-373 ns with the lines
/// prefetched first, 364-453 ns without, 319-402 ns with one load per line
/// first; docs/performance.md, session 11).
///
/// The product and its sum are one pass: each 32-entry chunk of products is
/// stored and added to [`sum`]'s lane sums while still in registers, in
/// [`sum`]'s order (the same bits as [`weigh`] and then [`sum`], tested), so
/// the normalisation that waits for the sum starts as soon as the last
/// product is made.
pub(crate) fn weigh_linear_f32(prior: &[f64], lik: &[f32], out: &mut [f64]) -> f64 {
    crate::prefetch::prefetch_lines(lik);
    crate::simd::dispatch_widen(WeighSum {
        prior: Some(prior),
        lik,
        out,
    })
    .0
}

/// [`weigh_linear_f32`]'s pass compiled for the instruction set `simd`
/// (AVX-512, AVX2 or baseline), whatever this CPU prefers, from `prior` or
/// (`None`) in place as [`weigh_linear_f32_in_place`] (the prior's sum is
/// then the second value, else 0): the tests check that each gives the bits
/// of the two-pass reference.
#[cfg(test)]
pub(crate) fn weigh_linear_f32_on<S: crate::simd::Widen>(
    simd: S,
    prior: Option<&[f64]>,
    lik: &[f32],
    out: &mut [f64],
) -> (f64, f64) {
    use crate::simd::WidenOp;
    simd.vectorize(
        #[inline(always)]
        || WeighSum { prior, lik, out }.run(simd),
    )
}

/// [`weigh_linear_f32`]'s pass: the sum of the products and, weighed in
/// place, the sum of the prior (else 0), each in [`sum`]'s order.
struct WeighSum<'a> {
    /// `None`: `out` holds the prior and is weighed in place.
    prior: Option<&'a [f64]>,
    lik: &'a [f32],
    out: &'a mut [f64],
}

impl crate::simd::WidenOp for WeighSum<'_> {
    type Output = (f64, f64);

    #[inline(always)]
    fn run<S: crate::simd::Widen>(self, simd: S) -> (f64, f64) {
        const {
            assert!(
                LANES.is_multiple_of(S::F64_LANES),
                "whole vectors per chunk"
            )
        };
        let n = self.out.len().min(self.lik.len());
        let n = self.prior.map_or(n, |p| n.min(p.len()));
        let (lik, out) = (&self.lik[..n], &mut self.out[..n]);
        let (out_chunks, out_tail) = out.as_chunks_mut::<LANES>();
        let (lik_chunks, lik_tail) = lik.as_chunks::<LANES>();
        let mut lanes = [0.0; LANES];
        let (acc, _) = S::as_mut_simd_f64s(&mut lanes);
        let prior_total = match self.prior {
            Some(prior) => {
                let (prior_chunks, prior_tail) = prior[..n].as_chunks::<LANES>();
                for ((o, p), l) in out_chunks.iter_mut().zip(prior_chunks).zip(lik_chunks) {
                    let (o, _) = S::as_mut_simd_f64s(o);
                    let (p, _) = S::as_simd_f64s(p);
                    for (j, ((a, o), &p)) in acc.iter_mut().zip(o).zip(p).enumerate() {
                        *o = simd.mul_f64s(p, simd.widen(&l[j * S::F64_LANES..]));
                        *a = simd.add_f64s(*a, *o);
                    }
                }
                weigh(prior_tail, lik_tail, out_tail, f64::from);
                0.0
            }
            None => {
                let mut prior_lanes = [0.0; LANES];
                let (prior_acc, _) = S::as_mut_simd_f64s(&mut prior_lanes);
                for (o, l) in out_chunks.iter_mut().zip(lik_chunks) {
                    let (o, _) = S::as_mut_simd_f64s(o);
                    for (j, ((a, b), o)) in
                        acc.iter_mut().zip(prior_acc.iter_mut()).zip(o).enumerate()
                    {
                        *b = simd.add_f64s(*b, *o);
                        *o = simd.mul_f64s(*o, simd.widen(&l[j * S::F64_LANES..]));
                        *a = simd.add_f64s(*a, *o);
                    }
                }
                let prior_total = fold_lanes(prior_lanes, out_tail);
                weigh_in_place(out_tail, lik_tail, f64::from);
                prior_total
            }
        };
        (fold_lanes(lanes, out_tail), prior_total)
    }
}

/// The product of [P000 Eq. 3] for [`weigh_linear`] and [`weigh_linear_f32`]
/// (their normaliser [P000 Eq. 4] is [`sum`] of `out` afterwards, in L1).
///
/// A plain element-wise loop, which the loop vectoriser turns into full-width
/// code (conversions included); a loop fused with the sum was left scalar.
#[inline(always)]
pub(crate) fn weigh<T: Copy>(prior: &[f64], lik: &[T], out: &mut [f64], wide: impl Fn(T) -> f64) {
    let n = out.len().min(prior.len()).min(lik.len());
    let (prior, lik, out) = (&prior[..n], &lik[..n], &mut out[..n]);
    for ((o, &p), &l) in out.iter_mut().zip(prior).zip(lik) {
        *o = p * wide(l);
    }
}

/// `xs[n] *= wide(lik[n])`: [`weigh`] with the prior in `xs` (the same bits).
#[inline(always)]
pub(crate) fn weigh_in_place<T: Copy>(xs: &mut [f64], lik: &[T], wide: impl Fn(T) -> f64) {
    for (x, &l) in xs.iter_mut().zip(lik) {
        *x *= wide(l);
    }
}

/// `xs[n] *= wide(lik[n])`; returns the sums (by [`sum`]) of `xs` after and
/// before: the normaliser of [P000 Eqs. 3-4] for a prior already in `xs` (a
/// shifted belief) and the prior's own mass (the shift's normaliser).
pub(crate) fn weigh_sum_in_place<T: Copy>(
    xs: &mut [f64],
    lik: &[T],
    wide: impl Fn(T) -> f64,
) -> (f64, f64) {
    let prior_total = sum(xs);
    dispatch(
        #[inline(always)]
        || weigh_in_place(xs, lik, wide),
    );
    (sum(xs), prior_total)
}

/// [`weigh_linear_f32`] with the prior in `xs`, weighed in place: the same
/// bits as [`weigh_sum_in_place`] in one pass (both sums gathered while the
/// products are made; no prefetch: the caller asks for the row first).
pub(crate) fn weigh_linear_f32_in_place(xs: &mut [f64], lik: &[f32]) -> (f64, f64) {
    crate::simd::dispatch_widen(WeighSum {
        prior: None,
        lik,
        out: xs,
    })
}

/// Marginals of a location-major joint belief [P000 Eqs. 5-6] and their MAP
/// indices (as used by [P000 Eqs. 7-8], ties to the lowest index).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Marginals {
    /// `P(x_l | z_{1:t})`, length `N_loc`.
    pub(crate) location: Vec<f64>,
    /// `P(w_i | z_{1:t})`, length `N_id`.
    pub(crate) identity: Vec<f64>,
    /// `argmax_l` of `location`.
    pub(crate) map_location: usize,
    /// `location[map_location]`, the largest location marginal (the move
    /// decision of [P000 Eq. 8] compares it with `theta_loc`).
    pub(crate) max_location: f64,
    /// `argmax_i` of `identity`.
    pub(crate) map_identity: usize,
}

impl Marginals {
    pub(crate) fn new(n_loc: usize, n_id: usize) -> Self {
        Self {
            location: vec![0.0; n_loc],
            identity: vec![0.0; n_id],
            map_location: 0,
            max_location: f64::NEG_INFINITY,
            map_identity: 0,
        }
    }
}

/// Multiplies every entry of `xs` (location-major, `N_id` per location) by
/// `factor` (the normalisation of [P000 Eq. 3]) and writes both marginals of
/// the result [P000 Eqs. 5-6] into `m`, in one pass.
///
/// `P(x_l)` is summed over `i` ascending; `P(w_i)` in [`BLOCK`] interleaved
/// partial sums over the locations (`l mod BLOCK`), combined pairwise, so no
/// addition chain is longer than `N_loc / BLOCK`. Small `N_id` (1-8) use
/// register accumulators; the lazy [`identity_sums`] and [`location_sums`]
/// add in the same orders.
pub(crate) fn scale_with_marginals(xs: &mut [f64], factor: f64, m: &mut Marginals) {
    dispatch(
        #[inline(always)]
        || scale_with_marginals_body(xs, factor, m),
    )
}

#[inline(always)]
pub(crate) fn scale_with_marginals_body(xs: &mut [f64], factor: f64, m: &mut Marginals) {
    match m.identity.len() {
        1 => scale_marg_n::<1, { BLOCK }>(xs, factor, m),
        2 => scale_marg_n::<2, { 2 * BLOCK }>(xs, factor, m),
        3 => scale_marg_n::<3, { 3 * BLOCK }>(xs, factor, m),
        4 => scale_marg_n::<4, { 4 * BLOCK }>(xs, factor, m),
        5 => scale_marg_n::<5, { 5 * BLOCK }>(xs, factor, m),
        6 => scale_marg_n::<6, { 6 * BLOCK }>(xs, factor, m),
        7 => scale_marg_n::<7, { 7 * BLOCK }>(xs, factor, m),
        8 => scale_marg_n::<8, { 8 * BLOCK }>(xs, factor, m),
        _ => scale_marg_any(xs, factor, m),
    }
    m.map_identity = argmax(&m.identity).0;
}

/// [`scale_with_marginals`] for `N` identities, `M = BLOCK * N`: two plain
/// loops that vectorise (scale and identity partial sums over blocks of
/// `BLOCK` locations; then the location sums and their argmax).
#[inline(always)]
fn scale_marg_n<const N: usize, const M: usize>(xs: &mut [f64], factor: f64, m: &mut Marginals) {
    debug_assert_eq!(M, BLOCK * N);
    // `part[b * N + i]`: the identity-`i` mass of the locations `l = b (mod BLOCK)`.
    let mut part = [0.0; M];
    let (blocks, rest) = xs.as_chunks_mut::<M>();
    for block in blocks {
        for k in 0..M {
            block[k] *= factor;
            part[k] += block[k];
        }
    }
    for (p, x) in part.iter_mut().zip(rest) {
        *x *= factor;
        *p += *x;
    }
    m.identity.copy_from_slice(&combine::<N, M>(&part));
    location_rows::<N>(xs, &mut m.location);
    (m.map_location, m.max_location) = argmax(&m.location);
}

/// `out[l] = sum_i rows[l * N + i]`, each over `i` ascending from 0 [P000 Eq. 5].
#[inline(always)]
fn location_rows<const N: usize>(xs: &[f64], out: &mut [f64]) {
    for (o, row) in out.iter_mut().zip(xs.as_chunks::<N>().0) {
        let mut s = 0.0;
        for &p in row {
            s += p;
        }
        *o = s;
    }
}

/// `sum_b part[b * N + i]` for each `i`, pairwise in a fixed order.
#[inline(always)]
fn combine<const N: usize, const M: usize>(part: &[f64; M]) -> [f64; N] {
    let mut out = [0.0; N];
    for i in 0..N {
        let p = |b: usize| part[b * N + i];
        out[i] = ((p(0) + p(4)) + (p(1) + p(5))) + ((p(2) + p(6)) + (p(3) + p(7)));
    }
    out
}

#[inline(always)]
fn scale_marg_any(xs: &mut [f64], factor: f64, m: &mut Marginals) {
    let n_id = m.identity.len();
    m.identity.fill(0.0);
    let mut best = (0, f64::NEG_INFINITY);
    for (l, (row, loc)) in xs
        .chunks_exact_mut(n_id)
        .zip(m.location.iter_mut())
        .enumerate()
    {
        let mut s = 0.0;
        for (x, id) in row.iter_mut().zip(m.identity.iter_mut()) {
            *x *= factor;
            s += *x;
            *id += *x;
        }
        *loc = s;
        if s > best.1 {
            best = (l, s);
        }
    }
    (m.map_location, m.max_location) = best;
}

/// `out[i] = sum_l xs[l * N_id + i]` with `N_id = out.len()`: the identity
/// marginal [P000 Eq. 6] of a location-major belief, for small `N_id` (1-8) in
/// the interleaved order of [`scale_with_marginals`] (bit-identical to it),
/// above that over `l` ascending, as [`scale_with_marginals`] does there.
pub(crate) fn identity_sums(xs: &[f64], out: &mut [f64]) {
    dispatch(
        #[inline(always)]
        || match out.len() {
            1 => identity_sums_n::<1, { BLOCK }>(xs, out),
            2 => identity_sums_n::<2, { 2 * BLOCK }>(xs, out),
            3 => identity_sums_n::<3, { 3 * BLOCK }>(xs, out),
            4 => identity_sums_n::<4, { 4 * BLOCK }>(xs, out),
            5 => identity_sums_n::<5, { 5 * BLOCK }>(xs, out),
            6 => identity_sums_n::<6, { 6 * BLOCK }>(xs, out),
            7 => identity_sums_n::<7, { 7 * BLOCK }>(xs, out),
            8 => identity_sums_n::<8, { 8 * BLOCK }>(xs, out),
            n => {
                out.fill(0.0);
                for row in xs.chunks_exact(n) {
                    for (o, &p) in out.iter_mut().zip(row) {
                        *o += p;
                    }
                }
            }
        },
    )
}

#[inline(always)]
fn identity_sums_n<const N: usize, const M: usize>(xs: &[f64], out: &mut [f64]) {
    let mut part = [0.0; M];
    let (blocks, rest) = xs.as_chunks::<M>();
    for block in blocks {
        for k in 0..M {
            part[k] += block[k];
        }
    }
    for (p, &x) in part.iter_mut().zip(rest) {
        *p += x;
    }
    out.copy_from_slice(&combine::<N, M>(&part));
}

/// `out[l] = sum_i xs[l * N_id + i]` with `N_id = xs.len() / out.len()`, each
/// summed over `i` ascending from 0: the location marginal [P000 Eq. 5].
/// Returns its argmax (ties to the lowest index) and maximum.
pub(crate) fn location_sums(xs: &[f64], out: &mut [f64]) -> (usize, f64) {
    dispatch(
        #[inline(always)]
        || {
            let n_id = xs.len() / out.len().max(1);
            let mut best = (0, f64::NEG_INFINITY);
            for (l, (o, row)) in out.iter_mut().zip(xs.chunks_exact(n_id)).enumerate() {
                let mut s = 0.0;
                for &p in row {
                    s += p;
                }
                *o = s;
                if s > best.1 {
                    best = (l, s);
                }
            }
            best
        },
    )
}

/// Smallest and largest entries of `xs` (`+inf`, `-inf` if empty) and a probe
/// that is NaN iff some entry is NaN or infinite.
pub(crate) fn range_and_probe(xs: &[f64]) -> (f64, f64, f64) {
    dispatch(
        #[inline(always)]
        || range_and_probe_body(xs),
    )
}

#[inline(always)]
pub(crate) fn range_and_probe_body(xs: &[f64]) -> (f64, f64, f64) {
    let (chunks, tail) = xs.as_chunks::<8>();
    let mut low = [f64::INFINITY; 8];
    let mut high = [f64::NEG_INFINITY; 8];
    let mut probe = [0.0; 8];
    for c in chunks {
        for k in 0..8 {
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
    let mut nan = reduce8(probe);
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
    dispatch(
        #[inline(always)]
        || weigh_log_body(prior, log_lik, shift, out),
    );
    sum(out)
}

#[inline(always)]
pub(crate) fn weigh_log_body(prior: &[f64], log_lik: &[f64], shift: f64, out: &mut [f64]) {
    // A plain element-wise loop (no reduction) so the loop vectoriser takes it.
    for ((o, &p), &l) in out.iter_mut().zip(prior).zip(log_lik) {
        *o = p * exp_nonpos(l - shift);
    }
}

/// Pairwise reduction of eight partial sums in a fixed order.
#[inline(always)]
fn reduce8(acc: [f64; 8]) -> f64 {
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
