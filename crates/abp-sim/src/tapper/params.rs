//! Every parameter of the tapper simulator, with its check. Equations and the
//! reasoning behind each default are in `docs/simulators.md`.

use serde::{Deserialize, Serialize};

use crate::Result;
use crate::error::invalid;

/// Position of one taxel on the fingertip surface.
///
/// `u` runs along the fingertip (base negative, tip positive), `v` across it;
/// both in mm from the fingertip centre (the point under which a rod at
/// `x = centre_x_mm` makes first contact).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaxelSpec {
    /// Along the fingertip, mm.
    pub u_mm: f64,
    /// Across the fingertip, mm.
    pub v_mm: f64,
}

/// The default 12-taxel layout, ordered base to tip (channel order).
///
/// Two side columns (`v = -/+3.5 mm`) of four taxels at `u = -6, -2, 2, 6` and
/// a staggered middle column (`v = 0`) at `u = -4, 0, 4, 8` (the last one on
/// the rounded tip): neighbours are about 4 mm apart (paper 000 Sec. IV).
pub fn default_taxels() -> Vec<TaxelSpec> {
    let mut t: Vec<TaxelSpec> = [-6.0, -2.0, 2.0, 6.0]
        .iter()
        .flat_map(|&u| [-3.5, 3.5].map(|v| TaxelSpec { u_mm: u, v_mm: v }))
        .chain(
            [-4.0, 0.0, 4.0, 8.0]
                .iter()
                .map(|&u| TaxelSpec { u_mm: u, v_mm: 0.0 }),
        )
        .collect();
    t.sort_by(|a, b| a.u_mm.total_cmp(&b.u_mm).then(a.v_mm.total_cmp(&b.v_mm)));
    t
}

/// Largest `depth_levels`: the indentation levels of one tap fit a fixed-size buffer.
pub(crate) const MAX_DEPTH_LEVELS: usize = 256;

/// Parameters of [`TapperSim`](crate::TapperSim): workspace, rods, fingertip
/// geometry, contact mechanics, tap dynamics, read-out and noise.
///
/// Every field may be omitted in RON (its default is used); unknown fields are
/// errors. The full table with equations is in `docs/simulators.md`.
///
/// | Name | Default | Purpose | Range |
/// |---|---|---|---|
/// | `x_range_mm` | 20 | horizontal workspace `[0, x_range]` | > 0 |
/// | `y_range_mm` | `Some(4)` | vertical workspace `[0, y_range]`; `None` = 1-D tapper | > 0, < `depth_at_y0_mm` |
/// | `y_fixed_mm` | 1.0 | vertical position of a 1-D tapper | `[0, depth_at_y0_mm)` |
/// | `centre_x_mm` | 10 | `x` where the rod is under the fingertip centre | finite |
/// | `rod_diameters_mm` | 4, 6, 8, 10, 12 | the objects | each > 0 |
/// | `fingertip_length_mm` | 14.5 | sensing pad length (parabolic part of the profile) | > 0 |
/// | `fingertip_width_mm` | 13 | pad width (contact integration across `v`) | > 0 |
/// | `length_radius_mm` | 60 | radius of curvature along the pad, `rho_L` | > 0 |
/// | `edge_radius_mm` | 30 | extra curvature beyond the pad (base, tip), `rho_E` | > 0 |
/// | `width_radius_mm` | 6.5 | radius of curvature across the pad, `rho_W` | > 0 |
/// | `taxels` | [`default_taxels`] | taxel centres `(u, v)` | >= 1 |
/// | `rf_sigma_mm` | 2.0 | receptive-field centre width `sigma_c` (~8 mm field) | > 0 |
/// | `surround_sigma_mm` | 4.0 | outward-deformation surround width `sigma_s` | > `rf_sigma_mm` |
/// | `surround_weight` | 0.1 | surround weight `eta` (negative readings) | `[0, (sigma_c/sigma_s)^2)` |
/// | `bulge_weight` | 0.05 (`rl_1d`: 0) | weight `kappa` of the whole-skin outward bulge: every taxel reads `-kappa` times the contact's pressure integral | `[0, 2 pi (sigma_c^2 - eta sigma_s^2) / (L W))` |
/// | `depth_at_y0_mm` | 6 | indentation at the closest point at `y = 0`, `D0` | > 0 |
/// | `saturation_depth_mm` | 2.0 | foam saturation depth `d_s` | > 0 |
/// | `grid_step_mm` | 0.05 | contact integration grid step (along `u`) | `(0, 1]` |
/// | `samples` | 50 | samples per tap | >= 1 |
/// | `sample_rate_hz` | 50 | sampling rate | > 0 |
/// | `tap_speed_mm_s` | 50 | fingertip speed during the tap, `v_tap` | > 0 |
/// | `bottom_time_s` | 0.15 | time of the bottom of the stroke in the window, `t_b` | >= 0 |
/// | `hold_s` | 0.3 | dwell at the bottom | >= 0 |
/// | `depth_levels` | 16 | indentation levels the taxel time courses interpolate | 2..=256 |
/// | `sensor_time_constant_s` | 0.03 | each of two low-pass stages, `tau_s` | > 0 |
/// | `highpass_time_constant_s` | 1.5 | read-out high-pass, `tau_hp` | > 0 |
/// | `adc_bits` | 8 | quantisation | 1..=16 |
/// | `baseline_counts` | 40 | mean resting reading | `[0, full scale)` |
/// | `peak_counts` | 150 | strongest taxel, 12 mm rod, centred, `y = 0` | > 0, fits the ADC |
/// | `taxel_gain_spread` | 0.1 | s.d. of fixed per-taxel gains (log-normal) | `[0, 1)` |
/// | `noise_counts` | 0.4 | additive sensor noise s.d. per sample | >= 0 |
/// | `tap_gain_jitter` | 0.04 | s.d. of a per-tap gain factor | `[0, 0.5)` |
/// | `position_jitter_mm` | 0.03 | s.d. of the actual `x` per tap | >= 0 |
/// | `depth_jitter_mm` | 0.02 | s.d. of the actual `y` per tap | >= 0 |
/// | `onset_jitter_s` | 0.005 | sampling phase, uniform in `[0, onset_jitter)` | >= 0 |
/// | `mount_jitter_mm` | 0.2 | s.d. of each rod's horizontal mounting offset, per session | >= 0 |
/// | `mount_depth_jitter_mm` | 0.0 | s.d. of each rod's mounting offset in the tapping direction, per session | >= 0 |
/// | `session_gain_drift` | 0.2 (`rl_1d`: 0.12) | s.d. of each taxel's log-sensitivity change from one session to the next | >= 0 |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TapperSimParams {
    /// Horizontal workspace `[0, x_range_mm]`.
    pub x_range_mm: f64,
    /// Vertical workspace `[0, y_range_mm]`; `None` for a 1-D tapper.
    pub y_range_mm: Option<f64>,
    /// Vertical position of a 1-D tapper.
    pub y_fixed_mm: f64,
    /// `x` at which the rod's closest point is under the fingertip centre.
    pub centre_x_mm: f64,
    /// Rod diameters: the identity classes.
    pub rod_diameters_mm: Vec<f64>,
    /// Length of the sensing pad along `u`.
    pub fingertip_length_mm: f64,
    /// Width of the pad along `v`.
    pub fingertip_width_mm: f64,
    /// Radius of curvature of the pad along `u`.
    pub length_radius_mm: f64,
    /// Radius of the extra curvature beyond the pad ends.
    pub edge_radius_mm: f64,
    /// Radius of curvature of the pad along `v`.
    pub width_radius_mm: f64,
    /// Taxel centres, in channel order.
    pub taxels: Vec<TaxelSpec>,
    /// Receptive-field centre width.
    pub rf_sigma_mm: f64,
    /// Surround width (outward deformation).
    pub surround_sigma_mm: f64,
    /// Surround weight.
    pub surround_weight: f64,
    /// Indentation at the closest point at `y = 0`.
    pub depth_at_y0_mm: f64,
    /// Foam saturation depth.
    pub saturation_depth_mm: f64,
    /// Contact integration grid step.
    pub grid_step_mm: f64,
    /// Samples per tap.
    pub samples: usize,
    /// Sampling rate.
    pub sample_rate_hz: f64,
    /// Fingertip speed during the tap.
    pub tap_speed_mm_s: f64,
    /// Time of the bottom of the stroke in the sample window.
    pub bottom_time_s: f64,
    /// Dwell at the bottom of the stroke.
    pub hold_s: f64,
    /// Indentation levels at which the pressure field is computed per tap.
    pub depth_levels: usize,
    /// Time constant of each of the two low-pass sensor stages.
    pub sensor_time_constant_s: f64,
    /// Time constant of the read-out high-pass filter.
    pub highpass_time_constant_s: f64,
    /// ADC resolution.
    pub adc_bits: u32,
    /// Mean resting reading.
    pub baseline_counts: f64,
    /// Reading of the strongest taxel in the reference contact.
    pub peak_counts: f64,
    /// Spread of the fixed per-taxel gains.
    pub taxel_gain_spread: f64,
    /// Additive noise per sample.
    pub noise_counts: f64,
    /// Per-tap gain jitter.
    pub tap_gain_jitter: f64,
    /// Per-tap jitter of the actual `x`.
    pub position_jitter_mm: f64,
    /// Per-tap jitter of the actual `y`.
    pub depth_jitter_mm: f64,
    /// Width of the uniform sampling-phase jitter.
    pub onset_jitter_s: f64,
    /// Spread of each rod's horizontal mounting offset per session (rods are remounted for each collection).
    pub mount_jitter_mm: f64,
    /// Spread of each rod's mounting offset in the tapping direction per session
    /// (a rod mounted closer is indented deeper at every location).
    pub mount_depth_jitter_mm: f64,
    /// Spread of each taxel's log-sensitivity drift per session (foam and
    /// capacitance drift between collections), relative to the sensor's fixed gains.
    pub session_gain_drift: f64,
    /// Weight of the whole-skin outward bulge: the material a contact displaces lifts
    /// the skin off every taxel by `bulge_weight` times the contact's pressure integral.
    pub bulge_weight: f64,
}

impl Default for TapperSimParams {
    fn default() -> Self {
        Self {
            x_range_mm: 20.0,
            y_range_mm: Some(4.0),
            y_fixed_mm: 1.0,
            centre_x_mm: 10.0,
            rod_diameters_mm: vec![4.0, 6.0, 8.0, 10.0, 12.0],
            fingertip_length_mm: 14.5,
            fingertip_width_mm: 13.0,
            length_radius_mm: 60.0,
            edge_radius_mm: 30.0,
            width_radius_mm: 6.5,
            taxels: default_taxels(),
            rf_sigma_mm: 2.0,
            surround_sigma_mm: 4.0,
            surround_weight: 0.1,
            depth_at_y0_mm: 6.0,
            saturation_depth_mm: 2.0,
            grid_step_mm: 0.05,
            samples: 50,
            sample_rate_hz: 50.0,
            tap_speed_mm_s: 50.0,
            bottom_time_s: 0.15,
            hold_s: 0.3,
            depth_levels: 16,
            sensor_time_constant_s: 0.03,
            highpass_time_constant_s: 1.5,
            adc_bits: 8,
            baseline_counts: 40.0,
            peak_counts: 150.0,
            taxel_gain_spread: 0.1,
            noise_counts: 0.4,
            tap_gain_jitter: 0.04,
            position_jitter_mm: 0.03,
            depth_jitter_mm: 0.02,
            onset_jitter_s: 0.005,
            mount_jitter_mm: 0.2,
            mount_depth_jitter_mm: 0.0,
            session_gain_drift: 0.2,
            bulge_weight: 0.05,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite and > 0, got {v}")))
    }
}

/// `v` in `[0, max)`; the error names the bound (`bound` = `max`) and why it holds.
fn below(field: &str, v: f64, max: f64, bound: &str, why: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 && v < max {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("must lie in [0, {bound} = {max:.4}) so {why}, got {v}"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be finite and >= 0, got {v}")))
    }
}

impl TapperSimParams {
    /// The 1-D tapper of paper 001 Sec. II-B: 16 mm horizontal range at a fixed vertical position.
    ///
    /// It keeps the earlier read-out noise (`noise_counts` 0.6, `tap_gain_jitter` 0.06):
    /// the quieter 2-D defaults broke the RL sweep's check 2; and its taxels drift
    /// in sensitivity between the two collections (`session_gain_drift` 0.12), which
    /// makes its errors and the RL landscape closer to paper 001 Fig. 5
    /// (docs/simulators.md, "Recalibration of the session drift"). It has no
    /// whole-skin bulge (`bulge_weight` 0): the RL sweep was calibrated before the
    /// bulge was added to the 2-D defaults.
    pub fn rl_1d() -> Self {
        Self {
            x_range_mm: 16.0,
            y_range_mm: None,
            centre_x_mm: 8.0,
            noise_counts: 0.6,
            tap_gain_jitter: 0.06,
            session_gain_drift: 0.12,
            bulge_weight: 0.0,
            ..Self::default()
        }
    }

    /// Full scale of the ADC in counts, `2^bits - 1`.
    pub fn full_scale_counts(&self) -> f64 {
        f64::from((1u32 << self.adc_bits.min(16)) - 1)
    }

    /// Checks every field; the error names the first offending one.
    pub fn check(&self) -> Result<()> {
        positive("x_range_mm", self.x_range_mm)?;
        if let Some(y) = self.y_range_mm {
            positive("y_range_mm", y)?;
            if y >= self.depth_at_y0_mm {
                return Err(invalid(
                    "y_range_mm",
                    format!(
                        "{y} mm must be below depth_at_y0_mm = {} mm (no contact at the top)",
                        self.depth_at_y0_mm
                    ),
                ));
            }
        } else if !(self.y_fixed_mm.is_finite()
            && self.y_fixed_mm >= 0.0
            && self.y_fixed_mm < self.depth_at_y0_mm)
        {
            return Err(invalid(
                "y_fixed_mm",
                format!(
                    "must lie in [0, depth_at_y0_mm = {}), got {}",
                    self.depth_at_y0_mm, self.y_fixed_mm
                ),
            ));
        }
        if !self.centre_x_mm.is_finite() {
            return Err(invalid("centre_x_mm", "must be finite"));
        }
        if self.rod_diameters_mm.is_empty() {
            return Err(invalid("rod_diameters_mm", "needs at least one rod"));
        }
        for (i, &d) in self.rod_diameters_mm.iter().enumerate() {
            positive(&format!("rod_diameters_mm[{i}]"), d)?;
            if self.rod_diameters_mm[..i].contains(&d) {
                return Err(invalid(
                    format!("rod_diameters_mm[{i}]"),
                    format!("diameter {d} mm appears twice"),
                ));
            }
        }
        positive("fingertip_length_mm", self.fingertip_length_mm)?;
        positive("fingertip_width_mm", self.fingertip_width_mm)?;
        positive("length_radius_mm", self.length_radius_mm)?;
        positive("edge_radius_mm", self.edge_radius_mm)?;
        positive("width_radius_mm", self.width_radius_mm)?;
        if self.taxels.is_empty() {
            return Err(invalid("taxels", "needs at least one taxel (got zero)"));
        }
        for (k, t) in self.taxels.iter().enumerate() {
            if !(t.u_mm.is_finite() && t.v_mm.is_finite()) {
                return Err(invalid(
                    format!("taxels[{k}]"),
                    "coordinates must be finite",
                ));
            }
        }
        positive("rf_sigma_mm", self.rf_sigma_mm)?;
        positive("surround_sigma_mm", self.surround_sigma_mm)?;
        if self.surround_sigma_mm <= self.rf_sigma_mm {
            return Err(invalid(
                "surround_sigma_mm",
                "must exceed rf_sigma_mm (the surround is wider than the centre)",
            ));
        }
        let max_eta = (self.rf_sigma_mm / self.surround_sigma_mm).powi(2);
        below(
            "surround_weight",
            self.surround_weight,
            max_eta,
            "(rf_sigma/surround_sigma)^2",
            "a broad press reads positive",
        )?;
        // A press over the whole L x W pad must still read positive on every taxel.
        let pad_area = self.fingertip_length_mm * self.fingertip_width_mm;
        let max_kappa = 2.0
            * std::f64::consts::PI
            * (self.rf_sigma_mm.powi(2) - self.surround_weight * self.surround_sigma_mm.powi(2))
            / pad_area;
        below(
            "bulge_weight",
            self.bulge_weight,
            max_kappa,
            "2 pi (rf_sigma^2 - surround_weight surround_sigma^2) / (length width)",
            "a press over the whole pad reads positive",
        )?;
        positive("depth_at_y0_mm", self.depth_at_y0_mm)?;
        positive("saturation_depth_mm", self.saturation_depth_mm)?;
        positive("grid_step_mm", self.grid_step_mm)?;
        if self.grid_step_mm > 1.0 {
            return Err(invalid("grid_step_mm", "must be at most 1 mm"));
        }
        if self.samples == 0 {
            return Err(invalid("samples", "must be at least 1"));
        }
        positive("sample_rate_hz", self.sample_rate_hz)?;
        positive("tap_speed_mm_s", self.tap_speed_mm_s)?;
        non_negative("bottom_time_s", self.bottom_time_s)?;
        non_negative("hold_s", self.hold_s)?;
        if !(2..=MAX_DEPTH_LEVELS).contains(&self.depth_levels) {
            return Err(invalid(
                "depth_levels",
                format!(
                    "must lie in 2..={MAX_DEPTH_LEVELS}, got {}",
                    self.depth_levels
                ),
            ));
        }
        positive("sensor_time_constant_s", self.sensor_time_constant_s)?;
        positive("highpass_time_constant_s", self.highpass_time_constant_s)?;
        if !(1..=16).contains(&self.adc_bits) {
            return Err(invalid(
                "adc_bits",
                format!("must lie in 1..=16, got {}", self.adc_bits),
            ));
        }
        let full = self.full_scale_counts();
        if !(self.baseline_counts.is_finite()
            && self.baseline_counts >= 0.0
            && self.baseline_counts < full)
        {
            return Err(invalid(
                "baseline_counts",
                format!("must lie in [0, {full}), got {}", self.baseline_counts),
            ));
        }
        positive("peak_counts", self.peak_counts)?;
        if self.baseline_counts + self.peak_counts > full {
            return Err(invalid(
                "peak_counts",
                format!(
                    "baseline {} + peak {} exceeds the ADC full scale {full}",
                    self.baseline_counts, self.peak_counts
                ),
            ));
        }
        for (f, v, max) in [
            ("taxel_gain_spread", self.taxel_gain_spread, 1.0),
            ("tap_gain_jitter", self.tap_gain_jitter, 0.5),
        ] {
            if !(v.is_finite() && (0.0..max).contains(&v)) {
                return Err(invalid(f, format!("must lie in [0, {max}), got {v}")));
            }
        }
        non_negative("noise_counts", self.noise_counts)?;
        non_negative("position_jitter_mm", self.position_jitter_mm)?;
        non_negative("depth_jitter_mm", self.depth_jitter_mm)?;
        non_negative("onset_jitter_s", self.onset_jitter_s)?;
        non_negative("mount_jitter_mm", self.mount_jitter_mm)?;
        non_negative("mount_depth_jitter_mm", self.mount_depth_jitter_mm)?;
        non_negative("session_gain_drift", self.session_gain_drift)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimError;

    fn field_of(p: &TapperSimParams) -> String {
        match p.check() {
            Err(SimError::InvalidParam { field, .. }) => field,
            other => panic!("expected InvalidParam, got {other:?}"),
        }
    }

    #[test]
    fn defaults_are_valid_and_layout_is_twelve_taxels_about_4mm_apart() {
        TapperSimParams::default().check().unwrap();
        TapperSimParams::rl_1d().check().unwrap();
        let t = default_taxels();
        assert_eq!(t.len(), 12);
        for (k, a) in t.iter().enumerate() {
            let nearest = t
                .iter()
                .enumerate()
                .filter(|&(j, _)| j != k)
                .map(|(_, b)| ((a.u_mm - b.u_mm).powi(2) + (a.v_mm - b.v_mm).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            assert!((3.9..=4.1).contains(&nearest), "taxel {k}: {nearest}");
        }
        assert!(t.windows(2).all(|w| w[0].u_mm <= w[1].u_mm), "base to tip");
    }

    #[test]
    fn bad_fields_are_named() {
        let mut p = TapperSimParams::default();
        p.rod_diameters_mm[2] = -8.0;
        assert_eq!(field_of(&p), "rod_diameters_mm[2]");
        let p = TapperSimParams {
            taxels: vec![],
            ..Default::default()
        };
        assert_eq!(field_of(&p), "taxels");
        let p = TapperSimParams {
            surround_weight: 0.5,
            ..Default::default()
        };
        assert_eq!(field_of(&p), "surround_weight");
        for kappa in [-0.01, 0.09, f64::NAN] {
            let p = TapperSimParams {
                bulge_weight: kappa,
                ..Default::default()
            };
            assert_eq!(field_of(&p), "bulge_weight");
        }
        let p = TapperSimParams {
            peak_counts: 250.0,
            ..Default::default()
        };
        assert_eq!(field_of(&p), "peak_counts");
        let p = TapperSimParams {
            y_range_mm: Some(7.0),
            ..Default::default()
        };
        assert_eq!(field_of(&p), "y_range_mm");
    }
}
