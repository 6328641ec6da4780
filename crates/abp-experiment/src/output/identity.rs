//! What an output folder belongs to ([`RunIdentity`]) and the part files that
//! record it ([`write_part`], [`read_part`], [`load_part`]).

use std::fs;
use std::path::Path;

use serde::{Deserialize, Serialize, de::DeserializeOwned};

use super::{Shard, pretty, read_ron, ron_options, shard_text, write_atomic};
use crate::{ExperimentError, Result};

/// What an output folder belongs to: the kind of sweep, its resolved
/// configuration (seed, trials and every other field), the dataset checksum
/// and the shard. The dataset *path* and timings are not part of it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunIdentity {
    kind: String,
    /// Pretty RON of the resolved configuration (stable: abp writes it).
    config: String,
    dataset_checksum: String,
    shard: Option<Shard>,
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

impl RunIdentity {
    /// The identity of a `kind` sweep of `config` on the dataset with `dataset_checksum`.
    pub fn new<C: Serialize>(
        kind: &str,
        config: &C,
        dataset_checksum: &str,
        shard: Option<Shard>,
    ) -> Result<Self> {
        Ok(Self {
            kind: kind.to_string(),
            config: pretty(config, Path::new("the resolved configuration"))?,
            dataset_checksum: dataset_checksum.to_string(),
            shard,
        })
    }

    /// The kind of sweep (`solid`, `rl`, `hand`).
    pub fn kind(&self) -> &str {
        &self.kind
    }

    /// The shard (`None`: all configurations).
    pub fn shard(&self) -> Option<Shard> {
        self.shard
    }

    /// The same identity for another shard (merge compares shards' runs).
    pub fn with_shard(&self, shard: Option<Shard>) -> Self {
        Self {
            shard,
            ..self.clone()
        }
    }

    /// `fnv1a64:<16 hex digits>` of kind, configuration and dataset checksum
    /// (not the shard, which part files record on their own): what every part
    /// file records as `run`.
    pub fn fingerprint(&self) -> String {
        let mut h = FNV_OFFSET;
        for field in [&self.kind, &self.config, &self.dataset_checksum] {
            for &b in field.as_bytes().iter().chain(&[0u8]) {
                h = (h ^ u64::from(b)).wrapping_mul(FNV_PRIME);
            }
        }
        format!("fnv1a64:{h:016x}")
    }

    /// The first difference between the identity found in a folder (`self`)
    /// and the one of this run (`here`), in words, naming the field.
    pub fn difference(&self, here: &Self) -> Option<String> {
        if self.kind != here.kind {
            return Some(format!(
                "it holds a {} sweep, this is a {} sweep",
                self.kind, here.kind
            ));
        }
        if self.config != here.config {
            return Some(config_difference(&self.config, &here.config));
        }
        if self.dataset_checksum != here.dataset_checksum {
            return Some(format!(
                "the dataset differs: checksum {} there, {} here",
                self.dataset_checksum, here.dataset_checksum
            ));
        }
        if self.shard != here.shard {
            return Some(format!(
                "shard {} there, {} here",
                shard_text(self.shard),
                shard_text(here.shard)
            ));
        }
        None
    }
}

/// Names the first differing field of two pretty-RON configurations, e.g.
/// "config field `trials` is 200 there, 5000 here".
fn config_difference(there: &str, here: &str) -> String {
    let mut path: Vec<String> = Vec::new();
    let (a_lines, b_lines): (Vec<&str>, Vec<&str>) =
        (there.lines().collect(), here.lines().collect());
    for i in 0..a_lines.len().max(b_lines.len()) {
        let a = a_lines.get(i).copied().unwrap_or("");
        let b = b_lines.get(i).copied().unwrap_or("");
        let line = if a.is_empty() { b } else { a };
        let depth = (line.len() - line.trim_start().len()) / 4;
        let key = line
            .trim_start()
            .split_once(": ")
            .map(|(k, _)| k)
            .filter(|k| k.chars().all(|c| c.is_alphanumeric() || c == '_'));
        path.truncate(depth.saturating_sub(1));
        if a != b {
            if let Some(k) = key {
                path.push(k.to_string());
            }
            let value = |l: &str| {
                let t = l.trim();
                let t = key
                    .and_then(|k| t.strip_prefix(k))
                    .and_then(|t| t.strip_prefix(": "))
                    .unwrap_or(t);
                let t = t.trim_end_matches(',');
                if t.is_empty() || t == "(" || t == "[" {
                    "…".to_string()
                } else {
                    t.to_string()
                }
            };
            let field = if path.is_empty() {
                "the resolved configuration".to_string()
            } else {
                format!("config field `{}`", path.join("."))
            };
            return format!("{field} differs: {} there, {} here", value(a), value(b));
        }
        if let Some(k) = key {
            path.push(k.to_string());
        }
    }
    "the resolved configuration differs".into()
}

/// A sweep manifest: knows the run identity it records.
pub trait SweepIdentity {
    /// The run identity this manifest records.
    fn identity(&self) -> Result<RunIdentity>;
}

#[derive(Serialize)]
struct PartOut<'a, T> {
    run: &'a str,
    shard: Option<Shard>,
    part: &'a T,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PartIn<T> {
    run: String,
    shard: Option<Shard>,
    part: T,
}

/// Writes one part file (a finished configuration or block) recording the run
/// identity it belongs to: `(run: "fnv1a64:...", shard: ..., part: ...)`.
pub fn write_part<T: Serialize>(path: &Path, identity: &RunIdentity, part: &T) -> Result<()> {
    let fingerprint = identity.fingerprint();
    let envelope = PartOut {
        run: &fingerprint,
        shard: identity.shard,
        part,
    };
    // Compact RON: part files are read back only to resume or merge, and the
    // SOLID sweep's are 30 MB pretty-printed against 7.6 MB compact.
    let text = ron_options()
        .to_string(&envelope)
        .map_err(|e| ExperimentError::WriteFailed {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
    write_atomic(path, text.as_bytes())
}

/// Reads a part file written by [`write_part`] for `identity`.
///
/// `Ok(None)` when the file is missing or cannot be decoded (it is then
/// recomputed); an error when it belongs to another run or shard (a folder
/// must never mix runs).
pub fn read_part<T: DeserializeOwned>(path: &Path, identity: &RunIdentity) -> Result<Option<T>> {
    if fs::symlink_metadata(path).is_err() {
        return Ok(None);
    }
    let Ok(found) = read_ron::<PartIn<T>>(path) else {
        tracing::warn!(
            "{}: unreadable part file, computing it again",
            path.display()
        );
        return Ok(None);
    };
    check_part(path, identity, &found.run, found.shard)?;
    Ok(Some(found.part))
}

/// Reads a part file that must be there and belong to `identity`.
pub fn load_part<T: DeserializeOwned>(path: &Path, identity: &RunIdentity) -> Result<T> {
    let found: PartIn<T> = read_ron(path)?;
    check_part(path, identity, &found.run, found.shard)?;
    Ok(found.part)
}

fn check_part(path: &Path, identity: &RunIdentity, run: &str, shard: Option<Shard>) -> Result<()> {
    let want = identity.fingerprint();
    if run != want {
        return Err(ExperimentError::ForeignPart {
            path: path.to_path_buf(),
            reason: format!("it records run {run}, this run is {want}"),
        });
    }
    if shard != identity.shard {
        return Err(ExperimentError::ForeignPart {
            path: path.to_path_buf(),
            reason: format!(
                "it records shard {}, this folder holds shard {}",
                shard_text(shard),
                shard_text(identity.shard)
            ),
        });
    }
    Ok(())
}
