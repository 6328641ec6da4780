//! Keeping the 'where' belief aligned with the sensor after a move [P000 Eq. 10],
//! on its own ([`Belief::shift`]) or fused into the next Bayes update
//! [P000 Eqs. 3-4] ([`Belief::update_checked_after_shift`] and its siblings).

use abp_core::{ClassMove, MAX_AXES};

use crate::{Belief, FilterError, Result, kernel};

impl Belief {
    /// Shifts the belief after the sensor executed the move `mv` [P000 Eq. 10].
    ///
    /// # Sign convention
    ///
    /// The location `x_l` is the location of the **sensor relative to the
    /// object**, per axis in class units. A move of `+d` classes on an axis
    /// (the `Δ` of [P000 Eq. 9], `x_sensor <- x_sensor + Δ`) takes a sensor that was
    /// at class `c` to class `c + d`, so belief moves *with* the sensor:
    ///
    /// `P'(x_l, w_i) = P(x_l - Δ, w_i)`, i.e. the mass at class `c` goes to `c + d`.
    ///
    /// For example the fixation move `Δ = x_fix - x_loc` of [P000 Eq. 9] carries
    /// the MAP location `x_loc` onto `x_fix`. Shift by the move the sensor
    /// actually executed (a backend may clamp a proposed move).
    ///
    /// Classes whose source `x_l - Δ` lies outside the grid get the uniform
    /// prior value `1/N` ([P000 Eq. 10]: "beliefs outside the original range ...
    /// are uniform"); mass shifted off the grid is dropped; then the whole belief
    /// is renormalised. A zero move leaves the belief exactly unchanged.
    /// Allocation-free.
    ///
    /// When a Bayes update follows at once (the loop's next contact),
    /// [`Belief::update_checked_after_shift`] and its siblings do both in the
    /// passes of the update alone.
    ///
    /// Errors with [`FilterError::MoveAxes`] (belief unchanged) when the move
    /// has a different number of axes than the grid.
    pub fn shift(&mut self, mv: &ClassMove) -> Result<()> {
        self.check_move(mv)?;
        if mv.is_zero() {
            return Ok(());
        }
        let layout = Layout::of(self);
        let mut runs = Runs::new(Plain {
            src: &self.probs,
            dst: &mut self.scratch,
            value: layout.fill,
        });
        layout.runs(mv.deltas(), &mut runs);
        runs.finish();
        let total = kernel::sum(&self.scratch);
        self.commit_scratch(total, false)
    }

    /// Errors unless `mv` has one delta per location axis.
    pub(crate) fn check_move(&self, mv: &ClassMove) -> Result<()> {
        if mv.n_axes() == self.n_axes {
            Ok(())
        } else {
            Err(FilterError::MoveAxes {
                expected: self.n_axes,
                found: mv.n_axes(),
            })
        }
    }

    /// The shift by the non-zero move `mv` [P000 Eq. 10] and the Bayes update
    /// with the row `lik` (read through `wide`) [P000 Eqs. 3-4] in the passes
    /// of the update alone: `posterior[n] = lik[n] src(n) / U`, with `src(n)`
    /// the shifted-from entry or the fill value `1/N`, and `U = sum_n
    /// lik[n] src(n)`. The shift's own normaliser `S` (the shifted mass before
    /// renormalising) is summed from the location marginal, so the returned
    /// normaliser of the update as [P000 Eq. 4] defines it, `T = U / S`, is the
    /// one of shifting and then updating (up to rounding).
    ///
    /// `row` and `mv` must have been checked against the belief. `prefetch` is
    /// given the row first (a replayed row from memory has its cache lines
    /// asked for: [`crate::prefetch::prefetch_lines`]).
    ///
    /// Errors with [`FilterError::DegenerateBelief`] (belief unchanged, the
    /// shift not applied either) when `T` or `U` is zero, subnormal or not finite.
    pub(crate) fn weigh_shifted<T: Copy>(
        &mut self,
        mv: &ClassMove,
        row: &[T],
        wide: impl Fn(T) -> f64 + Copy,
        prefetch: impl Fn(&[T]) + Copy,
    ) -> Result<f64> {
        debug_assert!(!mv.is_zero() && mv.n_axes() == self.n_axes);
        debug_assert_eq!(row.len(), self.probs.len());
        if !self.marginals_valid {
            // The location sums of the belief (the buffer is free until the next commit).
            kernel::location_sums(&self.probs, &mut self.marginals.location);
        }
        let layout = Layout::of(self);
        let (probs, scratch, location) = (&self.probs, &mut self.scratch, &self.marginals.location);
        let shifted_mass = crate::simd::dispatch(
            #[inline(always)]
            || {
                prefetch(row);
                let mut runs = Runs::new(Weighed {
                    src: probs,
                    row,
                    out: scratch,
                    value: layout.fill,
                    wide,
                    n_id: layout.n_id,
                    location,
                    copied: [0.0; 8],
                    filled: 0,
                });
                layout.runs(mv.deltas(), &mut runs);
                runs.finish().shifted_mass()
            },
        );
        let total = kernel::sum(&self.scratch);
        let normaliser = total / shifted_mass;
        if !(normaliser.is_finite()
            && normaliser >= f64::MIN_POSITIVE
            && total >= f64::MIN_POSITIVE)
        {
            return Err(FilterError::DegenerateBelief {
                total_mass: normaliser,
            });
        }
        self.commit_scratch(total, true)?;
        Ok(normaliser)
    }
}

/// The shape of a belief's grid, copied out so the runs can be enumerated
/// while its buffers are borrowed.
#[derive(Clone, Copy)]
struct Layout {
    n_loc: usize,
    n_id: usize,
    n_axes: usize,
    classes: [usize; MAX_AXES],
    strides: [usize; MAX_AXES],
    /// The uniform prior value `1/N` of classes shifted in from outside the grid.
    fill: f64,
}

impl Layout {
    fn of(belief: &Belief) -> Self {
        Self {
            n_loc: belief.n_loc,
            n_id: belief.n_id,
            n_axes: belief.n_axes,
            classes: belief.classes,
            strides: belief.strides,
            fill: 1.0 / belief.probs.len() as f64,
        }
    }

    /// Emits the shifted belief by the non-zero move `d` as runs in ascending
    /// target order, each written once: copies `dst[at..at + len] =
    /// src[from..from + len]` and fills with `1/N` [P000 Eq. 10]. Every `at`,
    /// `from` and `len` is a multiple of `N_id` (whole locations).
    ///
    /// The axes inside the innermost moved axis `k` are copied whole, so the
    /// grid is walked in slabs of axis `k` (one per combination of the axes
    /// before it: a single slab for a move along the outermost axis, one per
    /// row for a move along the last), each a fill, one copy and a fill.
    #[inline(always)]
    fn runs(&self, d: &[i64], sink: &mut impl RunSink) {
        let n_id = self.n_id;
        // Target classes on axis `a` whose source `c - d[a]` lies inside it: `lo[a]..hi[a]`.
        let (mut lo, mut hi) = ([0usize; MAX_AXES], [0usize; MAX_AXES]);
        for a in 0..self.n_axes {
            lo[a] = clamp_class(i128::from(d[a]), self.classes[a]);
            hi[a] = clamp_class(self.classes[a] as i128 + i128::from(d[a]), self.classes[a]);
        }
        let k = (0..self.n_axes).rev().find(|&a| d[a] != 0).unwrap_or(0);
        // Entries per step on axis `k`, per slab, and the number of slabs.
        let step = self.strides[k] * n_id;
        let slab = self.classes[k] * step;
        let slabs = self.n_loc * n_id / slab;
        let mut outer = [0usize; MAX_AXES];
        for o in 0..slabs {
            let start = o * slab;
            // Source flat location of the slab's class 0 on axis `k`, if the axes before it are inside.
            let mut src = Some(0usize);
            for a in 0..k {
                src = src
                    .filter(|_| (lo[a]..hi[a]).contains(&outer[a]))
                    .map(|base| base + source_class(outer[a], d[a]) * self.strides[a]);
            }
            match src {
                Some(base) if lo[k] < hi[k] => {
                    let first = base + source_class(lo[k], d[k]) * self.strides[k];
                    sink.fill(start, lo[k] * step);
                    sink.copy(start + lo[k] * step, first * n_id, (hi[k] - lo[k]) * step);
                    sink.fill(start + hi[k] * step, slab - hi[k] * step);
                }
                _ => sink.fill(start, slab),
            }
            for a in (0..k).rev() {
                outer[a] += 1;
                if outer[a] < self.classes[a] {
                    break;
                }
                outer[a] = 0;
            }
        }
    }
}

/// The source class `c - d` of the target class `c`, which must have one
/// (`c` in `lo..hi` of [`Layout::runs`], so `|d|` is below the axis length).
#[inline(always)]
fn source_class(c: usize, d: i64) -> usize {
    (c as i128 - i128::from(d)) as usize
}

/// Where the runs of a shifted belief go.
trait RunSink {
    /// `dst[at..at + len] = src[from..from + len]`.
    fn copy(&mut self, at: usize, from: usize, len: usize);
    /// `dst[at..at + len] = 1/N`.
    fn fill(&mut self, at: usize, len: usize);
}

/// Merges runs into maximal ones before passing them on: consecutive rows
/// often continue one copy (a move along the outer axes only) or one fill,
/// so each is written once, not row by row. Runs arrive in ascending `dst`
/// order and never overlap, so every entry is still written exactly once.
struct Runs<K> {
    sink: K,
    /// Pending copy: `(at, from, len)`.
    copy: (usize, usize, usize),
    /// Pending fill: `(at, len)`.
    fill: (usize, usize),
}

impl<K: RunSink> Runs<K> {
    fn new(sink: K) -> Self {
        Self {
            sink,
            copy: (0, 0, 0),
            fill: (0, 0),
        }
    }

    #[inline(always)]
    fn flush_copy(&mut self) {
        let (at, from, len) = std::mem::take(&mut self.copy);
        if len > 0 {
            self.sink.copy(at, from, len);
        }
    }

    #[inline(always)]
    fn flush_fill(&mut self) {
        let (at, len) = std::mem::take(&mut self.fill);
        if len > 0 {
            self.sink.fill(at, len);
        }
    }

    /// Writes the pending runs and returns the sink.
    #[inline(always)]
    fn finish(mut self) -> K {
        self.flush_copy();
        self.flush_fill();
        self.sink
    }
}

impl<K: RunSink> RunSink for Runs<K> {
    #[inline(always)]
    fn copy(&mut self, at: usize, from: usize, len: usize) {
        let (a, f, l) = self.copy;
        if l > 0 && a + l == at && f + l == from {
            self.copy.2 += len;
        } else if len > 0 {
            self.flush_copy();
            self.copy = (at, from, len);
        }
    }

    #[inline(always)]
    fn fill(&mut self, at: usize, len: usize) {
        let (a, l) = self.fill;
        if l > 0 && a + l == at {
            self.fill.1 += len;
        } else if len > 0 {
            self.flush_fill();
            self.fill = (at, len);
        }
    }
}

/// The plain shift: copies and fills into the scratch buffer.
struct Plain<'a> {
    src: &'a [f64],
    dst: &'a mut [f64],
    value: f64,
}

impl RunSink for Plain<'_> {
    fn copy(&mut self, at: usize, from: usize, len: usize) {
        self.dst[at..at + len].copy_from_slice(&self.src[from..from + len]);
    }

    fn fill(&mut self, at: usize, len: usize) {
        self.dst[at..at + len].fill(self.value);
    }
}

/// The shift fused into a Bayes update: each run is written already
/// multiplied by the likelihood row [P000 Eq. 3], and the shifted mass is
/// summed from the location marginal of the source (8 partial sums).
struct Weighed<'a, T, W> {
    src: &'a [f64],
    row: &'a [T],
    out: &'a mut [f64],
    value: f64,
    wide: W,
    n_id: usize,
    /// Location marginal of `src` [P000 Eq. 5].
    location: &'a [f64],
    /// Partial sums of the copied source mass.
    copied: [f64; 8],
    /// Number of filled entries.
    filled: usize,
}

impl<T: Copy, W: Fn(T) -> f64> Weighed<'_, T, W> {
    /// The shift's normaliser `S`: the copied mass plus `1/N` per filled entry.
    #[inline(always)]
    fn shifted_mass(&self) -> f64 {
        let c = &self.copied;
        (((c[0] + c[4]) + (c[1] + c[5])) + ((c[2] + c[6]) + (c[3] + c[7])))
            + self.value * self.filled as f64
    }
}

impl<T: Copy, W: Fn(T) -> f64> RunSink for Weighed<'_, T, W> {
    #[inline(always)]
    fn copy(&mut self, at: usize, from: usize, len: usize) {
        kernel::weigh(
            &self.src[from..from + len],
            &self.row[at..at + len],
            &mut self.out[at..at + len],
            &self.wide,
        );
        let first = from / self.n_id;
        let (chunks, tail) = self.location[first..first + len / self.n_id].as_chunks::<8>();
        let mut acc = self.copied;
        for c in chunks {
            for k in 0..8 {
                acc[k] += c[k];
            }
        }
        // The tail padded with zeros, all eight lanes added at once: `x + 0.0`
        // is `x` for these non-negative sums, so the bits are those of adding
        // the tail alone, and no masked store of the lanes (which a full-width
        // reload of them could not forward from, a stall per run) is left.
        for k in 0..8 {
            acc[k] += tail.get(k).copied().unwrap_or(0.0);
        }
        self.copied = acc;
    }

    #[inline(always)]
    fn fill(&mut self, at: usize, len: usize) {
        let (out, row) = (&mut self.out[at..at + len], &self.row[at..at + len]);
        for (o, &l) in out.iter_mut().zip(row) {
            *o = self.value * (self.wide)(l);
        }
        self.filled += len;
    }
}

/// `x` clamped into `0..=classes`.
fn clamp_class(x: i128, classes: usize) -> usize {
    x.clamp(0, classes as i128) as usize
}

#[cfg(test)]
mod tests {
    use abp_core::{ClassMove, ClassSpace, Identity, LocationAxis};

    use proptest::prelude::*;

    use super::{Layout, RunSink, Runs};
    use crate::{Belief, FilterError};

    fn line(n_loc: usize) -> ClassSpace {
        ClassSpace::new(
            vec![LocationAxis::new("x", "mm", 0.0, 1.0, n_loc).unwrap()],
            Identity::labelled("rod", ["a"]).unwrap(),
        )
        .unwrap()
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-15)
    }

    #[test]
    fn one_d_shift_closed_form_with_uniform_fill() {
        let s = line(4);
        let mut b = Belief::from_probs(&s, &[0.1, 0.2, 0.3, 0.4]).unwrap();
        // +1: mass at c goes to c+1; class 0 gets 1/N = 0.25; 0.4 falls off.
        b.shift(&ClassMove::new(&[1]).unwrap()).unwrap();
        let t = 0.25 + 0.1 + 0.2 + 0.3;
        assert!(
            close(b.probs(), &[0.25 / t, 0.1 / t, 0.2 / t, 0.3 / t]),
            "{:?}",
            b.probs()
        );
        // -2 from [0.1, 0.2, 0.3, 0.4]: classes 0, 1 get 0.3, 0.4; classes 2, 3 get 0.25.
        let mut b = Belief::from_probs(&s, &[0.1, 0.2, 0.3, 0.4]).unwrap();
        b.shift(&ClassMove::new(&[-2]).unwrap()).unwrap();
        assert!(close(
            b.probs(),
            &[0.3 / 1.2, 0.4 / 1.2, 0.25 / 1.2, 0.25 / 1.2]
        ));
        // A move past the whole grid gives the uniform belief.
        b.shift(&ClassMove::new(&[9]).unwrap()).unwrap();
        assert!(close(b.probs(), &[0.25; 4]));
    }

    #[test]
    fn two_d_shift_moves_the_peak_by_the_move() {
        let s = ClassSpace::new(
            vec![
                LocationAxis::new("x", "mm", 0.0, 1.0, 5).unwrap(),
                LocationAxis::new("y", "mm", 0.0, 0.4, 4).unwrap(),
            ],
            Identity::labelled("rod", ["a", "b"]).unwrap(),
        )
        .unwrap();
        let grid = s.location();
        let mut w = vec![0.0; s.len()];
        w[s.joint(grid.flat(&[3, 1]).unwrap(), 1).0] = 1.0;
        let mut b = Belief::from_probs(&s, &w).unwrap();
        b.shift(&ClassMove::new(&[-2, 2]).unwrap()).unwrap();
        let n = s.joint(grid.flat(&[1, 3]).unwrap(), 1).0;
        // Filled classes: target x in {3,4} or y in {0,1}: 5*4 - 3*2 = 14 locations, 2 ids.
        let fill = 1.0 / 40.0;
        let total = 1.0 + 28.0 * fill;
        assert!((b.probs()[n] - 1.0 / total).abs() < 1e-15);
        let filled = b
            .probs()
            .iter()
            .filter(|&&p| (p - fill / total).abs() < 1e-15)
            .count();
        assert_eq!(filled, 28);
        assert_eq!(b.probs().iter().filter(|&&p| p == 0.0).count(), 40 - 28 - 1);
    }

    /// Each target entry's source (`Some(from)`) or fill (`None`), as the runs wrote it.
    struct Record {
        source: Vec<Option<usize>>,
        writes: Vec<u32>,
    }

    impl RunSink for Record {
        fn copy(&mut self, at: usize, from: usize, len: usize) {
            for j in 0..len {
                self.source[at + j] = Some(from + j);
                self.writes[at + j] += 1;
            }
        }

        fn fill(&mut self, at: usize, len: usize) {
            for j in at..at + len {
                self.source[j] = None;
                self.writes[j] += 1;
            }
        }
    }

    fn grid(classes: &[usize], n_id: usize) -> ClassSpace {
        let axes = classes
            .iter()
            .enumerate()
            .map(|(a, &c)| LocationAxis::new(format!("a{a}"), "mm", 0.0, 1.0, c).unwrap())
            .collect();
        let labels: Vec<String> = (0..n_id).map(|i| format!("w{i}")).collect();
        ClassSpace::new(axes, Identity::labelled("rod", labels).unwrap()).unwrap()
    }

    proptest! {
        /// The merged runs of any non-zero move write every entry exactly once,
        /// from the source [P000 Eq. 10] names (`c - d` on every axis) or with
        /// the fill when that lies outside the grid: exactly, entry by entry.
        #[test]
        fn runs_write_every_entry_once_from_its_eq_10_source(
            classes in prop::collection::vec(1usize..6, 1..=4),
            n_id in 1usize..4,
            raw in prop::collection::vec(-7i64..=7, 4),
            huge in prop::option::of(0usize..4),
        ) {
            let s = grid(&classes, n_id);
            let mut d = raw[..classes.len()].to_vec();
            if let Some(a) = huge.filter(|&a| a < d.len()) {
                d[a] = if a % 2 == 0 { i64::MAX } else { i64::MIN };
            }
            prop_assume!(d.iter().any(|&x| x != 0));
            let b = Belief::uniform(&s);
            let layout = Layout::of(&b);
            let mut runs = Runs::new(Record { source: vec![Some(usize::MAX); s.len()], writes: vec![0; s.len()] });
            layout.runs(&d, &mut runs);
            let got = runs.finish();
            prop_assert!(got.writes.iter().all(|&w| w == 1), "{:?}", got.writes);
            let grid = s.location();
            for l in 0..grid.len() {
                let mut source = Some(0usize);
                for a in 0..classes.len() {
                    let c = (l / grid.stride(a)) % classes[a];
                    let from = c as i128 - i128::from(d[a]);
                    source = source
                        .filter(|_| (0..classes[a] as i128).contains(&from))
                        .map(|base| base + from as usize * grid.stride(a));
                }
                for i in 0..n_id {
                    prop_assert_eq!(got.source[l * n_id + i], source.map(|f| f * n_id + i), "location {}", l);
                }
            }
        }
    }

    #[test]
    fn wrong_axis_count_is_an_error() {
        let mut b = Belief::uniform(&line(3));
        let before = b.clone();
        assert_eq!(
            b.shift(&ClassMove::new(&[1, 0]).unwrap()),
            Err(FilterError::MoveAxes {
                expected: 1,
                found: 2
            })
        );
        assert_eq!(b, before);
        let mut id_only = Belief::uniform(
            &ClassSpace::identity_only(Identity::labelled("r", ["a", "b"]).unwrap()).unwrap(),
        );
        id_only.shift(&ClassMove::zero(0)).unwrap();
        assert_eq!(id_only.probs(), &[0.5, 0.5]);
    }
}
