//! The folder rule: the lock ([`OutputLock`]), what a folder holds
//! ([`inspect_folder`]) and the claims of sweeps, merges and dataset builds.

use std::fs;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use fs4::{FileExt, TryLockError};
use serde::de::DeserializeOwned;

use super::{OutputDir, SweepIdentity, file_kind, read_ron, read_text};
use crate::{ExperimentError, Result, error::io_err};

/// An advisory lock on an output folder, held while a run writes it.
///
/// The lock file is a sibling of the folder, `.<name>.lock` (so moving the
/// folder aside or swapping a dataset in keeps it, and the folder itself holds
/// only results); it records the holder's pid. The lock is released when the
/// value is dropped or the process ends (however it ends).
#[derive(Debug)]
pub struct OutputLock {
    _file: fs::File,
    path: PathBuf,
}

impl OutputLock {
    /// Locks `dir` (which need not exist yet), failing at once when another
    /// process holds it.
    pub fn acquire(dir: &Path) -> Result<Self> {
        let path = lock_path(dir)?;
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(io_err(parent))?;
        }
        let mut file = fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io_err(&path))?;
        // `FileExt::try_lock`, not the inherent `File::try_lock` of Rust 1.89 (above the MSRV).
        match FileExt::try_lock(&file) {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(locked(dir, &path, &mut file)),
            Err(TryLockError::Error(source)) => return Err(ExperimentError::Io { path, source }),
        }
        let pid = std::process::id().to_string();
        let written = file
            .set_len(0)
            .and_then(|()| file.rewind())
            .and_then(|()| file.write_all(pid.as_bytes()))
            .and_then(|()| file.flush());
        written.map_err(io_err(&path))?;
        Ok(Self { _file: file, path })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

fn locked(dir: &Path, path: &Path, file: &mut fs::File) -> ExperimentError {
    let mut text = String::new();
    let _ = file.read_to_string(&mut text);
    let pid = text.trim();
    ExperimentError::OutputLocked {
        dir: dir.to_path_buf(),
        lock: path.to_path_buf(),
        holder: if pid.is_empty() {
            "another process (pid not yet recorded)".into()
        } else {
            format!("process {pid}")
        },
    }
}

/// `.<name>.lock` beside `dir`.
fn lock_path(dir: &Path) -> Result<PathBuf> {
    let abs = std::path::absolute(dir).map_err(io_err(dir))?;
    let (Some(parent), Some(name)) = (abs.parent(), abs.file_name()) else {
        return Err(ExperimentError::OutputTaken {
            dir: dir.to_path_buf(),
            what: "is a file-system root".into(),
            hint: "choose a folder below it".into(),
        });
    };
    Ok(parent.join(format!(".{}.lock", name.to_string_lossy())))
}

/// What an output folder holds, as [`inspect_folder`] finds it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FolderContent {
    /// Nothing is there.
    Absent,
    /// An empty folder (abp's own temporary files aside).
    Empty,
    /// A sweep folder: `manifest.ron` says `kind: "<kind>"`.
    Sweep {
        /// `solid`, `rl`, `hand`.
        kind: String,
    },
    /// A dataset folder (its `manifest.ron` is a dataset manifest).
    Dataset {
        /// The dataset's name.
        name: String,
    },
    /// Anything else, described.
    Other {
        /// What is there, in words.
        what: String,
    },
}

impl FolderContent {
    /// In words, for messages: "holds a solid sweep", ...
    pub fn describe(&self) -> String {
        match self {
            Self::Absent => "does not exist".into(),
            Self::Empty => "is empty".into(),
            Self::Sweep { kind } => format!("holds a {kind} sweep"),
            Self::Dataset { name } => format!("holds a dataset (`{name}`)"),
            Self::Other { what } => what.clone(),
        }
    }
}

/// The `kind: "..."` of a sweep manifest's text, if it has one at the top level.
fn sweep_kind(text: &str) -> Option<String> {
    text.lines().find_map(|l| {
        let rest = l.strip_prefix("    kind: \"")?;
        let (kind, _) = rest.split_once('"')?;
        Some(kind.to_string())
    })
}

/// Looks at what `dir` holds without changing anything.
pub fn inspect_folder(dir: &Path) -> Result<FolderContent> {
    let meta = match fs::symlink_metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(FolderContent::Absent),
        Err(source) => {
            return Err(ExperimentError::Io {
                path: dir.to_path_buf(),
                source,
            });
        }
    };
    if !meta.is_dir() {
        let meta = fs::metadata(dir).unwrap_or(meta);
        if !meta.is_dir() {
            return Ok(FolderContent::Other {
                what: format!("is {}, not a folder", file_kind(&meta)),
            });
        }
    }
    let mut names: Vec<String> = fs::read_dir(dir)
        .map_err(io_err(dir))?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !(n.starts_with(".abp-tmp-") || (n.starts_with('.') && n.contains(".tmp-"))))
        .collect();
    names.sort();
    if names.is_empty() {
        return Ok(FolderContent::Empty);
    }
    let manifest = dir.join("manifest.ron");
    match fs::metadata(&manifest) {
        Ok(m) if !m.is_file() => {
            return Ok(FolderContent::Other {
                what: format!("holds {} named manifest.ron", file_kind(&m)),
            });
        }
        Ok(_) => {
            let Ok(text) = read_text(&manifest) else {
                return Ok(FolderContent::Other {
                    what: "holds a manifest.ron that is not text".into(),
                });
            };
            if let Some(kind) = sweep_kind(&text) {
                return Ok(FolderContent::Sweep { kind });
            }
            if let Ok(m) = abp_data::Manifest::from_ron(&text, &manifest) {
                return Ok(FolderContent::Dataset { name: m.name });
            }
            return Ok(FolderContent::Other {
                what: "holds a manifest.ron that is neither a sweep's nor a dataset's".into(),
            });
        }
        Err(_) => {}
    }
    let shown: Vec<&str> = names.iter().take(4).map(String::as_str).collect();
    Ok(FolderContent::Other {
        what: format!(
            "holds {} entr{} that no abp run recorded (no manifest.ron): {}{}",
            names.len(),
            if names.len() == 1 { "y" } else { "ies" },
            shown.join(", "),
            if names.len() > shown.len() {
                ", ..."
            } else {
                ""
            }
        ),
    })
}

/// Moves `dir` aside to the first free sibling `<name>.old-<n>`; returns it.
pub fn move_aside(dir: &Path) -> Result<PathBuf> {
    let abs = std::path::absolute(dir).map_err(io_err(dir))?;
    let name = abs
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let parent = abs.parent().unwrap_or(Path::new("."));
    for n in 1u32.. {
        let target = parent.join(format!("{name}.old-{n}"));
        if fs::symlink_metadata(&target).is_err() {
            fs::rename(&abs, &target).map_err(io_err(dir))?;
            tracing::warn!(
                "--force: moved the previous content of {} to {}",
                dir.display(),
                target.display()
            );
            return Ok(target);
        }
    }
    Err(ExperimentError::OutputTaken {
        dir: dir.to_path_buf(),
        what: "has no free `.old-<n>` sibling to move it to".into(),
        hint: "remove old siblings".into(),
    })
}

/// What a run may do with its output folder.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ClaimMode {
    /// Continue the same run already in the folder (`--resume`).
    pub resume: bool,
    /// Move foreign content aside instead of refusing (`--force`).
    pub force: bool,
}

/// A claimed output folder: the lock (hold it while writing) and the manifest
/// found there when the run continues one.
#[derive(Debug)]
pub struct Claim<M> {
    /// The lock on the folder.
    pub lock: OutputLock,
    /// The manifest of the same run found in the folder (with `--resume`).
    pub previous: Option<M>,
    /// Where `--force` moved the old content, if it did.
    pub moved_to: Option<PathBuf>,
}

/// Claims `out` for the run `manifest` describes, before anything is written:
/// locks it, then accepts nothing, an empty folder, or the same run (only with
/// `resume`); refuses anything else with what is there, unless `force` moves
/// it aside.
pub fn claim_output<M>(out: &OutputDir, manifest: &M, mode: ClaimMode) -> Result<Claim<M>>
where
    M: SweepIdentity + DeserializeOwned,
{
    let here = manifest.identity()?;
    let dir = out.root();
    let lock = OutputLock::acquire(dir)?;
    let refuse = |what: String, hint: &str| -> Result<Claim<M>> {
        Err(ExperimentError::OutputTaken {
            dir: dir.to_path_buf(),
            what,
            hint: hint.into(),
        })
    };
    let force_hint = "choose another --out, or pass --force to move it aside";
    let content = inspect_folder(dir)?;
    let verdict = match &content {
        FolderContent::Absent | FolderContent::Empty => Ok(None),
        FolderContent::Sweep { kind } if kind == here.kind() => {
            match read_ron::<M>(&out.manifest()) {
                Err(e) => Err((
                    format!("holds a {kind} sweep whose manifest.ron cannot be read ({e})"),
                    force_hint,
                )),
                Ok(found) => {
                    let there = found.identity()?;
                    match there.difference(&here) {
                        Some(d) => Err((
                            format!("holds another {kind} sweep: {d}"),
                            "choose another --out, pass --force to move it aside, or rerun with its configuration and --resume",
                        )),
                        None if mode.resume => Ok(Some(found)),
                        None => Err((
                            format!("already holds this {kind} sweep"),
                            "pass --resume to finish it, or --force to move it aside and start again",
                        )),
                    }
                }
            }
        }
        other => Err((other.describe(), force_hint)),
    };
    match verdict {
        Ok(previous) => Ok(Claim {
            lock,
            previous,
            moved_to: None,
        }),
        Err(_) if mode.force => Ok(Claim {
            lock,
            previous: None,
            moved_to: Some(move_aside(dir)?),
        }),
        Err((what, hint)) => refuse(what, hint),
    }
}

/// Claims `dir` for `dataset build`: nothing, an empty folder or a dataset
/// (rebuilt in place) is accepted; anything else is refused unless `force`
/// moves it aside. Returns the lock to hold while building.
pub fn claim_dataset_output(dir: &Path, force: bool) -> Result<OutputLock> {
    let lock = OutputLock::acquire(dir)?;
    match inspect_folder(dir)? {
        FolderContent::Absent | FolderContent::Empty | FolderContent::Dataset { .. } => {}
        _ if force => {
            move_aside(dir)?;
        }
        other => {
            return Err(ExperimentError::OutputTaken {
                dir: dir.to_path_buf(),
                what: other.describe(),
                hint: "choose another --out, or pass --force to move it aside".into(),
            });
        }
    }
    Ok(lock)
}

/// Claims `dir` for a run that neither resumes nor records a manifest (the
/// exploration sweep): nothing or an empty folder is accepted; anything else is
/// refused with what is there, unless `force` moves it aside. Returns the lock
/// to hold while writing.
pub fn claim_fresh_output(dir: &Path, force: bool) -> Result<OutputLock> {
    let lock = OutputLock::acquire(dir)?;
    match inspect_folder(dir)? {
        FolderContent::Absent | FolderContent::Empty => {}
        _ if force => {
            move_aside(dir)?;
        }
        other => {
            return Err(ExperimentError::OutputTaken {
                dir: dir.to_path_buf(),
                what: other.describe(),
                hint: "choose another --out, or pass --force to move it aside".into(),
            });
        }
    }
    Ok(lock)
}
