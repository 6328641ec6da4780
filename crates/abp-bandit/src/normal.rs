//! Standard normal draws by the Box-Muller transform (keeps the crate free of `rand_distr`).

use rand::{Rng, RngExt};

/// Two independent standard normal draws from two uniform draws (Box-Muller).
pub(crate) fn standard_normal_pair(rng: &mut dyn Rng) -> (f64, f64) {
    // `random::<f64>()` lies in [0, 1); `1 - u` lies in (0, 1] so the log is finite.
    let u1 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    let radius = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
    (radius * c, radius * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn moments_are_standard() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let n = 20_000;
        let (mut sum, mut sq, mut cross) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let (a, b) = standard_normal_pair(&mut rng);
            assert!(a.is_finite() && b.is_finite());
            sum += a + b;
            sq += a * a + b * b;
            cross += a * b;
        }
        let m = 2.0 * n as f64;
        assert!((sum / m).abs() < 0.02);
        assert!((sq / m - 1.0).abs() < 0.03);
        assert!((cross / n as f64).abs() < 0.03);
    }
}
