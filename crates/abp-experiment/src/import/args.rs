//! The import spec given on the command line instead of a RON file
//! (`cargo xtask dataset import DIR --name ... --pattern ... --axis ... --identity ...`).

use std::path::Path;

use abp_core::{Identity, LocationAxis};

use super::{ImportSpec, SplitRule, import_err};
use crate::Result;

/// The spec's fields as command-line text; [`ImportArgs::spec`] checks and builds the spec.
///
/// | Flag | Field | Text |
/// |------|-------|------|
/// | `--name` | `name` | the dataset name |
/// | `--pattern` | `pattern` | e.g. `{identity}_{action}_{trial}` |
/// | `--rate` | `sample_rate_hz` | a number, Hz |
/// | `--axis` (once per axis, in order) | `location` | `name:unit:origin:step:classes`, e.g. `action:index:0:1:64` |
/// | `--identity` | `identity` | `name=label,label,...`, e.g. `nodule=10mil,5mil,na` |
/// | `--test-from` | `split: TestTrials(from: n)` | trials `>= n` are test |
/// | `--test-fraction` (with `--split-seed`, default 0) | `split: Fraction(test: f, seed: s)` | `f` in `[0, 1)` |
/// | `--sensor`, `--description` | `sensor`, `description` | free text |
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ImportArgs {
    /// `--name`.
    pub name: Option<String>,
    /// `--pattern`.
    pub pattern: Option<String>,
    /// `--rate`.
    pub rate_hz: Option<f64>,
    /// `--axis`, one per location axis.
    pub axes: Vec<String>,
    /// `--identity`.
    pub identity: Option<String>,
    /// `--test-from`.
    pub test_from: Option<u64>,
    /// `--test-fraction`.
    pub test_fraction: Option<f64>,
    /// `--split-seed`.
    pub split_seed: Option<u64>,
    /// `--sensor`.
    pub sensor: Option<String>,
    /// `--description`.
    pub description: Option<String>,
}

/// Parses `name:unit:origin:step:classes`.
pub fn parse_axis(text: &str) -> Result<LocationAxis> {
    let flag = Path::new("--axis");
    let parts: Vec<&str> = text.split(':').collect();
    let [name, unit, origin, step, classes] = parts[..] else {
        return Err(import_err(
            flag,
            format!("{text:?} is not `name:unit:origin:step:classes` (e.g. `action:index:0:1:64`)"),
        ));
    };
    let number = |what: &str, v: &str| -> Result<f64> {
        v.trim()
            .parse::<f64>()
            .map_err(|_| import_err(flag, format!("{text:?}: the {what} {v:?} is not a number")))
    };
    let classes = classes.trim().parse::<usize>().map_err(|_| {
        import_err(
            flag,
            format!("{text:?}: the class count {classes:?} is not a whole number"),
        )
    })?;
    LocationAxis::new(
        name.trim(),
        unit.trim(),
        number("origin", origin)?,
        number("step", step)?,
        classes,
    )
    .map_err(|e| import_err(flag, format!("{text:?}: {e}")))
}

/// Parses `name=label,label,...`.
pub fn parse_identity(text: &str) -> Result<Identity> {
    let flag = Path::new("--identity");
    let Some((name, labels)) = text.split_once('=') else {
        return Err(import_err(
            flag,
            format!("{text:?} is not `name=label,label,...` (e.g. `nodule=10mil,5mil,na`)"),
        ));
    };
    Identity::labelled(name.trim(), labels.split(',').map(str::trim))
        .map_err(|e| import_err(flag, format!("{text:?}: {e}")))
}

impl ImportArgs {
    /// Whether any spec flag is given (then `--spec` must not be).
    pub fn any(&self) -> bool {
        *self != Self::default()
    }

    /// The spec these flags describe.
    ///
    /// Errors ([`crate::ExperimentError::Import`], naming the flag): a required
    /// flag missing (`--name`, `--pattern`, `--rate`, `--axis`, `--identity`,
    /// one of `--test-from` / `--test-fraction`), both split flags, `--split-seed`
    /// without `--test-fraction`, or a value that does not parse.
    pub fn spec(&self) -> Result<ImportSpec> {
        let missing =
            |flag: &str| import_err(Path::new(flag), "is required when no --spec file is given");
        if self.axes.is_empty() {
            return Err(missing("--axis"));
        }
        let split = match (self.test_from, self.test_fraction) {
            (Some(from), None) => {
                if self.split_seed.is_some() {
                    return Err(import_err(
                        Path::new("--split-seed"),
                        "applies to --test-fraction only",
                    ));
                }
                SplitRule::TestTrials { from }
            }
            (None, Some(test)) => SplitRule::Fraction {
                test,
                seed: self.split_seed.unwrap_or(0),
            },
            (Some(_), Some(_)) => {
                return Err(import_err(
                    Path::new("--test-from"),
                    "give either --test-from or --test-fraction, not both",
                ));
            }
            (None, None) => return Err(missing("--test-from or --test-fraction")),
        };
        Ok(ImportSpec {
            name: self.name.clone().ok_or_else(|| missing("--name"))?,
            pattern: self.pattern.clone().ok_or_else(|| missing("--pattern"))?,
            sample_rate_hz: self.rate_hz.ok_or_else(|| missing("--rate"))?,
            location: self
                .axes
                .iter()
                .map(|a| parse_axis(a))
                .collect::<Result<_>>()?,
            identity: parse_identity(
                self.identity
                    .as_deref()
                    .ok_or_else(|| missing("--identity"))?,
            )?,
            split,
            description: self.description.clone(),
            sensor: self.sensor.clone(),
            provenance: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn palpation() -> ImportArgs {
        ImportArgs {
            name: Some("my-palpation".into()),
            pattern: Some("{identity}_{action}_{trial}".into()),
            rate_hz: Some(10.0),
            axes: vec!["action:index:0:1:2".into()],
            identity: Some("nodule=10mil, 5mil,na".into()),
            test_from: Some(10),
            sensor: Some("7-taxel skin".into()),
            ..ImportArgs::default()
        }
    }

    #[test]
    fn flags_give_the_same_spec_as_the_documented_ron_file() {
        let ron = ImportSpec::from_ron(
            r#"Import(
                name: "my-palpation",
                pattern: "{identity}_{action}_{trial}",
                sample_rate_hz: 10.0,
                location: [(name: "action", unit: "index", origin: 0.0, step: 1.0, classes: 2)],
                identity: (name: "nodule", labels: ["10mil", "5mil", "na"]),
                split: TestTrials(from: 10),
                sensor: Some("7-taxel skin"),
            )"#,
            Path::new("spec.ron"),
        )
        .unwrap();
        assert_eq!(palpation().spec().unwrap(), ron);
        let f = ImportArgs {
            test_from: None,
            test_fraction: Some(0.5),
            split_seed: Some(3),
            ..palpation()
        };
        assert_eq!(
            f.spec().unwrap().split,
            SplitRule::Fraction { test: 0.5, seed: 3 }
        );
        assert!(palpation().any() && !ImportArgs::default().any());
    }

    #[test]
    fn bad_flags_name_the_flag() {
        for (args, flag) in [
            (
                ImportArgs {
                    name: None,
                    ..palpation()
                },
                "--name",
            ),
            (
                ImportArgs {
                    axes: vec![],
                    ..palpation()
                },
                "--axis",
            ),
            (
                ImportArgs {
                    axes: vec!["action:index:0:1".into()],
                    ..palpation()
                },
                "--axis",
            ),
            (
                ImportArgs {
                    axes: vec!["action:index:zero:1:2".into()],
                    ..palpation()
                },
                "--axis",
            ),
            (
                ImportArgs {
                    axes: vec!["action:index:0:1:0".into()],
                    ..palpation()
                },
                "--axis",
            ),
            (
                ImportArgs {
                    identity: Some("10mil,5mil".into()),
                    ..palpation()
                },
                "--identity",
            ),
            (
                ImportArgs {
                    test_fraction: Some(0.5),
                    ..palpation()
                },
                "--test-from",
            ),
            (
                ImportArgs {
                    split_seed: Some(1),
                    ..palpation()
                },
                "--split-seed",
            ),
            (
                ImportArgs {
                    test_from: None,
                    ..palpation()
                },
                "--test-from or --test-fraction",
            ),
        ] {
            let e = args.spec().unwrap_err();
            assert!(
                matches!(&e, crate::ExperimentError::Import { file, .. } if file == Path::new(flag)),
                "{flag}: {e}"
            );
        }
    }
}
