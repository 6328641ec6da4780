//! The simulated Cartesian tapper: a [`TapperModel`] behind the [`CartesianTapper`]
//! trait, with sessions, per-object noise streams and per-tap jitter.

use std::sync::Arc;

use abp_core::{Contact, stream_rng};
use abp_hw::{AxisRange, CartesianTapper, ContactShape, HwError, Millimetres, Position, Workspace};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;

use super::{TapperModel, TapperSimParams};
use crate::Result;

/// Seed-stream key of each rod's mounting offset in a session.
const MOUNT_KEY: u64 = 0xD81F_7000;
/// Seed-stream key of the per-tap noise.
const NOISE_KEY: u64 = 0x7A90_0000;
/// Seed-stream key of each taxel's sensitivity drift in a session.
const DRIFT_KEY: u64 = 0xD41F_7000;

/// A simulated fingertip on a Cartesian robot tapping rods (paper 000 Sec. IV).
///
/// Deterministic: the contacts depend only on the seed, the session, the object
/// and the sequence of taps since that object was installed (each
/// [`set_object`](Self::set_object) starts the stream
/// `stream_rng(seed, [NOISE, session, object, visit])`, `visit` counting the
/// installs of that object), so sessions and rods can run in any order or in parallel.
/// A session models one data collection: every rod is mounted afresh, with an
/// unknown horizontal offset (s.d. `mount_jitter_mm`) and an unknown offset in
/// the tapping direction (s.d. `mount_depth_jitter_mm`: the rod mounts align the
/// closest points only to within that, paper 000 Sec. IV) fixed for that (session,
/// rod) and drawn from `stream_rng(seed, [MOUNT, session, rod])`; and every
/// taxel's sensitivity drifts by a factor `exp(N(0, session_gain_drift^2))`
/// fixed for that (session, taxel), drawn from `stream_rng(seed, [DRIFT, session])`.
#[derive(Debug, Clone)]
pub struct TapperSim {
    model: Arc<TapperModel>,
    workspace: Workspace,
    position: Position,
    seed: u64,
    session: u64,
    /// Mounting offset `(x, y)` of the installed rod, mm.
    mount: [f64; 2],
    /// Sensitivity factor of each taxel in this session.
    session_gain: Vec<f64>,
    object: usize,
    visits: Vec<u64>,
    rng: Pcg64Mcg,
    levels: Vec<f64>,
    course: Vec<f64>,
    scratch: Vec<f64>,
}

impl TapperSim {
    /// A simulator for `params` with sensor and noise seed `seed`, in session 0,
    /// with rod 0 installed, at the workspace origin.
    pub fn new(params: &TapperSimParams, seed: u64) -> Result<Self> {
        Ok(Self::with_model(
            Arc::new(TapperModel::new(params, seed)?),
            seed,
            0,
        ))
    }

    /// A simulator sharing a precomputed `model` (e.g. one per session or thread).
    pub fn with_model(model: Arc<TapperModel>, seed: u64, session: u64) -> Self {
        let p = model.params();
        let mut axes = vec![AxisRange {
            name: "x".into(),
            min: Millimetres(0.0),
            max: Millimetres(p.x_range_mm),
        }];
        if let Some(y) = p.y_range_mm {
            axes.push(AxisRange {
                name: "y".into(),
                min: Millimetres(0.0),
                max: Millimetres(y),
            });
        }
        // Checked params give finite, ordered, distinct axes.
        let workspace = Workspace::new(axes).unwrap_or_else(|_| unreachable!("checked params"));
        let position = Position::zeros(workspace.n_axes()).unwrap_or_default();
        let k = model.taxels();
        let samples = p.samples;
        let n_rods = p.rod_diameters_mm.len();
        let levels = vec![0.0; model.levels() * k];
        let mut sim = Self {
            model,
            workspace,
            position,
            seed,
            session,
            mount: [0.0; 2],
            session_gain: vec![1.0; k],
            object: 0,
            visits: vec![0; n_rods],
            rng: Pcg64Mcg::seed_from_u64(0),
            levels,
            course: vec![0.0; samples * k],
            scratch: vec![0.0; 3 * k],
        };
        sim.set_session(session);
        sim
    }

    /// The shared physics.
    pub fn model(&self) -> &Arc<TapperModel> {
        &self.model
    }

    /// The parameters.
    pub fn params(&self) -> &TapperSimParams {
        self.model.params()
    }

    /// Starts session `session` (every rod is mounted afresh); rod 0 installed.
    pub fn set_session(&mut self, session: u64) {
        self.session = session;
        let mut r = stream_rng(self.seed, &[DRIFT_KEY, session]);
        let s = self.model.params().session_gain_drift;
        for g in &mut self.session_gain {
            *g = (s * r.sample::<f64, _>(StandardNormal)).exp();
        }
        self.visits.fill(0);
        self.install(0);
    }

    /// The current session.
    pub fn session(&self) -> u64 {
        self.session
    }

    /// The mounting offset `(x, y)` of the installed rod in this session, mm
    /// (`y > 0`: the rod sits farther away, so every tap indents less).
    pub fn mount_offset_mm(&self) -> [f64; 2] {
        self.mount
    }

    /// Each taxel's sensitivity factor in this session (1 without drift).
    pub fn session_gains(&self) -> &[f64] {
        &self.session_gain
    }

    /// Number of rods.
    pub fn n_objects(&self) -> usize {
        self.model.params().rod_diameters_mm.len()
    }

    /// The installed rod.
    pub fn object(&self) -> usize {
        self.object
    }

    /// Installs rod `object` (identity index) and starts its noise stream.
    pub fn set_object(&mut self, object: usize) -> abp_hw::Result<()> {
        if object >= self.n_objects() {
            return Err(HwError::UnknownObject {
                index: object,
                count: self.n_objects(),
            });
        }
        self.install(object);
        Ok(())
    }

    fn install(&mut self, object: usize) {
        self.object = object;
        // The rod's mounting offset: fixed for (session, rod), whatever the install order.
        let mut r = stream_rng(self.seed, &[MOUNT_KEY, self.session, object as u64]);
        let p = self.model.params();
        let (sx, sy) = (p.mount_jitter_mm, p.mount_depth_jitter_mm);
        let dx = sx * r.sample::<f64, _>(StandardNormal);
        let dy = sy * r.sample::<f64, _>(StandardNormal);
        self.mount = [dx, dy];
        let visit = self.visits[object];
        self.visits[object] += 1;
        self.rng = stream_rng(self.seed, &[NOISE_KEY, self.session, object as u64, visit]);
    }

    /// Replaces the noise stream (e.g. one seed per Monte Carlo trial).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// Noise-free peak reading per taxel (counts above baseline) at robot position
    /// `(x, y)` (`y` ignored by a 1-D tapper) for rod `object`, without mounting offset.
    pub fn peak_counts(&self, x_mm: f64, y_mm: f64, object: usize) -> abp_hw::Result<Vec<f64>> {
        let p = self.model.params();
        let d = *p
            .rod_diameters_mm
            .get(object)
            .ok_or(HwError::UnknownObject {
                index: object,
                count: self.n_objects(),
            })?;
        let y = if p.y_range_mm.is_some() {
            y_mm
        } else {
            p.y_fixed_mm
        };
        let mut out = vec![0.0; self.model.taxels()];
        self.model.peak_counts_at(x_mm, y, d, &mut out);
        Ok(out)
    }

    fn normal(&mut self) -> f64 {
        self.rng.sample::<f64, _>(StandardNormal)
    }
}

impl CartesianTapper for TapperSim {
    fn workspace(&self) -> &Workspace {
        &self.workspace
    }

    fn contact_shape(&self) -> ContactShape {
        ContactShape {
            samples: self.model.params().samples,
            channels: self.model.taxels(),
        }
    }

    fn position(&self) -> Position {
        self.position
    }

    fn move_to(&mut self, target: &Position) -> abp_hw::Result<Position> {
        self.workspace.check_target(target)?;
        self.position = *target;
        Ok(self.position)
    }

    /// One tap (paper 000 Sec. IV; equations (S2)-(S9) of `docs/simulators.md`).
    fn tap(&mut self) -> abp_hw::Result<Contact> {
        let model = Arc::clone(&self.model);
        let p = model.params();
        let k_n = model.taxels();
        let samples = p.samples;
        // Actual contact this tap: robot position + mounting offset + per-tap jitter (S2).
        let x = self.position.as_mm()[0] + self.mount[0] + p.position_jitter_mm * self.normal();
        let y_cmd = self
            .position
            .as_mm()
            .get(1)
            .copied()
            .unwrap_or(p.y_fixed_mm);
        let y = y_cmd + self.mount[1] + p.depth_jitter_mm * self.normal();
        let depth = model.depth_at(y);
        let radius = p.rod_diameters_mm[self.object] / 2.0;
        model.pressure_levels(x - p.centre_x_mm, depth, radius, &mut self.levels);
        let tap_gain = (1.0 + p.tap_gain_jitter * self.normal()).max(0.0);
        let phase = p.onset_jitter_s * self.rng.random::<f64>();
        model.taxel_courses(
            depth,
            phase,
            &self.levels,
            &mut self.course,
            &mut self.scratch,
        );
        // Read-out: counts, noise, 8-bit quantisation, high-pass, normalisation (S7)-(S9).
        let full = p.full_scale_counts();
        let alpha =
            p.highpass_time_constant_s / (p.highpass_time_constant_s + 1.0 / p.sample_rate_hz);
        let mut prev_raw: Vec<f64> = model.baselines().iter().map(|b| b.round()).collect();
        let mut prev_out = vec![0.0; k_n];
        let mut values = vec![0.0; samples * k_n];
        for j in 0..samples {
            for k in 0..k_n {
                let signal =
                    model.gains()[k] * self.session_gain[k] * tap_gain * self.course[j * k_n + k];
                let noise = p.noise_counts * self.normal();
                let raw = (model.baselines()[k] + signal + noise)
                    .round()
                    .clamp(0.0, full);
                let out = alpha * (prev_out[k] + raw - prev_raw[k]);
                prev_raw[k] = raw;
                prev_out[k] = out;
                values[j * k_n + k] = out / full;
            }
        }
        Ok(Contact::new(samples, k_n, values)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_taps_other_session_differs() {
        let p = TapperSimParams::default();
        let mut a = TapperSim::new(&p, 7).unwrap();
        let mut b = TapperSim::new(&p, 7).unwrap();
        let at = Position::new(&[10.0, 1.0]).unwrap();
        a.set_object(2).unwrap();
        b.set_object(2).unwrap();
        assert_eq!(a.tap_at(&at).unwrap(), b.tap_at(&at).unwrap());
        b.set_session(1);
        b.set_object(2).unwrap();
        assert_ne!(a.tap_at(&at).unwrap(), b.tap_at(&at).unwrap());
        assert!(a.set_object(5).is_err());
    }

    #[test]
    fn sessions_differ_in_mounting_and_sensitivity_only_when_asked() {
        // Without the whole-skin bulge, whose growth with depth offsets the saturating
        // peak of the largest rods, a closer rod always reads more.
        let still = TapperSimParams {
            session_gain_drift: 0.0,
            bulge_weight: 0.0,
            ..TapperSimParams::default()
        };
        let mut a = TapperSim::new(&still, 7).unwrap();
        assert_eq!(a.mount_offset_mm()[1], 0.0);
        assert!(a.session_gains().iter().all(|&g| g == 1.0));
        let drifting = TapperSimParams {
            mount_depth_jitter_mm: 0.2,
            session_gain_drift: 0.1,
            ..still.clone()
        };
        let mut b = TapperSim::new(&drifting, 7).unwrap();
        b.set_object(3).unwrap();
        let (m0, g0) = (b.mount_offset_mm(), b.session_gains().to_vec());
        assert!(m0[1] != 0.0 && m0[1].abs() < 1.0, "{m0:?}");
        assert!(
            g0.iter().all(|&g| g != 1.0 && (0.5..2.0).contains(&g)),
            "{g0:?}"
        );
        // Fixed within a session whatever the install order; redrawn in the next one.
        b.set_object(1).unwrap();
        b.set_object(3).unwrap();
        assert_eq!(b.mount_offset_mm(), m0);
        assert_eq!(b.session_gains(), &g0[..]);
        b.set_session(1);
        b.set_object(3).unwrap();
        assert_ne!(b.mount_offset_mm()[1], m0[1]);
        assert_ne!(b.session_gains(), &g0[..]);
        // Same noise streams: a rod mounted closer (negative offset) reads more, farther less.
        let depth_only = TapperSimParams {
            mount_depth_jitter_mm: 0.2,
            ..still.clone()
        };
        let mut c = TapperSim::new(&depth_only, 7).unwrap();
        let at = Position::new(&[10.0, 1.0]).unwrap();
        let peak = |c: &Contact| c.values().iter().copied().fold(f64::MIN, f64::max);
        let mut signs = [false; 2];
        for rod in 0..5 {
            a.set_object(rod).unwrap();
            c.set_object(rod).unwrap();
            let offset = c.mount_offset_mm()[1];
            let (still_peak, moved_peak) =
                (peak(&a.tap_at(&at).unwrap()), peak(&c.tap_at(&at).unwrap()));
            assert_eq!(
                moved_peak > still_peak,
                offset < 0.0,
                "rod {rod}: offset {offset}"
            );
            signs[usize::from(offset < 0.0)] = true;
        }
        assert!(signs[0] && signs[1], "both signs among the five rods");
    }
}
