//! Cache hints for the replayed likelihood rows: a row asked for ahead of its
//! use comes from memory while the current contact is computed, and a row
//! asked for whole at the start of its own update has all its cache misses in
//! flight at once.

/// Prefetches every 64-byte cache line of `xs` into the first-level cache
/// (`prefetcht0` on x86_64; nothing elsewhere).
pub(crate) fn prefetch_lines(xs: &[f32]) {
    let bytes = std::mem::size_of_val(xs);
    if bytes == 0 {
        return;
    }
    let base = xs.as_ptr().cast::<u8>();
    // One address per 64 bytes from the first entry hits every line but maybe
    // the last (when the slice does not start on a line); the last byte adds it.
    for offset in (0..bytes).step_by(64).chain([bytes - 1]) {
        prefetch_line(base.wrapping_add(offset));
    }
}

/// A prefetch of the cache line holding `p`, which must point into a live
/// allocation (it does: [`prefetch_lines`] derives it from a slice).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
#[allow(unsafe_code)]
fn prefetch_line(p: *const u8) {
    use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
    // SAFETY: `prefetcht0` is a hint: it reads no memory architecturally,
    // never faults (not even on an invalid address) and changes no register
    // or memory value; SSE, which it needs, is part of the x86_64 baseline.
    unsafe { _mm_prefetch::<_MM_HINT_T0>(p.cast::<i8>()) }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn prefetch_line(_p: *const u8) {}
