//! `.npy` writing (format v1.0, little-endian, C order, as numpy writes), atomically.

use std::io::Write;
use std::path::Path;

use npyz::{DType, TypeStr, WriteOptions, WriterBuilder};

use crate::atomic::write_file;
use crate::{DataError, Result};

/// Writes the header and data of one C-order array with dtype `descr` (e.g. `"<f8"`) to `w`.
pub(crate) fn write_npy_to<T: npyz::Serialize + Copy>(
    w: &mut impl Write,
    file: &Path,
    descr: &str,
    shape: &[u64],
    data: impl ExactSizeIterator<Item = T>,
) -> Result<()> {
    check_len(file, shape, data.len())?;
    let type_str: TypeStr =
        descr
            .parse()
            .map_err(|e: npyz::ParseTypeStrError| DataError::NpyHeader {
                file: file.to_path_buf(),
                reason: e.to_string(),
            })?;
    let dtype = DType::new_scalar(type_str);
    let io = |e| DataError::io(file, "write", e);
    let mut writer = WriteOptions::<T>::new()
        .dtype(dtype)
        .shape(shape)
        .writer(w)
        .begin_nd()
        .map_err(io)?;
    writer.extend(data).map_err(io)?;
    writer.finish().map_err(io)
}

/// Checks that `shape` multiplies (without overflow) to `len`.
fn check_len(file: &Path, shape: &[u64], len: usize) -> Result<()> {
    let expected = shape
        .iter()
        .try_fold(1u64, |acc, &d| acc.checked_mul(d))
        .unwrap_or(u64::MAX);
    if expected != len as u64 {
        return Err(DataError::DataLength {
            file: file.to_path_buf(),
            shape: shape.to_vec(),
            expected,
            found: len,
        });
    }
    Ok(())
}

/// Writes a float64 array of `shape` (C order) to `path` atomically (temporary sibling,
/// then rename), creating parent directories. `data.len()` must equal the shape's product.
///
/// Used e.g. for likelihood matrices `[n_taps, n_classes]`; numpy reads the result with
/// `np.load`.
pub fn write_npy_f64(path: &Path, shape: &[u64], data: &[f64]) -> Result<()> {
    check_len(path, shape, data.len())?;
    write_file(path, |w| {
        write_npy_to(w, path, "<f8", shape, data.iter().copied())
    })
}

/// Writes a float32 array of `shape` (C order) to `path` atomically; see [`write_npy_f64`].
pub fn write_npy_f32(path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    check_len(path, shape, data.len())?;
    write_file(path, |w| {
        write_npy_to(w, path, "<f4", shape, data.iter().copied())
    })
}

/// Writes an int64 array of `shape` (C order) to `path` atomically; see [`write_npy_f64`].
pub fn write_npy_i64(path: &Path, shape: &[u64], data: &[i64]) -> Result<()> {
    check_len(path, shape, data.len())?;
    write_file(path, |w| {
        write_npy_to(w, path, "<i8", shape, data.iter().copied())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{read_npy_f64, read_npy_i64};

    #[test]
    fn round_trips_and_matches_numpy_layout() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/l.npy");
        let data = [1.5, -0.0, f64::MIN_POSITIVE, 1e300, 2.0, 3.0];
        write_npy_f64(&path, &[2, 3], &data).unwrap();
        let (shape, back) = read_npy_f64(&path).unwrap();
        assert_eq!(shape, vec![2, 3]);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&data));
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0, "data 64-byte aligned like numpy");
        let text = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(
            text.starts_with("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3, ), }"),
            "{text}"
        );
        assert_eq!(
            &bytes[10 + header_len..10 + header_len + 8],
            &1.5f64.to_le_bytes()
        );

        let ipath = dir.path().join("i.npy");
        write_npy_i64(&ipath, &[3, 1], &[-1, 0, i64::MAX]).unwrap();
        assert_eq!(
            read_npy_i64(&ipath).unwrap(),
            (vec![3, 1], vec![-1, 0, i64::MAX])
        );
        let fpath = dir.path().join("f.npy");
        write_npy_f32(&fpath, &[0, 4], &[]).unwrap();
        assert_eq!(read_npy_f64(&fpath).unwrap(), (vec![0, 4], vec![]));
    }

    #[test]
    fn shape_and_length_must_agree() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("l.npy");
        let err = write_npy_f64(&path, &[2, 2], &[0.0; 3]).unwrap_err();
        assert!(
            matches!(
                err,
                DataError::DataLength {
                    expected: 4,
                    found: 3,
                    ..
                }
            ),
            "{err}"
        );
        assert!(!path.exists());
    }

    #[test]
    fn unwritable_path_names_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, "x").unwrap();
        let path = blocker.join("l.npy");
        let err = write_npy_f64(&path, &[1], &[0.0]).unwrap_err();
        assert!(matches!(&err, DataError::Io { .. }), "{err}");
        assert!(err.to_string().contains("file"), "{err}");
    }
}
