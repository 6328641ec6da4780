//! A stable content hash of a dataset directory, to identify data in experiment manifests.
//!
//! FNV-1a 64 (a few lines, no dependency; not cryptographic, but ample to tell datasets
//! apart) over, for each file of [`CHECKSUM_FILES`] in order: its relative path, a zero
//! byte, its length as little-endian `u64`, then its bytes. The hash is of the *files*: the
//! same contacts written with another [`TapDtype`](crate::TapDtype) hash differently.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use crate::{DataError, Result};

/// The files hashed by [`checksum`], in order, relative to the dataset directory.
pub const CHECKSUM_FILES: [&str; 5] = [
    "manifest.ron",
    "train/taps.npy",
    "train/labels.npy",
    "test/taps.npy",
    "test/labels.npy",
];

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

/// Incremental FNV-1a 64.
struct Fnv1a(u64);

impl Fnv1a {
    fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(FNV_PRIME);
        }
    }
}

/// The content hash of the dataset in `dir`, as `"fnv1a64:<16 hex digits>"`.
///
/// Errors name a file that cannot be read. The dataset is not validated.
pub fn checksum(dir: &Path) -> Result<String> {
    let mut hash = Fnv1a(FNV_OFFSET);
    let mut buf = vec![0u8; 1 << 16];
    for rel in CHECKSUM_FILES {
        let path = dir.join(rel);
        DataError::check_regular(&path)?;
        let mut file = File::open(&path).map_err(|e| DataError::io(&path, "open", e))?;
        let len = file
            .metadata()
            .map_err(|e| DataError::io(&path, "read metadata of", e))?
            .len();
        hash.update(rel.as_bytes());
        hash.update(&[0]);
        hash.update(&len.to_le_bytes());
        loop {
            let n = file
                .read(&mut buf)
                .map_err(|e| DataError::io(&path, "read", e))?;
            if n == 0 {
                break;
            }
            hash.update(&buf[..n]);
        }
    }
    Ok(format!("fnv1a64:{:016x}", hash.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_published_vectors() {
        let h = |s: &[u8]| {
            let mut f = Fnv1a(FNV_OFFSET);
            f.update(s);
            f.0
        };
        assert_eq!(h(b""), 0xcbf29ce484222325);
        assert_eq!(h(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(h(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn checksum_sees_every_byte_and_names_missing_files() {
        let dir = tempfile::tempdir().unwrap();
        let err = checksum(dir.path()).unwrap_err();
        assert!(err.to_string().contains("manifest.ron"), "{err}");
        for rel in CHECKSUM_FILES {
            let p = dir.path().join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(&p, rel).unwrap();
        }
        let a = checksum(dir.path()).unwrap();
        assert_eq!(a.len(), "fnv1a64:".len() + 16);
        assert_eq!(checksum(dir.path()).unwrap(), a);
        std::fs::write(dir.path().join("test/labels.npy"), "test/labels.npz").unwrap();
        assert_ne!(checksum(dir.path()).unwrap(), a);
        // Moving a byte from one file to the next changes the hash (lengths are hashed).
        std::fs::write(dir.path().join("test/labels.npy"), "test/labels.npy").unwrap();
        std::fs::write(dir.path().join("test/taps.npy"), "test/taps.npyt").unwrap();
        std::fs::write(dir.path().join("test/labels.npy"), "est/labels.npy").unwrap();
        assert_ne!(checksum(dir.path()).unwrap(), a);
    }
}
