//! Linear-domain likelihood rows: `exp(log P(z | c_n) - max_n log P(z | c_n))` in
//! single precision, the likelihood of [P000 Eq. 2] up to a per-row constant (which
//! cancels in the normalisation of the Bayes update).
//!
//! The exponential is a vectorisable polynomial (`exp_nonpositive`, within a few f64
//! ulps of `f64::exp` on `[-110, 0]`), so a row is exponentiated at SIMD width instead
//! of one libm call per value; rounded to `f32` the two agree except where an f64 value
//! lies within a few ulps of an f32 rounding boundary.

use pulp::{Simd, WithSimd};

use crate::kernel::dispatch;
use crate::{ModelError, Result};

/// Below this (`exp(-110) = 1.7e-48`) the `f32` value rounds to zero anyway.
const CUT: f64 = -110.0;

/// `exp(x)` for `x` in `[-110, 0]`: `2^k * p(r)` with `x = k ln 2 + r`, `|r| <= ln 2 / 2`,
/// `p` the Taylor polynomial of degree 13 (truncation below 1e-17).
#[inline(always)]
fn exp_nonpositive(x: f64) -> f64 {
    // fdlibm's split of ln 2: `k * LN2_HI` is exact for |k| < 2^20.
    const LN2_HI: f64 = 6.931_471_803_691_238e-1;
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    // Adding 1.5 * 2^52 rounds to an integer held in the low mantissa bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let kf = x * std::f64::consts::LOG2_E + ROUND;
    let k = kf - ROUND;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 6_227_020_800.0; // 1/13!
    for d in [
        479_001_600.0,
        39_916_800.0,
        3_628_800.0,
        362_880.0,
        40_320.0,
        5_040.0,
        720.0,
        120.0,
        24.0,
        6.0,
        2.0,
        1.0,
        1.0,
    ] {
        p = p * r + 1.0 / d;
    }
    // The low 12 bits of `kf`'s mantissa hold `k` (two's complement); `k + 1023` is the
    // biased exponent of `2^k` (in 864..=1023 for x in [-110, 0]).
    let scale = f64::from_bits(kf.to_bits().wrapping_add(1023) << 52);
    p * scale
}

/// Max and exponentiation of one row.
struct LinearRow<'a> {
    row: &'a [f64],
    out: &'a mut [f32],
}

impl WithSimd for LinearRow<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        let Self { row, out } = self;
        let (head, tail) = S::as_simd_f64s(row);
        let mut m = simd.splat_f64s(f64::NEG_INFINITY);
        for &v in head {
            m = simd.max_f64s(m, v);
        }
        let max = tail.iter().copied().fold(simd.reduce_max_f64s(m), f64::max);
        if !max.is_finite() {
            return max;
        }
        for (o, &ll) in out.iter_mut().zip(row) {
            let x = ll - max;
            // `x >= CUT` is false for NaN, which must stay NaN (and fail the row check).
            let v = if x >= CUT {
                exp_nonpositive(x)
            } else if x.is_nan() {
                x
            } else {
                0.0
            };
            // Below the smallest normal `f32` the value is zero: the table then needs no
            // flush pass of its own (and no subnormal arithmetic ever happens).
            let f = v as f32;
            *o = if f < f32::MIN_POSITIVE { 0.0 } else { f };
        }
        max
    }
}

/// Writes `exp(row[n] - max(row))` into `out` as `f32` and returns the max; a value
/// below `f32::MIN_POSITIVE` (the smallest normal `f32`) is written as zero.
///
/// # Errors
/// [`ModelError::NonFiniteLikelihood`] (with `row_index`) when the row's max is not
/// finite; [`ModelError::ShapeMismatch`] when the lengths differ.
pub fn linear_likelihood_row(row: &[f64], out: &mut [f32], row_index: usize) -> Result<f64> {
    if out.len() != row.len() {
        return Err(ModelError::ShapeMismatch {
            what: "linear likelihood row length",
            expected: row.len(),
            found: out.len(),
        });
    }
    let max = dispatch(LinearRow { row, out });
    if max.is_finite() {
        Ok(max)
    } else {
        Err(ModelError::NonFiniteLikelihood { row: row_index })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polynomial_exp_matches_libm_to_a_few_ulps() {
        let mut worst: f64 = 0.0;
        for i in 0..=220_000 {
            let x = -(i as f64) * 5e-4;
            let (a, b) = (exp_nonpositive(x), x.exp());
            worst = worst.max(((a - b) / b).abs());
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        assert_eq!(exp_nonpositive(0.0), 1.0);
    }

    #[test]
    fn rows_are_max_subtracted_and_flushed() {
        let row = [-3.0, -1.0, -1.0 - 200.0, f64::NEG_INFINITY, -2.0];
        let mut out = [9.0f32; 5];
        assert_eq!(linear_likelihood_row(&row, &mut out, 0).unwrap(), -1.0);
        let want = [
            (-2.0f64).exp() as f32,
            1.0,
            0.0,
            0.0,
            (-1.0f64).exp() as f32,
        ];
        assert_eq!(out, want);
        let bad = [f64::NEG_INFINITY; 3];
        assert!(matches!(
            linear_likelihood_row(&bad, &mut [0.0; 3], 7),
            Err(ModelError::NonFiniteLikelihood { row: 7 })
        ));
    }
}
