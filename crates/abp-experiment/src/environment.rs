//! Where contacts come from: the [`Environment`] seam of the perception loop.
//!
//! The loop (see [`crate::episode`]) asks an environment for the evidence of one
//! contact at the current sensor location and asks it to execute moves. Two
//! implementations ship here: [`ReplayEnvironment`], the papers' "virtual
//! environment" over a recorded test split with precomputed likelihood rows
//! (the Monte Carlo fast path), and [`TapperEnvironment`], any
//! [`CartesianTapper`] (a simulator or a real robot) whose contacts are turned
//! into log-likelihoods by a measurement model as they arrive.

use abp_core::{ClassMove, LocationGrid};
use abp_hw::{CartesianTapper, Position};
use abp_model::HistogramModel;
use abp_sim::ReplayTapper;

use crate::likelihood_table::LikelihoodTable;
use crate::{ExperimentError, Result};

/// The evidence of one contact, over every joint class (location-major order).
#[derive(Debug, Clone, Copy)]
pub enum Evidence<'a> {
    /// `log P(z_t | c_n)` (paper 000, Eq. (2)).
    LogLikelihood(&'a [f64]),
    /// `P(z_t | c_n)` up to a constant factor (e.g. `exp(ll - max ll)` precomputed).
    Likelihood(&'a [f64]),
    /// A likelihood row checked when its table was built (the replay fast path).
    Checked(abp_filter::CheckedRow<'a>),
}

/// A source of contacts that can move the sensor on the location grid.
pub trait Environment {
    /// Makes one contact at the current location and returns its evidence.
    fn observe(&mut self) -> Result<Evidence<'_>>;

    /// Executes a move of `requested` classes per axis (clamped to what the
    /// backend can reach) and returns the move actually executed, in classes.
    fn execute(&mut self, requested: &ClassMove) -> Result<ClassMove>;

    /// Flat location class of the sensor relative to the object, when known
    /// (always in simulation and replay; used to score errors and draw trajectories).
    fn true_location(&self) -> usize;
}

/// Location class of coordinate `v` on `axis`; the top edge of the range (and
/// anything beyond it) belongs to the last class, anything below to the first.
fn class_on(axis: &abp_core::LocationAxis, v: f64) -> usize {
    axis.class_of(v)
        .unwrap_or_else(|| if v < axis.origin { 0 } else { axis.classes - 1 })
}

/// Centre of location class `coords` as a tapper position.
pub(crate) fn class_centre(grid: &LocationGrid, coords: &[usize]) -> Result<Position> {
    let mut mm = [0.0; abp_core::MAX_AXES];
    for (a, axis) in grid.axes().iter().enumerate() {
        mm[a] = axis.value(coords[a]) + 0.5 * axis.step;
    }
    Ok(Position::new(&mm[..grid.n_axes()])?)
}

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
}

impl<'a> ReplayEnvironment<'a> {
    /// Wraps a replay tapper and the likelihood table of the same split.
    pub fn new(tapper: ReplayTapper, table: &'a LikelihoodTable, grid: &'a LocationGrid) -> Self {
        Self {
            tapper,
            table,
            grid,
            coords: [0; abp_core::MAX_AXES],
            location: 0,
        }
    }

    /// Starts a trial: object `identity` at flat location class `location`, contacts drawn with `seed`.
    pub fn start(&mut self, identity: usize, location: usize, seed: u64) -> Result<()> {
        self.tapper.set_object(identity)?;
        self.tapper.move_to_location(location)?;
        self.tapper.reseed(seed);
        self.grid
            .coords_into(location, &mut self.coords[..self.grid.n_axes()]);
        self.location = location;
        Ok(())
    }
}

impl Environment for ReplayEnvironment<'_> {
    fn observe(&mut self) -> Result<Evidence<'_>> {
        let index = self.tapper.tap_index()?;
        let row = self.table.row(index).ok_or(ExperimentError::AxesMismatch {
            what: "likelihood table rows".into(),
            expected: index + 1,
            found: self.table.rows(),
        })?;
        Ok(Evidence::Checked(row))
    }

    fn execute(&mut self, requested: &ClassMove) -> Result<ClassMove> {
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
            self.tapper.move_to_location(target)?;
            self.location = target;
        }
        Ok(executed)
    }

    fn true_location(&self) -> usize {
        self.location
    }
}

/// Any Cartesian tapper (simulator or robot) with a measurement model: each
/// contact is synthesised (or measured) anew and scored with Eq. (2).
///
/// The tapper's frame is taken to be the object's frame, as in the papers'
/// set-up and in `abp-sim`: the location class of its position is the
/// 'where' class the belief estimates.
#[derive(Debug)]
pub struct TapperEnvironment<'m, T> {
    tapper: T,
    model: &'m HistogramModel,
    log_lik: Vec<f64>,
}

impl<'m, T: CartesianTapper> TapperEnvironment<'m, T> {
    /// Wraps `tapper`; contacts are scored by `model`, whose grid the tapper's axes must match.
    pub fn new(tapper: T, model: &'m HistogramModel) -> Result<Self> {
        let grid = model.space().location();
        if tapper.workspace().n_axes() != grid.n_axes() {
            return Err(ExperimentError::AxesMismatch {
                what: "tapper workspace".into(),
                expected: grid.n_axes(),
                found: tapper.workspace().n_axes(),
            });
        }
        Ok(Self {
            tapper,
            model,
            log_lik: vec![0.0; model.space().len()],
        })
    }

    /// The wrapped tapper.
    pub fn tapper(&self) -> &T {
        &self.tapper
    }

    /// The wrapped tapper, mutably (e.g. to place it before an episode).
    pub fn tapper_mut(&mut self) -> &mut T {
        &mut self.tapper
    }

    /// Moves the sensor to the centre of flat location class `location`.
    pub fn place_at_class(&mut self, location: usize) -> Result<()> {
        let grid = self.model.space().location();
        let centre = class_centre(grid, &grid.coords(location))?;
        self.tapper.move_to(&centre)?;
        Ok(())
    }
}

impl<T: CartesianTapper> Environment for TapperEnvironment<'_, T> {
    fn observe(&mut self) -> Result<Evidence<'_>> {
        let contact = self.tapper.tap()?;
        self.model
            .log_likelihood_into(contact.as_ref(), &mut self.log_lik)?;
        Ok(Evidence::LogLikelihood(&self.log_lik))
    }

    fn execute(&mut self, requested: &ClassMove) -> Result<ClassMove> {
        let grid = self.model.space().location();
        let before = self.tapper.position();
        let mut target = before;
        for (a, axis) in grid.axes().iter().enumerate() {
            target.as_mm_mut()[a] += requested.deltas()[a] as f64 * axis.step;
        }
        let target = self.tapper.workspace().clamp(&target)?;
        let reached = self.tapper.move_to(&target)?;
        // The executed move is the change of location class, the quantity the belief tracks.
        let mut executed = ClassMove::zero(grid.n_axes());
        for (a, axis) in grid.axes().iter().enumerate() {
            executed.deltas_mut()[a] = class_on(axis, reached.as_mm()[a]) as i64
                - class_on(axis, before.as_mm()[a]) as i64;
        }
        Ok(executed)
    }

    fn true_location(&self) -> usize {
        let grid = self.model.space().location();
        let p = self.tapper.position();
        let mut coords = [0usize; abp_core::MAX_AXES];
        for (a, axis) in grid.axes().iter().enumerate() {
            coords[a] = axis
                .class_of(p.as_mm()[a])
                .unwrap_or_else(|| axis.nearest_class(p.as_mm()[a]));
        }
        grid.flat(&coords[..grid.n_axes()]).unwrap_or(0)
    }
}
