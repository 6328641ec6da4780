//! The recipe a dataset folder was built from, recorded beside its manifest
//! (`recipe.ron`), so that a folder built from an older recipe is noticed and
//! rebuilt instead of replayed stale.

use std::path::Path;

use abp_data::{Dataset, MANIFEST_FILE, TapDtype};

use super::Recipe;
use crate::{Result, SimError};

/// File name of the recorded recipe inside a dataset folder.
pub const RECIPE_FILE: &str = "recipe.ron";

impl Recipe {
    /// Builds the dataset, writes it to `dir` (atomically, see [`Dataset::write`])
    /// and records this recipe beside it as [`RECIPE_FILE`].
    ///
    /// The data replace the whole folder (the old record goes with the old data),
    /// and the record is written last: a build that fails before the swap leaves
    /// the old data with their own record, one that stops after it leaves new data
    /// without a record, which [`Recipe::is_built_in`] rejects.
    pub fn build_into(&self, dir: &Path, dtype: TapDtype) -> Result<Dataset> {
        let dataset = self.build()?;
        dataset.write(dir, dtype)?;
        let path = dir.join(RECIPE_FILE);
        let tmp = dir.join(format!(".{RECIPE_FILE}.tmp"));
        std::fs::write(&tmp, self.to_ron())
            .and_then(|()| std::fs::rename(&tmp, &path))
            .map_err(|source| SimError::RecipeWrite { path, source })?;
        Ok(dataset)
    }

    /// Builds into `dir` unless it already holds a dataset built from exactly this
    /// recipe; returns whether it built. An exclusive lock on the sibling file
    /// `.<folder>.lock` serialises concurrent builders (two sweeps started at once
    /// on a fresh checkout, or parallel tests): the second waits, then finds the
    /// dataset built and reuses it.
    pub fn ensure_built(&self, dir: &Path, dtype: TapDtype) -> Result<bool> {
        if self.is_built_in(dir) {
            return Ok(false);
        }
        let lock_path = lock_file(dir);
        let lock_err = |source| SimError::BuildLock {
            path: lock_path.clone(),
            source,
        };
        if let Some(parent) = lock_path.parent() {
            std::fs::create_dir_all(parent).map_err(lock_err)?;
        }
        let lock = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(lock_err)?;
        lock.lock().map_err(lock_err)?;
        let built = if self.is_built_in(dir) {
            false
        } else {
            self.build_into(dir, dtype)?;
            true
        };
        // Dropping the file releases the lock; the lock file stays (removing it
        // while another builder waits on it would let a third one in beside it).
        drop(lock);
        Ok(built)
    }

    /// Whether `dir` holds a dataset built from exactly this recipe (its manifest
    /// and a [`RECIPE_FILE`] equal to this recipe's RON).
    pub fn is_built_in(&self, dir: &Path) -> bool {
        dir.join(MANIFEST_FILE).is_file()
            && std::fs::read_to_string(dir.join(RECIPE_FILE)).is_ok_and(|t| t == self.to_ron())
    }
}

/// The lock file of builds into `dir`: `.<folder>.lock` beside it.
fn lock_file(dir: &Path) -> std::path::PathBuf {
    let name = dir
        .file_name()
        .map_or_else(|| "dataset".into(), |n| n.to_string_lossy().into_owned());
    dir.with_file_name(format!(".{name}.lock"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Recipe {
        let mut r = Recipe::builtin("hand-6").unwrap();
        r.seed = 5;
        r
    }

    #[test]
    fn concurrent_builders_of_one_folder_build_it_once() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("build").join("hand");
        let r = small();
        let built: Vec<bool> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..4)
                .map(|_| s.spawn(|| r.ensure_built(&dir, TapDtype::F32).unwrap()))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        assert_eq!(built.iter().filter(|&&b| b).count(), 1, "{built:?}");
        assert!(r.is_built_in(&dir));
        assert!(Dataset::read(&dir).is_ok());
        assert!(!r.ensure_built(&dir, TapDtype::F32).unwrap());
    }

    #[test]
    fn a_build_records_its_recipe_and_a_changed_recipe_is_not_built() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("hand");
        let r = small();
        assert!(!r.is_built_in(&dir));
        r.build_into(&dir, TapDtype::F32).unwrap();
        assert!(r.is_built_in(&dir));
        let mut changed = r.clone();
        changed.seed = 6;
        assert!(!changed.is_built_in(&dir));
        // Rebuilding from the changed recipe replaces the data and the record.
        changed.build_into(&dir, TapDtype::F32).unwrap();
        assert!(changed.is_built_in(&dir) && !r.is_built_in(&dir));
        // A folder without the record (built by an older abp) is not trusted.
        std::fs::remove_file(dir.join(RECIPE_FILE)).unwrap();
        assert!(!changed.is_built_in(&dir));
    }
}
