//! Shared pieces of every sweep configuration: where the dataset comes from,
//! the paper's default thresholds, and the RON options configuration files are
//! read with. A leaf module: the sweep configurations import it, it imports none.

use std::path::PathBuf;

use serde::{Deserialize, Serialize, de::DeserializeOwned};

use crate::{ExperimentError, Result};

/// Where a sweep's dataset comes from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum DatasetSource {
    /// A dataset built from one of the embedded recipes (`solid-2d`, `rl-1d`, `hand-6`),
    /// built into `datasets/build/<name>` when missing.
    Builtin(String),
    /// A dataset folder in the standard format (`docs/dataset-format.md`).
    Dir(PathBuf),
}

impl Default for DatasetSource {
    fn default() -> Self {
        Self::Builtin("solid-2d".into())
    }
}

/// The thresholds `theta_id` of paper 000 Sec. V: `{0, 0.1, ..., 0.9, 0.95, 0.99}`.
pub fn paper_thresholds() -> Vec<f64> {
    let mut t: Vec<f64> = (0..10).map(|i| f64::from(i) / 10.0).collect();
    t.extend([0.95, 0.99]);
    t
}

/// Parses configuration text (`file` names it in errors) with the options every
/// sweep file is read with: newtype variants unwrapped, `Some` implicit.
pub(crate) fn parse_config<T: DeserializeOwned>(text: &str, file: &std::path::Path) -> Result<T> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str(text)
        .map_err(|e| ExperimentError::ConfigParse {
            file: file.to_path_buf(),
            reason: e.to_string(),
        })
}
