//! `dataset import`: builds an abp dataset folder (docs/dataset-format.md)
//! from a directory of per-recording files, one recording `[samples, channels]`
//! per `.npy` (float32/float64) or `.csv` (numbers only, one line per sample)
//! file, whose names carry the labels by a pattern such as
//! `{identity}_{action}_{trial}`.
//!
//! The spec (a small RON file, [`ImportSpec`], or the same fields as command-line
//! flags, [`ImportArgs`]) declares the axes, their units,
//! the identity labels, the file-name pattern and the split rule. Every bad
//! input is an [`ExperimentError::Import`] naming the file. The output is
//! written atomically (a temporary sibling renamed into place, as
//! `Dataset::write`), and an existing output folder is refused unless `force`.

use std::path::{Path, PathBuf};

use abp_core::{ContactSet, Identity, JointClass, LocationAxis, stream_rng};
use abp_data::{Dataset, Manifest, TapDtype};
use rand::RngExt;
use serde::{Deserialize, Serialize};

use crate::{ExperimentError, Result};

mod args;

pub use args::{ImportArgs, parse_axis, parse_identity};

const SPLIT_KEY: u64 = 0x494D_504F_5254;

/// How recordings are split into train and test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum SplitRule {
    /// Trials `>= from` go to the test split, the others to training.
    TestTrials {
        /// First test trial.
        from: u64,
    },
    /// Per joint class, a seeded random `test` fraction of the recordings goes to the test split
    /// (rounded down; at least one recording of every class stays in training).
    Fraction {
        /// Fraction in `[0, 1)`.
        test: f64,
        /// Seed of the draw.
        seed: u64,
    },
}

/// The import spec, a RON file `Import(...)`.
///
/// | Name | Default | Purpose | Range |
/// |------|---------|---------|-------|
/// | `name` | — | dataset name | not empty |
/// | `pattern` | — | file-name pattern without extension; `{identity}`, `{trial}` and one `{<axis name>}` per location axis, separated by literal text | every field once |
/// | `sample_rate_hz` | — | sampling rate of a recording | finite, `> 0` |
/// | `location` | — | location axes (manifest format); a file gives each axis's **class index** | as the manifest |
/// | `identity` | — | identity classes (manifest format); a file gives a **label** | as the manifest |
/// | `split` | — | `TestTrials(from: n)` or `Fraction(test: f, seed: s)` | |
/// | `description`, `sensor`, `provenance` | `None` | copied into the manifest | |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImportSpec {
    /// Dataset name.
    pub name: String,
    /// File-name pattern.
    pub pattern: String,
    /// Sampling rate, Hz.
    pub sample_rate_hz: f64,
    /// Location axes.
    pub location: Vec<LocationAxis>,
    /// Identity classes.
    pub identity: Identity,
    /// Split rule.
    pub split: SplitRule,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Sensor.
    #[serde(default)]
    pub sensor: Option<String>,
    /// Provenance.
    #[serde(default)]
    pub provenance: Option<String>,
}

/// The `Import(...)` wrapper of the spec file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
enum SpecFile {
    Import(ImportSpec),
}

impl ImportSpec {
    /// Parses a spec; `file` names it in errors.
    pub fn from_ron(text: &str, file: &Path) -> Result<Self> {
        let SpecFile::Import(s) = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES)
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| import_err(file, format!("cannot parse the import spec: {e}")))?;
        Ok(s)
    }

    /// Reads a spec file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(crate::error::io_err(path))?;
        Self::from_ron(&text, path)
    }
}

fn import_err(file: &Path, reason: impl Into<String>) -> ExperimentError {
    ExperimentError::Import {
        file: file.to_path_buf(),
        reason: reason.into(),
    }
}

/// One piece of a pattern.
#[derive(Debug, Clone, PartialEq)]
enum Piece {
    Literal(String),
    Field(String),
}

fn parse_pattern(pattern: &str, spec_file: &Path) -> Result<Vec<Piece>> {
    let mut pieces = Vec::new();
    let mut rest = pattern;
    while !rest.is_empty() {
        if let Some(body) = rest.strip_prefix('{') {
            let end = body.find('}').ok_or_else(|| {
                import_err(spec_file, format!("pattern {pattern:?}: `{{` without `}}`"))
            })?;
            if matches!(pieces.last(), Some(Piece::Field(_))) {
                return Err(import_err(
                    spec_file,
                    format!("pattern {pattern:?}: two fields need literal text between them"),
                ));
            }
            pieces.push(Piece::Field(body[..end].to_string()));
            rest = &body[end + 1..];
        } else {
            let end = rest.find('{').unwrap_or(rest.len());
            pieces.push(Piece::Literal(rest[..end].to_string()));
            rest = &rest[end..];
        }
    }
    Ok(pieces)
}

/// Matches `stem` against `pieces`: each field takes the text up to the next literal.
fn match_pattern(pieces: &[Piece], stem: &str) -> Option<Vec<(String, String)>> {
    let mut out = Vec::new();
    let mut rest = stem;
    for (k, piece) in pieces.iter().enumerate() {
        match piece {
            Piece::Literal(l) => rest = rest.strip_prefix(l.as_str())?,
            Piece::Field(name) => {
                let end = match pieces.get(k + 1) {
                    Some(Piece::Literal(l)) => rest.find(l.as_str())?,
                    _ => rest.len(),
                };
                if end == 0 {
                    return None;
                }
                out.push((name.clone(), rest[..end].to_string()));
                rest = &rest[end..];
            }
        }
    }
    rest.is_empty().then_some(out)
}

fn read_csv(path: &Path) -> Result<(usize, usize, Vec<f64>)> {
    let text = std::fs::read_to_string(path).map_err(crate::error::io_err(path))?;
    let (mut rows, mut cols, mut values) = (0, None, Vec::new());
    for (line_no, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let mut n = 0;
        for cell in line.split(',') {
            let v: f64 = cell.trim().parse().map_err(|_| {
                import_err(
                    path,
                    format!("line {}: {:?} is not a number", line_no + 1, cell.trim()),
                )
            })?;
            values.push(v);
            n += 1;
        }
        match cols {
            None => cols = Some(n),
            Some(c) if c != n => {
                return Err(import_err(
                    path,
                    format!(
                        "line {} has {n} values, the first line has {c}",
                        line_no + 1
                    ),
                ));
            }
            _ => {}
        }
        rows += 1;
    }
    Ok((rows, cols.unwrap_or(0), values))
}

/// Reads one recording as `(samples, channels, values)`.
fn read_recording(path: &Path) -> Result<(usize, usize, Vec<f64>)> {
    if path.extension().is_some_and(|e| e == "csv") {
        return read_csv(path);
    }
    let (shape, values) = abp_data::read_npy_f64(path)?;
    match shape[..] {
        [s, c] => Ok((s as usize, c as usize, values)),
        _ => Err(import_err(
            path,
            format!("a recording is [samples, channels], this file has shape {shape:?}"),
        )),
    }
}

/// What an import did.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportSummary {
    /// Recordings in the training split.
    pub train: usize,
    /// Recordings in the test split.
    pub test: usize,
    /// Samples and channels per recording.
    pub shape: (usize, usize),
}

/// Builds a dataset in `out` from the recordings in `input` as `spec` says.
///
/// Files other than `.npy` and `.csv` are ignored. Errors ([`ExperimentError::Import`],
/// naming the file): a name that does not match the pattern, a label or class
/// index that is not declared, recordings of different shapes, NaN or infinite
/// samples, a joint class with no training recording, an existing `out` without
/// `force`, and a pattern without every field.
pub fn import_dataset(
    input: &Path,
    spec: &ImportSpec,
    spec_file: &Path,
    out: &Path,
    force: bool,
) -> Result<ImportSummary> {
    if out.exists() && !force {
        return Err(import_err(
            out,
            "the output folder exists; pass --force to replace it",
        ));
    }
    let pieces = parse_pattern(&spec.pattern, spec_file)?;
    let mut needed: Vec<String> = spec.location.iter().map(|a| a.name.clone()).collect();
    needed.push("identity".into());
    needed.push("trial".into());
    for field in &needed {
        let count = pieces
            .iter()
            .filter(|p| **p == Piece::Field(field.clone()))
            .count();
        if count != 1 {
            return Err(import_err(
                spec_file,
                format!(
                    "pattern {:?} must name `{{{field}}}` exactly once (found {count})",
                    spec.pattern
                ),
            ));
        }
    }
    if let Some(Piece::Field(f)) = pieces
        .iter()
        .find(|p| matches!(p, Piece::Field(f) if !needed.contains(f)))
    {
        return Err(import_err(
            spec_file,
            format!("pattern field `{{{f}}}` is not an axis, `identity` or `trial`"),
        ));
    }
    let probe = Manifest {
        name: spec.name.clone(),
        channels: 1,
        samples: 1,
        sample_rate_hz: spec.sample_rate_hz,
        location: spec.location.clone(),
        identity: spec.identity.clone(),
        description: spec.description.clone(),
        sensor: spec.sensor.clone(),
        provenance: spec.provenance.clone(),
    };
    let space = probe.check(spec_file)?;
    if let SplitRule::Fraction { test, .. } = spec.split
        && !(test.is_finite() && (0.0..1.0).contains(&test))
    {
        return Err(import_err(
            spec_file,
            format!("split fraction {test} is outside [0, 1)"),
        ));
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(input)
        .map_err(crate::error::io_err(input))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "npy" || e == "csv"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(import_err(
            input,
            "no .npy or .csv recordings in this folder",
        ));
    }
    // (joint class, trial, file, values)
    let mut recs: Vec<(usize, u64, PathBuf, Vec<f64>)> = Vec::with_capacity(files.len());
    let mut shape: Option<(usize, usize, PathBuf)> = None;
    for path in files {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let fields = match_pattern(&pieces, &stem).ok_or_else(|| {
            import_err(
                &path,
                format!("the name does not match the pattern {:?}", spec.pattern),
            )
        })?;
        let get = |name: &str| {
            fields
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| v.as_str())
                .unwrap_or("")
        };
        let id_label = get("identity");
        let id = spec
            .identity
            .labels
            .iter()
            .position(|l| l == id_label)
            .ok_or_else(|| {
                import_err(
                    &path,
                    format!(
                        "identity {id_label:?} is not declared (labels {:?})",
                        spec.identity.labels
                    ),
                )
            })?;
        let mut coords = Vec::with_capacity(spec.location.len());
        for axis in &spec.location {
            let v = get(&axis.name);
            let c = v
                .parse::<usize>()
                .ok()
                .filter(|&c| c < axis.classes)
                .ok_or_else(|| {
                    import_err(
                        &path,
                        format!(
                            "{} {v:?} is not a declared class index (0 to {})",
                            axis.name,
                            axis.classes - 1
                        ),
                    )
                })?;
            coords.push(c);
        }
        let trial: u64 = get("trial").parse().map_err(|_| {
            import_err(
                &path,
                format!("trial {:?} is not a non-negative integer", get("trial")),
            )
        })?;
        let (s, c, values) = read_recording(&path)?;
        if s == 0 || c == 0 {
            return Err(import_err(
                &path,
                format!("the recording is empty ({s} samples x {c} channels)"),
            ));
        }
        match &shape {
            None => shape = Some((s, c, path.clone())),
            Some((s0, c0, first)) if (*s0, *c0) != (s, c) => {
                return Err(import_err(
                    &path,
                    format!(
                        "the recording is {s} samples x {c} channels but {} is {s0} x {c0}",
                        first.display()
                    ),
                ));
            }
            _ => {}
        }
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(import_err(
                &path,
                format!(
                    "sample {}, channel {} is {} (every value must be finite)",
                    k / c,
                    k % c,
                    values[k]
                ),
            ));
        }
        recs.push((space.joint_from_label(&coords, id)?.0, trial, path, values));
    }
    let (samples, channels, _) = shape.expect("at least one file");
    let mut is_test = vec![false; recs.len()];
    match spec.split {
        SplitRule::TestTrials { from } => {
            for (k, r) in recs.iter().enumerate() {
                is_test[k] = r.1 >= from;
            }
        }
        SplitRule::Fraction { test, seed } => {
            for class in 0..space.len() {
                let mut members: Vec<usize> =
                    (0..recs.len()).filter(|&k| recs[k].0 == class).collect();
                members.sort_by_key(|&k| recs[k].1);
                let mut rng = stream_rng(seed, &[SPLIT_KEY, class as u64]);
                // Fisher-Yates shuffle on the class's own stream.
                for i in (1..members.len()).rev() {
                    let j = rng.random_range(0..=i);
                    members.swap(i, j);
                }
                let n_test = ((test * members.len() as f64).floor() as usize)
                    .min(members.len().saturating_sub(1));
                for &k in &members[..n_test] {
                    is_test[k] = true;
                }
            }
        }
    }
    let mut order: Vec<usize> = (0..recs.len()).collect();
    order.sort_by_key(|&k| (recs[k].0, recs[k].1));
    let mut train = ContactSet::empty(samples, channels);
    let mut test = ContactSet::empty(samples, channels);
    let mut has_train = vec![false; space.len()];
    for k in order {
        let (class, _, _, values) = &recs[k];
        let contact = abp_core::ContactRef::new(samples, channels, values)?;
        if is_test[k] {
            test.push(contact, JointClass(*class))?;
        } else {
            has_train[*class] = true;
            train.push(contact, JointClass(*class))?;
        }
    }
    if let Some(class) = has_train.iter().position(|&h| !h) {
        let count = has_train.iter().filter(|&&h| !h).count();
        let (l, i) = (
            space.loc_of(JointClass(class)),
            space.id_of(JointClass(class)),
        );
        let mut at = Vec::new();
        let mut rest = l;
        for axis in spec.location.iter().rev() {
            at.push(format!("{} {}", axis.name, rest % axis.classes));
            rest /= axis.classes;
        }
        at.reverse();
        return Err(import_err(
            input,
            format!(
                "{count} class(es) have no training recording, e.g. {} identity {:?} (check the split rule and the file names)",
                at.join(", "),
                spec.identity.labels[i]
            ),
        ));
    }
    let (n_train, n_test) = (train.len(), test.len());
    let manifest = Manifest {
        channels,
        samples,
        ..probe
    };
    let dataset = Dataset::new(manifest, train, test)?;
    dataset.write(out, TapDtype::F64)?;
    Ok(ImportSummary {
        train: n_train,
        test: n_test,
        shape: (samples, channels),
    })
}

#[cfg(test)]
mod tests;
