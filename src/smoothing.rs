//! Integrated-random-walk smoothing (IRWSM) for derivative estimation [P §4.1]
//! (docs/method.md §8).
//!
//! The position is modelled as level T and slope S in sample units,
//! `T_k = T_{k−1} + S_{k−1}`, `S_k = S_{k−1} + ϖ`, observed with white noise; the noise
//! variance ratio NVR = var(ϖ)/var(ξ) is found by maximising the concentrated likelihood
//! (prediction-error decomposition) over log10 NVR, then a Kalman filter with an exact
//! diffuse start and a Rauch–Tung–Striebel smoother give the level and the slope. Applied
//! twice (position → velocity → acceleration), it replaces the Butterworth filter and the
//! central differences of IDIM-LS with derivatives whose bandwidth the data choose.
//!
//! Far from the ends the smoother is the zero-phase filter
//! `G(f) = NVR / (NVR + 16 sin⁴(π f Ts))` (eq. S23), reported as its 50 % frequency.
//!
//! Alignment: the slope state `S_k = T_{k+1} − T_k` is a forward difference and leads by
//! half a sample. [`SlopeAlignment::Centred`] averages neighbouring slopes, which centres
//! it (`(T_{k+1} − T_{k−1})/2`); see docs/method.md, "What the real data showed", item 5.
//! [`SlopeAlignment::Zoh`] (the default) matches a zero-order-hold loop: the torque τ(k)
//! acts over [t_k, t_k+1), where the exact equation is the interval mean,
//! `τ(k) = M·(v(k+1) − v(k))/Ts + Fv·(q(k+1) − q(k))/Ts + …`: the velocity is the forward
//! slope and the acceleration the forward slope of the centred velocity, both half a sample
//! ahead. On noise-free data it removes the ±2–3 % friction bias of the other two (README).
//!
//! References: P. C. Young, *Recursive Estimation and Time-Series Analysis* (2011), ch. 5;
//! CAPTAIN toolbox `irwsm`/`irwsmopt`.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::optimize::brent_bounded;
use crate::signal::sample_slope_fourth_order;

/// Bounds and tolerance of the NVR search, in log10 of the NVR in sample units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NvrSearch {
    pub log10_min: f64,
    pub log10_max: f64,
    pub tolerance: f64,
}

impl NvrSearch {
    /// NVR from 1e-12 to 1e2, to 1e-3 in log10.
    pub const DEFAULT: NvrSearch = NvrSearch {
        log10_min: -12.0,
        log10_max: 2.0,
        tolerance: 1e-3,
    };
}

impl Default for NvrSearch {
    fn default() -> Self {
        Self::DEFAULT
    }
}

crate::choice_enum! {
    /// How the IRW slopes are aligned in time.
    pub enum SlopeAlignment default Zoh {
        /// The slope state as the model gives it (leads by half a sample; the paper).
        Forward = "forward",
        /// Averaged with the previous slope: centred on the sample.
        Centred = "centred" | "centered",
        /// Aligned with a zero-order-hold torque, which acts over [t_k, t_k+1): the velocity is
        /// the forward slope (the interval's mean velocity) and the acceleration the forward
        /// slope of the centred velocity (the interval's mean acceleration); both lead by half
        /// a sample.
        Zoh = "zoh",
        /// As `zoh`, with the velocity at the samples, whose forward slope is the acceleration,
        /// of fourth order (the five-point difference) instead of the centred average, which
        /// loses 1 % of the band at 40 Hz (docs/model.md, "The ripple's bias").
        Zoh4 = "zoh4",
    }
}

impl SlopeAlignment {
    /// True for the alignments of a zero-order-hold torque (`zoh`, `zoh4`): the velocity and
    /// the acceleration are the interval's means, the position its midpoint.
    pub fn is_zoh(self) -> bool {
        matches!(self, SlopeAlignment::Zoh | SlopeAlignment::Zoh4)
    }
}

/// One IRWSM pass: the ML noise variance ratio and the smoothed level and slope.
#[derive(Debug, Clone)]
pub struct IrwFit {
    /// NVR in sample units.
    pub nvr: f64,
    /// Concentrated −2 log-likelihood at the optimum (up to a constant).
    pub neg2_log_lik: f64,
    /// Kalman-filter passes used by the search.
    pub evaluations: usize,
    /// True if the optimum lies on a bound of the search.
    pub on_bound: bool,
    /// Smoothed level, in the data's units.
    pub level: Vec<f64>,
    /// Smoothed slope, in the data's units per second, aligned as asked.
    pub slope: Vec<f64>,
}

/// Summary of one pass for reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IrwPassSummary {
    pub nvr_sample: f64,
    /// NVR in the paper's Δt-scaled units: NVR_sample / Ts² (eq. S18).
    pub nvr_si: f64,
    pub f50_hz: f64,
    pub evaluations: usize,
    pub on_bound: bool,
}

impl IrwFit {
    /// Report summary.
    pub fn summary(&self, ts: f64) -> IrwPassSummary {
        IrwPassSummary {
            nvr_sample: self.nvr,
            nvr_si: self.nvr / (ts * ts),
            f50_hz: irw_f50(self.nvr, ts),
            evaluations: self.evaluations,
            on_bound: self.on_bound,
        }
    }
}

/// Frequency response of the IRW fixed-interval smoother far from the ends (eq. S23).
pub fn irw_gain(nvr: f64, f_ts: f64) -> f64 {
    let s = (std::f64::consts::PI * f_ts).sin();
    nvr / (nvr + 16.0 * s.powi(4))
}

/// 50 % frequency of the IRW smoother, Hz (Nyquist when the NVR passes everything).
pub fn irw_f50(nvr: f64, ts: f64) -> f64 {
    let x = (nvr / 16.0).powf(0.25);
    if x >= 1.0 {
        0.5 / ts
    } else {
        x.asin() / (std::f64::consts::PI * ts)
    }
}

/// IRW smoothing of `x` (sampled every `ts`) with the NVR chosen by maximum likelihood.
pub fn irw_smoother(
    x: &[f64],
    ts: f64,
    search: &NvrSearch,
    alignment: SlopeAlignment,
) -> Result<IrwFit> {
    let (y, mean, sd) = standardise(x)?;
    let (log10_nvr, evaluations, on_bound) = optimise_log10_nvr(&y, search);
    let nvr = 10f64.powf(log10_nvr);
    let (neg2_log_lik, level, slope) = smooth_standardised(&y, mean, sd, ts, nvr, alignment);
    Ok(IrwFit {
        nvr,
        neg2_log_lik,
        evaluations,
        on_bound,
        level,
        slope,
    })
}

/// IRW smoothing of `x` with a given NVR (sample units): level and slope per second.
pub fn irw_smooth_with_nvr(
    x: &[f64],
    ts: f64,
    nvr: f64,
    alignment: SlopeAlignment,
) -> Result<(Vec<f64>, Vec<f64>)> {
    if !(nvr > 0.0 && nvr.is_finite()) {
        return Err(Error::setting(
            "nvr",
            format!("the noise variance ratio must be positive, found {nvr}"),
        ));
    }
    let (y, mean, sd) = standardise(x)?;
    let (_, level, slope) = smooth_standardised(&y, mean, sd, ts, nvr, alignment);
    Ok((level, slope))
}

/// (x − mean)/std with its mean and std; the smoother needs ten samples and a spread.
fn standardise(x: &[f64]) -> Result<(Vec<f64>, f64, f64)> {
    let n = x.len();
    if n < 10 {
        return Err(Error::TooShort {
            stage: "IRW smoothing",
            found: n,
            needed: 10,
        });
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
    if !(sd > 0.0 && sd.is_finite()) {
        return Err(Error::NonFinite {
            stage: "IRW smoothing",
            what: "the signal is constant (zero spread): no derivative to estimate".into(),
        });
    }
    Ok((x.iter().map(|v| (v - mean) / sd).collect(), mean, sd))
}

fn smooth_standardised(
    y: &[f64],
    mean: f64,
    sd: f64,
    ts: f64,
    nvr: f64,
    alignment: SlopeAlignment,
) -> (f64, Vec<f64>, Vec<f64>) {
    let mut pass = KalmanPass::new(y.len());
    let neg2_log_lik = pass.filter(y, nvr);
    let (level_std, slope_std) = pass.smooth();
    let level = level_std.iter().map(|t| sd * t + mean).collect();
    let forward: Vec<f64> = slope_std.iter().map(|s| sd * s / ts).collect();
    // One pass: the ZOH alignment of a slope is the forward one (the interval's mean).
    let slope = match alignment {
        SlopeAlignment::Forward | SlopeAlignment::Zoh | SlopeAlignment::Zoh4 => forward,
        SlopeAlignment::Centred => centre(&forward),
    };
    (neg2_log_lik, level, slope)
}

/// Averages each slope with the previous one (first sample kept): a half-sample delay.
fn centre(forward: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(forward.len());
    out.push(forward[0]);
    out.extend(forward.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    out
}

/// Coarse scan over integer log10 NVR, then Brent on the bracketing interval.
fn optimise_log10_nvr(y: &[f64], search: &NvrSearch) -> (f64, usize, bool) {
    let mut objective = |lambda: f64| kalman_filter(y, 10f64.powf(lambda), &mut LikelihoodOnly);
    let steps = (search.log10_max - search.log10_min).round().max(1.0) as usize;
    let grid: Vec<f64> = (0..=steps)
        .map(|i| search.log10_min + (search.log10_max - search.log10_min) * i as f64 / steps as f64)
        .collect();
    // The scan's points are independent: evaluated side by side, SCAN_LANES to a pass over
    // the data and the passes on both cores (the same numbers).
    let values: Vec<f64> = grid
        .par_chunks(SCAN_LANES)
        .map(|chunk| scan_likelihoods(y, chunk))
        .collect::<Vec<_>>()
        .concat();
    let best = values
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i);
    // The scan's best point on a bound, and the objective rising just inside it: the
    // optimum is the bound (J is unimodal over the scan), no need for Brent to walk there.
    let at_bound = best == 0 || best == steps;
    if at_bound {
        let inside = if best == 0 {
            grid[0] + search.tolerance
        } else {
            grid[steps] - search.tolerance
        };
        if objective(inside) >= values[best] {
            return (grid[best], grid.len() + 1, true);
        }
    }
    let lo = grid[best.saturating_sub(1)];
    let hi = grid[(best + 1).min(steps)];
    let min = brent_bounded(&mut objective, lo, hi, search.tolerance);
    let x = if values[best] < min.value {
        grid[best]
    } else {
        min.x
    };
    let on_bound = (x - search.log10_min).abs() < 2.0 * search.tolerance
        || (search.log10_max - x).abs() < 2.0 * search.tolerance;
    (
        x,
        grid.len() + usize::from(at_bound) + min.evaluations,
        on_bound,
    )
}

/// What a forward Kalman pass keeps of each step: nothing for a likelihood evaluation, every
/// state and covariance for the smoother.
trait PassRecord {
    fn record(&mut self, k: usize, step: &FilterStep);
}

/// One step of the forward pass: predicted and filtered state and covariance.
struct FilterStep {
    xp: [f64; 2],
    xf: [f64; 2],
    pp: [f64; 3],
    pf: [f64; 3],
}

/// The likelihood alone: the NVR search evaluates it dozens of times and needs no states.
struct LikelihoodOnly;

impl PassRecord for LikelihoodOnly {
    #[inline(always)]
    fn record(&mut self, _: usize, _: &FilterStep) {}
}

/// Runs the filter with an exact diffuse start (eq. S19–S20); returns the concentrated
/// −2 log-likelihood (eq. S21).
fn kalman_filter(y: &[f64], nvr: f64, out: &mut impl PassRecord) -> f64 {
    kalman_lanes(y, [nvr], [out])[0]
}

/// NVR scan points evaluated in one pass over the data ([`kalman_lanes`]).
const SCAN_LANES: usize = 4;

/// The −2 log-likelihood at each log10 NVR of `chunk` (at most [`SCAN_LANES`]).
fn scan_likelihoods(y: &[f64], chunk: &[f64]) -> Vec<f64> {
    let nvr = |i: usize| 10f64.powf(chunk[i]);
    match chunk.len() {
        1 => likelihoods(y, [nvr(0)]).to_vec(),
        2 => likelihoods(y, [nvr(0), nvr(1)]).to_vec(),
        3 => likelihoods(y, [nvr(0), nvr(1), nvr(2)]).to_vec(),
        _ => likelihoods(y, std::array::from_fn::<_, SCAN_LANES, _>(nvr)).to_vec(),
    }
}

/// The likelihoods alone of `L` filter passes ([`kalman_lanes`]).
fn likelihoods<const L: usize>(y: &[f64], nvr: [f64; L]) -> [f64; L] {
    let mut nothing = [(); L].map(|_| LikelihoodOnly);
    kalman_lanes(y, nvr, nothing.each_mut())
}

/// [`kalman_filter`] for `L` NVRs in one pass over `y`, lane `l` recorded by `out[l]`.
///
/// Each lane is the same arithmetic in the same order as a pass of its own, so the same
/// numbers to the bit; but one pass is a chain of dependent operations that leaves the
/// processor waiting, and the lanes' chains fill those waits (the NVR scan runs four).
/// Once a lane's predicted covariance stops changing (to the last bit) it is in its steady
/// state: its gains and ln f are then reused instead of recomputed.
fn kalman_lanes<const L: usize, R: PassRecord>(
    y: &[f64],
    nvr: [f64; L],
    out: [&mut R; L],
) -> [f64; L] {
    let n = y.len();
    let mut xf = [[y[1], y[1] - y[0]]; L];
    let mut pf: [[f64; 3]; L] = std::array::from_fn(|l| [1.0, 1.0, 2.0 + nvr[l]]);
    let mut pp_prev = [[0.0; 3]; L];
    for l in 0..L {
        out[l].record(
            1,
            &FilterStep {
                xp: [0.0; 2],
                xf: xf[l],
                pp: pp_prev[l],
                pf: pf[l],
            },
        );
    }
    let (mut sum_e2_f, mut sum_ln_f) = ([0.0; L], [0.0; L]);
    let mut steady: [Option<(f64, f64, f64, f64)>; L] = [None; L]; // (k0, k1, f, ln f)
    for (k, &yk) in y.iter().enumerate().skip(2) {
        for l in 0..L {
            let [t, s] = xf[l];
            let xp = [t + s, s];
            let e = yk - xp[0];
            let (k0, k1, f, ln_f) = match steady[l] {
                Some(g) => g,
                None => {
                    // Predict: F = [[1, 1], [0, 1]], Q = NVR·G Gᵀ with G = [0, 1]ᵀ.
                    let [p00, p01, p11] = pf[l];
                    let pp = [p00 + 2.0 * p01 + p11, p01 + p11, p11 + nvr[l]];
                    let f = 1.0 + pp[0];
                    let (k0, k1) = (pp[0] / f, pp[1] / f);
                    let next = [pp[0] - k0 * pp[0], pp[1] - k0 * pp[1], pp[2] - k1 * pp[1]];
                    if next == pf[l] && pp == pp_prev[l] {
                        steady[l] = Some((k0, k1, f, f.ln()));
                    }
                    pp_prev[l] = pp;
                    pf[l] = next;
                    (k0, k1, f, f.ln())
                }
            };
            xf[l] = [xp[0] + k0 * e, xp[1] + k1 * e];
            out[l].record(
                k,
                &FilterStep {
                    xp,
                    xf: xf[l],
                    pp: pp_prev[l],
                    pf: pf[l],
                },
            );
            sum_e2_f[l] += e * e / f;
            sum_ln_f[l] += ln_f;
        }
    }
    let m = (n - 2) as f64;
    std::array::from_fn(|l| m * (sum_e2_f[l] / m).ln() + sum_ln_f[l])
}

/// Storage of one forward Kalman pass (normalised by σ²) for the RTS smoother.
struct KalmanPass {
    /// Filtered state [T, S] and covariance (00, 01, 11).
    xf: Vec<[f64; 2]>,
    pf: Vec<[f64; 3]>,
    /// Predicted state and covariance.
    xp: Vec<[f64; 2]>,
    pp: Vec<[f64; 3]>,
}

impl PassRecord for KalmanPass {
    #[inline(always)]
    fn record(&mut self, k: usize, step: &FilterStep) {
        self.xp[k] = step.xp;
        self.xf[k] = step.xf;
        self.pp[k] = step.pp;
        self.pf[k] = step.pf;
    }
}

impl KalmanPass {
    fn new(n: usize) -> Self {
        KalmanPass {
            xf: vec![[0.0; 2]; n],
            pf: vec![[0.0; 3]; n],
            xp: vec![[0.0; 2]; n],
            pp: vec![[0.0; 3]; n],
        }
    }

    /// Runs the filter, keeping every step for [`KalmanPass::smooth`].
    fn filter(&mut self, y: &[f64], nvr: f64) -> f64 {
        kalman_filter(y, nvr, self)
    }

    /// Rauch–Tung–Striebel smoother over the last filter run (eq. S22); returns level and
    /// slope in standardised sample units.
    fn smooth(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.xf.len();
        let mut xs = vec![[0.0; 2]; n];
        xs[n - 1] = self.xf[n - 1];
        for k in (1..n - 1).rev() {
            let [a, b, c] = self.pf[k];
            // P_k Fᵀ with Fᵀ = [[1, 0], [1, 1]].
            let m = [[a + b, b], [b + c, c]];
            let [p, q, r] = self.pp[k + 1];
            let det = p * r - q * q;
            let inv = [[r / det, -q / det], [-q / det, p / det]];
            let j = [
                [
                    m[0][0] * inv[0][0] + m[0][1] * inv[1][0],
                    m[0][0] * inv[0][1] + m[0][1] * inv[1][1],
                ],
                [
                    m[1][0] * inv[0][0] + m[1][1] * inv[1][0],
                    m[1][0] * inv[0][1] + m[1][1] * inv[1][1],
                ],
            ];
            let d = [
                xs[k + 1][0] - self.xp[k + 1][0],
                xs[k + 1][1] - self.xp[k + 1][1],
            ];
            xs[k] = [
                self.xf[k][0] + j[0][0] * d[0] + j[0][1] * d[1],
                self.xf[k][1] + j[1][0] * d[0] + j[1][1] * d[1],
            ];
        }
        // Diffuse boundary: x_0 = F⁻¹ x_1.
        xs[0] = [xs[1][0] - xs[1][1], xs[1][1]];
        xs.into_iter().map(|[t, s]| (t, s)).unzip()
    }
}

/// Position, velocity and acceleration from two IRWSM passes [P §4.1].
#[derive(Debug, Clone)]
pub struct IrwDerivatives {
    pub position: Vec<f64>,
    /// Pass-1 slope.
    pub velocity: Vec<f64>,
    /// Pass-2 slope (pass 2 smooths the pass-1 velocity).
    pub acceleration: Vec<f64>,
    pub pass1: IrwPassSummary,
    pub pass2: IrwPassSummary,
    /// Lead of the velocity used, in samples, estimated from the data (see [`lead_samples`]).
    pub velocity_lead: f64,
    /// Lead of the acceleration used, in samples.
    pub acceleration_lead: f64,
}

/// Lead, in samples, of a derivative estimate `d` over the centred difference of the
/// smoothed signal `level` it came from (positive: `d` runs ahead in time).
///
/// To first order a lead δ gives d(k) ≈ c(k) + δ·Ts·c'(k), with c the central difference of
/// `level` and c' its central second difference; δ is the least-squares coefficient. It is
/// ≈ +0.5 for the forward IRW slope and ≈ 0 for the centred one: the alignment measured on
/// the data, reported with every result.
pub fn lead_samples(level: &[f64], d: &[f64], ts: f64) -> f64 {
    let n = level.len().min(d.len());
    if n < 5 {
        return f64::NAN;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for k in 2..n - 2 {
        let c = (level[k + 1] - level[k - 1]) / (2.0 * ts);
        let c_prime = (level[k + 1] - 2.0 * level[k] + level[k - 1]) / (ts * ts);
        let x = ts * c_prime;
        num += (d[k] - c) * x;
        den += x * x;
    }
    if den > 0.0 { num / den } else { f64::NAN }
}

/// The two IRW passes of the derivatives in `alignment`'s form, each made by `pass` (of its
/// index, its series and the slope form it smooths with): the position's, then its slope's
/// (for the zoh forms, the slope at the samples, centred or of fourth order).
fn two_passes<P>(
    qm: &[f64],
    alignment: SlopeAlignment,
    pass: impl Fn(usize, &[f64], SlopeAlignment) -> Result<P>,
    slope: impl Fn(&P) -> &[f64],
) -> Result<(P, P)> {
    match alignment {
        SlopeAlignment::Forward | SlopeAlignment::Centred => {
            let pass1 = pass(0, qm, alignment)?;
            let pass2 = pass(1, slope(&pass1), alignment)?;
            Ok((pass1, pass2))
        }
        SlopeAlignment::Zoh | SlopeAlignment::Zoh4 => {
            let pass1 = pass(0, qm, SlopeAlignment::Forward)?;
            let sample_velocity = if alignment == SlopeAlignment::Zoh {
                centre(slope(&pass1))
            } else {
                sample_slope_fourth_order(slope(&pass1))
            };
            let pass2 = pass(1, &sample_velocity, SlopeAlignment::Forward)?;
            Ok((pass1, pass2))
        }
    }
}

/// The IRW derivatives of `qm` at the NVRs (sample units) of the position's pass and the
/// velocity's, given rather than found: the same linear smoother on another series (the
/// noise-free twin of a record, [`crate::estimation::derivative_bias`]). Position,
/// velocity and acceleration.
pub fn irw_derivatives_at(
    qm: &[f64],
    ts: f64,
    nvr: [f64; 2],
    alignment: SlopeAlignment,
) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let ((position, velocity), (_, acceleration)) = two_passes(
        qm,
        alignment,
        |i, x, form| irw_smooth_with_nvr(x, ts, nvr[i], form),
        |p| &p.1,
    )?;
    Ok((position, velocity, acceleration))
}

/// Velocity and acceleration of a measured position by IRWSM applied twice.
pub fn irw_derivatives(
    qm: &[f64],
    ts: f64,
    search: &NvrSearch,
    alignment: SlopeAlignment,
) -> Result<IrwDerivatives> {
    let (pass1, pass2) = two_passes(
        qm,
        alignment,
        |_, x, form| irw_smoother(x, ts, search, form),
        |p| &p.slope,
    )?;
    // Pass 2's level is the smoothed velocity it was given; the acceleration leads that by
    // its own lead, plus the lead of its input (the velocity, or its centred form for Zoh).
    let velocity_lead = lead_samples(&pass1.level, &pass1.slope, ts);
    let input_lead = if alignment.is_zoh() {
        0.0
    } else {
        velocity_lead
    };
    let acceleration_lead = input_lead + lead_samples(&pass2.level, &pass2.slope, ts);
    Ok(IrwDerivatives {
        pass1: pass1.summary(ts),
        pass2: pass2.summary(ts),
        velocity_lead,
        acceleration_lead,
        position: pass1.level,
        velocity: pass1.slope,
        acceleration: pass2.slope,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At the NVRs the search found, the given-NVR derivatives are the searched ones, bit
    /// for bit, in every alignment (the twin's derivatives are the record's smoother).
    #[test]
    fn derivatives_at_the_found_nvrs_are_the_found_derivatives() {
        let qm: Vec<f64> = (0..4000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                ((0.3 * t).sin() * 0.1 / 5e-8).round() * 5e-8
            })
            .collect();
        for alignment in [
            SlopeAlignment::Forward,
            SlopeAlignment::Centred,
            SlopeAlignment::Zoh,
            SlopeAlignment::Zoh4,
        ] {
            let found = irw_derivatives(&qm, 1e-3, &NvrSearch::DEFAULT, alignment).unwrap();
            let nvr = [found.pass1.nvr_sample, found.pass2.nvr_sample];
            let at = irw_derivatives_at(&qm, 1e-3, nvr, alignment).unwrap();
            assert_eq!(at.0, found.position, "{alignment:?}");
            assert_eq!(at.1, found.velocity, "{alignment:?}");
            assert_eq!(at.2, found.acceleration, "{alignment:?}");
        }
    }

    /// The scan's lanes give each NVR's likelihood to the bit of a pass of its own, before
    /// and after the covariance settles, whatever the number of lanes.
    #[test]
    fn lanes_give_the_likelihood_of_a_pass_of_their_own() {
        let y: Vec<f64> = (0..3000)
            .map(|k| (k as f64 * 0.01).sin() + 0.01 * ((k * 7919 % 101) as f64 - 50.0))
            .collect();
        let grid = [-12.0, -7.5, -3.0, -0.5, 2.0];
        let alone: Vec<f64> = grid
            .iter()
            .map(|&l| kalman_filter(&y, 10f64.powf(l), &mut LikelihoodOnly))
            .collect();
        for lanes in 1..=SCAN_LANES {
            let together: Vec<f64> = grid
                .chunks(lanes)
                .flat_map(|chunk| scan_likelihoods(&y, chunk))
                .collect();
            assert_eq!(together, alone, "{lanes} lanes");
        }
        // The short series never settles: the same.
        let short = &y[..12];
        assert_eq!(
            scan_likelihoods(short, &grid[..4]),
            grid[..4]
                .iter()
                .map(|&l| kalman_filter(short, 10f64.powf(l), &mut LikelihoodOnly))
                .collect::<Vec<_>>()
        );
    }
}
