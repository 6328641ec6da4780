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
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use fs4::{FileExt, TryLockError};
use serde::{Deserialize, Serialize, de::DeserializeOwned};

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

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Model {
        bins: usize,
        epsilon: f64,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Config {
        model: Model,
        trials: usize,
        seed: u64,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Manifest {
        kind: String,
        config: Config,
        dataset_checksum: String,
    }

    impl SweepIdentity for Manifest {
        fn identity(&self) -> Result<RunIdentity> {
            RunIdentity::new(&self.kind, &self.config, &self.dataset_checksum, None)
        }
    }

    fn manifest(seed: u64) -> Manifest {
        Manifest {
            kind: "solid".into(),
            config: Config {
                model: Model {
                    bins: 100,
                    epsilon: 1e-16,
                },
                trials: 200,
                seed,
            },
            dataset_checksum: "fnv1a64:0000000000000001".into(),
        }
    }

    #[test]
    fn identity_differences_name_the_field_in_the_users_words() {
        let a = manifest(1).identity().unwrap();
        assert_eq!(a.difference(&a), None);
        let mut m = manifest(1);
        m.config.seed = 2;
        let d = a.difference(&m.identity().unwrap()).unwrap();
        assert_eq!(d, "config field `seed` differs: 1 there, 2 here");
        let mut m = manifest(1);
        m.config.model.bins = 50;
        let d = a.difference(&m.identity().unwrap()).unwrap();
        assert_eq!(d, "config field `model.bins` differs: 100 there, 50 here");
        let mut m = manifest(1);
        m.dataset_checksum = "fnv1a64:0000000000000002".into();
        let d = a.difference(&m.identity().unwrap()).unwrap();
        assert!(d.contains("dataset differs"), "{d}");
        let d = a
            .difference(&a.with_shard(Some(Shard { index: 1, count: 2 })))
            .unwrap();
        assert!(d.contains("shard none") && d.contains("1/2"), "{d}");
        let mut m = manifest(1);
        m.kind = "rl".into();
        let d = a.difference(&m.identity().unwrap()).unwrap();
        assert!(d.contains("solid sweep") && d.contains("rl sweep"), "{d}");
        assert_ne!(a.fingerprint(), m.identity().unwrap().fingerprint());
    }

    #[test]
    fn parts_of_another_run_or_shard_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("part.ron");
        let a = manifest(1).identity().unwrap();
        assert_eq!(read_part::<u32>(&p, &a).unwrap(), None);
        write_part(&p, &a, &7u32).unwrap();
        assert_eq!(read_part::<u32>(&p, &a).unwrap(), Some(7));
        assert_eq!(load_part::<u32>(&p, &a).unwrap(), 7);
        let text = fs::read_to_string(&p).unwrap();
        assert!(
            text.contains(&format!("run:\"{}\"", a.fingerprint())),
            "{text}"
        );
        let b = manifest(2).identity().unwrap();
        for e in [
            read_part::<u32>(&p, &b).unwrap_err(),
            load_part::<u32>(&p, &b).unwrap_err(),
        ] {
            assert!(matches!(e, ExperimentError::ForeignPart { .. }), "{e}");
            assert!(e.to_string().contains("part.ron"), "{e}");
        }
        let sharded = a.with_shard(Some(Shard { index: 0, count: 2 }));
        let e = read_part::<u32>(&p, &sharded).unwrap_err();
        assert!(e.to_string().contains("shard"), "{e}");
        // An undecodable part (an older layout) is recomputed, not trusted.
        fs::write(&p, "(steering: Fixation)").unwrap();
        assert_eq!(read_part::<u32>(&p, &a).unwrap(), None);
    }

    #[test]
    fn folder_contents_are_described() {
        let root = tempfile::tempdir().unwrap();
        let d = root.path().join("out");
        assert_eq!(inspect_folder(&d).unwrap(), FolderContent::Absent);
        fs::create_dir(&d).unwrap();
        assert_eq!(inspect_folder(&d).unwrap(), FolderContent::Empty);
        fs::write(d.join(".manifest.ron.tmp-12"), "x").unwrap();
        assert_eq!(inspect_folder(&d).unwrap(), FolderContent::Empty);
        fs::write(d.join("results.csv"), "mine").unwrap();
        let c = inspect_folder(&d).unwrap().describe();
        assert!(
            c.contains("results.csv") && c.contains("no manifest.ron"),
            "{c}"
        );
        // A UTF-8 byte-order mark does not hide a sweep manifest.
        write_ron(&d.join("manifest.ron"), &manifest(1)).unwrap();
        let text = fs::read_to_string(d.join("manifest.ron")).unwrap();
        fs::write(d.join("manifest.ron"), format!("\u{feff}{text}")).unwrap();
        assert_eq!(
            inspect_folder(&d).unwrap(),
            FolderContent::Sweep {
                kind: "solid".into()
            }
        );
        assert!(read_ron::<Manifest>(&d.join("manifest.ron")).is_ok());
        fs::remove_file(d.join("manifest.ron")).unwrap();
        fs::create_dir(d.join("manifest.ron")).unwrap();
        let c = inspect_folder(&d).unwrap().describe();
        assert!(c.contains("a directory named manifest.ron"), "{c}");
        let e = read_ron::<Manifest>(&d.join("manifest.ron")).unwrap_err();
        assert!(matches!(e, ExperimentError::NotAFile { .. }), "{e}");
        fs::remove_dir(d.join("manifest.ron")).unwrap();
        fs::write(
            d.join("manifest.ron"),
            r#"(name: "solid-2d", channels: 1, samples: 1, sample_rate_hz: 1.0, location: [], identity: (name: "id", unit: None, labels: ["a"], values: None))"#,
        )
        .unwrap();
        assert_eq!(
            inspect_folder(&d).unwrap(),
            FolderContent::Dataset {
                name: "solid-2d".into()
            }
        );
        fs::write(d.join("manifest.ron"), "hello").unwrap();
        let c = inspect_folder(&d).unwrap().describe();
        assert!(c.contains("neither a sweep's nor a dataset's"), "{c}");
        let f = root.path().join("file");
        fs::write(&f, "x").unwrap();
        assert!(
            inspect_folder(&f)
                .unwrap()
                .describe()
                .contains("not a folder")
        );
    }

    #[test]
    fn a_second_lock_fails_at_once_naming_the_holder() {
        let root = tempfile::tempdir().unwrap();
        let d = root.path().join("out");
        let first = OutputLock::acquire(&d).unwrap();
        assert_eq!(first.path(), root.path().join(".out.lock"));
        let e = OutputLock::acquire(&d).unwrap_err();
        assert!(matches!(e, ExperimentError::OutputLocked { .. }), "{e}");
        let pid = std::process::id().to_string();
        assert!(e.to_string().contains(&format!("process {pid}")), "{e}");
        drop(first);
        OutputLock::acquire(&d).unwrap();
    }

    #[test]
    fn claims_follow_the_folder_rule_and_force_moves_content_aside() {
        let root = tempfile::tempdir().unwrap();
        let out = OutputDir::new(root.path().join("out"));
        let m = manifest(1);
        let resume = ClaimMode {
            resume: true,
            force: false,
        };
        // Nothing there: free; the claim writes nothing into the folder.
        let c = claim_output(&out, &m, ClaimMode::default()).unwrap();
        assert!(c.previous.is_none() && !out.root().exists());
        drop(c);
        out.create().unwrap();
        write_ron(&out.manifest(), &m).unwrap();
        let e = claim_output(&out, &m, ClaimMode::default()).unwrap_err();
        assert!(
            e.to_string().contains("already holds this solid sweep"),
            "{e}"
        );
        assert_eq!(
            claim_output(&out, &m, resume).unwrap().previous,
            Some(m.clone())
        );
        let e = claim_output(&out, &manifest(2), resume).unwrap_err();
        assert!(e.to_string().contains("config field `seed` differs"), "{e}");
        // --force moves the folder aside, whole, and the run starts afresh.
        let forced = ClaimMode {
            resume: false,
            force: true,
        };
        let c = claim_output(&out, &manifest(2), forced).unwrap();
        let aside = c.moved_to.clone().unwrap();
        assert_eq!(aside, root.path().join("out.old-1"));
        assert_eq!(
            read_ron::<Manifest>(&aside.join("manifest.ron")).unwrap(),
            m
        );
        assert!(!out.root().exists());
        drop(c);
        // A dataset build takes a dataset folder, not a sweep folder.
        out.create().unwrap();
        write_ron(&out.manifest(), &m).unwrap();
        let e = claim_dataset_output(out.root(), false).unwrap_err();
        assert!(e.to_string().contains("holds a solid sweep"), "{e}");
        claim_dataset_output(out.root(), true).unwrap();
        assert!(root.path().join("out.old-2/manifest.ron").is_file());
    }
}
