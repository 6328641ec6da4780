//! Guarded `.npy` reading: the header is checked against the file before any data is read.
//!
//! `npyz` parses the header dictionary, but it allocates whatever header length the file
//! claims and multiplies shape dimensions unchecked, so this module first bounds the header
//! length by the file length (and by [`MAX_HEADER_LEN`], numpy's own default limit), limits
//! bracket nesting, and rejects integers whose product would overflow. The data section must
//! then hold exactly `product(shape) * item_size` bytes, which detects truncation before
//! anything is allocated for the data.

use std::collections::TryReserveError;
use std::fs::File;
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};

use abp_core::FiniteValues;
use npyz::{DType, Endianness, NpyHeader, Order, TypeChar};

use crate::{DataError, Result};

/// Longest header dictionary accepted, in bytes (numpy's default `max_header_size`).
pub const MAX_HEADER_LEN: usize = 10_000;

/// Deepest bracket nesting accepted in a header (a plain array header nests 2 deep).
const MAX_HEADER_DEPTH: usize = 8;

/// Scalar element types this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Elem {
    F32,
    F64,
    I32,
    I64,
}

impl Elem {
    fn size(self) -> u64 {
        match self {
            Elem::F32 | Elem::I32 => 4,
            Elem::F64 | Elem::I64 => 8,
        }
    }
}

/// Which family of element types a file may hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Want {
    /// float32 or float64.
    Float,
    /// int32 or int64.
    Int,
}

impl Want {
    fn expected(self) -> &'static str {
        match self {
            Want::Float => "float32 or float64 ('<f4', '<f8')",
            Want::Int => "int32 or int64 ('<i4', '<i8')",
        }
    }
}

/// An `.npy` file whose header passed every check, positioned at its data.
pub(crate) struct OpenNpy {
    file: PathBuf,
    header: NpyHeader,
    reader: BufReader<File>,
    elem: Elem,
    big_endian: bool,
}

impl OpenNpy {
    /// Opens `path`, checks its header and that the data size matches it exactly.
    pub(crate) fn open(path: &Path, want: Want) -> Result<Self> {
        let file = path.to_path_buf();
        let bad = |reason: String| DataError::NpyHeader {
            file: file.clone(),
            reason,
        };
        DataError::check_regular(path)?;
        let handle = File::open(path).map_err(|e| DataError::io(path, "open", e))?;
        let len = handle
            .metadata()
            .map_err(|e| DataError::io(path, "read metadata of", e))?
            .len();
        let mut reader = BufReader::new(handle);

        let mut prefix = vec![0u8; 10];
        read_header_bytes(&mut reader, &mut prefix, path)?;
        if &prefix[..6] != b"\x93NUMPY" {
            return Err(bad("magic string \\x93NUMPY not found".into()));
        }
        let header_len = match (prefix[6], prefix[7]) {
            (1, 0) => u64::from(u16::from_le_bytes([prefix[8], prefix[9]])),
            (2, 0) | (3, 0) => {
                let mut rest = [0u8; 2];
                read_header_bytes(&mut reader, &mut rest, path)?;
                prefix.extend_from_slice(&rest);
                u64::from(u32::from_le_bytes([
                    prefix[8], prefix[9], prefix[10], prefix[11],
                ]))
            }
            (major, minor) => {
                return Err(bad(format!("unsupported format version {major}.{minor}")));
            }
        };
        if header_len > MAX_HEADER_LEN as u64 {
            return Err(bad(format!(
                "header is {header_len} bytes, more than the {MAX_HEADER_LEN} accepted"
            )));
        }
        let data_start = prefix.len() as u64 + header_len;
        if data_start > len {
            return Err(bad(format!(
                "truncated: file is {len} bytes but its header ends at byte {data_start}"
            )));
        }
        let mut text = vec![0u8; header_len as usize];
        read_header_bytes(&mut reader, &mut text, path)?;
        guard_header_text(&text).map_err(&bad)?;
        prefix.extend_from_slice(&text);
        let header = NpyHeader::from_reader(Cursor::new(prefix)).map_err(|e| bad(e.to_string()))?;

        if header.order() == Order::Fortran {
            return Err(DataError::FortranOrder { file });
        }
        let dtype = header.dtype();
        let elem = elem_of(&dtype, want).ok_or_else(|| DataError::WrongDtype {
            file: file.clone(),
            expected: want.expected(),
            found: dtype.descr(),
        })?;
        let expected_bytes = u128::from(header.len()) * u128::from(elem.size());
        let found_bytes = len - data_start;
        let saturate = |b: u128| u64::try_from(b).unwrap_or(u64::MAX);
        match expected_bytes.cmp(&u128::from(found_bytes)) {
            std::cmp::Ordering::Greater => Err(DataError::Truncated {
                file,
                expected_bytes: saturate(expected_bytes),
                found_bytes,
            }),
            std::cmp::Ordering::Less => Err(DataError::TrailingBytes {
                file,
                expected_bytes: saturate(expected_bytes),
                found_bytes,
            }),
            std::cmp::Ordering::Equal => Ok(Self {
                file,
                big_endian: matches!(&dtype, DType::Plain(ts) if ts.endianness() == Endianness::Big),
                header,
                reader,
                elem,
            }),
        }
    }

    /// The array shape.
    pub(crate) fn shape(&self) -> &[u64] {
        self.header.shape()
    }

    /// The dtype as written in the header, e.g. `'<f4'`.
    pub(crate) fn descr(&self) -> String {
        self.header.dtype().descr()
    }

    /// The file path.
    pub(crate) fn path(&self) -> &Path {
        &self.file
    }

    /// Number of elements (fits in memory: the file holds them all).
    fn count(&self) -> usize {
        self.header.len() as usize
    }

    /// Reads all elements as `f64` (float files only).
    pub(crate) fn read_f64(self) -> Result<Vec<f64>> {
        self.read_f64_into()
    }

    /// Reads all elements as `f64` (float files only), each block checked for
    /// finiteness as it is appended, while it is still in cache (no second pass).
    pub(crate) fn read_f64_finite(self) -> Result<FiniteValues> {
        self.read_f64_into()
    }

    /// Reads all elements as `f64` (float files only) into a new `S`.
    fn read_f64_into<S: Sink<f64>>(self) -> Result<S> {
        match self.elem {
            Elem::F64 => self.collect(|b: [u8; 8], big| {
                f64::from_bits(word(u64::from_le_bytes(b), u64::from_be_bytes(b), big))
            }),
            Elem::F32 => self.collect(|b: [u8; 4], big| {
                f64::from(f32::from_bits(word(
                    u32::from_le_bytes(b),
                    u32::from_be_bytes(b),
                    big,
                )))
            }),
            Elem::I32 | Elem::I64 => unreachable_kind(&self.file, "float"),
        }
    }

    /// Reads all elements as `i64` (integer files only).
    pub(crate) fn read_i64(self) -> Result<Vec<i64>> {
        match self.elem {
            Elem::I64 => self
                .collect(|b: [u8; 8], big| word(i64::from_le_bytes(b), i64::from_be_bytes(b), big)),
            Elem::I32 => self.collect(|b: [u8; 4], big| {
                i64::from(word(i32::from_le_bytes(b), i32::from_be_bytes(b), big))
            }),
            Elem::F32 | Elem::F64 => unreachable_kind(&self.file, "integer"),
        }
    }

    /// Reads the data section in blocks of bytes, converts each element with `conv`
    /// (given the element's bytes and whether the file is big-endian) and appends each
    /// converted block to a new `S`. The size was checked at open time, so the file
    /// holds exactly `count()` elements.
    fn collect<const W: usize, U, S: Sink<U>>(
        self,
        conv: impl Fn([u8; W], bool) -> U,
    ) -> Result<S> {
        /// Bytes read per block: large enough to amortise the call, small enough for L2.
        const BLOCK: usize = 1 << 16;
        let n = self.count();
        let OpenNpy {
            file,
            mut reader,
            big_endian,
            ..
        } = self;
        // A file may really be this large (a sparse file declaring 10^9 rows): refuse
        // what cannot be allocated instead of aborting.
        let mut out = S::with_capacity(n).map_err(|_| DataError::TooLarge {
            file: file.clone(),
            values: n as u64,
            bytes: n as u128 * std::mem::size_of::<U>() as u128,
        })?;
        let mut block = vec![0u8; BLOCK - BLOCK % W];
        let mut left = n;
        while left > 0 {
            let take = left.min(block.len() / W);
            let bytes = &mut block[..take * W];
            reader
                .read_exact(bytes)
                .map_err(|e| DataError::io(&file, "read data of", e))?;
            out.append(bytes.chunks_exact(W).map(|c| {
                let mut b = [0u8; W];
                b.copy_from_slice(c);
                conv(b, big_endian)
            }));
            left -= take;
        }
        Ok(out)
    }
}

/// Where [`OpenNpy::collect`] appends the converted blocks.
trait Sink<U>: Sized {
    /// Empty, with room for `n` elements.
    fn with_capacity(n: usize) -> std::result::Result<Self, TryReserveError>;
    /// Appends one block.
    fn append(&mut self, block: impl Iterator<Item = U>);
}

impl<U> Sink<U> for Vec<U> {
    fn with_capacity(n: usize) -> std::result::Result<Self, TryReserveError> {
        let mut out = Vec::new();
        out.try_reserve_exact(n)?;
        Ok(out)
    }

    fn append(&mut self, block: impl Iterator<Item = U>) {
        self.extend(block);
    }
}

impl Sink<f64> for FiniteValues {
    fn with_capacity(n: usize) -> std::result::Result<Self, TryReserveError> {
        FiniteValues::with_capacity(n)
    }

    fn append(&mut self, block: impl Iterator<Item = f64>) {
        self.extend(block);
    }
}

/// `little` or `big`, whichever the file's byte order says.
fn word<T>(little: T, big: T, big_endian: bool) -> T {
    if big_endian { big } else { little }
}

/// The element kind was checked at open time; reaching this is an internal mix-up that
/// is still reported as an error rather than a panic.
fn unreachable_kind<T>(file: &Path, kind: &'static str) -> Result<T> {
    Err(DataError::WrongDtype {
        file: file.to_path_buf(),
        expected: kind,
        found: "another kind".into(),
    })
}

fn read_header_bytes(reader: &mut impl Read, buf: &mut [u8], path: &Path) -> Result<()> {
    reader.read_exact(buf).map_err(|e| match e.kind() {
        std::io::ErrorKind::UnexpectedEof => DataError::NpyHeader {
            file: path.to_path_buf(),
            reason: "truncated: file ends inside the header".into(),
        },
        _ => DataError::io(path, "read header of", e),
    })
}

/// Rejects header texts that could make the header parser recurse deeply or overflow
/// while multiplying the shape: every bracket nesting is bounded, and the product of all
/// decimal integers in the text (a bound on the product of the shape) must fit a `u64`.
fn guard_header_text(text: &[u8]) -> std::result::Result<(), String> {
    let mut depth = 0usize;
    let mut product: u64 = 1;
    let mut run: Option<u64> = None;
    for &b in text.iter().chain(std::iter::once(&b' ')) {
        match b {
            b'(' | b'[' | b'{' => {
                depth += 1;
                if depth > MAX_HEADER_DEPTH {
                    return Err(format!("brackets nest deeper than {MAX_HEADER_DEPTH}"));
                }
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if b.is_ascii_digit() {
            let digit = u64::from(b - b'0');
            let v = run
                .unwrap_or(0)
                .checked_mul(10)
                .and_then(|v| v.checked_add(digit))
                .ok_or("an integer in the header does not fit 64 bits")?;
            run = Some(v);
        } else if let Some(v) = run.take() {
            product = product
                .checked_mul(v.max(1))
                .ok_or("the shape is too large (its product overflows 64 bits)")?;
        }
    }
    Ok(())
}

/// The element type of `dtype` if it is a plain scalar of the wanted family.
fn elem_of(dtype: &DType, want: Want) -> Option<Elem> {
    let DType::Plain(ts) = dtype else {
        return None;
    };
    match (want, ts.type_char(), ts.size_field()) {
        (Want::Float, TypeChar::Float, 4) => Some(Elem::F32),
        (Want::Float, TypeChar::Float, 8) => Some(Elem::F64),
        (Want::Int, TypeChar::Int, 4) => Some(Elem::I32),
        (Want::Int, TypeChar::Int, 8) => Some(Elem::I64),
        _ => None,
    }
}

/// Reads a float32 or float64 `.npy` file (C order) as `f64`: `(shape, values)`.
///
/// Errors name the file: not an `.npy` file, Fortran order, another dtype, truncated or
/// with trailing bytes.
pub fn read_npy_f64(path: &Path) -> Result<(Vec<u64>, Vec<f64>)> {
    let npy = OpenNpy::open(path, Want::Float)?;
    let shape = npy.shape().to_vec();
    Ok((shape, npy.read_f64()?))
}

/// Reads an int32 or int64 `.npy` file (C order) as `i64`: `(shape, values)`.
///
/// Errors as for [`read_npy_f64`].
pub fn read_npy_i64(path: &Path) -> Result<(Vec<u64>, Vec<i64>)> {
    let npy = OpenNpy::open(path, Want::Int)?;
    let shape = npy.shape().to_vec();
    Ok((shape, npy.read_i64()?))
}

#[cfg(test)]
mod tests;
