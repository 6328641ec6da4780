//! `f64` storage whose first value starts on a 64-byte (cache line) boundary, so the
//! SIMD loads of the likelihood kernels never straddle two lines (a plain `Vec<f64>`
//! of a large table comes from `mmap` at 16 bytes past a page boundary).

use std::ops::{Deref, DerefMut};

/// Spare values at the end of a buffer, enough to move a window to a line boundary.
pub(crate) const ALIGN_PAD: usize = 64 / std::mem::size_of::<f64>();

/// The first `len` values of `buf` from its first 64-byte boundary on (`buf` holds
/// [`ALIGN_PAD`] values more than `len`).
#[inline(always)]
pub(crate) fn line_aligned_mut(buf: &mut [f64], len: usize) -> &mut [f64] {
    let skip = buf.as_ptr().align_offset(64).min(ALIGN_PAD);
    &mut buf[skip..skip + len]
}

/// A fixed-length `[f64]` that starts on a cache line.
pub(crate) struct LineAligned {
    buf: Vec<f64>,
    start: usize,
    len: usize,
}

impl LineAligned {
    /// `len` zeros.
    pub(crate) fn zeros(len: usize) -> Self {
        let buf = vec![0.0; len + ALIGN_PAD];
        let start = buf.as_ptr().align_offset(64).min(ALIGN_PAD);
        Self { buf, start, len }
    }

    /// A copy of `values`.
    pub(crate) fn from_slice(values: &[f64]) -> Self {
        let mut out = Self::zeros(values.len());
        out.copy_from_slice(values);
        out
    }
}

impl Deref for LineAligned {
    type Target = [f64];

    fn deref(&self) -> &[f64] {
        &self.buf[self.start..self.start + self.len]
    }
}

impl DerefMut for LineAligned {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.buf[self.start..self.start + self.len]
    }
}

impl Clone for LineAligned {
    /// A new buffer, aligned on its own (a cloned `Vec` may sit elsewhere).
    fn clone(&self) -> Self {
        Self::from_slice(self)
    }
}

impl PartialEq for LineAligned {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl std::fmt::Debug for LineAligned {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        (**self).fmt(f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_start_on_a_line_and_keep_their_values() {
        for len in [0, 1, 7, 8, 1000] {
            let values: Vec<f64> = (0..len).map(|i| i as f64 * 0.5).collect();
            let a = LineAligned::from_slice(&values);
            assert_eq!(&*a, &values[..]);
            assert_eq!(a.as_ptr().align_offset(64), 0);
            let b = a.clone();
            assert_eq!(b, a);
            assert_eq!(b.as_ptr().align_offset(64), 0);
            let mut buf = vec![1.0; len + ALIGN_PAD];
            let w = line_aligned_mut(&mut buf, len);
            assert_eq!(w.len(), len);
            assert_eq!(w.as_ptr().align_offset(64), 0);
        }
    }
}
