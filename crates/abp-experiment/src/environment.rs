//! The replay "virtual environment" of the Monte Carlo engine: an
//! [`abp_loop::Environment`] over a recorded test split with precomputed
//! likelihood rows (the fast path). Live tappers (a simulator or a robot) are
//! [`abp_loop::TapperEnvironment`].

use abp_core::{ClassMove, LocationGrid};
use abp_loop::{Environment, Evidence, LoopError};
use abp_sim::ReplayTapper;

use crate::Result;
use crate::likelihood_table::LikelihoodTable;

/// The replay "virtual environment" (paper 000 Sec. IV): contacts are recorded
/// test taps of the current (location, identity) class, drawn by an
/// [`abp_sim::ReplayTapper`], and their evidence is the precomputed likelihood
/// row of the recorded contact, so one contact costs a table look-up.
#[derive(Debug)]
pub struct ReplayEnvironment<'a> {
    tapper: ReplayTapper,
    table: &'a LikelihoodTable,
    grid: &'a LocationGrid,
    coords: [usize; abp_core::MAX_AXES],
    location: usize,
    prefetch: bool,
}

impl<'a> ReplayEnvironment<'a> {
    /// Wraps a replay tapper and the likelihood table of the same split
    /// (prefetching the next contact's row: [`with_prefetch`](Self::with_prefetch)).
    pub fn new(tapper: ReplayTapper, table: &'a LikelihoodTable, grid: &'a LocationGrid) -> Self {
        Self {
            tapper,
            table,
            grid,
            coords: [0; abp_core::MAX_AXES],
            location: 0,
            prefetch: true,
        }
    }

    /// Whether each contact prefetches the row the next one will read (on by
    /// default; off only to measure what it saves). The draws, and so every
    /// result, are the same either way.
    pub fn with_prefetch(mut self, prefetch: bool) -> Self {
        self.prefetch = prefetch;
        self
    }

    /// Starts a trial: object `identity` at flat location class `location`, contacts drawn with `seed`.
    pub fn start(&mut self, identity: usize, location: usize, seed: u64) -> Result<()> {
        self.tapper.set_object(identity)?;
        self.tapper.move_to_location(location)?;
        self.tapper.reseed(seed);
        self.grid
            .coords_into(location, &mut self.coords[..self.grid.n_axes()]);
        self.location = location;
        self.prefetch_next();
        Ok(())
    }

    /// Prefetches the likelihood row of the contact the next tap draws if the
    /// tapper stays where it is ([`ReplayTapper::peek_index`]: the draws are
    /// unchanged), so its memory latency overlaps this contact's update. A move
    /// asks again for the new location.
    fn prefetch_next(&self) {
        if !self.prefetch {
            return;
        }
        if let Some(next) = self.tapper.peek_index() {
            self.table.prefetch_row(next);
        }
    }
}

impl Environment for ReplayEnvironment<'_> {
    fn observe(&mut self) -> abp_loop::Result<Evidence<'_>> {
        let index = self.tapper.tap_index().map_err(LoopError::backend)?;
        let row = self.table.row(index).ok_or(LoopError::LengthMismatch {
            what: "likelihood table rows".into(),
            expected: index + 1,
            found: self.table.rows(),
        })?;
        self.prefetch_next();
        Ok(Evidence::Checked(row))
    }

    fn execute(&mut self, requested: &ClassMove) -> abp_loop::Result<ClassMove> {
        let n_axes = self.grid.n_axes();
        let mut executed = ClassMove::zero(n_axes);
        let mut target = self.location;
        for (a, axis) in self.grid.axes().iter().enumerate() {
            let here = self.coords[a] as i64;
            let reach = (here + requested.deltas()[a]).clamp(0, axis.classes as i64 - 1);
            executed.deltas_mut()[a] = reach - here;
            self.coords[a] = reach as usize;
            target = (target as i64 + (reach - here) * self.grid.stride(a) as i64) as usize;
        }
        if !executed.is_zero() {
            self.tapper
                .move_to_location(target)
                .map_err(LoopError::backend)?;
            self.location = target;
            self.prefetch_next();
        }
        Ok(executed)
    }

    fn true_location(&self) -> usize {
        self.location
    }
}
