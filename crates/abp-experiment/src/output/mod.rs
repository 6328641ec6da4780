//! The output folder of a sweep: atomic writes, the run manifest, one results
//! file per finished configuration (so a killed run loses at most the
//! configuration in flight and `--resume` skips what is done), shards and merge.
//!
//! # The folder rule
//!
//! An output folder belongs to one *run identity* ([`RunIdentity`]): the kind
//! of sweep, its resolved configuration (seed and trials included), the
//! dataset checksum and the shard. Every part file records the identity it
//! was computed for ([`write_part`]); `--resume` and merge accept only parts of
//! the same identity ([`read_part`]). Before anything is written, [`claim_output`]
//! takes an advisory lock ([`OutputLock`]: a second writer fails at once,
//! naming the holder's pid) and looks at what the folder holds
//! ([`FolderContent`]): anything but nothing, an empty folder, or this very
//! run (with `--resume`) is refused with a message saying what is there,
//! unless `--force` is given, which moves the old content aside to a sibling
//! `<name>.old-<n>` (never deletes it). `dataset build` follows the same rule
//! through [`claim_dataset_output`].

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Serialize, de::DeserializeOwned};

use crate::{ExperimentError, Result, error::io_err};

mod folder;
mod identity;
#[cfg(test)]
mod tests;

pub use folder::{
    Claim, ClaimMode, FolderContent, OutputLock, claim_dataset_output, claim_fresh_output,
    claim_output, inspect_folder, move_aside,
};
pub use identity::{RunIdentity, SweepIdentity, load_part, read_part, write_part};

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

/// The pretty RON text of `value` as abp writes it (no struct names).
fn pretty<T: Serialize>(value: &T, path: &Path) -> Result<String> {
    ron_options()
        .to_string_pretty(value, ron::ser::PrettyConfig::default().struct_names(false))
        .map_err(|e| ExperimentError::WriteFailed {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })
}

/// Serialises `value` as pretty RON into `path`, atomically.
pub fn write_ron<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    write_atomic(path, pretty(value, path)?.as_bytes())
}

/// The text of a file abp reads, refusing what is not a regular file (a FIFO
/// would block, a directory cannot be read) and dropping a UTF-8 byte-order mark.
pub(crate) fn read_text(path: &Path) -> Result<String> {
    let meta = fs::metadata(path).map_err(io_err(path))?;
    if !meta.is_file() {
        return Err(ExperimentError::NotAFile {
            path: path.to_path_buf(),
            found: file_kind(&meta),
        });
    }
    let text = fs::read_to_string(path).map_err(io_err(path))?;
    Ok(match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_string(),
        None => text,
    })
}

/// What a non-regular file is, in words.
pub(crate) fn file_kind(meta: &fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe (FIFO)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_file() {
        "a file"
    } else {
        "not a regular file"
    }
}

/// Reads a RON file written by [`write_ron`].
pub fn read_ron<T: DeserializeOwned>(path: &Path) -> Result<T> {
    let text = read_text(path)?;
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

fn shard_text(shard: Option<Shard>) -> String {
    match shard {
        Some(s) => format!("{}/{}", s.index, s.count),
        None => "none (all configurations)".into(),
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
