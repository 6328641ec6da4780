//! Checking a recipe and building its dataset.

use std::sync::Arc;

use abp_core::{ClassSpace, ContactSet, Identity, LocationAxis};
use abp_data::{Dataset, Manifest};
use abp_hw::HwError;

use super::{Protocol, Recipe, Simulator};
use crate::error::invalid;
use crate::{HandSim, Result, SetObject, SimError, TapperModel, TapperSim};

/// Session index of the training collection (the test collection is session 1).
const TRAIN_SESSION: u64 = 0;
/// Session index of the test collection.
const TEST_SESSION: u64 = 1;

/// Prefixes the field of a parameter error with `prefix`.
fn prefixed(e: SimError, prefix: &str) -> SimError {
    match e {
        SimError::InvalidParam { field, reason } => SimError::InvalidParam {
            field: format!("{prefix}{field}"),
            reason,
        },
        SimError::Hw(HwError::InvalidProtocol { field, reason }) => SimError::InvalidParam {
            field: format!("{prefix}{field}"),
            reason,
        },
        other => other,
    }
}

impl Recipe {
    /// Checks the recipe; errors name the field (`simulator.rod_diameters_mm[2]`,
    /// `protocol.axes[0].tap_step_mm`, ...).
    pub fn check(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", "must not be empty"));
        }
        match &self.simulator {
            Simulator::Tapper(p) => p.check().map_err(|e| prefixed(e, "simulator."))?,
            Simulator::Hand(p) => p.check().map_err(|e| prefixed(e, "simulator."))?,
        }
        match (&self.simulator, &self.protocol) {
            (Simulator::Tapper(p), Protocol::Sweep(s)) => {
                s.check()
                    .map_err(|e| prefixed(SimError::Hw(e), "protocol."))?;
                let mut ranges = vec![("x", p.x_range_mm)];
                if let Some(y) = p.y_range_mm {
                    ranges.push(("y", y));
                }
                if s.axes.len() != ranges.len() {
                    return Err(invalid(
                        "protocol.axes",
                        format!(
                            "has {} axes but the tapper has {} ({})",
                            s.axes.len(),
                            ranges.len(),
                            if p.y_range_mm.is_some() { "x, y" } else { "x" }
                        ),
                    ));
                }
                for (a, (ax, (name, max))) in s.axes.iter().zip(ranges).enumerate() {
                    if ax.name != name {
                        return Err(invalid(
                            format!("protocol.axes[{a}].name"),
                            format!(
                                "must be `{name}` (the tapper's axis {a}), got `{}`",
                                ax.name
                            ),
                        ));
                    }
                    let last = ax.start_mm + ax.range_mm - ax.tap_step_mm;
                    if ax.start_mm < 0.0 || last > max + 1e-9 {
                        return Err(invalid(
                            format!("protocol.axes[{a}].range_mm"),
                            format!(
                                "taps from {} to {last} mm leave the tapper's range [0, {max}] mm",
                                ax.start_mm
                            ),
                        ));
                    }
                }
            }
            (Simulator::Hand(p), Protocol::Hand(h)) => {
                h.check()
                    .map_err(|e| prefixed(SimError::Hw(e), "protocol."))?;
                let last = h.start_deg + (h.orientations - 1) as f64 * h.step_deg;
                if h.start_deg < p.wrist_min_deg || last > p.wrist_max_deg + 1e-9 {
                    return Err(invalid(
                        "protocol.orientations",
                        format!(
                            "orientations {} to {last} deg leave the wrist range [{}, {}] deg",
                            h.start_deg, p.wrist_min_deg, p.wrist_max_deg
                        ),
                    ));
                }
                if h.repetitions < 2 {
                    return Err(invalid(
                        "protocol.repetitions",
                        "needs at least 2 (repetition 1 trains, the others test)",
                    ));
                }
            }
            (Simulator::Tapper(_), Protocol::Hand(_)) => {
                return Err(invalid(
                    "protocol",
                    "a Tapper simulator needs a Sweep protocol",
                ));
            }
            (Simulator::Hand(_), Protocol::Sweep(_)) => {
                return Err(invalid(
                    "protocol",
                    "a Hand simulator needs a Hand protocol",
                ));
            }
        }
        Ok(())
    }

    fn axes_and_identity(&self) -> Result<(Vec<LocationAxis>, Identity)> {
        let axes = match &self.protocol {
            Protocol::Sweep(s) => s.location_axes()?,
            Protocol::Hand(h) => vec![h.location_axis()?],
        };
        let identity = match &self.simulator {
            Simulator::Tapper(p) => Identity::new(
                "diameter",
                Some("mm".into()),
                p.rod_diameters_mm
                    .iter()
                    .map(|d| format!("{d} mm"))
                    .collect(),
                Some(p.rod_diameters_mm.clone()),
            )?,
            Simulator::Hand(p) => {
                Identity::labelled("object", p.objects.iter().map(|o| o.label.clone()))?
            }
        };
        Ok((axes, identity))
    }

    /// The class space of the dataset this recipe builds.
    pub fn class_space(&self) -> Result<ClassSpace> {
        self.check()?;
        let (axes, identity) = self.axes_and_identity()?;
        Ok(ClassSpace::new(axes, identity)?)
    }

    /// The manifest of the dataset this recipe builds.
    pub fn manifest(&self) -> Result<Manifest> {
        self.check()?;
        let (location, identity) = self.axes_and_identity()?;
        let (channels, samples, rate, sensor) = match &self.simulator {
            Simulator::Tapper(p) => (
                p.taxels.len(),
                p.samples,
                p.sample_rate_hz,
                format!(
                    "abp-sim TapperSim: {}-taxel biomimetic fingertip on a Cartesian robot, {}-bit read-out, high-pass filtered, normalised to full scale",
                    p.taxels.len(),
                    p.adc_bits
                ),
            ),
            Simulator::Hand(p) => (
                abp_hw::HAND_CHANNELS,
                p.samples,
                p.sample_rate_hz,
                "abp-sim HandSim: Barrett-hand proprioception (finger 1-3 joint angles, spread, wrist orientation; degrees)".to_string(),
            ),
        };
        Ok(Manifest {
            name: self.name.clone(),
            channels,
            samples,
            sample_rate_hz: rate,
            location,
            identity,
            description: self.description.clone(),
            sensor: Some(sensor),
            provenance: Some(format!(
                "simulated by abp-sim {} from recipe `{}`, seed {}",
                env!("CARGO_PKG_VERSION"),
                self.name,
                self.seed
            )),
        })
    }

    /// Builds the dataset: runs the protocol on the simulator for the training
    /// and the test collection (two sessions of a sweep, built in parallel; or
    /// repetition 1 versus repetitions 2.. of the hand exploration).
    pub fn build(&self) -> Result<Dataset> {
        let manifest = self.manifest()?;
        let space = manifest.class_space()?;
        let (train, test) = match (&self.simulator, &self.protocol) {
            (Simulator::Tapper(p), Protocol::Sweep(s)) => {
                let model = Arc::new(TapperModel::new(p, self.seed)?);
                let collect = |session: u64| -> Result<ContactSet> {
                    let mut sim = TapperSim::with_model(Arc::clone(&model), self.seed, session);
                    Ok(s.run(&mut sim, &mut SetObject, &space)?)
                };
                std::thread::scope(|scope| {
                    let test = scope.spawn(|| collect(TEST_SESSION));
                    let train = collect(TRAIN_SESSION);
                    let test = test
                        .join()
                        .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
                    Ok::<_, SimError>((train?, test?))
                })?
            }
            (Simulator::Hand(p), Protocol::Hand(h)) => {
                let mut sim = HandSim::new(p, self.seed)?;
                let mut reps = h.run(&mut sim, &mut SetObject, &space)?.into_iter();
                let train = reps
                    .next()
                    .ok_or_else(|| invalid("protocol.repetitions", "produced no repetition"))?;
                (train, concat(reps)?)
            }
            _ => unreachable!("check() pairs simulators with their protocols"),
        };
        Ok(Dataset::new(manifest, train, test)?)
    }
}

/// Stacks contact sets of one shape.
fn concat(sets: impl Iterator<Item = ContactSet>) -> Result<ContactSet> {
    let mut values = Vec::new();
    let mut classes = Vec::new();
    let mut shape = None;
    for s in sets {
        shape.get_or_insert((s.samples(), s.channels()));
        values.extend_from_slice(s.values());
        classes.extend_from_slice(s.classes());
    }
    let (samples, channels) = shape
        .ok_or_else(|| invalid("protocol.repetitions", "needs at least one test repetition"))?;
    Ok(ContactSet::new(samples, channels, values, classes)?)
}
