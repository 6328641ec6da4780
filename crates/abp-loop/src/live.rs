//! Live environments over any `abp-hw` backend (a simulator or a robot):
//! every contact is taken anew and scored by a measurement model as it arrives.

use abp_core::{ClassMove, LocationAxis, LocationGrid};
use abp_hw::{CartesianTapper, Degrees, Hand, Position};
use abp_model::HistogramModel;

use crate::environment::check_action;
use crate::error::check_len;
use crate::{ActionEnvironment, ActionModel, Environment, Evidence, LoopError, Result};

/// Location class of coordinate `v` on `axis`; the top edge of the range (and
/// anything beyond it) belongs to the last class, anything below to the first.
fn class_on(axis: &LocationAxis, v: f64) -> usize {
    axis.class_of(v)
        .unwrap_or_else(|| if v < axis.origin { 0 } else { axis.classes - 1 })
}

/// Centre of location class `coords` as a tapper position.
pub fn class_centre(grid: &LocationGrid, coords: &[usize]) -> Result<Position> {
    let mut mm = [0.0; abp_core::MAX_AXES];
    for (a, axis) in grid.axes().iter().enumerate() {
        mm[a] = axis.value(coords[a]) + 0.5 * axis.step;
    }
    Ok(Position::new(&mm[..grid.n_axes()])?)
}

/// Any Cartesian tapper (simulator or robot) with a measurement model: each
/// contact is synthesised (or measured) anew and scored with [P000 Eq. 2].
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
        check_len(
            "tapper workspace axes",
            grid.n_axes(),
            tapper.workspace().n_axes(),
        )?;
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

/// The change of location class between two positions: the quantity a joint
/// belief tracks ([P000 Eq. 10] shifts by it).
pub fn executed_move(grid: &LocationGrid, before: &Position, reached: &Position) -> ClassMove {
    let mut executed = ClassMove::zero(grid.n_axes());
    for (a, axis) in grid.axes().iter().enumerate() {
        executed.deltas_mut()[a] =
            class_on(axis, reached.as_mm()[a]) as i64 - class_on(axis, before.as_mm()[a]) as i64;
    }
    executed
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
        Ok(executed_move(grid, &before, &reached))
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

/// A live hand (simulator or robot): every grasp is new and is scored by the
/// object model at the commanded orientation [P002 Eq. 3]. The model's
/// action axis is the wrist orientation in degrees.
#[derive(Debug, Clone)]
pub struct LiveHandEnvironment<'m, H> {
    hand: H,
    model: &'m ActionModel,
    scratch: Vec<f64>,
    log_lik: Vec<f64>,
}

impl<'m, H: Hand> LiveHandEnvironment<'m, H> {
    /// Wraps `hand`, whose objects are `objects` (checked against the model's:
    /// a model trained on another object set is an error naming the difference).
    ///
    /// Errors also when the model's action axis is not in degrees, the hand
    /// cannot reach an orientation of the model, or its contacts have another
    /// shape than the model's.
    pub fn new(hand: H, model: &'m ActionModel, objects: &[String]) -> Result<Self> {
        model.check_objects(objects, "the live hand")?;
        let axis = model.action_axis();
        if axis.unit != "deg" {
            return Err(LoopError::NotAnActionSpace {
                reason: format!(
                    "a live hand needs wrist orientations in `deg`, but action axis `{}` is in `{}`",
                    axis.name, axis.unit
                ),
            });
        }
        let wrist = hand.wrist_range();
        if let Some(a) =
            (0..model.n_actions()).find(|&a| !wrist.contains(Degrees(model.action_value(a))))
        {
            return Err(LoopError::Unreachable {
                orientation_deg: model.action_value(a),
                min_deg: wrist.min.0,
                max_deg: wrist.max.0,
            });
        }
        let shape = hand.contact_shape();
        let (samples, channels) = model.contact_shape();
        check_len("live hand contact samples", samples, shape.samples)?;
        check_len("live hand contact channels", channels, shape.channels)?;
        Ok(Self {
            hand,
            scratch: vec![0.0; model.scratch_len()],
            log_lik: vec![0.0; model.n_objects()],
            model,
        })
    }

    /// The wrapped hand.
    pub fn hand(&self) -> &H {
        &self.hand
    }

    /// The wrapped hand, mutably (e.g. to install the object of a trial).
    pub fn hand_mut(&mut self) -> &mut H {
        &mut self.hand
    }
}

impl<H: Hand> ActionEnvironment for LiveHandEnvironment<'_, H> {
    fn n_actions(&self) -> usize {
        self.model.n_actions()
    }

    fn contact_at(&mut self, action: usize) -> Result<Evidence<'_>> {
        check_action(action, self.model.n_actions())?;
        let contact = self
            .hand
            .grasp_at(Degrees(self.model.action_value(action)))?;
        self.model.object_log_lik_into(
            contact.as_ref(),
            action,
            &mut self.scratch,
            &mut self.log_lik,
        )?;
        Ok(Evidence::LogLikelihood(&self.log_lik))
    }
}
