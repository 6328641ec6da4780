//! Dataset recipes: a simulator, its parameters, a collection protocol and a
//! seed, read from RON (`datasets/*.ron`) and built into an [`abp_data::Dataset`].

mod build;
mod builtin;
mod stamp;

pub use stamp::RECIPE_FILE;

use std::path::Path;

use abp_hw::{HandProtocol, SweepProtocol};
use serde::{Deserialize, Serialize};

use crate::{HandSimParams, Result, SimError, TapperSimParams};

use builtin::BUILTIN_NAMES;

/// The simulator a recipe drives, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Simulator {
    /// The fingertip on a Cartesian robot ([`TapperSim`](crate::TapperSim)).
    Tapper(TapperSimParams),
    /// The Barrett hand ([`HandSim`](crate::HandSim)).
    Hand(HandSimParams),
}

/// The collection protocol of a recipe.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Protocol {
    /// A tap sweep (train and test are two sessions of the same sweep).
    Sweep(SweepProtocol),
    /// The hand exploration (train = repetition 1, test = repetitions 2..).
    Hand(HandProtocol),
}

/// A dataset recipe (RON, unknown fields are errors).
///
/// | Field | Type | Meaning |
/// |---|---|---|
/// | `name` | string | dataset name (manifest `name`) |
/// | `description` | `Option<String>` | free text for the manifest |
/// | `seed` | integer | run seed: sensor gains, rod mounting offsets, noise streams |
/// | `simulator` | [`Simulator`] | `Tapper((..))` or `Hand((..))` |
/// | `protocol` | [`Protocol`] | `Sweep((..))` with `Tapper`, `Hand((..))` with `Hand` |
///
/// The same recipe always builds byte-identical dataset files.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recipe {
    /// Dataset name.
    pub name: String,
    /// Free-text description.
    #[serde(default)]
    pub description: Option<String>,
    /// Run seed.
    pub seed: u64,
    /// Simulator and parameters.
    pub simulator: Simulator,
    /// Collection protocol.
    pub protocol: Protocol,
}

impl Recipe {
    /// Parses and checks a recipe from RON text; `origin` names it in errors.
    pub fn from_ron(text: &str, origin: &str) -> Result<Self> {
        let recipe: Recipe = ron::from_str(text).map_err(|e| SimError::RecipeSyntax {
            origin: origin.to_string(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })?;
        recipe.check()?;
        Ok(recipe)
    }

    /// Reads, parses and checks a recipe file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_ron(&text, &path.display().to_string())
    }

    /// A recipe embedded in the crate (`datasets/<name>.ron` at build time).
    pub fn builtin(name: &str) -> Result<Self> {
        let text = builtin::text(name).ok_or_else(|| SimError::UnknownRecipe {
            name: name.to_string(),
            known: BUILTIN_NAMES.join(", "),
        })?;
        Self::from_ron(text, &format!("builtin:{name}"))
    }

    /// Names of the embedded recipes: `solid-2d`, `rl-1d`, `hand-6`.
    pub fn builtin_names() -> &'static [&'static str] {
        BUILTIN_NAMES
    }

    /// The recipe as pretty RON (parses back to an equal recipe).
    pub fn to_ron(&self) -> String {
        ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::new().struct_names(false))
            .unwrap_or_else(|_| unreachable!("recipes hold only serialisable values"))
    }
}
