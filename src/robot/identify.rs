//! IDIM-LS on a robot: the base parameters from the stacked, filtered and decimated
//! regressor of every joint, weighted per joint by its residual's σ (Gautier's weighting).
//!
//! Each joint's position is filtered (Butterworth, zero phase) and differentiated as on the
//! axis; the regressor of the base parameters is formed at every sample, and each joint's
//! rows (its effort and its row of every column) are trimmed at the borders and decimated
//! column by column (parallel filtering). A joint's rows where it moves slower than a
//! fraction of its top speed are left out (its sgn q̇ is least certain there). The
//! unweighted fit gives each joint's residual σⱼ; the rows are divided by σⱼ and solved
//! again, so that a joint with a noisier effort does not weigh as much as a clean one.

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::base_columns::BaseColumns;
use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::model::RobotModel;
use crate::derivatives::differentiate;
use crate::diagnostics::{WhitenessSettings, whiteness};
use crate::error::{Error, Result};
use crate::estimation::{
    CovarianceForm, LAG_WINDOW_LAGS, aligned_position, lag_window_covariance_in_blocks,
};
use crate::signal::{Decimator, butterworth_lowpass, diffcent, filtfilt, trim};
use crate::smoothing::SlopeAlignment;

/// The filters and the low-speed cut of a robot identification.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSettings {
    /// The Butterworth cut-off of the positions, Hz.
    pub fq: f64,
    /// A joint's own cut-off in place of `fq` (the description's `[joints.NAME] fq`); empty
    /// when every joint has `fq`.
    pub joint_fq: Vec<Option<f64>>,
    /// The decimation factor.
    pub nd: usize,
    /// A joint's own decimation factor in place of `nd` (from the description's
    /// `[joints.NAME] fp`); empty when every joint has `nd`.
    pub joint_nd: Vec<Option<usize>>,
    /// Samples dropped at each end before decimating (the filters' edges).
    pub border: usize,
    /// A joint's rows slower than this fraction of its top speed are left out (0: none).
    pub low_speed: f64,
    /// Which instant or period the derivatives (and the instruments' states) stand for:
    /// the axis's default, `zoh`, the period [t_k, t_k+1) the effort is held over.
    pub alignment: SlopeAlignment,
    /// How every method's σ are computed from its residual: over a lag window within each
    /// joint's rows (a robot's default, [`ROBOT_COVARIANCE`]) or white (the paper's, the
    /// axis's default): the axis's `--covariance`.
    pub covariance: CovarianceForm,
}

/// A robot's default form of the σ: the lag window. The decimate filter passes only 0.8 of
/// the decimated band, so even a white disturbance reaches the rows band-limited and no AR
/// model whitens it; taken as white, the σ of every method are too small on a robot. In
/// the Monte Carlos (100 runs each, AR(1) torque disturbance, fine encoder; the base
/// parameters below 5 %) the white σ ratios on UR5 were LS 0.42–0.55, IV 0.41–0.55 and
/// AIV 0.71–1.01 over three batches (0.76–0.92 for AIV on the planar arm); over the lag
/// window every method's were 0.76–1.07 (docs/robot-evidence.md). The axis keeps the white form as its default: its numbers are the
/// paper's.
pub const ROBOT_COVARIANCE: CovarianceForm = CovarianceForm::LagWindow;

impl Default for RobotSettings {
    /// The axis's `good` preset (60 Hz, decimation by 10, 50 samples of border, 0.1, zoh),
    /// and the lag-window σ ([`ROBOT_COVARIANCE`]).
    fn default() -> Self {
        RobotSettings {
            fq: 60.0,
            joint_fq: Vec::new(),
            nd: 10,
            joint_nd: Vec::new(),
            border: crate::settings::DEFAULT_BORDER,
            low_speed: 0.1,
            alignment: SlopeAlignment::Zoh,
            covariance: ROBOT_COVARIANCE,
        }
    }
}

/// The base parameters estimated by weighted least squares.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotEstimate {
    pub names: Vec<String>,
    pub theta: Vec<f64>,
    pub std: Vec<f64>,
    /// How `std` was computed from the residual.
    pub covariance: CovarianceForm,
    /// The base parameters' covariance, row by row (`std` is the root of its diagonal):
    /// what a σ of a combination of them, or in another basis, is computed from.
    pub covariance_matrix: Vec<Vec<f64>>,
    /// Each joint's residual σ (N·m or N) of the unweighted fit, the weights.
    pub joint_sigma: Vec<f64>,
    /// Each joint's rows solved on.
    pub joint_rows: Vec<usize>,
    /// Each joint's share of its effort the estimate leaves unexplained on its rows,
    /// ‖y − Wθ‖/‖y‖ (the stage's rows: whitened in AIV's second stage, the output error
    /// for DIDIM).
    pub joint_unexplained: Vec<f64>,
    /// For each of the postures along the record at which this estimate's inertia matrix is
    /// not positive definite, the joint leading its weakest direction (empty: a physical
    /// robot's there; checked for LS, whose estimate the simulations start from).
    pub non_physical_postures: Vec<usize>,
    /// Each joint's share of its effort's variance above the decimate filter's pass band
    /// ([`effort_above_passband`]): a sampled loop that rings shows here.
    pub effort_above_passband: Vec<f64>,
    /// Per joint, the constant effort an offset of that joint would take out of its
    /// residual (None where its terms have one, or the rows cannot tell one apart).
    pub joint_offset: Vec<Option<crate::omitted_offset::OmittedOffset>>,
    /// Per joint, the strongest sinusoid of its residual in its position (the axis's
    /// spatial periodogram, over [`RIPPLE_PERIOD_RANGE`]): a cogging or a gear's mesh the
    /// terms lack shows here (None where the joint moves too little to tell).
    pub joint_ripple: Vec<Option<crate::residual_map::SpatialPeak>>,
    /// Each joint's Ljung–Box p-value of its residual on the rows solved on (the whitened
    /// residual for AIV): a small p says the residual is not white and the σ are too small.
    pub joint_whiteness_p: Vec<Option<f64>>,
    /// IV's and AIV's: the periods of the last instruments' simulation in which the
    /// estimate's inertia matrix was not positive definite and was floored (0 for LS).
    pub inertia_floored: usize,
    /// The condition number of the system solved: the weighted base regressor W's for LS,
    /// ZᵀW's for IV.
    pub condition: f64,
    /// The condition number of the weighted base regressor with unit-norm columns (the
    /// excitation's, free of the parameters' units), and the base parameters of its worst
    /// determined direction.
    pub scaled_condition: f64,
    pub tangled: Vec<String>,
}

/// One joint's decimated rows: its effort and the base regressor's row, and which of the
/// decimated samples they are (the low-speed cut's choice, which the instruments follow).
#[derive(Debug, Clone)]
pub(crate) struct JointRows {
    pub(crate) y: Vec<f64>,
    pub(crate) w: Vec<Vec<f64>>,
    pub(crate) keep: Vec<usize>,
    /// Every decimated row, the left-out ones too, in time order: the series a noise
    /// model is fitted on and filtered through.
    pub(crate) all_y: Vec<f64>,
    pub(crate) all_w: Vec<Vec<f64>>,
    /// The joint's position and velocity on every decimated row (where the rows were
    /// built from a motion): what its residual is mapped against.
    pub(crate) motion: Option<(Vec<f64>, Vec<f64>)>,
    /// The lengths of the runs of `y` that are one record's each, in order (one run unless
    /// several records were stacked): no lag of the σ's window reaches across them.
    pub(crate) segments: Vec<usize>,
}

impl JointRows {
    /// The rows `keep` of the series `all_y` and `all_w`.
    pub(crate) fn of_series(all_y: Vec<f64>, all_w: Vec<Vec<f64>>, keep: Vec<usize>) -> Self {
        let pick = |x: &Vec<f64>| keep.iter().map(|&k| x[k]).collect::<Vec<f64>>();
        let y = pick(&all_y);
        JointRows {
            segments: vec![y.len()],
            y,
            w: all_w.iter().map(pick).collect(),
            keep,
            all_y,
            all_w,
            motion: None,
        }
    }

    /// One joint's rows of several records, one after the other: each record's kept rows
    /// indexed past the rows of the records before it.
    pub(crate) fn stacked_records(parts: Vec<JointRows>) -> JointRows {
        let mut parts = parts.into_iter();
        let mut out = parts.next().expect("at least one record");
        for part in parts {
            let offset = out.all_y.len();
            out.keep.extend(part.keep.iter().map(|k| k + offset));
            out.y.extend(part.y);
            out.all_y.extend(part.all_y);
            for (column, more) in out.w.iter_mut().zip(part.w) {
                column.extend(more);
            }
            for (column, more) in out.all_w.iter_mut().zip(part.all_w) {
                column.extend(more);
            }
            out.motion = match (out.motion.take(), part.motion) {
                (Some((mut q, mut v)), Some((more_q, more_v))) => {
                    q.extend(more_q);
                    v.extend(more_v);
                    Some((q, v))
                }
                _ => None,
            };
            out.segments.extend(part.segments);
        }
        out
    }

    /// Which of the decimated rows are solved on, as a mask over all of them.
    pub(crate) fn kept_mask(&self) -> Vec<bool> {
        let mut kept = vec![false; self.all_y.len()];
        for &k in &self.keep {
            kept[k] = true;
        }
        kept
    }

    /// The residual y − Wθ over every decimated row.
    pub(crate) fn residual_of_all(&self, theta: &[f64]) -> Vec<f64> {
        (0..self.all_y.len())
            .map(|k| {
                let fit: f64 = self.all_w.iter().zip(theta).map(|(c, t)| c[k] * t).sum();
                self.all_y[k] - fit
            })
            .collect()
    }

    /// The measured effort and the model's Wθ over every decimated row.
    pub(crate) fn efforts_of_all(&self, theta: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let residual = self.residual_of_all(theta);
        let model = self
            .all_y
            .iter()
            .zip(&residual)
            .map(|(y, e)| y - e)
            .collect();
        (self.all_y.clone(), model)
    }

    /// The residual y − Wθ on the rows solved on.
    pub(crate) fn residual(&self, theta: &[f64]) -> Vec<f64> {
        (0..self.y.len())
            .map(|k| {
                let fit: f64 = self.w.iter().zip(theta).map(|(c, t)| c[k] * t).sum();
                self.y[k] - fit
            })
            .collect()
    }
}

/// IDIM-LS of the base parameters `base` of `model` on `data`.
pub fn identify_robot_ls(
    model: &RobotModel,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
) -> Result<RobotEstimate> {
    let blocks = regression_blocks(model, base, data, settings)?;
    Ok(ls_of_blocks(model, &blocks, base, data, settings)?.0)
}

/// IDIM-LS of the base parameters `base` of `model` on several records at once: each
/// filtered and decimated on its own, each joint's rows of all of them stacked (no σ's lag
/// reaches from one record into the next). The diagnostics that look at a record's
/// signals are each record's worst (the share above the pass band) or all of theirs (the
/// postures where the estimate is not physical, counted over the records in order).
pub fn identify_robot_ls_of_records(
    model: &RobotModel,
    base: &BaseParameters,
    records: &[RobotData],
    settings: &RobotSettings,
) -> Result<RobotEstimate> {
    let per_record = records
        .iter()
        .map(|data| regression_blocks(model, base, data, settings))
        .collect::<Result<Vec<_>>>()?;
    let mut per_joint: Vec<Vec<JointRows>> = vec![Vec::new(); model.chain.dof()];
    for blocks in per_record {
        for (j, block) in blocks.into_iter().enumerate() {
            per_joint[j].push(block);
        }
    }
    let blocks: Vec<JointRows> = per_joint
        .into_iter()
        .map(JointRows::stacked_records)
        .collect();
    let (mut estimate, _) = ls_of_blocks(model, &blocks, base, &records[0], settings)?;
    let decimators = settings.decimators(blocks.len())?;
    for data in &records[1..] {
        for (j, (tau, decimator)) in data.tau.iter().zip(&decimators).enumerate() {
            let share = effort_above_passband(tau, decimator)?;
            estimate.effort_above_passband[j] = estimate.effort_above_passband[j].max(share);
        }
        estimate
            .non_physical_postures
            .extend(super::physical::non_physical_along(
                model,
                base,
                &estimate.theta,
                &data.q,
            )?);
    }
    Ok(estimate)
}

/// LS on rows already built, and the per-joint weights it found (IV keeps them).
pub(crate) fn ls_of_blocks(
    model: &RobotModel,
    blocks: &[JointRows],
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
) -> Result<(RobotEstimate, Vec<f64>)> {
    let (joint_sigma, weights) =
        joint_weights(blocks, base.rank()).map_err(|e| named_if_singular(e, blocks, base))?;
    let Fit {
        theta,
        std,
        covariance: covariance_matrix,
        condition,
    } = solve(blocks, &weights, settings.covariance)
        .map_err(|e| named_if_singular(e, blocks, base))?;
    let joint_offset = joint_offsets(blocks, &weights, &theta);
    let joint_ripple = joint_ripples(blocks, theta.as_slice(), settings, data.ts());
    let (scaled_condition, tangled) =
        crate::identifiability::scaled_condition(&base.names(), &stacked(blocks, &weights).0)
            .unwrap_or((f64::NAN, Vec::new()));
    let decimators = settings.decimators(blocks.len())?;
    let estimate = RobotEstimate {
        names: base.names(),
        theta: theta.as_slice().to_vec(),
        std,
        covariance: settings.covariance,
        covariance_matrix: rows_of(&covariance_matrix),
        joint_sigma,
        joint_rows: blocks.iter().map(|b| b.y.len()).collect(),
        joint_unexplained: unexplained_shares(blocks, theta.as_slice()),
        joint_whiteness_p: joint_whiteness(blocks, theta.as_slice(), &vec![0; blocks.len()]),
        inertia_floored: 0,
        scaled_condition,
        tangled,
        effort_above_passband: data
            .tau
            .iter()
            .zip(&decimators)
            .map(|(tau, decimator)| effort_above_passband(tau, decimator))
            .collect::<Result<_>>()?,
        joint_offset,
        joint_ripple,
        non_physical_postures: super::physical::non_physical_along(
            model,
            base,
            theta.as_slice(),
            &data.q,
        )?,
        condition,
    };
    Ok((estimate, weights))
}

/// Each joint's omitted offset at θ: the column that is the joint's weight on its rows of
/// the stacked, weighted regression and 0 on the others', judged against its own rows'
/// residual (so that its value is in the joint's effort unit).
fn joint_offsets(
    blocks: &[JointRows],
    weights: &[f64],
    theta: &DVector<f64>,
) -> Vec<Option<crate::omitted_offset::OmittedOffset>> {
    let (w, y) = stacked(blocks, weights);
    let e = &y - &w * theta;
    let mut start = 0;
    let candidates: Vec<(DVector<f64>, f64)> = blocks
        .iter()
        .zip(weights)
        .map(|(b, &weight)| {
            let rows = start..start + b.y.len();
            start = rows.end;
            let column = DVector::from_fn(
                w.nrows(),
                |k, _| if rows.contains(&k) { weight } else { 0.0 },
            );
            let total = rows.map(|k| e[k] * e[k]).sum();
            (column, total)
        })
        .collect();
    crate::omitted_offset::omitted_columns(&w, &e, &candidates)
}

/// Each joint's Ljung–Box p-value of its residual at θ on the rows solved on, the lags of
/// the axis's default; `model_df` is each joint's noise-model order (0 for none).
pub(crate) fn joint_whiteness(
    blocks: &[JointRows],
    theta: &[f64],
    model_df: &[usize],
) -> Vec<Option<f64>> {
    let settings = WhitenessSettings::default();
    blocks
        .iter()
        .zip(model_df)
        .map(|(b, &df)| {
            whiteness(&b.residual(theta), &settings, df)
                .ljung_box
                .p_value
        })
        .collect()
}

/// A share of an effort's variance above this is a loop that rings at the sampling rate.
pub const RINGING_SHARE: f64 = 0.25;

/// The share of `tau`'s variance that the decimate filter removes: with c = τ − mean(τ),
/// the energy of c − F c against that energy plus the pass band's, Σ(c − Fc)² / (Σ(c −
/// Fc)² + Σ(Fc)²), which lies in [0, 1] (var(τ − Fτ) / var(τ) reached 223 % and 504 %:
/// the filter's edge transients on an offset are not orthogonal to the pass band).
///
/// The identification sees only the pass band. A healthy loop's effort lies almost all in
/// it: 0.01–3 % above it on simulated arms, whose noise is the encoder's rounding and an
/// AR(1) disturbance. A loop whose gains are too high for the joint's inertia at this
/// sampling rate rings near the Nyquist frequency, and puts 89–100 % of its effort there
/// (UR5's wrists with the arm's gains, 2026-12-19). Above [`RINGING_SHARE`] the joint's
/// estimates are not to be trusted.
pub fn effort_above_passband(tau: &[f64], decimator: &Decimator) -> Result<f64> {
    // The mean is taken out first: filtered with it, a large offset's edge transients
    // counted as effort above the pass band.
    let mean = tau.iter().sum::<f64>() / tau.len() as f64;
    let centred: Vec<f64> = tau.iter().map(|t| t - mean).collect();
    let low = filtfilt(decimator.filter(), &centred)?;
    let pass: f64 = low.iter().map(|l| l * l).sum();
    let high: f64 = centred.iter().zip(&low).map(|(t, l)| (t - l).powi(2)).sum();
    let total = high + pass;
    Ok(if total > 0.0 { high / total } else { 0.0 })
}

/// Every joint's decimated rows of the measured data.
pub(crate) fn regression_blocks(
    model: &RobotModel,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
) -> Result<Vec<JointRows>> {
    let motion = filtered_motion(&model.chain.joint_names(), data, settings, data.ts())?;
    blocks_of_motion(model, base, data, &motion, settings)
}

/// Every joint's decimated rows of the measured efforts, the regressor formed on `motion`
/// (each joint's position, velocity and acceleration, however they were estimated).
pub(crate) fn blocks_of_motion(
    model: &RobotModel,
    base: &BaseParameters,
    data: &RobotData,
    motion: &[[Vec<f64>; 3]],
    settings: &RobotSettings,
) -> Result<Vec<JointRows>> {
    let samples = data.samples().saturating_sub(2 * settings.border);
    let dof = model.chain.dof();
    let rows = (0..dof)
        .map(|j| samples / settings.nd_of(j).max(1))
        .min()
        .unwrap_or(0);
    if rows <= base.rank() {
        return Err(Error::TooShort {
            stage: "robot identification (samples less the borders, decimated by nd)",
            found: rows,
            needed: base.rank(),
        });
    }
    let decimators = settings.decimators(dof)?;
    let columns = BaseColumns::of_motion(model, base, motion);
    (0..dof)
        .into_par_iter()
        .map(|j| {
            joint_rows(
                (&data.tau[j], &columns, j),
                (&motion[j][0], &motion[j][1]),
                &coupled_motor_speeds(model, motion, j),
                settings,
                &decimators[j],
            )
        })
        .collect()
}

/// The velocities of the coupled motors that turn with joint j (their Coulomb columns
/// reach its rows): u̇ = Σᵢ wᵢ q̇ᵢ of each.
fn coupled_motor_speeds(model: &RobotModel, motion: &[[Vec<f64>; 3]], j: usize) -> Vec<Vec<f64>> {
    model
        .motor_terms
        .iter()
        .filter(|m| m.weights.iter().any(|(i, _)| *i == j))
        .map(|m| {
            let samples = motion[j][1].len();
            (0..samples)
                .map(|k| m.weights.iter().map(|&(i, w)| w * motion[i][1][k]).sum())
                .collect()
        })
        .collect()
}

/// Each joint's residual σ of the unweighted LS fit, and the weights 1/σⱼ.
/// A singular LS said with the base parameters of the regression's weakest direction (its
/// columns scaled to unit norm, as the scaled condition number is found).
fn named_if_singular(error: Error, blocks: &[JointRows], base: &BaseParameters) -> Error {
    let Error::Singular { method, rcond, .. } = error else {
        return error;
    };
    let w = stacked(blocks, &vec![1.0; blocks.len()]).0;
    match crate::identifiability::scaled_condition(&base.names(), &w) {
        Some((_, names)) if !names.is_empty() => Error::Unexcited {
            method,
            names,
            rcond,
        },
        _ => error,
    }
}

fn joint_weights(blocks: &[JointRows], parameters: usize) -> Result<(Vec<f64>, Vec<f64>)> {
    let unweighted = solve(blocks, &vec![1.0; blocks.len()], CovarianceForm::White)?;
    let rows: usize = blocks.iter().map(|b| b.y.len()).sum();
    let sigma: Vec<f64> = blocks
        .iter()
        .map(|b| residual_sigma(b, &unweighted.theta, parameters, rows))
        .collect();
    let weights = sigma
        .iter()
        .map(|s| if *s > 0.0 { 1.0 / s } else { 1.0 })
        .collect();
    Ok((sigma, weights))
}

impl RobotSettings {
    /// Joint j's position cut-off: its own if described, else the shared `fq`.
    pub fn fq_of(&self, j: usize) -> f64 {
        self.joint_fq.get(j).copied().flatten().unwrap_or(self.fq)
    }

    /// Joint j's decimation factor: its own if its decimate cut-off is described, else the
    /// shared `nd`.
    pub fn nd_of(&self, j: usize) -> usize {
        self.joint_nd.get(j).copied().flatten().unwrap_or(self.nd)
    }

    /// Each joint's decimate filter (its own factor's, or the shared one's).
    pub fn decimators(&self, joints: usize) -> Result<Vec<Decimator>> {
        (0..joints).map(|j| Decimator::new(self.nd_of(j))).collect()
    }

    /// Every joint's cut-off lies below the Nyquist frequency of data sampled every `ts`
    /// seconds (the error names the setting: `fq`, or the joint's own).
    pub fn check_cutoffs(&self, joints: &[String], ts: f64) -> Result<()> {
        let nyquist = 0.5 / ts;
        for (j, name) in joints.iter().enumerate() {
            let fq = self.fq_of(j);
            if !(fq > 0.0 && fq < nyquist) {
                let key = if self.joint_fq.get(j).copied().flatten().is_some() {
                    "joint fq"
                } else {
                    "fq"
                };
                return Err(Error::setting(
                    key,
                    format!(
                        "expected a cut-off between 0 and {} Hz for joint `{name}`, found {}",
                        crate::number_format::number_text(nyquist),
                        crate::number_format::number_text(fq)
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Every joint's filtered position, velocity and acceleration, each with its cut-off.
pub(crate) fn filtered_motion(
    joints: &[String],
    data: &RobotData,
    settings: &RobotSettings,
    ts: f64,
) -> Result<Vec<[Vec<f64>; 3]>> {
    settings.check_cutoffs(joints, ts)?;
    let nyquist = 0.5 / ts;
    data.q
        .iter()
        .enumerate()
        .map(|(j, q)| {
            let filter = butterworth_lowpass(4, settings.fq_of(j) / nyquist)?;
            let qf = filtfilt(&filter, q)?;
            let (qd, qdd) = differentiate(&qf, ts, settings.alignment);
            if !qdd.iter().all(|v| v.is_finite()) {
                return Err(Error::setting(
                    "fq",
                    format!(
                        "the Butterworth filter at {} Hz gives non-finite derivatives of joint `{}`: raise its fq",
                        crate::number_format::number_text(settings.fq_of(j)),
                        joints.get(j).map_or("?", String::as_str)
                    ),
                ));
            }
            Ok([aligned_position(&qf, settings.alignment), qd, qdd])
        })
        .collect()
}

/// A joint's decimated effort and base-regressor row, its slow rows left out.
fn joint_rows(
    (tau, columns, j): (&[f64], &BaseColumns, usize),
    (position, velocity): (&[f64], &[f64]),
    motor_speeds: &[Vec<f64>],
    settings: &RobotSettings,
    decimator: &Decimator,
) -> Result<JointRows> {
    let b = settings.border;
    let decimated = columns.decimated(j, &[tau], b, decimator)?;
    let speed = decimator.subsample(trim(velocity, b, b));
    let at = decimator.subsample(trim(position, b, b));
    // A row is kept where the joint, and every coupled motor turning with it, moves at
    // least low_speed of its top speed: where the regressor's sign and the plant's smooth
    // sign agree.
    let mut speeds = vec![speed.clone()];
    speeds.extend(
        motor_speeds
            .iter()
            .map(|u| decimator.subsample(trim(u, b, b))),
    );
    let tops: Vec<f64> = speeds
        .iter()
        .map(|s| s.iter().fold(0.0_f64, |m, v| m.max(v.abs())))
        .collect();
    let keep: Vec<usize> = (0..speed.len())
        .filter(|&k| {
            speeds
                .iter()
                .zip(&tops)
                .all(|(s, top)| s[k].abs() >= settings.low_speed * top)
        })
        .collect();
    let mut decimated = decimated.into_iter();
    let all_y = decimated.next().unwrap_or_default();
    Ok(JointRows {
        motion: Some((at, speed)),
        ..JointRows::of_series(all_y, decimated.collect(), keep)
    })
}

/// The periods a robot joint's ripple is looked for over, in its position's unit (m or
/// rad; at most a tenth of its travel, as on the axis): down to the axis's shortest, up to
/// half a radian (a gear's mesh or a motor's cogging seen at the link is 2π over hundreds).
pub const RIPPLE_PERIOD_RANGE: (f64, f64) = (crate::residual_map::PERIOD_RANGE.0, 0.5);

/// Each joint's strongest position-periodic sinusoid of its residual at θ, over every
/// decimated row (the axis's spatial periodogram), each joint with its own pass band.
fn joint_ripples(
    blocks: &[JointRows],
    theta: &[f64],
    settings: &RobotSettings,
    ts: f64,
) -> Vec<Option<crate::residual_map::SpatialPeak>> {
    blocks
        .iter()
        .enumerate()
        .map(|(j, b)| {
            let (q, qd) = b.motion.as_ref()?;
            let passband = crate::signal::DECIMATE_EDGE * 0.5 / ts / settings.nd_of(j) as f64;
            crate::residual_map::spatial_peak_within(
                &b.residual_of_all(theta),
                q,
                qd,
                passband,
                RIPPLE_PERIOD_RANGE,
            )
        })
        .collect()
}

/// The rows of every joint stacked, each joint's scaled by its weight: (W, y).
pub(crate) fn stacked(blocks: &[JointRows], weights: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let rows: usize = blocks.iter().map(|b| b.y.len()).sum();
    let r = blocks[0].w.len();
    let mut w = DMatrix::zeros(rows, r);
    let mut y = DVector::zeros(rows);
    let mut at = 0;
    for (block, &weight) in blocks.iter().zip(weights) {
        for k in 0..block.y.len() {
            y[at + k] = block.y[k] * weight;
            for c in 0..r {
                w[(at + k, c)] = block.w[c][k] * weight;
            }
        }
        at += block.y.len();
    }
    (w, y)
}

/// The weighted least-squares solution, the σ of each parameter, their covariance and the
/// condition number.
fn solve(blocks: &[JointRows], weights: &[f64], covariance: CovarianceForm) -> Result<Fit> {
    let rows: usize = blocks.iter().map(|b| b.y.len()).sum();
    let r = blocks[0].w.len();
    if rows <= r {
        return Err(Error::TooShort {
            stage: "robot identification",
            found: rows,
            needed: r,
        });
    }
    let (w, y) = stacked(blocks, weights);
    least_squares(&w, &y, "robot LS", window(covariance, blocks).as_deref())
}

/// The joints' row counts when the σ are computed over a lag window (within each joint's
/// rows), None for the white form.
pub(crate) fn window(covariance: CovarianceForm, blocks: &[JointRows]) -> Option<Vec<usize>> {
    (covariance == CovarianceForm::LagWindow).then(|| {
        blocks
            .iter()
            .flat_map(|b| b.segments.iter().copied())
            .collect()
    })
}

/// A solve of the base parameters: θ, the σ of each, their covariance, and the condition
/// number of the system solved.
#[derive(Debug, Clone)]
pub(crate) struct Fit {
    pub(crate) theta: DVector<f64>,
    pub(crate) std: Vec<f64>,
    pub(crate) covariance: DMatrix<f64>,
    pub(crate) condition: f64,
}

/// The lag-window covariance and its σ, S summed over the joints' blocks of rows
/// (`blocks`: their lengths, in the order they are stacked), each the lag-window sum of
/// its scores.
pub(crate) fn lag_window_fit(
    a_inv: &DMatrix<f64>,
    z: &DMatrix<f64>,
    residual: &DVector<f64>,
    blocks: &[usize],
) -> (Vec<f64>, DMatrix<f64>) {
    let covariance =
        lag_window_covariance_in_blocks(a_inv, z, residual.as_slice(), blocks, LAG_WINDOW_LAGS);
    let std = (0..z.ncols())
        .map(|i| covariance[(i, i)].max(0.0).sqrt())
        .collect();
    (std, covariance)
}

/// The least-squares solution of `w θ = y` by Householder QR (w = QR), the σ of each
/// parameter from σ²(WᵀW)⁻¹ = σ² R⁻¹R⁻ᵀ, and the condition number of `w` (its singular
/// values are R's). `method` names the fit in its errors.
pub(crate) fn least_squares(
    w: &DMatrix<f64>,
    y: &DVector<f64>,
    method: &'static str,
    window: Option<&[usize]>,
) -> Result<Fit> {
    let (rows, r) = (w.nrows(), w.ncols());
    let qr = w.clone().qr();
    let upper = qr.r();
    let (largest, smallest) = crate::estimation::singular_values(&upper)
        .map_or((f64::NAN, f64::NAN), |s| (s.max(), s.min()));
    let singular = || Error::Singular {
        method,
        iteration: 0,
        rcond: smallest / largest,
    };
    if !(smallest > largest * 1e-12) {
        return Err(singular());
    }
    let mut rotated = y.clone();
    qr.q_tr_mul(&mut rotated);
    let theta = upper
        .solve_upper_triangular(&rotated.rows(0, r).into_owned())
        .ok_or_else(singular)?;
    let inverse = upper
        .solve_upper_triangular(&DMatrix::identity(r, r))
        .ok_or_else(singular)?;
    let residual = y - w * &theta;
    let (std, covariance) = match window {
        Some(blocks) => lag_window_fit(&(&inverse * inverse.transpose()), w, &residual, blocks),
        None => {
            let variance = residual.norm_squared() / (rows - r) as f64;
            let std = (0..r)
                .map(|i| (variance * inverse.row(i).norm_squared()).sqrt())
                .collect();
            (std, &inverse * inverse.transpose() * variance)
        }
    };
    Ok(Fit {
        theta,
        std,
        covariance,
        condition: largest / smallest,
    })
}

/// The rows of a matrix.
pub(crate) fn rows_of(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

/// Each joint's ‖y − Wθ‖/‖y‖ on its rows (NaN for a joint whose effort is zero there).
pub(crate) fn unexplained_shares(blocks: &[JointRows], theta: &[f64]) -> Vec<f64> {
    blocks
        .iter()
        .map(|b| {
            let residual: f64 = b.residual(theta).iter().map(|e| e * e).sum();
            let effort: f64 = b.y.iter().map(|y| y * y).sum();
            if effort > 0.0 {
                (residual / effort).sqrt()
            } else {
                f64::NAN
            }
        })
        .collect()
}

/// A joint's residual σ at θ, its degrees of freedom its share of the rows less its share
/// of the parameters.
pub(crate) fn residual_sigma(
    block: &JointRows,
    theta: &DVector<f64>,
    parameters: usize,
    rows: usize,
) -> f64 {
    let n = block.y.len();
    let sum: f64 = block.residual(theta.as_slice()).iter().map(|e| e * e).sum();
    let dof = n as f64 - parameters as f64 * n as f64 / rows as f64;
    (sum / dof.max(1.0)).sqrt()
}

/// The condition number of the base regressor on the data's reference trajectory, or the
/// measured positions when the record has no reference (its derivatives by central
/// differences, every tenth sample): how well the excitation separates the base parameters.
pub fn excitation_condition(
    model: &RobotModel,
    base: &BaseParameters,
    data: &RobotData,
) -> Result<f64> {
    let ts = data.ts();
    let n = model.chain.dof();
    let motion = data.qg.as_ref().unwrap_or(&data.q);
    let derivatives: Vec<(Vec<f64>, Vec<f64>)> = motion
        .iter()
        .map(|q| {
            let qd = diffcent(q, ts);
            let qdd = diffcent(&qd, ts);
            (qd, qdd)
        })
        .collect();
    let samples: Vec<usize> = (2..data.samples().saturating_sub(2)).step_by(10).collect();
    let mut w = DMatrix::zeros(samples.len() * n, base.rank());
    for (row, &k) in samples.iter().enumerate() {
        let q: Vec<f64> = motion.iter().map(|s| s[k]).collect();
        let qd: Vec<f64> = derivatives.iter().map(|d| d.0[k]).collect();
        let qdd: Vec<f64> = derivatives.iter().map(|d| d.1[k]).collect();
        let full = base.base_regressor(&model.regressor(&q, &qd, &qdd));
        w.view_mut((row * n, 0), (n, base.rank())).copy_from(&full);
    }
    match crate::estimation::condition(&w) {
        c if c.is_finite() => Ok(c),
        _ => Err(Error::Singular {
            method: "excitation",
            iteration: 0,
            rcond: 0.0,
        }),
    }
}
