//! The dataset manifest `manifest.ron`: what the arrays mean.

use std::path::{Path, PathBuf};

use abp_core::{ClassSpace, Identity, LocationAxis};
use serde::{Deserialize, Serialize};

use crate::atomic::write_file;
use crate::{DataError, Result};

/// File name of the manifest inside a dataset directory.
pub const MANIFEST_FILE: &str = "manifest.ron";

/// Most joint classes a manifest may describe (`2^26`, about 67 million): a bound that keeps
/// per-class tables allocatable and class counts from overflowing.
pub const MAX_JOINT_CLASSES: usize = 1 << 26;

/// The manifest of a dataset (`manifest.ron`, RON, unknown fields are an error).
///
/// | Field | Type | Meaning | Range |
/// |---|---|---|---|
/// | `name` | string | dataset name | not empty |
/// | `channels` | integer | sensor channels per sample | `>= 1` |
/// | `samples` | integer | time samples per tap | `>= 1` |
/// | `sample_rate_hz` | float | sampling rate of the time series | finite, `> 0` |
/// | `location` | list of axes | location grid, first axis slowest (may be empty) | see [`LocationAxis`]; at most [`MAX_JOINT_CLASSES`] joint classes |
/// | `identity` | identity | identity classes | see [`Identity`] |
/// | `description` | `Option<String>` | free text | optional |
/// | `sensor` | `Option<String>` | sensor description | optional |
/// | `provenance` | `Option<String>` | where the data came from | optional |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Dataset name, e.g. `"solid-2d"`.
    pub name: String,
    /// Sensor channels per time sample.
    pub channels: usize,
    /// Time samples per tap.
    pub samples: usize,
    /// Sampling rate of the tap time series, in Hz.
    pub sample_rate_hz: f64,
    /// Location axes (empty for a pure identity task).
    pub location: Vec<LocationAxis>,
    /// Identity classes.
    pub identity: Identity,
    /// Free-text description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Sensor description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor: Option<String>,
    /// Where the data came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub provenance: Option<String>,
}

impl Manifest {
    /// Checks every field and builds the class space. Errors name `manifest.ron`.
    pub fn class_space(&self) -> Result<ClassSpace> {
        self.check(Path::new(MANIFEST_FILE))
    }

    /// Checks every field and builds the class space; errors name `file`.
    pub fn check(&self, file: &Path) -> Result<ClassSpace> {
        let bad = |field: &'static str, reason: String| DataError::ManifestField {
            file: file.to_path_buf(),
            field,
            reason,
        };
        if self.name.trim().is_empty() {
            return Err(bad("name", "must not be empty".into()));
        }
        if self.channels == 0 {
            return Err(bad("channels", "must be >= 1, got 0".into()));
        }
        if self.samples == 0 {
            return Err(bad("samples", "must be >= 1, got 0".into()));
        }
        if !(self.sample_rate_hz.is_finite() && self.sample_rate_hz > 0.0) {
            return Err(bad(
                "sample_rate_hz",
                format!("must be finite and > 0, got {}", self.sample_rate_hz),
            ));
        }
        if self.samples.checked_mul(self.channels).is_none() {
            return Err(bad(
                "samples",
                format!("times `channels` ({}) overflows", self.channels),
            ));
        }
        let joint = self
            .location
            .iter()
            .try_fold(self.identity.labels.len().max(1), |acc, axis| {
                acc.checked_mul(axis.classes.max(1))
            })
            .filter(|&n| n <= MAX_JOINT_CLASSES);
        if joint.is_none() {
            return Err(bad(
                "location",
                format!("and `identity` describe more than {MAX_JOINT_CLASSES} joint classes"),
            ));
        }
        ClassSpace::new(self.location.clone(), self.identity.clone()).map_err(|source| {
            DataError::ManifestClasses {
                file: file.to_path_buf(),
                source,
            }
        })
    }

    /// Parses manifest text; errors (with RON line and column) name `file`. Does not check
    /// field values: see [`Manifest::check`].
    pub fn from_ron(text: &str, file: &Path) -> Result<Self> {
        // A UTF-8 byte-order mark (some editors write one) is not part of the RON.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        ron::from_str(text).map_err(|e| DataError::ManifestParse {
            file: file.to_path_buf(),
            line: e.span.start.line,
            col: e.span.start.col,
            reason: e.code.to_string(),
        })
    }

    /// The manifest as pretty RON text (one location axis per line).
    pub fn to_ron(&self) -> String {
        let config = ron::ser::PrettyConfig::new().depth_limit(2);
        match ron::ser::to_string_pretty(self, config) {
            Ok(text) => text + "\n",
            // Plain strings, numbers, options and lists always serialise.
            Err(e) => unreachable!("manifest serialisation cannot fail: {e}"),
        }
    }

    /// Reads and checks a manifest. `path` is the manifest file or a dataset directory
    /// (then `manifest.ron` inside it is read).
    pub fn read(path: &Path) -> Result<Self> {
        let file: PathBuf = if path.is_dir() {
            path.join(MANIFEST_FILE)
        } else {
            path.to_path_buf()
        };
        DataError::check_regular(&file)?;
        let text = std::fs::read_to_string(&file).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => DataError::ManifestMissing { file: file.clone() },
            _ => DataError::io(&file, "read", e),
        })?;
        let manifest = Self::from_ron(&text, &file)?;
        manifest.check(&file)?;
        Ok(manifest)
    }

    /// Checks the manifest and writes it to the file `path` atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        self.check(path)?;
        let text = self.to_ron();
        write_file(path, |w| {
            std::io::Write::write_all(w, text.as_bytes())
                .map_err(|e| DataError::io(path, "write", e))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOLID: &str = r#"(
    name: "solid-2d",
    channels: 12,
    samples: 50,
    sample_rate_hz: 50.0,
    location: [
        (name: "x", unit: "mm", origin: 0.0, step: 1.0, classes: 20),
        (name: "y", unit: "mm", origin: 0.0, step: 0.4, classes: 10),
    ],
    identity: (name: "diameter", unit: Some("mm"), labels: ["4 mm", "6 mm", "8 mm", "10 mm", "12 mm"], values: Some([4.0, 6.0, 8.0, 10.0, 12.0])),
)"#;

    fn parse(text: &str) -> Result<Manifest> {
        let m = Manifest::from_ron(text, Path::new("m.ron"))?;
        m.check(Path::new("m.ron"))?;
        Ok(m)
    }

    #[test]
    fn the_documented_example_parses_and_round_trips() {
        let m = parse(SOLID).unwrap();
        let space = m.class_space().unwrap();
        assert_eq!(space.len(), 20 * 10 * 5);
        assert_eq!(m.description, None);
        let text = m.to_ron();
        assert_eq!(parse(&text).unwrap(), m);
        assert!(!text.contains("description"), "{text}");
        let with = SOLID.replace(
            "name: \"solid-2d\",",
            "name: \"solid-2d\", description: Some(\"rods\"), sensor: Some(\"TacTip\"), provenance: Some(\"lab\"),",
        );
        let m = parse(&with).unwrap();
        assert_eq!(m.sensor.as_deref(), Some("TacTip"));
        assert_eq!(parse(&m.to_ron()).unwrap(), m);
    }

    #[test]
    fn unknown_fields_name_line_and_column() {
        let bad = SOLID.replace("samples: 50,", "samples: 50,\n    colour: 3,");
        let err = parse(&bad).unwrap_err();
        match &err {
            DataError::ManifestParse {
                line, reason, file, ..
            } => {
                assert_eq!(*line, 5, "{err}");
                assert!(reason.contains("colour"), "{err}");
                assert_eq!(file, Path::new("m.ron"));
            }
            other => panic!("wrong error {other}"),
        }
        let bad = SOLID.replace("classes: 10)", "classes: 10, colour: 1)");
        assert!(matches!(
            parse(&bad),
            Err(DataError::ManifestParse { line: 8, .. })
        ));
        let err = parse("(name: \"a\", channels: ").unwrap_err();
        assert!(
            matches!(err, DataError::ManifestParse { line: 1, .. }),
            "{err}"
        );
        let err = parse(&SOLID.replace("samples: 50,", "")).unwrap_err();
        assert!(err.to_string().contains("samples"), "{err}");
    }

    #[test]
    fn bad_field_values_name_the_field() {
        for (from, to, field) in [
            ("channels: 12", "channels: 0", "channels"),
            ("samples: 50", "samples: 0", "samples"),
            (
                "sample_rate_hz: 50.0",
                "sample_rate_hz: 0.0",
                "sample_rate_hz",
            ),
            (
                "sample_rate_hz: 50.0",
                "sample_rate_hz: inf",
                "sample_rate_hz",
            ),
            (
                "sample_rate_hz: 50.0",
                "sample_rate_hz: NaN",
                "sample_rate_hz",
            ),
            ("name: \"solid-2d\"", "name: \" \"", "name"),
        ] {
            let err = parse(&SOLID.replace(from, to)).unwrap_err();
            assert!(
                matches!(&err, DataError::ManifestField { field: f, .. } if *f == field),
                "{to}: {err}"
            );
        }
    }

    #[test]
    fn absurd_sizes_are_errors_not_overflows() {
        let err = parse(&SOLID.replace("classes: 20", "classes: 10000000000")).unwrap_err();
        assert!(
            matches!(
                err,
                DataError::ManifestField {
                    field: "location",
                    ..
                }
            ),
            "{err}"
        );
        let huge = format!("classes: {}", usize::MAX);
        let err = parse(
            &SOLID
                .replace("classes: 20", &huge)
                .replace("classes: 10", &huge),
        )
        .unwrap_err();
        assert!(
            matches!(
                err,
                DataError::ManifestField {
                    field: "location",
                    ..
                }
            ),
            "{err}"
        );
        let err =
            parse(&SOLID.replace("samples: 50", &format!("samples: {}", usize::MAX))).unwrap_err();
        assert!(
            matches!(
                err,
                DataError::ManifestField {
                    field: "samples",
                    ..
                }
            ),
            "{err}"
        );
    }

    #[test]
    fn zero_classes_are_rejected() {
        let err = parse(&SOLID.replace("classes: 20", "classes: 0")).unwrap_err();
        assert!(matches!(err, DataError::ManifestClasses { .. }), "{err}");
        assert!(err.to_string().contains("classes"), "{err}");
        let no_ids = SOLID
            .replace(r#"["4 mm", "6 mm", "8 mm", "10 mm", "12 mm"]"#, "[]")
            .replace("values: Some([4.0, 6.0, 8.0, 10.0, 12.0])", "values: None");
        let err = parse(&no_ids).unwrap_err();
        assert!(matches!(err, DataError::ManifestClasses { .. }), "{err}");
        assert!(err.to_string().contains("labels"), "{err}");
    }

    #[test]
    fn empty_location_is_a_pure_identity_task() {
        let text = r#"(name: "objects", channels: 1, samples: 3, sample_rate_hz: 100.0,
            location: [], identity: (name: "object", labels: ["cup", "ball"]))"#;
        let m = parse(text).unwrap();
        assert_eq!(m.class_space().unwrap().len(), 2);
    }

    #[test]
    fn read_reports_missing_and_write_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let err = Manifest::read(dir.path()).unwrap_err();
        assert!(
            matches!(&err, DataError::ManifestMissing { file } if file.ends_with(MANIFEST_FILE)),
            "{err}"
        );
        let m = parse(SOLID).unwrap();
        let path = dir.path().join(MANIFEST_FILE);
        m.write(&path).unwrap();
        assert_eq!(Manifest::read(dir.path()).unwrap(), m);
        assert_eq!(Manifest::read(&path).unwrap(), m);
    }

    #[test]
    fn a_byte_order_mark_is_ignored_and_a_fifo_or_directory_is_refused() {
        assert_eq!(
            parse(&format!("\u{feff}{SOLID}")).unwrap(),
            parse(SOLID).unwrap()
        );
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join(MANIFEST_FILE)).unwrap();
        let err = Manifest::read(dir.path()).unwrap_err();
        assert!(
            matches!(
                err,
                DataError::NotAFile {
                    found: "a directory",
                    ..
                }
            ),
            "{err}"
        );
        let other = tempfile::tempdir().unwrap();
        let fifo = other.path().join(MANIFEST_FILE);
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success(), "mkfifo failed");
        // Reading a FIFO would block until a writer comes.
        let err = Manifest::read(&fifo).unwrap_err();
        assert!(matches!(err, DataError::NotAFile { .. }), "{err}");
        let report = crate::inspect(other.path());
        assert!(!report.is_ok());
    }
}
