//! Criterion benches of the filter hot paths on the paper 000 task size
//! (20 x 10 locations x 5 identities = 1,000 joint classes).

use std::hint::black_box;

use abp_core::{ClassMove, ClassSpace};
use abp_filter::{Belief, LikelihoodRows, move_decision, stop_decision};
use criterion::{Criterion, criterion_group, criterion_main};

fn space() -> ClassSpace {
    abp_testkit::solid_space()
}

/// A deterministic log-likelihood row in `[-15, 0]` peaked around one class.
fn row(n: usize, peak: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let d = k.abs_diff(peak) as f64;
            -(d * 0.05).min(12.0) - 3.0 * (0.5 + 0.5 * (k as f64 * 1.7).sin())
        })
        .collect()
}

fn linear(ll: &[f64]) -> Vec<f64> {
    let max = ll.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    ll.iter().map(|v| (v - max).exp()).collect()
}

fn benches(c: &mut Criterion) {
    let s = space();
    let n = s.len();
    let ll = row(n, 517);
    let lik = linear(&ll);
    // A mid-trial belief: a few contacts in.
    let mut mid = Belief::uniform(&s);
    for peak in [480, 530, 505] {
        mid.update_log(&row(n, peak)).unwrap();
    }
    // A late-trial belief: many contacts, tiny (possibly subnormal) entries.
    let mut late = mid.clone();
    for _ in 0..40 {
        late.update_log(&ll).unwrap();
    }

    // The benches below keep one belief and alternate a row with its inverse
    // (or a move with its reverse), so the state stays a realistic mid-trial
    // belief and nothing is allocated or cloned inside the timed loop.
    // Each timed iteration is therefore TWO updates (or two shifts).
    let inv_ll: Vec<f64> = ll.iter().map(|v| -v).collect();
    let inv_lik = linear(&inv_ll);

    let mut g = c.benchmark_group("update_1000_x2");
    let mut belief = mid.clone();
    g.bench_function("log", |b| {
        b.iter(|| {
            belief.update_log(black_box(&ll)).unwrap();
            belief.update_log(black_box(&inv_ll)).unwrap()
        })
    });
    let mut belief = mid.clone();
    g.bench_function("lik", |b| {
        b.iter(|| {
            belief.update_lik(black_box(&lik)).unwrap();
            belief.update_lik(black_box(&inv_lik)).unwrap()
        })
    });
    let mut belief = late.clone();
    g.bench_function("lik_late_trial", |b| {
        b.iter(|| {
            belief.update_lik(black_box(&lik)).unwrap();
            belief.update_lik(black_box(&inv_lik)).unwrap()
        })
    });
    g.finish();

    let mut g = c.benchmark_group("marginals_1000");
    let mut loc = vec![0.0; s.n_loc()];
    let mut id = vec![0.0; s.n_id()];
    g.bench_function("location_into", |b| {
        b.iter(|| black_box(&mid).location_marginal_into(&mut loc).unwrap())
    });
    g.bench_function("identity_into", |b| {
        b.iter(|| black_box(&mid).identity_marginal_into(&mut id).unwrap())
    });
    g.bench_function("map_location", |b| {
        b.iter(|| black_box(&mid).map_location())
    });
    g.bench_function("map_identity", |b| {
        b.iter(|| black_box(&mid).map_identity())
    });
    g.bench_function("both_marginals_and_decisions", |b| {
        b.iter(|| {
            mid.location_marginal_into(&mut loc).unwrap();
            mid.identity_marginal_into(&mut id).unwrap();
            (
                stop_decision(&id, black_box(0.9)),
                move_decision(&loc, black_box(0.0)),
            )
        })
    });
    g.finish();

    let mut g = c.benchmark_group("shift_1000");
    let mv = ClassMove::new(&[3, -2]).unwrap();
    let back = mv.reversed();
    let mut belief = mid.clone();
    g.bench_function("shift_2d_x2", |b| {
        b.iter(|| {
            belief.shift(black_box(&mv)).unwrap();
            belief.shift(black_box(&back)).unwrap()
        })
    });
    let mut belief = mid.clone();
    g.bench_function("reset", |b| b.iter(|| black_box(&mut belief).reset()));
    g.finish();
}

/// One replayed contact as the SOLID Monte Carlo makes it, against the memory
/// bound of reading its likelihood row (docs/performance.md).
///
/// The table has the shape of `solid-2d`'s test split (10,000 rows x 1,000
/// classes, `f32`, 40 MB: larger than the last-level cache), rows visited in
/// a pseudo-random order as the replay draws them.
fn contact_benches(c: &mut Criterion) {
    let s = space();
    let n = s.len();
    let rows = 10_000;
    let mut data = Vec::with_capacity(rows * n);
    for t in 0..rows {
        // Likelihood rows of the class `t / 10` (10 taps per class), peaked there.
        data.extend(linear(&row(n, (t / 10 * 7919) % n)));
    }
    let table = LikelihoodRows::new(n, data).unwrap();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next_row = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % rows as u64) as usize
    };
    let mut g = c.benchmark_group("contact_1000");
    // The bound: stream one random 4 KB row from memory (16 independent lane
    // sums, so the loop waits on memory, not on one addition chain).
    g.bench_function("read_row_only", |b| {
        b.iter(|| lane_sum(table.row(next_row()).unwrap().values()))
    });
    let mut loc = vec![0.0; s.n_loc()];
    let mut id = vec![0.0; s.n_id()];
    let mv = ClassMove::new(&[1, 0]).unwrap();
    let back = mv.reversed();
    // update + identity marginal (stop decisions) + location marginal (the policy's
    // move) + shift: `abp_loop::run_episode`'s filter work per contact up to session 8.
    let mut unfused = |belief: &mut Belief, flip: &mut bool| {
        if belief
            .update_checked(table.row(next_row()).unwrap())
            .is_err()
        {
            belief.reset();
        }
        belief.identity_marginal_into(&mut id).unwrap();
        belief.location_marginal_into(&mut loc).unwrap();
        *flip = !*flip;
        belief.shift(if *flip { &mv } else { &back }).unwrap();
        (id[0], loc[0])
    };
    // The same contact followed by the MAP identity after the shift (a second
    // identity-marginal pass the loop does not make; the bench of sessions 6-8).
    let (mut belief, mut flip) = (Belief::uniform(&s), false);
    g.bench_function("update_marginals_shift", |b| {
        b.iter(|| {
            unfused(&mut belief, &mut flip);
            black_box(belief.map_identity())
        })
    });
    let (mut belief, mut flip) = (Belief::uniform(&s), false);
    g.bench_function("loop_contact_unfused", |b| {
        b.iter(|| black_box(unfused(&mut belief, &mut flip)))
    });
    // Exactly `abp_loop::run_episode`'s filter work per contact now: the last
    // contact's move shifted in by this contact's update (one set of passes),
    // the identity marginal (stop decisions), the location marginal (the
    // policy's move).
    let (outer, outer_back) = (&mv, &back);
    let mut contact = LoopContact::new(&s);
    g.bench_function("loop_contact", |b| {
        b.iter(|| black_box(contact.run(Some((outer, outer_back)), table.row(next_row()).unwrap())))
    });
    // The same contact after a diagonal move: a move along the last axis
    // leaves a fill in every grid row (20 slabs of the shift), not two at most.
    let diagonal = ClassMove::new(&[1, 1]).unwrap();
    let diagonal_back = diagonal.reversed();
    let mut contact = LoopContact::new(&s);
    g.bench_function("loop_contact_diagonal", |b| {
        b.iter(|| {
            let row = table.row(next_row()).unwrap();
            black_box(contact.run(Some((&diagonal, &diagonal_back)), row))
        })
    });
    // A contact that follows no move (77 % of the default sweep's contacts).
    let mut contact = LoopContact::new(&s);
    g.bench_function("loop_contact_no_move", |b| {
        b.iter(|| black_box(contact.run(None, table.row(next_row()).unwrap())))
    });
    // The same with the next row prefetched one contact ahead, as the replay
    // environment does for a contact that follows no move.
    let mut contact = LoopContact::new(&s);
    let mut ahead = next_row();
    g.bench_function("loop_contact_no_move_prefetched", |b| {
        b.iter(|| {
            let now = std::mem::replace(&mut ahead, next_row());
            table.prefetch_row(ahead);
            black_box(contact.run(None, table.row(now).unwrap()))
        })
    });
    // The contact's arithmetic alone: its rows come from eight rows that stay in
    // the cache, so what is left is the work on the belief.
    let mut cached = 0;
    let mut cached_row = || {
        cached = (cached + 1) % 8;
        table.row(5_000 + 10 * cached).unwrap()
    };
    let mut contact = LoopContact::new(&s);
    g.bench_function("loop_contact_cached_rows", |b| {
        b.iter(|| black_box(contact.run(Some((outer, outer_back)), cached_row())))
    });
    let mut contact = LoopContact::new(&s);
    g.bench_function("loop_contact_no_move_cached_rows", |b| {
        b.iter(|| black_box(contact.run(None, cached_row())))
    });
    // The bandwidth bound: the rows read in table order (the hardware prefetcher
    // streams them), one row per iteration, so the time is 4 KB over one core's
    // streaming bandwidth.
    let mut streamed = 0;
    g.bench_function("stream_row", |b| {
        b.iter(|| {
            streamed = (streamed + 1) % rows;
            lane_sum(table.row(streamed).unwrap().values())
        })
    });
    g.finish();
}

/// Exactly `abp_loop::run_episode`'s filter work per contact: the last
/// contact's move (alternating with its reverse) shifted in by this contact's
/// update (one set of passes), the identity marginal (stop decisions), the
/// location marginal (the policy's move).
struct LoopContact {
    belief: Belief,
    id: Vec<f64>,
    loc: Vec<f64>,
    flip: bool,
}

impl LoopContact {
    fn new(s: &abp_core::ClassSpace) -> Self {
        Self {
            belief: Belief::uniform(s),
            id: vec![0.0; s.n_id()],
            loc: vec![0.0; s.n_loc()],
            flip: false,
        }
    }

    /// One contact with `row`, after `moves.0` and `moves.1` in turn (or no move).
    fn run(
        &mut self,
        moves: Option<(&ClassMove, &ClassMove)>,
        row: abp_filter::CheckedRow<'_>,
    ) -> (f64, f64) {
        let updated = match moves {
            Some((there, back)) => {
                self.flip = !self.flip;
                let moved = if self.flip { there } else { back };
                self.belief.update_checked_after_shift(moved, row)
            }
            None => self.belief.update_checked(row),
        };
        if updated.is_err() {
            self.belief.reset();
        }
        self.belief.identity_marginal_into(&mut self.id).unwrap();
        self.belief.location_marginal_into(&mut self.loc).unwrap();
        (self.id[0], self.loc[0])
    }
}

/// Sum of `xs` in 16 independent lanes, so reading it waits on memory, not on
/// one addition chain.
fn lane_sum(xs: &[f32]) -> f32 {
    let (chunks, tail) = xs.as_chunks::<16>();
    let mut acc = [0.0f32; 16];
    for c in chunks {
        for k in 0..16 {
            acc[k] += c[k];
        }
    }
    acc.iter().sum::<f32>() + tail.iter().sum::<f32>()
}

criterion_group!(filter, benches, contact_benches);
criterion_main!(filter);
