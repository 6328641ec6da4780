//! The error type of `abp-experiment`.

use std::path::PathBuf;

/// Errors of experiments: configuration, data, model, filter, backends, output.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A configuration value is invalid.
    #[error("config field `{field}`: {reason}")]
    InvalidConfig {
        /// The offending field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A configuration file could not be parsed.
    #[error("{}: cannot parse the config: {reason}", file.display())]
    ConfigParse {
        /// The file.
        file: PathBuf,
        /// Parser message (with line and column).
        reason: String,
    },
    /// Two buffers or lists that must have the same length do not.
    #[error("{what}: {found} entries, expected {expected}")]
    LengthMismatch {
        /// What was checked, in the user's words.
        what: String,
        /// Expected length.
        expected: usize,
        /// Found length.
        found: usize,
    },
    /// A likelihood row has no finite entry.
    #[error("likelihood row {row} has no finite entry")]
    NonFiniteLikelihood {
        /// Row (recorded contact) index.
        row: usize,
    },
    /// The replayed split lacks classes every trial may need.
    #[error("the {split} split of {} has no contacts for {count} classes, e.g. {example}", dataset.display())]
    MissingClasses {
        /// Dataset folder.
        dataset: PathBuf,
        /// Split name.
        split: &'static str,
        /// How many classes are missing.
        count: usize,
        /// One missing class, described.
        example: String,
    },
    /// Data handed to a predictor or a replay (not a dataset folder) lacks
    /// contacts for some classes.
    #[error("{what} has no contacts for {count} classes, e.g. {example}")]
    ClassesWithoutContacts {
        /// The data, e.g. "the training split given to the information-gain predictor".
        what: String,
        /// How many classes are missing.
        count: usize,
        /// One missing class, described.
        example: String,
    },
    /// The output folder holds something this run may not write over.
    #[error("{}: {what}; {hint}", dir.display())]
    OutputTaken {
        /// The output folder.
        dir: PathBuf,
        /// What it holds, in words.
        what: String,
        /// What the user can do.
        hint: String,
    },
    /// Another process writes the output folder.
    #[error("{}: {holder} is writing this folder (lock {}); wait for it to finish or choose another --out", dir.display(), lock.display())]
    OutputLocked {
        /// The output folder.
        dir: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The holder, e.g. `process 1234`.
        holder: String,
    },
    /// A part file in the output folder belongs to another run.
    #[error("{}: this part file belongs to another run ({reason}); the folder mixes runs: move it away or start in a fresh --out", path.display())]
    ForeignPart {
        /// The part file.
        path: PathBuf,
        /// What differs.
        reason: String,
    },
    /// Something that must be a regular file is not.
    #[error("{}: is {found}, not a regular file", path.display())]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is.
        found: &'static str,
    },
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A results file could not be decoded.
    #[error("{}: cannot read results: {reason}", path.display())]
    CorruptResults {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A results file (table, part file, manifest) could not be written.
    #[error("{}: cannot write: {reason}", path.display())]
    WriteFailed {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// Drawing a figure failed.
    #[error("{}: cannot draw figure: {reason}", path.display())]
    Plot {
        /// The figure file.
        path: PathBuf,
        /// Plotting back-end message.
        reason: String,
    },
    /// A requested feature is not available for this configuration.
    #[error("{what} is not supported here")]
    Unsupported {
        /// What was asked for.
        what: String,
    },
    /// An internal invariant does not hold: a bug in abp, not a bad input.
    #[error("internal error (a bug in abp, please report it): {what}")]
    Internal {
        /// The invariant that failed.
        what: String,
    },
    /// `dataset import`: a recording file or the import spec is unusable.
    #[error("{}: {reason}", file.display())]
    Import {
        /// The file (recording, spec or output folder).
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Shards given to merge do not form one sweep.
    #[error("cannot merge: {reason}")]
    Merge {
        /// What is wrong.
        reason: String,
    },
    /// Core vocabulary error.
    #[error(transparent)]
    Core(#[from] abp_core::CoreError),
    /// Dataset error.
    #[error(transparent)]
    Data(#[from] abp_data::DataError),
    /// Measurement model error.
    #[error(transparent)]
    Model(#[from] abp_model::ModelError),
    /// Bayes filter error.
    #[error(transparent)]
    Filter(#[from] abp_filter::FilterError),
    /// Policy error.
    #[error(transparent)]
    Policy(#[from] abp_policy::PolicyError),
    /// Hardware backend error.
    #[error(transparent)]
    Hw(#[from] abp_hw::HwError),
    /// Simulator error.
    #[error(transparent)]
    Sim(#[from] abp_sim::SimError),
    /// Perception-loop error (sessions, environments, the action model).
    #[error(transparent)]
    Loop(#[from] abp_loop::LoopError),
    /// Bandit error.
    #[error(transparent)]
    Bandit(#[from] abp_bandit::BanditError),
}

/// Result alias of `abp-experiment`.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;

/// Attaches a path to an I/O error.
pub(crate) fn io_err(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> ExperimentError {
    let path = path.into();
    move |source| ExperimentError::Io { path, source }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_say_what_happened_and_name_the_file_or_field() {
        let write = ExperimentError::WriteFailed {
            path: "out/results.csv".into(),
            reason: "disk full".into(),
        };
        assert_eq!(
            write.to_string(),
            "out/results.csv: cannot write: disk full"
        );
        let len = ExperimentError::LengthMismatch {
            what: "arm set field `fixation_classes`".into(),
            expected: 3,
            found: 2,
        };
        assert_eq!(
            len.to_string(),
            "arm set field `fixation_classes`: 2 entries, expected 3"
        );
        let classes = ExperimentError::ClassesWithoutContacts {
            what: "the replayed test split".into(),
            count: 2,
            example: "object \"cube\"".into(),
        };
        assert!(
            classes
                .to_string()
                .starts_with("the replayed test split has no contacts for 2 classes"),
            "{classes}"
        );
        let bug = ExperimentError::Internal {
            what: "a live part without a live hand".into(),
        };
        assert!(bug.to_string().contains("bug in abp"), "{bug}");
    }
}
