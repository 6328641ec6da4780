//! The output folder of a sweep: atomic writes, the run manifest, one results
//! file per finished configuration (so a killed run loses at most the
//! configuration in flight and `--resume` skips what is done), shards and merge.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Serialize, de::DeserializeOwned};

use crate::{ExperimentError, Result, error::io_err};

/// Writes `bytes` to `path` atomically: a temporary sibling is written, flushed
/// and renamed over `path`, so a failure (full disk, unwritable folder) never
/// leaves a half-written file and never destroys the previous content.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(source) = result {
        let _ = fs::remove_file(&tmp);
        return Err(ExperimentError::Io {
            path: path.to_path_buf(),
            source,
        });
    }
    Ok(())
}

/// RON options used for every file abp writes and reads.
pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default()
}

/// Serialises `value` as pretty RON into `path`, atomically.
pub fn write_ron<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    let text = ron_options()
        .to_string_pretty(value, ron::ser::PrettyConfig::default().struct_names(false))
        .map_err(|e| ExperimentError::CorruptResults {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
    write_atomic(path, text.as_bytes())
}

/// Reads a RON file written by [`write_ron`].
pub fn read_ron<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = fs::read_to_string(path).map_err(io_err(path))?;
    ron_options()
        .from_str(&text)
        .map_err(|e| ExperimentError::CorruptResults {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
}

/// A deterministic subset of a sweep's configurations: those whose index `i`
/// satisfies `i % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Parses `I/N`.
    pub fn parse(text: &str) -> Result<Self> {
        let bad = || ExperimentError::InvalidConfig {
            field: "shard",
            reason: format!("`{text}` is not I/N with 0 <= I < N"),
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether configuration `i` belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        i % self.count == self.index
    }
}

/// Paths inside an output folder.
#[derive(Debug, Clone)]
pub struct OutputDir {
    root: PathBuf,
}

impl OutputDir {
    /// The folder at `root` (not created yet).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `manifest.ron`.
    pub fn manifest(&self) -> PathBuf {
        self.root.join("manifest.ron")
    }

    /// Folder of per-configuration result files.
    pub fn configs(&self) -> PathBuf {
        self.root.join("configs")
    }

    /// Result file of configuration `index`.
    pub fn config_file(&self, index: usize) -> PathBuf {
        self.configs().join(format!("{index:04}.ron"))
    }

    /// Any file at the root.
    pub fn file(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// Creates the folder (and `configs/`), with a clear error when it cannot be.
    pub fn create(&self) -> Result<()> {
        let configs = self.configs();
        fs::create_dir_all(&configs).map_err(io_err(&configs))?;
        Ok(())
    }
}

/// What a sweep's manifest must agree on for `--resume` and merge.
pub trait SweepIdentity {
    /// Describes the first difference from `other`, if any.
    fn difference(&self, other: &Self) -> Option<String>;
}

/// The first difference between two sweeps' identities — kind, resolved
/// configuration, dataset checksum — as [`SweepIdentity::difference`] reports it.
pub fn identity_difference<C: PartialEq>(
    kind: (&str, &str),
    config: (&C, &C),
    checksum: (&str, &str),
) -> Option<String> {
    if kind.0 != kind.1 {
        return Some(format!("kind {} vs {}", kind.0, kind.1));
    }
    if config.0 != config.1 {
        return Some("the resolved configuration differs".into());
    }
    if checksum.0 != checksum.1 {
        return Some(format!("dataset checksum {} vs {}", checksum.0, checksum.1));
    }
    None
}

/// Checks the output folder before a run: a folder with no manifest is free; a
/// folder with one is refused unless `resume` is set and the manifest matches.
pub fn claim_output<M>(out: &OutputDir, manifest: &M, resume: bool) -> Result<()>
where
    M: SweepIdentity + DeserializeOwned,
{
    let path = out.manifest();
    if !path.exists() {
        return Ok(());
    }
    let existing: M = read_ron(&path)?;
    if let Some(reason) = existing.difference(manifest) {
        return Err(ExperimentError::OutputHoldsOtherSweep {
            dir: out.root().to_path_buf(),
            reason,
        });
    }
    if !resume {
        return Err(ExperimentError::OutputHoldsOtherSweep {
            dir: out.root().to_path_buf(),
            reason: "it already holds this sweep and --resume was not given".into(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_reports_unwritable_paths() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        // A path under a regular file cannot be written, even as root.
        let bad = p.join("b.txt");
        let err = write_atomic(&bad, b"x").unwrap_err();
        assert!(err.to_string().contains("a.txt"), "{err}");
        assert_eq!(fs::read(&p).unwrap(), b"two");
    }

    #[test]
    fn shards_partition_configurations() {
        let s = Shard::parse("1/3").unwrap();
        assert!(s.owns(1) && s.owns(4) && !s.owns(0));
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("x").is_err());
        assert!(Shard::parse("0/0").is_err());
    }
}
