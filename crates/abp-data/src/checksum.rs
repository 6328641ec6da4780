//! A stable content hash of a dataset directory, to identify data in experiment manifests.
//!
//! XXH3-64 (`xxhash-rust`; not cryptographic, but ample to tell datasets apart, and
//! several GB/s where the FNV-1a 64 used before was byte-serial) over, for each file of
//! [`CHECKSUM_FILES`] in order: its relative path, a zero byte, its length as
//! little-endian `u64`, then its bytes. The hash is of the *files*: the
//! same contacts written with another [`TapDtype`](crate::TapDtype) hash differently.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use xxhash_rust::xxh3::Xxh3;

use crate::{DataError, Result};

/// The files hashed by [`checksum`], in order, relative to the dataset directory.
pub const CHECKSUM_FILES: [&str; 5] = [
    "manifest.ron",
    "train/taps.npy",
    "train/labels.npy",
    "test/taps.npy",
    "test/labels.npy",
];

/// The prefix of every checksum, naming its algorithm.
pub const CHECKSUM_PREFIX: &str = "xxh3-64:";

/// The content hash of the dataset in `dir`, as `"xxh3-64:<16 hex digits>"`.
///
/// Errors name a file that cannot be read. The dataset is not validated.
pub fn checksum(dir: &Path) -> Result<String> {
    let mut hash = Xxh3::new();
    let mut buf = vec![0u8; 1 << 18];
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
    Ok(format!("{CHECKSUM_PREFIX}{:016x}", hash.digest()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_is_xxh3_64_of_the_framed_files() {
        // The published XXH3-64 of the empty input (seed 0), so the format stays
        // reproducible by any xxh3 implementation.
        assert_eq!(Xxh3::new().digest(), 0x2d06_8005_38d3_94c2);
        let dir = tempfile::tempdir().unwrap();
        let mut framed = Vec::new();
        for rel in CHECKSUM_FILES {
            let p = dir.path().join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(&p, rel.repeat(3)).unwrap();
            framed.extend_from_slice(rel.as_bytes());
            framed.push(0);
            framed.extend_from_slice(&(rel.len() as u64 * 3).to_le_bytes());
            framed.extend_from_slice(rel.repeat(3).as_bytes());
        }
        let want = format!("xxh3-64:{:016x}", xxhash_rust::xxh3::xxh3_64(&framed));
        assert_eq!(checksum(dir.path()).unwrap(), want);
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
        assert_eq!(a.len(), CHECKSUM_PREFIX.len() + 16);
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
