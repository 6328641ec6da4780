//! The precomputed physics of the tapper simulator: fingertip and rod profiles,
//! the contact pressure field, taxel receptive fields, the tap time course and
//! the read-out chain. Equation numbers (S1)-(S9) refer to `docs/simulators.md`.

use abp_core::stream_rng;
use rand::RngExt;
use rand_distr::StandardNormal;

use super::TapperSimParams;
use super::params::MAX_DEPTH_LEVELS;
use crate::Result;

/// Seed-stream key of the fixed per-taxel gains and baselines (the sensor's identity).
const SENSOR_KEY: u64 = 0x5E45_0000;

/// Fine time step of the continuous-time sensor dynamics, s.
const FINE_DT_S: f64 = 1e-3;

/// Entries of the tabulated cross-pad integrals (linear interpolation in between).
const TABLE_SIZE: usize = 2048;

/// The precomputed tapper physics; shareable between sessions (read-only).
#[derive(Debug, Clone)]
pub struct TapperModel {
    params: TapperSimParams,
    /// Grid coordinates along the fingertip, mm.
    u: Vec<f64>,
    /// Fingertip rise `s_F(u)` at each `u`, mm (S1).
    rise_u: Vec<f64>,
    /// Along-pad receptive-field factors times the grid step: centre
    /// `h G_c(u_i - u_k)` at `2 (i K + k)`, surround `h eta G_s(u_i - u_k)` at `2 (i K + k) + 1` (S4).
    field_u: Vec<f64>,
    /// Column (distinct `v`) of each taxel.
    column: Vec<usize>,
    /// Number of distinct taxel columns.
    columns: usize,
    /// Cross-pad integrals `I(b) = int p(b - s_W(v)) G(v - v_c) dv` tabulated on
    /// `b = t * table_step`: centre at `2 (t C + c)`, surround at `2 (t C + c) + 1` (S4).
    table: Vec<f64>,
    /// Spacing of `table` in `b`, mm.
    table_step: f64,
    /// Cross-pad pressure integrals `int p(b - s_W(v)) dv` on the same `b` grid (the
    /// displaced volume that bulges the rest of the skin outwards).
    volume_table: Vec<f64>,
    /// Fixed gain `g_k` times the overall scale (counts per unit pressure).
    gain: Vec<f64>,
    /// Fixed resting reading per taxel, counts.
    baseline: Vec<f64>,
}

/// Rod surface drop `s_R(w) = R - sqrt(R^2 - w^2)` at horizontal offset `w` (S1);
/// `None` beyond the rod's silhouette.
fn rod_drop(radius: f64, w: f64) -> Option<f64> {
    let q = radius * radius - w * w;
    (q > 0.0).then(|| radius - q.sqrt())
}

impl TapperModel {
    /// Checks `params` and precomputes the physics; `seed` fixes the sensor's
    /// per-taxel gains and baselines (the same in every session).
    pub fn new(params: &TapperSimParams, seed: u64) -> Result<Self> {
        params.check()?;
        let p = params;
        let h = p.grid_step_mm;
        let r_max = p.rod_diameters_mm.iter().copied().fold(0.0, f64::max) / 2.0;
        // Every contact centre u_c = x - centre_x for x in the workspace, plus the rod silhouette.
        let u_lo = -p.centre_x_mm - r_max - 1.0;
        let u_hi = p.x_range_mm - p.centre_x_mm + r_max + 1.0;
        let nu = ((u_hi - u_lo) / h).ceil() as usize + 1;
        let u: Vec<f64> = (0..nu).map(|i| u_lo + i as f64 * h).collect();
        let half_len = 0.5 * p.fingertip_length_mm;
        let rise_u = u
            .iter()
            .map(|&u| {
                let beyond = (u.abs() - half_len).max(0.0);
                u * u / (2.0 * p.length_radius_mm) + beyond * beyond / (2.0 * p.edge_radius_mm)
            })
            .collect();
        let k_n = p.taxels.len();
        let (sc, ss, eta) = (p.rf_sigma_mm, p.surround_sigma_mm, p.surround_weight);
        let gauss = |d: f64, s: f64| (-d * d / (2.0 * s * s)).exp();
        let mut field_u = vec![0.0; 2 * nu * k_n];
        for (i, &ui) in u.iter().enumerate() {
            for (k, t) in p.taxels.iter().enumerate() {
                field_u[2 * (i * k_n + k)] = h * gauss(ui - t.u_mm, sc);
                field_u[2 * (i * k_n + k) + 1] = h * eta * gauss(ui - t.u_mm, ss);
            }
        }
        // Distinct taxel columns (v values) and the cross-pad integral tables.
        let mut col_v: Vec<f64> = Vec::new();
        let column = p
            .taxels
            .iter()
            .map(|t| {
                col_v.iter().position(|&v| v == t.v_mm).unwrap_or_else(|| {
                    col_v.push(t.v_mm);
                    col_v.len() - 1
                })
            })
            .collect();
        let columns = col_v.len();
        // b never exceeds the deepest indentation: D0 plus the jitter and mounting tails.
        let b_max = p.depth_at_y0_mm
            + 1.0
            + 8.0 * (p.depth_jitter_mm + p.mount_jitter_mm + p.mount_depth_jitter_mm);
        let table_step = b_max / (TABLE_SIZE - 1) as f64;
        let half_w = 0.5 * p.fingertip_width_mm;
        let nv = (2.0 * half_w / h).ceil() as usize + 1;
        let hv = 2.0 * half_w / (nv - 1) as f64;
        let d_s = p.saturation_depth_mm;
        let mut table = vec![0.0; 2 * TABLE_SIZE * columns];
        let mut volume_table = vec![0.0; TABLE_SIZE];
        for t in 1..TABLE_SIZE {
            let b = t as f64 * table_step;
            for j in 0..nv {
                let v = -half_w + j as f64 * hv;
                let pen = b - v * v / (2.0 * p.width_radius_mm);
                if pen <= 0.0 {
                    continue;
                }
                // Trapezoid weights at the pad edges.
                let wv = if j == 0 || j == nv - 1 { 0.5 * hv } else { hv };
                let pr = wv * pen / (1.0 + pen / d_s);
                volume_table[t] += pr;
                for (c, &vc) in col_v.iter().enumerate() {
                    table[2 * (t * columns + c)] += pr * gauss(v - vc, sc);
                    table[2 * (t * columns + c) + 1] += pr * gauss(v - vc, ss);
                }
            }
        }
        let mut rng = stream_rng(seed, &[SENSOR_KEY]);
        let mut gain: Vec<f64> = (0..k_n)
            .map(|_| (p.taxel_gain_spread * rng.sample::<f64, _>(StandardNormal)).exp())
            .collect();
        let baseline = (0..k_n)
            .map(|_| {
                let jitter = 0.25 * p.baseline_counts * (rng.random::<f64>() - 0.5);
                (p.baseline_counts + jitter).max(0.0)
            })
            .collect();
        let mut model = Self {
            params: p.clone(),
            u,
            rise_u,
            field_u,
            column,
            columns,
            table,
            table_step,
            volume_table,
            gain: vec![1.0; k_n],
            baseline,
        };
        // Scale so the strongest taxel of the reference contact (largest rod, centred, y = 0,
        // unit gains) reads `peak_counts` at the peak of its time course (S7).
        let mut levels = vec![0.0; p.depth_levels * k_n];
        model.pressure_levels(0.0, p.depth_at_y0_mm, r_max, &mut levels);
        let mut peaks = vec![0.0; k_n];
        model.peak_courses(p.depth_at_y0_mm, &levels, &mut peaks);
        let peak = peaks.iter().copied().fold(0.0, f64::max);
        let scale = if peak > 0.0 {
            p.peak_counts / peak
        } else {
            0.0
        };
        gain.iter_mut().for_each(|g| *g *= scale);
        model.gain = gain;
        Ok(model)
    }

    /// The parameters.
    pub fn params(&self) -> &TapperSimParams {
        &self.params
    }

    /// Number of taxels (channels).
    pub fn taxels(&self) -> usize {
        self.params.taxels.len()
    }

    /// Indentation `D = D0 - y` at the closest point for vertical position `y` (S2).
    pub fn depth_at(&self, y_mm: f64) -> f64 {
        self.params.depth_at_y0_mm - y_mm
    }

    /// Number of indentation levels the time course is interpolated from.
    pub fn levels(&self) -> usize {
        self.params.depth_levels
    }

    /// Static pressure read by each taxel (before gains) at `M` indentation levels
    /// `delta_m = (m + 1) D / M` of a rod of radius `radius` whose closest point is at
    /// `u_c` along the fingertip, for a tap of maximum indentation `depth` (S3)-(S4):
    /// `A_k(delta) = int int p(pen(u, v)) w_k(u, v) du dv`,
    /// `pen = delta - s_F(u) - s_W(v) - s_R(u - u_c)`, `p(pen) = pen / (1 + pen / d_s)`.
    ///
    /// The Gaussian fields are separable, so the `v` integral depends on `u` only
    /// through `b(u) = delta - s_F(u) - s_R(u - u_c)`: it is tabulated once per taxel
    /// column (`TABLE_SIZE` entries, linear interpolation) and the `u` integral is a
    /// sum over the grid of step `grid_step_mm`.
    ///
    /// `out[m * K + k]` receives `A_k(delta_m)`; `out.len() == M * K`.
    pub fn pressure_levels(&self, u_c: f64, depth: f64, radius: f64, out: &mut [f64]) {
        out.fill(0.0);
        if depth <= 0.0 {
            return;
        }
        let k_n = self.taxels();
        let c_n = self.columns;
        let m_n = self.levels();
        let step = depth / m_n as f64;
        let h = self.params.grid_step_mm;
        let u0 = self.u[0];
        let i_lo = (((u_c - radius - u0) / h).floor().max(0.0)) as usize;
        let i_hi = ((((u_c + radius - u0) / h).ceil()) as usize + 1).min(self.u.len());
        let last = (self.table.len() / (2 * c_n)) - 1;
        let bulge = self.params.bulge_weight;
        let mut volume = [0.0f64; MAX_DEPTH_LEVELS];
        for i in i_lo..i_hi {
            let Some(drop) = rod_drop(radius, self.u[i] - u_c) else {
                continue;
            };
            let base_full = depth - self.rise_u[i] - drop;
            if base_full <= 0.0 {
                continue;
            }
            let fu = &self.field_u[2 * i * k_n..2 * (i + 1) * k_n];
            // Level m indents base_full - (M - 1 - m) * step along this line of the pad.
            let first = (m_n - 1).saturating_sub((base_full / step).ceil() as usize - 1);
            for m in first..m_n {
                let b = base_full - (m_n - 1 - m) as f64 * step;
                if b <= 0.0 {
                    continue;
                }
                let pos = b / self.table_step;
                let t = (pos.floor() as usize).min(last - 1);
                let f = (pos - t as f64).min(1.0);
                let (lo, hi) = (
                    &self.table[2 * t * c_n..2 * (t + 1) * c_n],
                    &self.table[2 * (t + 1) * c_n..2 * (t + 2) * c_n],
                );
                if bulge > 0.0 {
                    let (vl, vh) = (self.volume_table[t], self.volume_table[t + 1]);
                    volume[m] += h * (vl + f * (vh - vl));
                }
                let row = &mut out[m * k_n..(m + 1) * k_n];
                for (k, o) in row.iter_mut().enumerate() {
                    let c = self.column[k];
                    let centre = lo[2 * c] + f * (hi[2 * c] - lo[2 * c]);
                    let surround = lo[2 * c + 1] + f * (hi[2 * c + 1] - lo[2 * c + 1]);
                    *o += fu[2 * k] * centre - fu[2 * k + 1] * surround;
                }
            }
        }
        if bulge > 0.0 {
            for m in 0..m_n {
                for o in &mut out[m * k_n..(m + 1) * k_n] {
                    *o -= bulge * volume[m];
                }
            }
        }
    }

    /// Indentation at the closest point at time `t` of a tap of maximum indentation
    /// `depth` (S5): the fingertip moves at `v_tap`, reaches the bottom at `t_b`,
    /// dwells `hold_s`, and leaves.
    pub fn indentation(&self, depth: f64, t: f64) -> f64 {
        let p = &self.params;
        let off = (p.bottom_time_s - t)
            .max(t - p.bottom_time_s - p.hold_s)
            .max(0.0);
        (depth - p.tap_speed_mm_s * off).max(0.0)
    }

    /// `A_k(delta)` by linear interpolation of `levels` (with `A_k(0) = 0`), into `out`.
    fn interpolate(&self, depth: f64, delta: f64, levels: &[f64], out: &mut [f64]) {
        let k_n = out.len();
        let m_n = self.levels();
        let pos = delta / depth * m_n as f64; // in (0, M]
        let hi = (pos.ceil() as usize).clamp(1, m_n);
        let frac = pos - (hi - 1) as f64;
        let upper = &levels[(hi - 1) * k_n..hi * k_n];
        if hi == 1 {
            for (o, &u) in out.iter_mut().zip(upper) {
                *o = frac * u;
            }
        } else {
            let lower = &levels[(hi - 2) * k_n..(hi - 1) * k_n];
            for ((o, &u), &l) in out.iter_mut().zip(upper).zip(lower) {
                *o = l + frac * (u - l);
            }
        }
    }

    /// The taxel time courses (S6): `A_k(delta(t))` through two first-order low-pass
    /// stages of time constant `tau_s` (1 ms steps), sampled at `phase + j / f_s`.
    ///
    /// `levels` is the output of [`pressure_levels`](Self::pressure_levels) for this
    /// `depth`; `out[j * K + k]` receives the course of taxel `k` at sample `j`
    /// (`out.len() == samples * K`); `scratch` holds `3 K` values.
    pub fn taxel_courses(
        &self,
        depth: f64,
        phase: f64,
        levels: &[f64],
        out: &mut [f64],
        scratch: &mut [f64],
    ) {
        let p = &self.params;
        let k_n = self.taxels();
        let a = (-FINE_DT_S / p.sensor_time_constant_s).exp();
        let (y1, rest) = scratch.split_at_mut(k_n);
        let (y2, f) = rest.split_at_mut(k_n);
        y1.fill(0.0);
        y2.fill(0.0);
        let contact_end = p.bottom_time_s + p.hold_s + depth / p.tap_speed_mm_s;
        let contact_start = p.bottom_time_s - depth / p.tap_speed_mm_s;
        let mut step = 0usize; // fine steps taken; time = step * dt
        for j in 0..p.samples {
            let tj = phase + j as f64 / p.sample_rate_hz;
            let target = ((tj / FINE_DT_S) + 1e-9).floor() as usize;
            let t_now = step as f64 * FINE_DT_S;
            if depth > 0.0 && t_now <= contact_end && tj >= contact_start {
                while step < target {
                    let delta = self.indentation(depth, step as f64 * FINE_DT_S);
                    if delta > 0.0 {
                        self.interpolate(depth, delta, levels, f);
                    } else {
                        f.fill(0.0);
                    }
                    for k in 0..k_n {
                        y1[k] = a * y1[k] + (1.0 - a) * f[k];
                        y2[k] = a * y2[k] + (1.0 - a) * y1[k];
                    }
                    step += 1;
                }
            } else if target > step {
                // No input over the interval: closed form of the two stages.
                let n = (target - step) as f64;
                let an = a.powf(n);
                for k in 0..k_n {
                    y2[k] = an * (y2[k] + n * (1.0 - a) * y1[k]);
                    y1[k] *= an;
                }
                step = target;
            }
            out[j * k_n..(j + 1) * k_n].copy_from_slice(y2);
        }
    }

    /// Noise-free peak reading per taxel (counts above baseline) for a rod of diameter
    /// `diameter_mm` at robot position `(x, y)`: the maximum of each taxel's time
    /// course (fine time grid) times its fixed gain.
    pub fn peak_counts_at(&self, x_mm: f64, y_mm: f64, diameter_mm: f64, out: &mut [f64]) {
        let depth = self.depth_at(y_mm);
        let k_n = self.taxels();
        let mut levels = vec![0.0; self.levels() * k_n];
        self.pressure_levels(
            x_mm - self.params.centre_x_mm,
            depth,
            diameter_mm / 2.0,
            &mut levels,
        );
        self.peak_courses(depth, &levels, out);
        for (o, g) in out.iter_mut().zip(&self.gain) {
            *o *= g;
        }
    }

    /// Peak of each taxel's low-passed time course (fine grid), before gains.
    fn peak_courses(&self, depth: f64, levels: &[f64], out: &mut [f64]) {
        let p = &self.params;
        let k_n = out.len();
        out.fill(0.0);
        if depth <= 0.0 {
            return;
        }
        let a = (-FINE_DT_S / p.sensor_time_constant_s).exp();
        let mut y1 = vec![0.0; k_n];
        let mut y2 = vec![0.0; k_n];
        let mut f = vec![0.0; k_n];
        let end =
            p.bottom_time_s + p.hold_s + depth / p.tap_speed_mm_s + 5.0 * p.sensor_time_constant_s;
        for s in 0..(end / FINE_DT_S).ceil() as usize {
            let delta = self.indentation(depth, s as f64 * FINE_DT_S);
            if delta > 0.0 {
                self.interpolate(depth, delta, levels, &mut f);
            } else {
                f.fill(0.0);
            }
            for k in 0..k_n {
                y1[k] = a * y1[k] + (1.0 - a) * f[k];
                y2[k] = a * y2[k] + (1.0 - a) * y1[k];
                out[k] = out[k].max(y2[k]);
            }
        }
    }

    /// Fixed per-taxel gains (counts per unit static pressure).
    pub fn gains(&self) -> &[f64] {
        &self.gain
    }

    /// Fixed per-taxel resting readings, counts.
    pub fn baselines(&self) -> &[f64] {
        &self.baseline
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rod_drop_is_a_circle() {
        assert_eq!(rod_drop(2.0, 0.0), Some(0.0));
        assert!((rod_drop(5.0, 3.0).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(rod_drop(2.0, 2.5), None);
    }

    #[test]
    fn reference_contact_reads_peak_counts() {
        let p = TapperSimParams {
            taxel_gain_spread: 0.0,
            ..Default::default()
        };
        let m = TapperModel::new(&p, 1).unwrap();
        let mut out = vec![0.0; 12];
        m.peak_counts_at(p.centre_x_mm, 0.0, 12.0, &mut out);
        let max = out.iter().copied().fold(0.0, f64::max);
        assert!((max - p.peak_counts).abs() < 1e-9 * p.peak_counts, "{max}");
    }

    fn peaks(p: &TapperSimParams, x: f64, y: f64, d: f64) -> Vec<f64> {
        let m = TapperModel::new(p, 1).unwrap();
        let mut out = vec![0.0; m.taxels()];
        m.peak_counts_at(x, y, d, &mut out);
        out
    }

    #[test]
    fn grid_and_depth_levels_are_converged() {
        let base = TapperSimParams::default();
        let fine_grid = TapperSimParams {
            grid_step_mm: base.grid_step_mm / 2.0,
            ..base.clone()
        };
        let fine_levels = TapperSimParams {
            depth_levels: 64,
            ..base.clone()
        };
        for (x, y, d) in [(10.0, 0.0, 12.0), (3.0, 2.0, 4.0), (17.5, 3.6, 8.0)] {
            let a = peaks(&base, x, y, d);
            let scale = a.iter().copied().fold(0.0, f64::max);
            for (name, other) in [("grid", &fine_grid), ("levels", &fine_levels)] {
                let b = peaks(other, x, y, d);
                for (va, vb) in a.iter().zip(&b) {
                    assert!(
                        (va - vb).abs() < 0.01 * scale,
                        "{name} ({x}, {y}, {d}): {va} vs {vb} of {scale}"
                    );
                }
            }
        }
    }

    #[test]
    fn time_course_rises_then_decays() {
        let m = TapperModel::new(&TapperSimParams::default(), 1).unwrap();
        let k_n = m.taxels();
        let mut levels = vec![0.0; m.levels() * k_n];
        m.pressure_levels(0.0, 4.0, 3.0, &mut levels);
        // Deeper levels press harder on the central taxel.
        let centre = 5;
        assert!((1..m.levels()).all(|l| levels[l * k_n + centre] > levels[(l - 1) * k_n + centre]));
        let mut course = vec![0.0; 50 * k_n];
        let mut scratch = vec![0.0; 3 * k_n];
        m.taxel_courses(4.0, 0.0, &levels, &mut course, &mut scratch);
        let c: Vec<f64> = (0..50).map(|j| course[j * k_n + centre]).collect();
        let pmax = c.iter().copied().fold(0.0, f64::max);
        let full = levels[(m.levels() - 1) * k_n + centre];
        // Rises to 80 % of its maximum within 0.2 s, holds near the full static value.
        let rise = c.iter().position(|&v| v >= 0.8 * pmax).unwrap();
        assert!(rise <= 10, "rise at sample {rise}");
        assert!(pmax > 0.9 * full && pmax <= full, "{pmax} vs {full}");
        // Decays within 0.2 s of the release.
        let p = m.params();
        let release = p.bottom_time_s + p.hold_s + 4.0 / p.tap_speed_mm_s;
        let after = ((release + 0.2) * p.sample_rate_hz).ceil() as usize;
        assert!(c[after] < 0.01 * full, "{}", c[after]);
        assert!(c[0] < 0.01 * full && c[49] < 1e-3 * full);
        // The closed-form skip agrees with stepping: a course sampled with a phase
        // equal to whole fine steps matches the same course shifted.
        let mut shifted = vec![0.0; 50 * k_n];
        m.taxel_courses(4.0, 0.02, &levels, &mut shifted, &mut scratch);
        for j in 0..49 {
            let (a, b) = (shifted[j * k_n + centre], course[(j + 1) * k_n + centre]);
            assert!((a - b).abs() <= 1e-9 * full, "sample {j}: {a} vs {b}");
        }
    }
}
