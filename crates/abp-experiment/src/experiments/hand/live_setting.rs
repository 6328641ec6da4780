//! The live environment of the hand sweep as a config writes it: its options
//! ([`LiveConfig`]) and whether it runs ([`LiveSetting`]: left out, off, or on).

use abp_sim::HandSimParams;
use serde::{Deserialize, Serialize};

/// The closed loop on the live hand simulator (paper 002's "real environment", Figs. 8-9).
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `repeats` | `1000` | explorations of every object per policy and threshold | `1..=10^8` |
/// | `theta` | `None` = the sweep's `theta` | thresholds of the live runs | each in `[0, 1]` |
/// | `simulator` | `None` = the dataset recipe's `HandSim` parameters (`HandSimParams::default()` for a dataset folder) | the live hand | objects must be the dataset's, every orientation reachable |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LiveConfig {
    /// Explorations per object.
    pub repeats: usize,
    /// Thresholds (default: the sweep's).
    pub theta: Option<Vec<f64>>,
    /// Simulator parameters (default: the recipe's).
    pub simulator: Option<HandSimParams>,
}

impl Default for LiveConfig {
    fn default() -> Self {
        Self {
            repeats: 1000,
            theta: None,
            simulator: None,
        }
    }
}

/// Whether the experiment runs the closed loop on a live simulator, as written in
/// a RON file: the field absent (`Auto`: on when a shipped simulator matches the
/// data set, that is the data set's recipe simulator or the default Barrett hand
/// has its objects and reaches every action, an axis in `deg`), `live: None`
/// (`Off`) or `live: (...)` (`On`: the simulator must match, else an error naming `live`).
#[derive(Debug, Clone, Default, PartialEq)]
pub enum LiveSetting {
    /// On when a shipped simulator matches the data set, off otherwise.
    #[default]
    Auto,
    /// No live environment.
    Off,
    /// The live environment with these options.
    On(LiveConfig),
}

impl LiveSetting {
    /// Whether the field was left out (not written back to RON).
    pub fn is_auto(&self) -> bool {
        *self == Self::Auto
    }

    /// The options to edit, turning `Auto` and `Off` into `On` with the defaults.
    pub fn options_mut(&mut self) -> &mut LiveConfig {
        if !matches!(self, Self::On(_)) {
            *self = Self::On(LiveConfig::default());
        }
        match self {
            Self::On(c) => c,
            _ => unreachable!("set to On above"),
        }
    }
}

impl Serialize for LiveSetting {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            Self::Auto | Self::Off => s.serialize_none(),
            Self::On(c) => s.serialize_some(c),
        }
    }
}

impl<'de> Deserialize<'de> for LiveSetting {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        Ok(Option::<LiveConfig>::deserialize(d)?.map_or(Self::Off, Self::On))
    }
}
