//! Argmax with ties broken uniformly at random by a caller-supplied rng.

use rand::{Rng, RngExt};

/// Index of a maximum of `values`, ties broken uniformly at random with `rng`.
///
/// NaN entries are ignored; `+inf` entries tie with each other. Returns `None` if `values`
/// is empty or holds only NaN. The rng is drawn from only when two or more entries tie for
/// the maximum (one `random_range` draw), so a unique maximum consumes no randomness and the
/// same seed always gives the same choice.
pub fn argmax(values: &[f64], rng: &mut dyn Rng) -> Option<usize> {
    let mut best = f64::NEG_INFINITY;
    let mut first = None;
    let mut ties = 0_usize;
    for (i, &v) in values.iter().enumerate() {
        if v.is_nan() {
            continue;
        }
        if first.is_none() || v > best {
            best = v;
            first = Some(i);
            ties = 1;
        } else if v == best {
            ties += 1;
        }
    }
    let first = first?;
    if ties == 1 {
        return Some(first);
    }
    let pick = rng.random_range(0..ties);
    values[first..]
        .iter()
        .enumerate()
        .filter(|&(_, &v)| v == best)
        .nth(pick)
        .map(|(i, _)| first + i)
}

/// [`argmax`] for learners, whose values are never all NaN and never empty: falls back to arm 0.
pub(crate) fn argmax_arm(values: &[f64], rng: &mut dyn Rng) -> usize {
    argmax(values, rng).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn rng(seed: u64) -> rand_pcg::Pcg64Mcg {
        rand_pcg::Pcg64Mcg::seed_from_u64(seed)
    }

    #[test]
    fn unique_max_and_edge_cases() {
        let mut r = rng(1);
        assert_eq!(argmax(&[1.0, 3.0, 2.0], &mut r), Some(1));
        assert_eq!(argmax(&[], &mut r), None);
        assert_eq!(argmax(&[f64::NAN, f64::NAN], &mut r), None);
        assert_eq!(argmax(&[f64::NAN, -1.0, f64::NAN], &mut r), Some(1));
        assert_eq!(
            argmax(&[f64::NEG_INFINITY, f64::NEG_INFINITY], &mut r).map(|i| i < 2),
            Some(true)
        );
        assert_eq!(argmax(&[0.0, f64::INFINITY, 5.0], &mut r), Some(1));
    }

    #[test]
    fn ties_are_spread_over_all_maxima() {
        let values = [5.0, 1.0, 5.0, 5.0, 0.0];
        let mut r = rng(7);
        let mut seen = [0_u32; 5];
        for _ in 0..3000 {
            seen[argmax(&values, &mut r).unwrap()] += 1;
        }
        assert_eq!(seen[1] + seen[4], 0);
        for i in [0, 2, 3] {
            assert!((800..1200).contains(&seen[i]), "{seen:?}");
        }
    }
}
