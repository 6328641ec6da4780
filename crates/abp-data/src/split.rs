//! Dataset splits and where their arrays live.

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// File name of the taps array inside a split directory.
pub const TAPS_FILE: &str = "taps.npy";
/// File name of the labels array inside a split directory.
pub const LABELS_FILE: &str = "labels.npy";

/// A dataset split: `train` (model fitting) or `test` (evaluation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Split {
    /// The training split, directory `train/`.
    Train,
    /// The test split, directory `test/`.
    Test,
}

impl Split {
    /// Both splits, train first.
    pub const ALL: [Split; 2] = [Split::Train, Split::Test];

    /// Directory name of the split: `"train"` or `"test"`.
    pub fn dir_name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Test => "test",
        }
    }

    /// `dir/<split>/taps.npy`.
    pub fn taps_file(self, dir: &Path) -> PathBuf {
        dir.join(self.dir_name()).join(TAPS_FILE)
    }

    /// `dir/<split>/labels.npy`.
    pub fn labels_file(self, dir: &Path) -> PathBuf {
        dir.join(self.dir_name()).join(LABELS_FILE)
    }
}

impl fmt::Display for Split {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.dir_name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_follow_the_layout() {
        assert_eq!(
            Split::Train.taps_file(Path::new("d")),
            Path::new("d/train/taps.npy")
        );
        assert_eq!(
            Split::Test.labels_file(Path::new("d")),
            Path::new("d/test/labels.npy")
        );
        assert_eq!(Split::Test.to_string(), "test");
    }
}
