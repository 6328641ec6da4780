//! Atomic writes: build into a temporary sibling, then rename into place.
//!
//! A failure at any point leaves the previous file or directory untouched (or nothing,
//! if there was none) and removes the temporary sibling.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::{DataError, MANIFEST_FILE, Result};

/// The parent directory of `path` (`.` for a bare file name), created if missing.
fn parent_of(path: &Path) -> Result<PathBuf> {
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&parent)
        .map_err(|e| DataError::io(path, "create the parent directory of", e))?;
    Ok(parent)
}

/// Writes `path` atomically: `fill` writes into a temporary file beside it, which is
/// flushed, synced and renamed over `path`. Errors name `path`.
pub(crate) fn write_file(
    path: &Path,
    fill: impl FnOnce(&mut BufWriter<&mut File>) -> Result<()>,
) -> Result<()> {
    let parent = parent_of(path)?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".abp-tmp-")
        .tempfile_in(&parent)
        .map_err(|e| DataError::io(path, "create a temporary file beside", e))?;
    {
        let mut writer = BufWriter::new(tmp.as_file_mut());
        fill(&mut writer)?;
        writer
            .flush()
            .map_err(|e| DataError::io(path, "write", e))?;
    }
    tmp.as_file()
        .sync_all()
        .map_err(|e| DataError::io(path, "sync", e))?;
    tmp.persist(path)
        .map_err(|e| DataError::io(path, "rename into place", e.error))?;
    Ok(())
}

/// Whether an existing `dir` may be replaced: it is an empty directory or holds a
/// dataset manifest (a sweep's `manifest.ron` or any other file of that name is not one).
fn replaceable(dir: &Path) -> Result<bool> {
    if !dir.is_dir() {
        return Ok(false);
    }
    let manifest = dir.join(MANIFEST_FILE);
    if manifest.is_file() {
        return Ok(std::fs::read_to_string(&manifest)
            .is_ok_and(|text| crate::Manifest::from_ron(&text, &manifest).is_ok()));
    }
    let mut entries = fs::read_dir(dir).map_err(|e| DataError::io(dir, "list", e))?;
    Ok(entries.next().is_none())
}

/// Writes directory `dir` atomically: `fill` populates a temporary sibling directory,
/// which then replaces `dir` by rename. An existing `dir` is replaced only when it is
/// empty or holds a `manifest.ron` (a previous dataset); anything else is an error.
pub(crate) fn write_dir(dir: &Path, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    if dir.file_name().is_none() {
        return Err(DataError::OutputNotDataset {
            file: dir.to_path_buf(),
        });
    }
    let parent = parent_of(dir)?;
    let exists = fs::symlink_metadata(dir).is_ok();
    if exists && !replaceable(dir)? {
        return Err(DataError::OutputNotDataset {
            file: dir.to_path_buf(),
        });
    }
    let tmp = tempfile::Builder::new()
        .prefix(".abp-tmp-")
        .tempdir_in(&parent)
        .map_err(|e| DataError::io(dir, "create a temporary directory beside", e))?;
    fill(tmp.path())?;
    if !exists {
        let tmp_path = tmp.keep();
        return fs::rename(&tmp_path, dir).map_err(|e| {
            let _ = fs::remove_dir_all(&tmp_path);
            DataError::io(dir, "rename into place", e)
        });
    }
    // Move the old directory onto an empty placeholder (rename replaces an empty directory),
    // move the new one in, then delete the old one; on failure move the old one back.
    let old = tempfile::Builder::new()
        .prefix(".abp-old-")
        .tempdir_in(&parent)
        .map_err(|e| DataError::io(dir, "create a temporary directory beside", e))?;
    let old_path = old.keep();
    if let Err(e) = fs::rename(dir, &old_path) {
        let _ = fs::remove_dir(&old_path);
        return Err(DataError::io(dir, "move the previous dataset aside", e));
    }
    let tmp_path = tmp.keep();
    if let Err(e) = fs::rename(&tmp_path, dir) {
        let _ = fs::rename(&old_path, dir);
        let _ = fs::remove_dir_all(&tmp_path);
        return Err(DataError::io(dir, "rename into place", e));
    }
    if let Err(e) = fs::remove_dir_all(&old_path) {
        tracing::warn!(
            "{}: new dataset in place, but the previous one could not be removed from {}: {e}",
            dir.display(),
            old_path.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_file_write_keeps_the_old_file_and_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_file(&path, |w| {
            w.write_all(b"old")
                .map_err(|e| DataError::io("x", "write", e))
        })
        .unwrap();
        let err = write_file(&path, |w| {
            w.write_all(b"half").unwrap();
            Err(DataError::OutputNotDataset { file: "x".into() })
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(
            fs::read_dir(dir.path()).unwrap().count(),
            1,
            "temp file removed"
        );
    }

    /// A dataset manifest (parsed, not checked, by [`replaceable`]).
    const OLD: &str = r#"(name: "old", channels: 1, samples: 1, sample_rate_hz: 1.0, location: [], identity: (name: "id", unit: None, labels: ["a"], values: None))"#;

    #[test]
    fn a_folder_whose_manifest_is_not_a_dataset_is_not_replaced() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("sweep");
        fs::create_dir(&out).unwrap();
        let sweep = "(\n    kind: \"solid\",\n)";
        fs::write(out.join(MANIFEST_FILE), sweep).unwrap();
        let err = write_dir(&out, |_| Ok(())).unwrap_err();
        assert!(matches!(err, DataError::OutputNotDataset { .. }), "{err}");
        assert_eq!(fs::read_to_string(out.join(MANIFEST_FILE)).unwrap(), sweep);
        fs::remove_file(out.join(MANIFEST_FILE)).unwrap();
        fs::create_dir(out.join(MANIFEST_FILE)).unwrap();
        assert!(write_dir(&out, |_| Ok(())).is_err());
        assert!(out.join(MANIFEST_FILE).is_dir());
    }

    #[test]
    fn failed_dir_write_keeps_the_old_dir_and_no_temp() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("ds");
        fs::create_dir(&out).unwrap();
        fs::write(out.join(MANIFEST_FILE), OLD).unwrap();
        let err = write_dir(&out, |tmp| {
            fs::write(tmp.join(MANIFEST_FILE), "half").unwrap();
            Err(DataError::OutputNotDataset { file: "x".into() })
        });
        assert!(err.is_err());
        assert_eq!(fs::read_to_string(out.join(MANIFEST_FILE)).unwrap(), OLD);
        assert_eq!(
            fs::read_dir(root.path()).unwrap().count(),
            1,
            "temp dir removed"
        );

        write_dir(&out, |tmp| {
            fs::write(tmp.join(MANIFEST_FILE), "new").map_err(|e| DataError::io(tmp, "w", e))
        })
        .unwrap();
        assert_eq!(fs::read_to_string(out.join(MANIFEST_FILE)).unwrap(), "new");
        assert_eq!(
            fs::read_dir(root.path()).unwrap().count(),
            1,
            "old dir removed"
        );
    }

    #[test]
    fn a_foreign_directory_is_never_replaced() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("home");
        fs::create_dir(&out).unwrap();
        fs::write(out.join("precious.txt"), "keep").unwrap();
        let err = write_dir(&out, |_| Ok(())).unwrap_err();
        assert!(matches!(err, DataError::OutputNotDataset { .. }), "{err}");
        assert!(out.join("precious.txt").exists());
    }
}
