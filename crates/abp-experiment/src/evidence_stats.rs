//! Statistics of the evidence behind a finding: confidence intervals of a mean
//! over runs (Student t), of a share (Wilson), and a weighted trend test.
//!
//! These judge a finding over several recordings and run seeds (`--recordings`,
//! `--repeats`): each run gives one effect size, and the interval over the runs
//! says how far the finding's effect is pinned down by the evidence.

/// Two-sided confidence level of every interval of the reports.
pub const LEVEL: f64 = 0.95;

/// An estimate with a two-sided confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Point estimate.
    pub estimate: f64,
    /// Lower bound (`None` when the sample gives no interval, e.g. one run without a standard error).
    pub lo: Option<f64>,
    /// Upper bound.
    pub hi: Option<f64>,
    /// Number of values behind it.
    pub n: usize,
}

impl Interval {
    /// `"0.352 [0.301, 0.403]"`, or `"0.352 (no interval)"`, with `digits` decimals.
    pub fn show(&self, digits: usize) -> String {
        match (self.lo, self.hi) {
            (Some(lo), Some(hi)) => {
                format!("{:.d$} [{lo:.d$}, {hi:.d$}]", self.estimate, d = digits)
            }
            _ => format!("{:.d$} (no interval)", self.estimate, d = digits),
        }
    }
}

/// Natural log of the gamma function (Lanczos, g = 7, 9 terms; relative error < 1e-13 for x > 0).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection.
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Continued fraction of the regularised incomplete beta function (modified Lentz).
fn beta_cf(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..300 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        if d.abs() < TINY {
            d = TINY;
        }
        c = 1.0 + aa / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// Regularised incomplete beta function `I_x(a, b)`.
fn beta_inc(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    let front = ln_front.exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(a, b, x) / a
    } else {
        1.0 - front * beta_cf(b, a, 1.0 - x) / b
    }
}

/// Cumulative distribution of Student's t with `df` degrees of freedom.
pub fn student_t_cdf(t: f64, df: f64) -> f64 {
    let x = df / (df + t * t);
    let tail = 0.5 * beta_inc(0.5 * df, 0.5, x);
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// Standard normal cumulative distribution (complementary error function by
/// its Chebyshev fit, fractional error below 1.2e-7).
pub fn normal_cdf(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * x);
    let erfc = t
        * (-x * x - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if z >= 0.0 {
        1.0 - 0.5 * erfc
    } else {
        0.5 * erfc
    }
}

/// Quantile `p` in (0, 1) of Student's t with `df >= 1` (bisection on the CDF).
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    let valid = p > 0.0 && p < 1.0 && df > 0.0;
    if !valid {
        return f64::NAN;
    }
    if (p - 0.5).abs() < 1e-15 {
        return 0.0;
    }
    let (mut lo, mut hi) = (-1.0, 1.0);
    while student_t_cdf(lo, df) > p {
        lo *= 2.0;
    }
    while student_t_cdf(hi, df) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 * hi.abs().max(1.0) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Standard normal quantile (Acklam's rational approximation, relative error
/// below 1.2e-9); NaN outside (0, 1).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    if !(p > 0.0 && p < 1.0) {
        return f64::NAN;
    }
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The `LEVEL` interval of the mean of `values` (non-finite values dropped):
/// Student t with `n - 1` degrees of freedom; no interval for one value.
pub fn mean_interval(values: &[f64]) -> Option<Interval> {
    let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    let n = v.len();
    if n == 0 {
        return None;
    }
    let mean = v.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some(Interval {
            estimate: mean,
            lo: None,
            hi: None,
            n,
        });
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let half = student_t_quantile(0.5 + LEVEL / 2.0, (n - 1) as f64) * (var / n as f64).sqrt();
    Some(Interval {
        estimate: mean,
        lo: Some(mean - half),
        hi: Some(mean + half),
        n,
    })
}

/// The `LEVEL` interval of an estimate with a known standard error (normal).
pub fn known_se_interval(estimate: f64, se: f64) -> Interval {
    let half = normal_quantile(0.5 + LEVEL / 2.0) * se;
    let ok = estimate.is_finite() && se.is_finite() && se >= 0.0;
    Interval {
        estimate,
        lo: ok.then_some(estimate - half),
        hi: ok.then_some(estimate + half),
        n: 1,
    }
}

/// One run's effect size, with its within-run standard error when known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunEffect {
    /// The effect in this run.
    pub value: f64,
    /// Its Monte Carlo standard error (`None`: not available).
    pub se: Option<f64>,
}

/// Pools one effect over runs: the t interval over the runs' values when there are
/// two or more (it holds the spread between recordings and run seeds as well as
/// the Monte Carlo error), the run's own normal interval when there is one.
pub fn pool(effects: &[RunEffect]) -> Option<Interval> {
    let finite: Vec<&RunEffect> = effects.iter().filter(|e| e.value.is_finite()).collect();
    match finite.as_slice() {
        [] => None,
        [one] => Some(match one.se {
            Some(se) => known_se_interval(one.value, se),
            None => Interval {
                estimate: one.value,
                lo: None,
                hi: None,
                n: 1,
            },
        }),
        many => mean_interval(&many.iter().map(|e| e.value).collect::<Vec<_>>()),
    }
}

/// Wilson score interval (`LEVEL`) of a share of `k` successes in `n`.
pub fn wilson_interval(k: u64, n: u64) -> Option<Interval> {
    if n == 0 || k > n {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let z = normal_quantile(0.5 + LEVEL / 2.0);
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    Some(Interval {
        estimate: p,
        lo: Some((centre - half).max(0.0)),
        hi: Some((centre + half).min(1.0)),
        n: n as usize,
    })
}

/// The slope of a curve `y(x)` with its interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trend {
    /// Slope `dy/dx`.
    pub slope: f64,
    /// Its standard error.
    pub se: f64,
    /// The `LEVEL` interval of the slope.
    pub interval: Interval,
}

impl Trend {
    /// Whether `y` rises with `x` beyond chance (the interval lies above 0).
    pub fn rises(&self) -> bool {
        self.interval.lo.is_some_and(|lo| lo > 0.0)
    }

    /// Whether `y` falls with `x` beyond chance (the interval lies below 0).
    pub fn falls(&self) -> bool {
        self.interval.hi.is_some_and(|hi| hi < 0.0)
    }
}

/// Weighted least-squares slope of `points` = `(x, y, se of y)`.
///
/// With every standard error positive, the points are weighted by `1 / se^2` and
/// the slope's standard error is the known-variance one, `1 / sqrt(sum w (x - x_w)^2)`,
/// with a normal interval: under a flat curve (every `y` of the same mean) the
/// test "interval above 0" then has its nominal one-sided size (2.5 %), however
/// many points the curve has. Without standard errors (a zero or missing one),
/// ordinary least squares with the residual variance and a t interval on `n - 2`
/// degrees of freedom. `None` for fewer than two distinct `x` (three without SEs).
pub fn weighted_slope(points: &[(f64, f64, f64)]) -> Option<Trend> {
    let pts: Vec<(f64, f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y, _)| x.is_finite() && y.is_finite())
        .collect();
    let known = !pts.is_empty() && pts.iter().all(|p| p.2.is_finite() && p.2 > 0.0);
    let w: Vec<f64> = pts
        .iter()
        .map(|p| if known { 1.0 / (p.2 * p.2) } else { 1.0 })
        .collect();
    let sw: f64 = w.iter().sum();
    if pts.len() < 2 || sw <= 0.0 {
        return None;
    }
    let xm = pts.iter().zip(&w).map(|(p, w)| w * p.0).sum::<f64>() / sw;
    let ym = pts.iter().zip(&w).map(|(p, w)| w * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - xm).powi(2))
        .sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts
        .iter()
        .zip(&w)
        .map(|(p, w)| w * (p.0 - xm) * (p.1 - ym))
        .sum();
    let slope = sxy / sxx;
    let (se, q) = if known {
        ((1.0 / sxx).sqrt(), normal_quantile(0.5 + LEVEL / 2.0))
    } else {
        let n = pts.len();
        if n < 3 {
            return None;
        }
        let rss: f64 = pts
            .iter()
            .map(|p| (p.1 - ym - slope * (p.0 - xm)).powi(2))
            .sum();
        let df = (n - 2) as f64;
        (
            (rss / df / sxx).sqrt(),
            student_t_quantile(0.5 + LEVEL / 2.0, df),
        )
    };
    Some(Trend {
        slope,
        se,
        interval: Interval {
            estimate: slope,
            lo: Some(slope - q * se),
            hi: Some(slope + q * se),
            n: pts.len(),
        },
    })
}

/// `"k of n"` with the pooled verdict's wording for a report.
pub fn holds_in(passes: &[bool]) -> String {
    format!(
        "{} of {}",
        passes.iter().filter(|p| **p).count(),
        passes.len()
    )
}

#[cfg(test)]
mod tests {
    use abp_core::stream_rng;
    use rand::RngExt;

    use super::*;

    /// A standard normal draw (Box-Muller) from uniform draws.
    fn normal(rng: &mut impl rand::Rng) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    #[test]
    fn quantiles_match_tables() {
        // Student t table values (two-sided 95 %) and the normal 97.5 % point.
        for (df, q) in [
            (1.0, 12.706),
            (2.0, 4.303),
            (4.0, 2.776),
            (9.0, 2.262),
            (29.0, 2.045),
        ] {
            let got = student_t_quantile(0.975, df);
            assert!((got - q).abs() < 2e-3, "df {df}: {got} vs {q}");
        }
        assert!((normal_quantile(0.975) - 1.959_964).abs() < 1e-5);
        assert!((normal_cdf(1.0) - 0.841_344_7).abs() < 1e-6);
        assert!((student_t_quantile(0.025, 4.0) + 2.776).abs() < 2e-3);
        assert!(student_t_quantile(1.5, 4.0).is_nan());
    }

    #[test]
    fn t_interval_covers_the_mean_at_its_level() {
        // 4,000 samples of 5 draws from N(3, 2^2): the 95 % t interval must cover 3
        // in 95 % of them (binomial SE 0.34 %; the bounds are 4 SE wide).
        let mut rng = stream_rng(7, &[1]);
        let reps = 4000;
        let mut covered = 0;
        for _ in 0..reps {
            let v: Vec<f64> = (0..5).map(|_| 3.0 + 2.0 * normal(&mut rng)).collect();
            let i = mean_interval(&v).unwrap();
            if i.lo.unwrap() <= 3.0 && 3.0 <= i.hi.unwrap() {
                covered += 1;
            }
        }
        let share = f64::from(covered) / f64::from(reps);
        assert!((0.936..=0.964).contains(&share), "coverage {share}");
        // A z interval on 5 values (the wrong quantile) would cover only ~88 %:
        // the test tells the two apart.
    }

    #[test]
    fn wilson_interval_covers_at_its_level() {
        let mut rng = stream_rng(8, &[2]);
        let (p, n, reps) = (0.9, 60u64, 3000);
        let mut covered = 0;
        for _ in 0..reps {
            let k = (0..n).filter(|_| rng.random::<f64>() < p).count() as u64;
            let i = wilson_interval(k, n).unwrap();
            if i.lo.unwrap() <= p && p <= i.hi.unwrap() {
                covered += 1;
            }
        }
        let share = f64::from(covered) / f64::from(reps);
        assert!((0.925..=0.97).contains(&share), "coverage {share}");
        assert!(wilson_interval(3, 0).is_none());
        let all = wilson_interval(10, 10).unwrap();
        assert_eq!(all.hi, Some(1.0));
        assert!(all.lo.unwrap() < 1.0);
    }

    /// 13 points like finding 2's `theta_loc` sweep, errors `mean(x) + noise` with SE `se`.
    fn curve(rng: &mut impl rand::Rng, mean: impl Fn(f64) -> f64, se: f64) -> Vec<(f64, f64, f64)> {
        let mut xs: Vec<f64> = (0..10).map(|i| f64::from(i) / 10.0).collect();
        xs.extend([0.95, 0.99, 1.0]);
        xs.iter()
            .map(|&x| (x, mean(x) + se * normal(rng), se))
            .collect()
    }

    #[test]
    fn a_flat_curve_does_not_pass_the_trend_test_and_a_clear_trend_does() {
        let mut rng = stream_rng(9, &[3]);
        // Flat: passes (rises) in about 2.5 % of curves, never in most.
        let reps = 2000;
        let flat_passes = (0..reps)
            .filter(|_| {
                weighted_slope(&curve(&mut rng, |_| 0.1, 0.005))
                    .unwrap()
                    .rises()
            })
            .count();
        let rate = flat_passes as f64 / f64::from(reps);
        assert!(rate < 0.045, "false-positive rate {rate}");
        // One fixed flat curve: the interval straddles zero.
        let flat = weighted_slope(&curve(&mut stream_rng(10, &[0]), |_| 0.1, 0.005)).unwrap();
        assert!(!flat.rises() && !flat.falls(), "{flat:?}");
        // A flat plateau near 0 that rises towards passive (finding 2's shape) passes
        // at every seed tried, and the slope's interval covers the true trend's sign.
        for seed in 0..50 {
            let t = weighted_slope(&curve(
                &mut stream_rng(11, &[seed]),
                |x| 0.02 + 0.3 * x * x,
                0.005,
            ))
            .unwrap();
            assert!(t.rises(), "seed {seed}: {t:?}");
            assert!(t.slope > 0.0);
        }
        // A falling curve fails "rises" and is seen to fall.
        let down = weighted_slope(&curve(&mut rng, |x| 0.3 - 0.2 * x, 0.005)).unwrap();
        assert!(!down.rises() && down.falls());
    }

    #[test]
    fn slope_is_exact_on_a_line_and_handles_missing_errors() {
        let pts: Vec<(f64, f64, f64)> = (0..5)
            .map(|i| (f64::from(i), 1.0 + 2.0 * f64::from(i), 0.1))
            .collect();
        let t = weighted_slope(&pts).unwrap();
        assert!((t.slope - 2.0).abs() < 1e-12);
        // Without SEs: OLS with residual variance (exact line: zero width).
        let pts0: Vec<(f64, f64, f64)> = pts.iter().map(|p| (p.0, p.1, 0.0)).collect();
        let t0 = weighted_slope(&pts0).unwrap();
        assert!((t0.slope - 2.0).abs() < 1e-12 && t0.se < 1e-9);
        assert!(weighted_slope(&[(1.0, 1.0, 0.1), (1.0, 2.0, 0.1)]).is_none());
        assert!(weighted_slope(&[(0.0, f64::NAN, 0.1)]).is_none());
    }

    #[test]
    fn pooling_uses_runs_when_there_are_several() {
        let one = pool(&[RunEffect {
            value: 2.0,
            se: Some(0.5),
        }])
        .unwrap();
        assert!((one.lo.unwrap() - (2.0 - 1.959_964 * 0.5)).abs() < 1e-5);
        let many = pool(&[
            RunEffect {
                value: 1.0,
                se: Some(0.0),
            },
            RunEffect {
                value: 3.0,
                se: Some(0.0),
            },
        ])
        .unwrap();
        // t(1) 97.5 % = 12.706, sd = sqrt 2, se = 1.
        assert!((many.hi.unwrap() - (2.0 + 12.706)).abs() < 2e-3);
        assert!(pool(&[]).is_none());
        assert_eq!(
            pool(&[RunEffect {
                value: 1.0,
                se: None
            }])
            .unwrap()
            .lo,
            None
        );
        assert_eq!(holds_in(&[true, false, true]), "2 of 3");
    }
}
