//! The SIMD kernels of [P000 Eq. 2]: a contact's log-likelihood row is the weighted
//! sum of the table rows of its occupied `(channel, bin)` pairs.
//!
//! A contact of 50 samples x 12 channels occupies at most 600 (about 180-240 in the
//! SOLID data) of the 1,200 table rows, so both paths walk the sparse list of occupied
//! rows instead of multiplying a dense count matrix. Every class value is summed in
//! the same order with a separate multiply and add (no FMA), so the single-contact
//! and the batch kernels give bit-identical rows whatever the SIMD width.
//!
//! The kernels are `pulp::WithSimd` operations: `pulp::Arch::dispatch` compiles the
//! `with_simd` body once per instruction set (AVX-512, AVX2+FMA, scalar) and picks one
//! at run time.

use pulp::{Arch, Simd, WithSimd};

use crate::aligned::{ALIGN_PAD, line_aligned_mut};
use crate::binning::Binning;

/// Bins counted per pass over a channel's samples (stack buffer, no allocation).
const BIN_CHUNK: usize = 128;

/// Occupied rows buffered before a single-contact accumulation pass.
pub(crate) const ROW_BATCH: usize = 64;

/// Accumulator vectors per class block of the batch kernel (8 x 4 = 32 classes with
/// AVX2): enough to hide the add latency, few enough to stay in the 16 registers.
const BLOCK_VECTORS: usize = 8;

/// Calls `visit(row, weight)` for every occupied `(channel, bin)` row of a contact, in
/// ascending `channel * bins + bin` order, with `weight = count / (samples * channels)`.
#[inline]
pub(crate) fn for_each_occupied(
    binning: &Binning,
    channels: usize,
    inv: f64,
    values: &[f64],
    mut visit: impl FnMut(usize, f64),
) {
    let bins = binning.bins();
    let mut counts = [0u32; BIN_CHUNK];
    for k in 0..channels {
        for start in (0..bins).step_by(BIN_CHUNK) {
            let width = BIN_CHUNK.min(bins - start);
            let counts = &mut counts[..width];
            counts.fill(0);
            for v in values.iter().skip(k).step_by(channels) {
                let b = binning.bin_of(k, *v).wrapping_sub(start);
                if b < width {
                    counts[b] += 1;
                }
            }
            for (i, &c) in counts.iter().enumerate() {
                if c > 0 {
                    visit(k * bins + start + i, f64::from(c) * inv);
                }
            }
        }
    }
}

/// `out[n] += w_i * table[row_i * n_classes + n]` for the buffered rows `i` in order
/// (single-contact path: `out` stays in L1 while the rows stream in).
pub(crate) struct AccumulateRows<'a> {
    pub(crate) table: &'a [f64],
    pub(crate) rows: &'a [usize],
    pub(crate) weights: &'a [f64],
    pub(crate) out: &'a mut [f64],
}

impl WithSimd for AccumulateRows<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let Self {
            table,
            rows,
            weights,
            out,
        } = self;
        let n = out.len();
        let row = |i: usize| &table[rows[i] * n..rows[i] * n + n];
        let mut i = 0;
        // Four rows per pass over `out`: ((out + w0 r0) + w1 r1) + ..., the same order as
        // one row per pass, with a quarter of the loads and stores of `out`.
        while i + 4 <= rows.len() {
            let (r0, r1, r2, r3) = (row(i), row(i + 1), row(i + 2), row(i + 3));
            let w = [weights[i], weights[i + 1], weights[i + 2], weights[i + 3]];
            let wv = w.map(|w| simd.splat_f64s(w));
            let (o_head, o_tail) = S::as_mut_simd_f64s(out);
            let (a, a_tail) = S::as_simd_f64s(r0);
            let (b, b_tail) = S::as_simd_f64s(r1);
            let (c, c_tail) = S::as_simd_f64s(r2);
            let (d, d_tail) = S::as_simd_f64s(r3);
            for ((((o, &a), &b), &c), &d) in o_head.iter_mut().zip(a).zip(b).zip(c).zip(d) {
                let mut acc = simd.add_f64s(*o, simd.mul_f64s(wv[0], a));
                acc = simd.add_f64s(acc, simd.mul_f64s(wv[1], b));
                acc = simd.add_f64s(acc, simd.mul_f64s(wv[2], c));
                *o = simd.add_f64s(acc, simd.mul_f64s(wv[3], d));
            }
            for (j, o) in o_tail.iter_mut().enumerate() {
                *o = *o + w[0] * a_tail[j] + w[1] * b_tail[j] + w[2] * c_tail[j] + w[3] * d_tail[j];
            }
            i += 4;
        }
        for i in i..rows.len() {
            let w = weights[i];
            let wv = simd.splat_f64s(w);
            let (o_head, o_tail) = S::as_mut_simd_f64s(out);
            let (a, a_tail) = S::as_simd_f64s(row(i));
            for (o, &a) in o_head.iter_mut().zip(a) {
                *o = simd.add_f64s(*o, simd.mul_f64s(wv, a));
            }
            for (o, &a) in o_tail.iter_mut().zip(a_tail) {
                *o += w * a;
            }
        }
    }
}

/// The occupied rows of a block of contacts: contact `t`'s rows are
/// `rows[offsets[t]..offsets[t + 1]]` (table row indices) with their weights.
#[derive(Debug, Default)]
pub(crate) struct SparseBlock {
    pub(crate) rows: Vec<usize>,
    pub(crate) weights: Vec<f64>,
    pub(crate) offsets: Vec<usize>,
    /// The same entries by table row: row `r`'s contacts (ascending) and weights are
    /// `by_contact[by_offsets[r]..by_offsets[r + 1]]`, `by_weight[..]`.
    by_offsets: Vec<usize>,
    by_contact: Vec<usize>,
    by_weight: Vec<f64>,
    /// The table rows that some contact of the block occupies, ascending.
    touched: Vec<usize>,
    /// Class-block accumulators, `[contacts, block width]`, from a cache line on
    /// ([`line_aligned_mut`]).
    acc: Vec<f64>,
    /// Samples of the current contact per table row (all zero between contacts).
    counts: Vec<u32>,
    /// A bit per table row the current contact occupies (all zero between contacts).
    occupied: Vec<u64>,
}

impl SparseBlock {
    /// Fills the lists of the contacts in `values` (`per` values each).
    ///
    /// The same rows and weights, in the same order, as [`for_each_occupied`]: one pass
    /// over each contact's samples in memory order counts them per table row and sets a
    /// bit per occupied row; the set bits are then walked in ascending order (no scan of
    /// the empty rows, no branch per row).
    pub(crate) fn fill(&mut self, binning: &Binning, channels: usize, per: usize, values: &[f64]) {
        let inv = 1.0 / per as f64;
        let bins = binning.bins();
        let width = channels * bins;
        self.rows.clear();
        self.weights.clear();
        self.offsets.clear();
        self.offsets.push(0);
        self.counts.resize(width, 0);
        self.occupied.resize(width.div_ceil(64), 0);
        let (counts, occupied) = (&mut self.counts[..width], &mut self.occupied[..]);
        for contact in values.chunks_exact(per) {
            for sample in contact.chunks_exact(channels) {
                for (k, &v) in sample.iter().enumerate() {
                    let row = k * bins + binning.bin_of(k, v);
                    counts[row] += 1;
                    occupied[row / 64] |= 1 << (row % 64);
                }
            }
            for (w, word) in occupied.iter_mut().enumerate() {
                let mut bits = std::mem::take(word);
                while bits != 0 {
                    let row = w * 64 + bits.trailing_zeros() as usize;
                    bits &= bits - 1;
                    self.rows.push(row);
                    self.weights
                        .push(f64::from(std::mem::take(&mut counts[row])) * inv);
                }
            }
            self.offsets.push(self.rows.len());
        }
    }

    /// Transposes the lists to by-row order (a counting sort over `width` table rows).
    fn index_by_row(&mut self, width: usize) {
        self.by_offsets.clear();
        self.by_offsets.resize(width + 1, 0);
        for &r in &self.rows {
            self.by_offsets[r + 1] += 1;
        }
        self.touched.clear();
        for r in 0..width {
            if self.by_offsets[r + 1] > 0 {
                self.touched.push(r);
            }
            self.by_offsets[r + 1] += self.by_offsets[r];
        }
        let total = self.rows.len();
        self.by_contact.resize(total, 0);
        self.by_weight.resize(total, 0.0);
        let mut next = self.by_offsets[..width].to_vec();
        for t in 0..self.len() {
            for i in self.offsets[t]..self.offsets[t + 1] {
                let r = self.rows[i];
                self.by_contact[next[r]] = t;
                self.by_weight[next[r]] = self.weights[i];
                next[r] += 1;
            }
        }
    }

    /// Number of contacts in the block.
    pub(crate) fn len(&self) -> usize {
        self.offsets.len() - 1
    }
}

/// The batch kernel: rows `out[t * n..(t + 1) * n]` of every contact `t` of a block,
/// class block by class block. Within a class block the touched table rows are walked in
/// ascending order; each row's segment (8 SIMD vectors, 32 classes with AVX2) is loaded
/// once into registers and added into the L1-resident sums of every contact that
/// occupies it. Each contact still adds its rows in ascending order, as the
/// single-contact kernel does, so the rows are bit-identical to it.
pub(crate) struct BlockRows<'a> {
    pub(crate) table: &'a [f64],
    pub(crate) block: &'a mut SparseBlock,
    pub(crate) out: &'a mut [f64],
}

impl WithSimd for BlockRows<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let Self { table, block, out } = self;
        let contacts = block.len();
        let n = out.len() / contacts.max(1);
        let width = table.len() / n.max(1);
        block.index_by_row(width);
        let lanes = S::F64_LANES;
        let wide = BLOCK_VECTORS * lanes;
        block.acc.resize(contacts * wide + ALIGN_PAD, 0.0);
        let mut cb = 0;
        while cb + wide <= n {
            class_block::<S, BLOCK_VECTORS>(simd, table, block, n, cb, out);
            cb += wide;
        }
        while cb + lanes <= n {
            class_block::<S, 1>(simd, table, block, n, cb, out);
            cb += lanes;
        }
        for t in 0..contacts {
            let span = block.offsets[t]..block.offsets[t + 1];
            for c in cb..n {
                let mut acc = 0.0;
                for (&r, &w) in block.rows[span.clone()]
                    .iter()
                    .zip(&block.weights[span.clone()])
                {
                    acc += w * table[r * n + c];
                }
                out[t * n + c] = acc;
            }
        }
    }
}

/// Classes `cb..cb + V * lanes` of every contact of the block.
#[inline(always)]
fn class_block<S: Simd, const V: usize>(
    simd: S,
    table: &[f64],
    block: &mut SparseBlock,
    n: usize,
    cb: usize,
    out: &mut [f64],
) {
    let lanes = S::F64_LANES;
    let width = V * lanes;
    let contacts = block.len();
    let SparseBlock {
        by_offsets,
        by_contact,
        by_weight,
        touched,
        acc,
        ..
    } = block;
    let acc = line_aligned_mut(acc, contacts * width);
    acc.fill(0.0);
    for &r in touched.iter() {
        let start = r * n + cb;
        let (seg, _) = S::as_simd_f64s(&table[start..start + width]);
        let seg = &seg[..V];
        let mut regs = [simd.splat_f64s(0.0); V];
        regs.copy_from_slice(seg);
        let span = by_offsets[r]..by_offsets[r + 1];
        for (&t, &w) in by_contact[span.clone()].iter().zip(&by_weight[span]) {
            let wv = simd.splat_f64s(w);
            let (dst, _) = S::as_mut_simd_f64s(&mut acc[t * width..(t + 1) * width]);
            let dst = &mut dst[..V];
            for j in 0..V {
                dst[j] = simd.add_f64s(dst[j], simd.mul_f64s(wv, regs[j]));
            }
        }
    }
    for t in 0..contacts {
        out[t * n + cb..t * n + cb + width].copy_from_slice(&acc[t * width..(t + 1) * width]);
    }
}

/// Runs a kernel with the widest instruction set of this CPU.
#[inline]
pub(crate) fn dispatch<Op: WithSimd>(op: Op) -> Op::Output {
    Arch::new().dispatch(op)
}
