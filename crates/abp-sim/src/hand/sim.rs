//! The simulated Barrett hand: three fingers close along lines in the grasp
//! plane until they touch the object's cross-section (paper 002 Secs. 2.1-2.2).

use std::sync::Arc;

use abp_core::{Contact, stream_rng};
use abp_hw::{ContactShape, Degrees, HAND_CHANNELS, Hand, HwError, WristRange};
use rand::RngExt;
use rand::SeedableRng;
use rand_distr::StandardNormal;
use rand_pcg::Pcg64Mcg;

use super::HandSimParams;
use crate::Result;

/// Seed-stream key of the per-grasp noise.
const NOISE_KEY: u64 = 0x4A4D_0000;

/// A simulated three-fingered hand on a rotating wrist around an object on a table.
///
/// Top view, wrist axis at the origin, wrist orientation `theta`: finger 3 (the
/// thumb) closes along the direction `theta + 180 deg` through the axis; fingers 1
/// and 2 (on the spread motor) close along `theta +/- sigma`, offset laterally by
/// `+/- w`. Each finger starts `r_0` from the axis and stops where its closing
/// line first meets the object's cross-section (ray-polygon / ray-circle
/// intersection); its joint angle is linear in the travel. The object is placed
/// with a small unknown offset and rotation per grasp. Deterministic: the
/// stream is `stream_rng(seed, [NOISE, session, object, visit])`, restarted by
/// each [`set_object`](Self::set_object).
#[derive(Debug, Clone)]
pub struct HandSim {
    params: Arc<HandSimParams>,
    wrist: WristRange,
    seed: u64,
    session: u64,
    object: usize,
    visits: Vec<u64>,
    rng: Pcg64Mcg,
    orientation: Degrees,
    closed: bool,
}

impl HandSim {
    /// A simulator for `params` with seed `seed`, session 0, object 0, wrist at its minimum.
    pub fn new(params: &HandSimParams, seed: u64) -> Result<Self> {
        params.check()?;
        let wrist = WristRange::new(Degrees(params.wrist_min_deg), Degrees(params.wrist_max_deg))?;
        let mut sim = Self {
            visits: vec![0; params.objects.len()],
            params: Arc::new(params.clone()),
            orientation: wrist.min,
            wrist,
            seed,
            session: 0,
            object: 0,
            rng: Pcg64Mcg::seed_from_u64(0),
            closed: false,
        };
        sim.set_session(0);
        Ok(sim)
    }

    /// The parameters.
    pub fn params(&self) -> &HandSimParams {
        &self.params
    }

    /// Starts session `session` (object 0 installed afresh).
    pub fn set_session(&mut self, session: u64) {
        self.session = session;
        self.visits.fill(0);
        self.install(0);
    }

    /// Number of objects.
    pub fn n_objects(&self) -> usize {
        self.params.objects.len()
    }

    /// The installed object.
    pub fn object(&self) -> usize {
        self.object
    }

    /// Installs object `object` and starts its noise stream.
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
        let visit = self.visits[object];
        self.visits[object] += 1;
        self.rng = stream_rng(self.seed, &[NOISE_KEY, self.session, object as u64, visit]);
    }

    /// Replaces the noise stream.
    pub fn reseed(&mut self, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(seed);
    }

    /// Noise-free contact joint angles of fingers 1-3 at `orientation` for object
    /// `object` placed exactly on the axis (H1)-(H3).
    pub fn contact_angles(&self, orientation: Degrees, object: usize) -> abp_hw::Result<[f64; 3]> {
        if object >= self.n_objects() {
            return Err(HwError::UnknownObject {
                index: object,
                count: self.n_objects(),
            });
        }
        Ok(self.angles(orientation.to_radians(), object, [0.0, 0.0], 0.0))
    }

    /// Joint angles at contact for an object placed at `centre`, rotated by `rot` (rad).
    fn angles(&self, theta: f64, object: usize, centre: [f64; 2], rot: f64) -> [f64; 3] {
        let p = &*self.params;
        let shape = &p.objects[object].shape;
        let sigma = p.spread_deg.to_radians();
        let fingers = [
            (theta + sigma, p.finger_offset_mm),
            (theta - sigma, -p.finger_offset_mm),
            (theta + std::f64::consts::PI, 0.0),
        ];
        let r0 = p.open_radius_mm;
        fingers.map(|(phi, w)| {
            let (s, c) = phi.sin_cos();
            let origin = [r0 * c - w * s, r0 * s + w * c];
            let dir = [-c, -s];
            let travel = shape
                .ray_hit(centre, rot, origin, dir)
                .map_or(r0, |hit| hit.min(r0));
            p.finger_open_deg + (p.finger_closed_deg - p.finger_open_deg) * travel / r0
        })
    }

    /// Whether the fingers are closed (after a grasp, before `open`).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    fn normal(&mut self) -> f64 {
        self.rng.sample::<f64, _>(StandardNormal)
    }
}

impl Hand for HandSim {
    fn wrist_range(&self) -> WristRange {
        self.wrist
    }

    fn contact_shape(&self) -> ContactShape {
        ContactShape {
            samples: self.params.samples,
            channels: HAND_CHANNELS,
        }
    }

    fn orientation(&self) -> Degrees {
        self.orientation
    }

    fn rotate_wrist(&mut self, to: Degrees) -> abp_hw::Result<Degrees> {
        self.wrist.check_target(to)?;
        self.orientation = to;
        Ok(to)
    }

    /// One grasp (H1)-(H4) of `docs/simulators.md`.
    fn close_until_contact(&mut self) -> abp_hw::Result<Contact> {
        let params = Arc::clone(&self.params);
        let p = &*params;
        // Unknown placement of the object this grasp.
        let centre = [
            p.placement_jitter_mm * self.normal(),
            p.placement_jitter_mm * self.normal(),
        ];
        let rot = p.rotation_jitter_deg.to_radians() * self.normal();
        let q_c = self.angles(self.orientation.to_radians(), self.object, centre, rot);
        if q_c.iter().all(|&q| q >= p.finger_closed_deg) {
            return Err(HwError::NoContact {
                device: "simulated hand".into(),
            });
        }
        // Closing transient: each finger moves at constant speed from the open
        // position and stops at contact; recording starts at the first contact (H4).
        let omega = p.finger_speed_deg_s;
        let t_c = q_c.map(|q| (q - p.finger_open_deg) / omega);
        let t0 = t_c.iter().copied().fold(f64::INFINITY, f64::min);
        let mut values = vec![0.0; p.samples * HAND_CHANNELS];
        for j in 0..p.samples {
            let t = t0 + j as f64 / p.sample_rate_hz;
            for i in 0..3 {
                let q = if t < t_c[i] {
                    p.finger_open_deg + omega * t
                } else if q_c[i] >= p.finger_closed_deg {
                    p.finger_closed_deg
                } else {
                    q_c[i] + p.compliance_deg * (1.0 - (-(t - t_c[i]) / p.compliance_time_s).exp())
                };
                values[j * HAND_CHANNELS + i] = q + p.finger_noise_deg * self.normal();
            }
            values[j * HAND_CHANNELS + 3] = p.spread_deg + p.spread_noise_deg * self.normal();
            values[j * HAND_CHANNELS + 4] =
                self.orientation.0 + p.orientation_noise_deg * self.normal();
        }
        self.closed = true;
        Ok(Contact::new(p.samples, HAND_CHANNELS, values)?)
    }

    fn open(&mut self) -> abp_hw::Result<()> {
        self.closed = false;
        Ok(())
    }
}
