//! How a tapper sensor is steered in one configuration: the fixation policy
//! (paper 000) or information-gain moves. Used by the SOLID sweep, the general
//! tapper Monte Carlo engine and the RL brute-force map; a leaf module.

use serde::{Deserialize, Serialize};

/// How the sensor is steered in one configuration of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Steering {
    /// Fixation point [P000 Eq. 9] gated by `theta_loc` [P000 Eq. 8], with relocation noise `sigma` (class units).
    Fixation {
        /// Location threshold (1 = passive, 0 = fully active).
        theta_loc: f64,
        /// Relocation noise, class units (0 = noise-free).
        sigma: f64,
    },
    /// Information-gain moves (expected identity-entropy reduction).
    InfoGain,
}

impl Steering {
    /// Location threshold as reported in results (`0` for information gain: it always moves).
    pub fn theta_loc(&self) -> f64 {
        match self {
            Self::Fixation { theta_loc, .. } => *theta_loc,
            Self::InfoGain => 0.0,
        }
    }

    /// Relocation noise as reported in results.
    pub fn sigma(&self) -> f64 {
        match self {
            Self::Fixation { sigma, .. } => *sigma,
            Self::InfoGain => 0.0,
        }
    }

    /// Short policy name for tables: `passive`, `weakly-active`, `active`, `active-noise`, `info-gain`.
    pub fn policy_name(&self) -> &'static str {
        match *self {
            Self::Fixation { theta_loc, .. } if theta_loc >= 1.0 => "passive",
            Self::Fixation { sigma, .. } if sigma > 0.0 => "active-noise",
            Self::Fixation { theta_loc, .. } if theta_loc <= 0.0 => "active",
            Self::Fixation { .. } => "weakly-active",
            Self::InfoGain => "info-gain",
        }
    }

    /// Seed key of the parameters that steer the sensor.
    pub fn seed_key(&self) -> u64 {
        use abp_core::{SeedStream, derive_seed};
        match *self {
            Self::Fixation { theta_loc, sigma } => derive_seed(
                1,
                &[SeedStream::key_f64(theta_loc), SeedStream::key_f64(sigma)],
            ),
            Self::InfoGain => derive_seed(2, &[]),
        }
    }
}
