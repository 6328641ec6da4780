//! Seed streams: every random stream in abp is a `rand_pcg` generator whose seed
//! is derived from the run seed and a path of keys (trial index, parameters that
//! steer the sensor, ...), so results do not depend on thread count or order.

use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// SplitMix64 finaliser: a bijective 64-bit mixer with good avalanche.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Derives a 64-bit seed from `run_seed` and a path of `keys`.
///
/// Distinct paths give (with overwhelming probability) unrelated seeds;
/// the same path always gives the same seed.
pub fn derive_seed(run_seed: u64, keys: &[u64]) -> u64 {
    keys.iter().fold(mix(run_seed), |acc, &k| {
        mix(acc ^ mix(k.wrapping_add(0xA076_1D64_78BD_642F)))
    })
}

/// A seeded PCG generator for `run_seed` and `keys` (see [`derive_seed`]).
pub fn stream_rng(run_seed: u64, keys: &[u64]) -> Pcg64Mcg {
    let s = derive_seed(run_seed, keys);
    Pcg64Mcg::seed_from_u64(s)
}

/// A named root of seed streams, e.g. one per run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct SeedStream {
    seed: u64,
}

impl SeedStream {
    /// A stream root at `seed`.
    pub fn new(seed: u64) -> Self {
        Self { seed }
    }

    /// The root seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// A child root for `key` (e.g. a configuration index).
    pub fn child(&self, key: u64) -> Self {
        Self {
            seed: derive_seed(self.seed, &[key]),
        }
    }

    /// A generator for `keys` under this root.
    pub fn rng(&self, keys: &[u64]) -> Pcg64Mcg {
        stream_rng(self.seed, keys)
    }
}

/// Hashes a float parameter into a seed key (bit pattern; `-0.0` folds to `0.0`).
impl SeedStream {
    /// Seed key of a float parameter, so parameters that steer the sensor can be part of a path.
    pub fn key_f64(value: f64) -> u64 {
        if value == 0.0 { 0 } else { value.to_bits() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn same_path_same_stream_distinct_paths_differ() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream_rng(7, &[1, 2]), |r, _: u64| Some(r.random::<u64>()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream_rng(7, &[1, 2]), |r, _: u64| Some(r.random::<u64>()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(derive_seed(7, &[1, 2]), derive_seed(7, &[2, 1]));
        assert_ne!(derive_seed(7, &[1]), derive_seed(8, &[1]));
        assert_ne!(derive_seed(7, &[]), derive_seed(7, &[0]));
        assert_eq!(
            SeedStream::new(3).child(5).rng(&[1]).random::<u64>(),
            stream_rng(derive_seed(3, &[5]), &[1]).random::<u64>()
        );
    }
}
