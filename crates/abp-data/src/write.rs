//! Writing a dataset directory atomically.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::Path;

use crate::atomic::write_dir;
use crate::npy_write::write_npy_to;
use crate::validate::encode_labels;
use crate::{DataError, Dataset, MANIFEST_FILE, Result, Split};

/// On-disk float type of `taps.npy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum TapDtype {
    /// `float32` (`'<f4'`): half the size; values are rounded to the nearest `f32`, so a
    /// round trip is exact only for `f32`-representable values.
    F32,
    /// `float64` (`'<f8'`): bit-exact round trip.
    #[default]
    F64,
}

impl TapDtype {
    /// The numpy dtype string, `"<f4"` or `"<f8"`.
    pub fn descr(self) -> &'static str {
        match self {
            TapDtype::F32 => "<f4",
            TapDtype::F64 => "<f8",
        }
    }
}

impl Dataset {
    /// Checks the dataset and writes it to `dir` with taps as `dtype` and labels as int64.
    ///
    /// The write is atomic: everything goes into a temporary sibling directory that is
    /// renamed into place, so a failure never leaves a half-written dataset and never
    /// destroys an existing one. An existing `dir` is replaced only if it is empty or holds
    /// a `manifest.ron` (a previous dataset); any other existing path is an error.
    /// With [`TapDtype::F32`], a finite value beyond the `f32` range is an error.
    pub fn write(&self, dir: &Path, dtype: TapDtype) -> Result<()> {
        self.check_in(dir)?;
        if dtype == TapDtype::F32 {
            self.check_f32_range(dir)?;
        }
        write_dir(dir, |tmp| {
            let text = self.manifest.to_ron();
            write_one(tmp, dir, Path::new(MANIFEST_FILE), |w| {
                w.write_all(text.as_bytes())
                    .map_err(|e| DataError::io(dir.join(MANIFEST_FILE), "write", e))
            })?;
            for split in Split::ALL {
                let sub = tmp.join(split.dir_name());
                fs::create_dir(&sub)
                    .map_err(|e| DataError::io(dir.join(split.dir_name()), "create", e))?;
                self.write_split(tmp, dir, split, dtype)?;
            }
            Ok(())
        })
    }

    fn write_split(&self, tmp: &Path, dir: &Path, split: Split, dtype: TapDtype) -> Result<()> {
        let set = self.split(split);
        let rel = Path::new(split.dir_name());
        let taps_file = split.taps_file(dir);
        let shape = [
            set.len() as u64,
            set.samples() as u64,
            set.channels() as u64,
        ];
        write_one(tmp, dir, &rel.join(crate::TAPS_FILE), |w| {
            let values = set.values().iter().copied();
            match dtype {
                TapDtype::F64 => write_npy_to(w, &taps_file, dtype.descr(), &shape, values),
                TapDtype::F32 => write_npy_to(
                    w,
                    &taps_file,
                    dtype.descr(),
                    &shape,
                    values.map(|v| v as f32),
                ),
            }
        })?;
        let labels = encode_labels(&self.space, set.classes());
        let width = self.space.location().n_axes() as u64 + 1;
        write_one(tmp, dir, &rel.join(crate::LABELS_FILE), |w| {
            write_npy_to(
                w,
                &split.labels_file(dir),
                "<i8",
                &[set.len() as u64, width],
                labels.iter().copied(),
            )
        })
    }

    /// With `f32` taps, every finite value must stay finite when rounded.
    fn check_f32_range(&self, dir: &Path) -> Result<()> {
        for split in Split::ALL {
            let set = self.split(split);
            let per = set.samples() * set.channels();
            if let Some(pos) = set.values().iter().position(|&v| (v as f32).is_infinite()) {
                return Err(DataError::NotRepresentable {
                    file: split.taps_file(dir),
                    tap: pos / per,
                    sample: (pos % per) / set.channels(),
                    channel: pos % set.channels(),
                    value: set.values()[pos],
                });
            }
        }
        Ok(())
    }
}

/// Writes `tmp/rel` (inside the temporary directory), synced; errors name `dir/rel`.
fn write_one(
    tmp: &Path,
    dir: &Path,
    rel: &Path,
    fill: impl FnOnce(&mut BufWriter<&mut File>) -> Result<()>,
) -> Result<()> {
    let target = dir.join(rel);
    let mut file = File::create(tmp.join(rel)).map_err(|e| DataError::io(&target, "create", e))?;
    {
        let mut w = BufWriter::new(&mut file);
        fill(&mut w)?;
        w.flush().map_err(|e| DataError::io(&target, "write", e))?;
    }
    file.sync_all()
        .map_err(|e| DataError::io(&target, "sync", e))
}
