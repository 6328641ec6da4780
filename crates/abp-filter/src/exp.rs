//! A branch-free `exp` for non-positive arguments that LLVM can vectorise,
//! used by the log-domain update (the std `exp` is a scalar libm call).
//!
//! Method (Cody-Waite): `x = k ln2 + r` with `k = round(x / ln2)` and
//! `|r| <= ln2/2`, `exp(r)` by its degree-13 Taylor polynomial (truncation
//! error below `5e-18`), then `2^k` built from the exponent bits. The relative
//! error against `f64::exp` is a few ulp (tested below `1e-15`). Arguments
//! below [`EXP_FLUSH`] return exactly `0` instead of a subnormal, which also
//! keeps subnormal (slow) numbers out of the belief.

/// Arguments below this give `0`; `exp(EXP_FLUSH)` is about `3e-308`, just above
/// the smallest normal `f64`.
pub(crate) const EXP_FLUSH: f64 = -708.0;

/// `exp(x)` for finite `x <= 0` (`x > 0` up to about `709` also works).
#[inline(always)]
pub(crate) fn exp_nonpos(x: f64) -> f64 {
    const LOG2E: f64 = std::f64::consts::LOG2_E;
    // ln 2 split into a head with trailing zero bits (so `k * LN2_HI` is exact)
    // and a tail: fdlibm's `ln2HI`, `ln2LO`.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // 1.5 * 2^52: adding it rounds to an integer held in the low mantissa bits.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let xc = if x < EXP_FLUSH { EXP_FLUSH } else { x };
    let y = xc * LOG2E + SHIFTER;
    let kf = y - SHIFTER;
    let k = y.to_bits().wrapping_sub(SHIFTER.to_bits());
    let r = (xc - kf * LN2_HI) - kf * LN2_LO;
    // exp(r) = sum_{j <= 13} r^j / j!, Horner.
    let mut p = 1.0 / 6_227_020_800.0;
    p = p * r + 1.0 / 479_001_600.0;
    p = p * r + 1.0 / 39_916_800.0;
    p = p * r + 1.0 / 3_628_800.0;
    p = p * r + 1.0 / 362_880.0;
    p = p * r + 1.0 / 40_320.0;
    p = p * r + 1.0 / 5_040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    // 2^k for k >= -1021 (guaranteed by the clamp): biased exponent bits.
    let two_k = f64::from_bits(k.wrapping_add(1023) << 52);
    if x < EXP_FLUSH { 0.0 } else { p * two_k }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_exp_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let mut x = EXP_FLUSH;
        while x <= 0.0 {
            let (got, want) = (exp_nonpos(x), x.exp());
            worst = worst.max(((got - want) / want).abs());
            x += 0.012_345_678_9;
        }
        for x in [
            0.0,
            -1e-300,
            -1e-12,
            -0.5,
            -std::f64::consts::LN_2 / 2.0,
            -1.0,
            -700.0,
            EXP_FLUSH,
        ] {
            worst = worst.max(((exp_nonpos(x) - x.exp()) / x.exp()).abs());
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        assert_eq!(exp_nonpos(0.0), 1.0);
        assert_eq!(exp_nonpos(-708.5), 0.0);
        assert_eq!(exp_nonpos(f64::NEG_INFINITY), 0.0);
        assert!((exp_nonpos(3.0) - 3f64.exp()).abs() < 1e-13);
    }
}
