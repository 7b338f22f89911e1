//! IDIM-IV and IDIM-AIV as a stepper: one `step()` is one iteration (docs/method.md §7, §10).
//!
//! Each iteration simulates the closed loop at the current estimate to build the
//! instruments Z, filters y, W and Z by the current noise model D (D = 1 for IV), solves
//! θ = (Z_fᵀW_f)⁻¹Z_fᵀy_f and records everything about the solve. The noise schedule says
//! when D changes:
//! - [`NoiseSchedule::None`]: never (IDIM-IV [P §3.3]);
//! - [`NoiseSchedule::Every`]: re-identified from the residual of every iteration (the
//!   paper's AIV, [P Fig. 3]);
//! - [`NoiseSchedule::Once`]: IV to convergence, then D fitted once on that residual and
//!   the instruments iterated with D fixed (Ljung's IV4 stage structure; "Read this first",
//!   item 5, R1).

use std::borrow::Cow;
use std::sync::Arc;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::ar::{ArModel, ar_order_by_aic, prefilter};
use super::instruments::InstrumentSimulator;
use super::lag_window::CovarianceForm;
use super::linear::{IvSolve, VarianceConvention, iv_solve};
use super::ls::relative_error_pct;
use super::output_error::{
    DidimJacobian, force_sensitivity, output_error_solve, sensitivity_solve, simulated_force,
};
use super::{EstimateSummary, StopSummary};
use crate::diagnostics::{WhitenessSettings, whiteness};
use crate::error::{Error, Result};

/// Floor of the denominator of the relative change (eq. S14).
pub const CHANGE_FLOOR: f64 = 1e-9;

crate::choice_enum! {
    /// When the AR noise model is (re-)identified.
    pub enum NoiseSchedule {
        /// No noise model (IDIM-IV).
        None = "none",
        /// Re-identified every iteration (the paper's AIV).
        Every = "every",
        /// Fitted once on the converged IV residual, then held fixed.
        Once = "once",
    }
}

/// Iteration settings shared by IV and AIV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IterationSettings {
    /// Starting estimate θ⁰.
    pub theta0: Vec<f64>,
    /// Iteration cap (all stages together).
    pub max_iter: usize,
    /// Convergence tolerance on the relative change (eq. S14).
    pub tolerance: f64,
    /// Largest AR order searched by AIC.
    pub max_ar: usize,
    pub variance: VarianceConvention,
    pub whiteness: WhitenessSettings,
    /// The Jacobian of DIDIM's step (left out of the JSON at its default).
    #[serde(default, skip_serializing_if = "crate::choice::is_default")]
    pub didim_jacobian: DidimJacobian,
    /// How the σ are computed from the residual (left out of the JSON at its default).
    #[serde(default, skip_serializing_if = "crate::choice::is_default")]
    pub covariance: CovarianceForm,
}

/// Which stage of the method an iteration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Instruments only, no noise model.
    Iv,
    /// Noise model re-identified every iteration.
    NoiseModelEvery,
    /// Noise model fixed (fitted once on the converged IV residual).
    NoiseModelFixed,
    /// DIDIM's output-error solve on the simulated regressor.
    OutputError,
}

/// How an iteration solves for θ from the simulated regressor Z.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Solver {
    /// IV: θ = (ZᵀW)⁻¹Zᵀy, Z the instruments (IDIM-IV, IDIM-AIV).
    Instrumental,
    /// Output error: θ = argmin ‖y − Zθ‖², Z the regressor of the simulated closed loop, so
    /// that Zθ is the force the simulated loop would need (one Gauss–Newton step of DIDIM:
    /// the simulated force is linear in θ at the simulated states).
    OutputError,
}

/// Why an iterative method stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum StopReason {
    /// A closed-form estimate (LS): no iterations.
    Direct,
    /// Not stopped yet: the last iterate of a run being stepped.
    InProgress,
    /// The relative change fell below the tolerance.
    Converged,
    /// The iteration cap was reached first.
    CapReached,
    /// The estimates repeat with this period instead of converging.
    Cycling { period: usize },
    /// An iteration failed (singular system, simulation diverged); the last good iterate is kept.
    Diverged { iteration: usize, why: String },
}

impl StopReason {
    /// Short name used in tables and JSON (`converged`, `cap_reached`, …).
    pub fn name(&self) -> &'static str {
        match self {
            StopReason::Direct => "direct",
            StopReason::InProgress => "in_progress",
            StopReason::Converged => "converged",
            StopReason::CapReached => "cap_reached",
            StopReason::Cycling { .. } => "cycling",
            StopReason::Diverged { .. } => "diverged",
        }
    }
}

/// Everything about one iteration.
#[derive(Debug, Clone, Serialize)]
pub struct IterationRecord {
    /// 1-based: the estimate of the it-th solve.
    pub iteration: usize,
    pub stage: Stage,
    /// Estimate, covariance and whiteness of this solve.
    pub estimate: EstimateSummary,
    /// Relative change from the previous iterate (eq. S14).
    pub change: f64,
    /// Relative change of the residual norm (eq. S15), from the second iteration on.
    pub residual_change: Option<f64>,
    /// RMS of the unfiltered residual y − Wθ.
    pub residual_rms: f64,
    /// The noise model D used in this solve.
    pub noise_model: ArModel,
    /// The iteration whose residual D was fitted on (None for D = 1).
    pub noise_model_from: Option<usize>,
    /// The AR order chosen from this iteration's residual, when one is fitted.
    pub ar_order_chosen: Option<usize>,
    /// The simulation floored a non-positive mass for this iterate's instruments.
    pub mass_floored: bool,
}

/// The regression an iterative method works on: decimated torque y, observation matrix W
/// and the simulator of its instruments.
#[derive(Debug, Clone)]
pub struct Regression {
    pub y: DVector<f64>,
    pub w: DMatrix<f64>,
    pub simulator: Arc<InstrumentSimulator>,
    /// The rows the estimates are solved on (None: all): the low-speed rows are left out
    /// after the noise-model prefilter, which runs over the whole series.
    pub rows: Option<Vec<usize>>,
    /// cond(W) over the rows solved on, computed once.
    pub cond_w: f64,
    /// The decimated position and velocity of every row (the residual's diagnostics).
    pub motion: Option<(Vec<f64>, Vec<f64>)>,
}

impl Regression {
    /// A regression solved on `rows` only (None: all).
    pub fn new(
        y: DVector<f64>,
        w: DMatrix<f64>,
        simulator: Arc<InstrumentSimulator>,
        rows: Option<Vec<usize>>,
    ) -> Self {
        let cond_w = condition_of(select_rows(w.clone(), rows.as_deref()));
        Regression {
            y,
            w,
            simulator,
            rows,
            cond_w,
            motion: None,
        }
    }

    /// y and W on the rows solved on (borrowed when every row is).
    pub fn solved_rows(&self) -> (Cow<'_, DVector<f64>>, Cow<'_, DMatrix<f64>>) {
        match &self.rows {
            None => (Cow::Borrowed(&self.y), Cow::Borrowed(&self.w)),
            Some(r) => (
                Cow::Owned(self.y.select_rows(r.iter())),
                Cow::Owned(self.w.select_rows(r.iter())),
            ),
        }
    }

    /// The unfiltered residual y − Wθ over every row.
    pub fn residual(&self, theta: &[f64]) -> Vec<f64> {
        (&self.y - &self.w * DVector::from_column_slice(theta))
            .iter()
            .copied()
            .collect()
    }

    /// Sets to zero the values (one per row) of the rows left out of the solve: their misfit
    /// (a sign at standstill, a reversal) is model error of the low-speed rows, which the
    /// estimate does not answer for, and would shape the noise model or the lap repetition.
    pub fn zero_left_out(&self, values: &mut [f64]) {
        if let Some(kept) = self.kept_mask() {
            for (v, k) in values.iter_mut().zip(kept) {
                if !k {
                    *v = 0.0;
                }
            }
        }
    }

    /// Which rows are solved on, as a mask over all rows (None: every row).
    pub fn kept_mask(&self) -> Option<Vec<bool>> {
        self.rows.as_ref().map(|rows| {
            let mut kept = vec![false; self.y.len()];
            for &i in rows {
                kept[i] = true;
            }
            kept
        })
    }
}

/// The filtered rows (indices after dropping the first `p`) whose prefilter window
/// `t − p..=t` lies wholly in the rows `kept` marks.
pub(crate) fn rows_with_whole_window(kept: &[bool], p: usize) -> Vec<usize> {
    let mut out = Vec::with_capacity(kept.len());
    let mut run = 0; // kept rows in a row ending at t
    for (t, &k) in kept.iter().enumerate() {
        run = if k { run + 1 } else { 0 };
        if t >= p && run > p {
            out.push(t - p);
        }
    }
    out
}

/// Z, W and y prefiltered by the noise model D (of `order`; 0: none) and cut to the rows
/// solved on. The prefilter drops its first p rows: row j of the filtered series is row
/// j + p, and it is kept only if every row its window reaches (j..=j + p) is kept (`kept`;
/// None: all), so that a left-out row's error does not leak into the rows solved on. The
/// filtered rows solved on are returned with them (None: all).
pub(crate) fn solved_filtered_rows(
    (w, y, z): (&DMatrix<f64>, &DVector<f64>, DMatrix<f64>),
    (d, order): (&[f64], usize),
    kept: Option<Vec<bool>>,
) -> FilteredRows {
    let (wf, yf, zf) = if order == 0 {
        (w.clone(), y.clone(), z)
    } else {
        (
            filter_columns(d, w),
            DVector::from_vec(prefilter(d, y.as_slice())),
            filter_columns(d, &z),
        )
    };
    let p = if order == 0 { 0 } else { d.len() - 1 };
    let shifted = kept.map(|kept| rows_with_whole_window(&kept, p));
    let rows = shifted.as_deref();
    (
        select_rows(zf, rows),
        select_rows(wf, rows),
        select_vector(yf, rows),
        shifted,
    )
}

/// Z, W and y as solved on, and the filtered rows they are (None: all).
pub(crate) type FilteredRows = (DMatrix<f64>, DMatrix<f64>, DVector<f64>, Option<Vec<usize>>);

/// The rows `rows` of `m` (all of it for None).
fn select_rows(m: DMatrix<f64>, rows: Option<&[usize]>) -> DMatrix<f64> {
    match rows {
        None => m,
        Some(r) => m.select_rows(r.iter()),
    }
}

/// The entries `rows` of `v` (all of it for None).
fn select_vector(v: DVector<f64>, rows: Option<&[usize]>) -> DVector<f64> {
    match rows {
        None => v,
        Some(r) => v.select_rows(r.iter()),
    }
}

/// IV / AIV iterations, one per `step()`.
#[derive(Debug, Clone)]
pub struct InstrumentalStepper {
    regression: Arc<Regression>,
    settings: IterationSettings,
    schedule: NoiseSchedule,
    solver: Solver,
    name: &'static str,
    theta: Vec<f64>,
    noise: ArModel,
    noise_from: Option<usize>,
    stage: Stage,
    records: Vec<IterationRecord>,
    stop: Option<StopReason>,
}

impl InstrumentalStepper {
    /// A stepper at θ⁰, before the first iteration.
    pub fn new(
        regression: Arc<Regression>,
        settings: IterationSettings,
        schedule: NoiseSchedule,
    ) -> Self {
        let (name, stage) = match schedule {
            NoiseSchedule::None => ("IDIM-IV", Stage::Iv),
            NoiseSchedule::Every => ("IDIM-AIV", Stage::NoiseModelEvery),
            NoiseSchedule::Once => ("IDIM-AIV", Stage::Iv),
        };
        InstrumentalStepper {
            theta: settings.theta0.clone(),
            regression,
            settings,
            schedule,
            solver: Solver::Instrumental,
            name,
            noise: ArModel::identity(),
            noise_from: None,
            stage,
            records: Vec::new(),
            stop: None,
        }
    }

    /// DIDIM at θ⁰: output-error solves, no noise model.
    pub fn output_error(regression: Arc<Regression>, settings: IterationSettings) -> Self {
        InstrumentalStepper {
            solver: Solver::OutputError,
            name: "DIDIM",
            stage: Stage::OutputError,
            ..InstrumentalStepper::new(regression, settings, NoiseSchedule::None)
        }
    }

    /// Iterations done so far.
    pub fn records(&self) -> &[IterationRecord] {
        &self.records
    }

    /// Why the method stopped, once it has.
    pub fn stop_reason(&self) -> Option<&StopReason> {
        self.stop.as_ref()
    }

    /// The schedule of this stepper.
    pub fn schedule(&self) -> NoiseSchedule {
        self.schedule
    }

    /// The settings of this stepper.
    pub fn settings(&self) -> &IterationSettings {
        &self.settings
    }

    /// Runs to the stop; returns the stop reason.
    pub fn run(&mut self) -> Result<&StopReason> {
        while self.stop.is_none() {
            self.step()?;
        }
        Ok(self.stop.as_ref().expect("loop ends when stopped"))
    }

    /// One iteration. Returns the new record, or `None` if the method has already stopped.
    ///
    /// A failure at the first iteration is an error (there is no estimate to keep); later
    /// failures stop the method with [`StopReason::Diverged`] and keep the last iterate.
    pub fn step(&mut self) -> Result<Option<&IterationRecord>> {
        if self.stop.is_some() {
            return Ok(None);
        }
        let iteration = self.records.len() + 1;
        let (mut record, residual) = match self.solve(iteration) {
            Ok(solved) => solved,
            Err(e) if iteration == 1 => return Err(e),
            Err(e) => {
                self.stop = Some(StopReason::Diverged {
                    iteration,
                    why: e.to_string(),
                });
                return Ok(None);
            }
        };
        let converged = record.change < self.settings.tolerance;
        self.theta = record.estimate.theta.clone();
        // Noise-model schedule: `every` refits after each solve; `once` fits when its IV
        // stage converges and then holds D fixed (that convergence is a switch, not a stop).
        let once_switch =
            self.schedule == NoiseSchedule::Once && self.stage == Stage::Iv && converged;
        let mut next_stop = None;
        if self.schedule == NoiseSchedule::Every || once_switch {
            match self.fit_noise_model(&residual, iteration) {
                Ok(m) => {
                    record.ar_order_chosen = Some(m.order);
                    self.noise = m;
                    self.noise_from = Some(iteration);
                    if once_switch {
                        self.stage = Stage::NoiseModelFixed;
                    }
                }
                Err(e) => {
                    next_stop = Some(StopReason::Diverged {
                        iteration,
                        why: e.to_string(),
                    })
                }
            }
        }
        if converged && !once_switch {
            next_stop = next_stop.or(Some(StopReason::Converged));
        }
        self.records.push(record);
        if next_stop.is_none() {
            next_stop = self.cycling().or_else(|| {
                (iteration >= self.settings.max_iter).then_some(StopReason::CapReached)
            });
        }
        self.stop = next_stop;
        Ok(self.records.last())
    }

    /// DIDIM's full Gauss–Newton step from the current iterate, `z` its simulated regressor
    /// (unfiltered: DIDIM has no noise model), solved on `rows`: the solve of the next
    /// iterate and the force residual y − τ_s(θ) − JΔθ it predicts on every row.
    fn sensitivity_step(
        &self,
        z: &DMatrix<f64>,
        rows: Option<&[usize]>,
        iteration: usize,
    ) -> Result<(IvSolve, Vec<f64>)> {
        let reg = &*self.regression;
        let force = simulated_force(z, &self.theta);
        let jacobian = force_sensitivity(&reg.simulator, &self.theta, &force)?;
        let force_residual = &reg.y - force;
        let fit = sensitivity_solve(
            &select_rows(jacobian.clone(), rows),
            &select_vector(force_residual.clone(), rows),
            &self.theta,
            (self.settings.variance, self.settings.covariance),
            iteration,
        )?;
        let step: Vec<f64> = fit
            .theta
            .iter()
            .zip(&self.theta)
            .map(|(t, p)| t - p)
            .collect();
        let predicted = force_residual - jacobian * DVector::from_vec(step);
        Ok((fit, predicted.as_slice().to_vec()))
    }

    fn fit_noise_model(&self, residual: &[f64], iteration: usize) -> Result<ArModel> {
        let mean = residual.iter().sum::<f64>() / residual.len() as f64;
        let mut centred: Vec<f64> = residual.iter().map(|v| v - mean).collect();
        // The rows left out of the solve (low speed: sticking, reversals) carry model error,
        // not noise: they are zeroed so that their spikes do not shape the noise model.
        self.regression.zero_left_out(&mut centred);
        ar_order_by_aic(&centred, self.settings.max_ar).map_err(|e| match e {
            Error::Singular { method, rcond, .. } => Error::Singular {
                method,
                iteration,
                rcond,
            },
            other => other,
        })
    }

    /// One IV solve at the current iterate: its record and the unfiltered residual y − Wθ.
    fn solve(&self, iteration: usize) -> Result<(IterationRecord, Vec<f64>)> {
        let reg = &*self.regression;
        let instruments = reg.simulator.instruments(&self.theta)?;
        let d = &self.noise.d;
        // DIDIM's residual is y − Zθ on the unfiltered Z: keep it only for that solve, so
        // that an IV iteration does not copy its instruments.
        let unfiltered_z = (self.solver == Solver::OutputError).then(|| instruments.z.clone());
        let (zf, wf, yf, shifted) = solved_filtered_rows(
            (&reg.w, &reg.y, instruments.z),
            (d, self.noise.order),
            reg.kept_mask(),
        );
        let rows = shifted.as_deref();
        let (fit, raw_residual) = match (self.solver, &unfiltered_z) {
            (Solver::OutputError, Some(z))
                if self.settings.didim_jacobian == DidimJacobian::Sensitivity =>
            {
                self.sensitivity_step(z, rows, iteration)?
            }
            (Solver::OutputError, Some(z)) => {
                let fit = output_error_solve(
                    &zf,
                    &yf,
                    (self.settings.variance, self.settings.covariance),
                    iteration,
                )?;
                let residual = (&reg.y - simulated_force(z, &fit.theta))
                    .as_slice()
                    .to_vec();
                (fit, residual)
            }
            _ => {
                let fit = iv_solve(
                    &zf,
                    &wf,
                    &yf,
                    self.settings.variance,
                    self.settings.covariance,
                    self.name,
                    iteration,
                )?;
                let residual = reg.residual(&fit.theta);
                (fit, residual)
            }
        };
        let record = self.record_of(iteration, fit, &raw_residual, instruments.mass_floored);
        Ok((record, raw_residual))
    }

    /// The record of iteration `iteration`'s solve `fit`, whose unfiltered residual is
    /// `raw_residual`: the estimate, its change from the current iterate and the residual's.
    fn record_of(
        &self,
        iteration: usize,
        fit: IvSolve,
        raw_residual: &[f64],
        mass_floored: bool,
    ) -> IterationRecord {
        let reg = &*self.regression;
        let white = whiteness(&fit.residual, &self.settings.whiteness, self.noise.order);
        let change = relative_change(&fit.theta, &self.theta);
        let rms =
            (raw_residual.iter().map(|v| v * v).sum::<f64>() / raw_residual.len() as f64).sqrt();
        let residual_change = self
            .records
            .last()
            .map(|prev| (rms - prev.residual_rms).abs() / prev.residual_rms);
        let estimate = EstimateSummary::new(
            fit.theta,
            fit.covariance,
            Some(fit.covariance_sym),
            fit.sigma2,
            fit.residual.len(),
            reg.cond_w,
            relative_error_pct(raw_residual, &reg.y),
            white,
            StopSummary {
                iterations: Some(iteration),
                stop_reason: StopReason::InProgress,
            },
        )
        .with_covariance_form(self.settings.covariance);
        IterationRecord {
            iteration,
            stage: self.stage,
            estimate,
            change,
            residual_change,
            residual_rms: rms,
            noise_model: self.noise.clone(),
            noise_model_from: self.noise_from,
            ar_order_chosen: None,
            mass_floored,
        }
    }

    /// With the `once` schedule, the IV stage up to its convergence (the switch to the noise
    /// model) as an IV stepper of its own, stopped converged: the same iterations an IV
    /// stepper on this regression from θ⁰ runs (same solves, same checks, the same first
    /// converged iterate), without running them again. None when the IV stage did not
    /// converge (it cycled, hit the cap or failed first) or the schedule is another.
    pub fn converged_iv_stage(&self) -> Option<Self> {
        if self.schedule != NoiseSchedule::Once || self.solver != Solver::Instrumental {
            return None;
        }
        let switch = self
            .records
            .iter()
            .position(|r| r.stage == Stage::Iv && r.change < self.settings.tolerance)?;
        let mut s = self.clone();
        s.records.truncate(switch + 1);
        s.records[switch].ar_order_chosen = None;
        s.theta = s.records[switch].estimate.theta.clone();
        s.schedule = NoiseSchedule::None;
        s.name = "IDIM-IV";
        s.noise = ArModel::identity();
        s.noise_from = None;
        s.stage = Stage::Iv;
        s.stop = Some(StopReason::Converged);
        Some(s)
    }

    /// This stepper for a largest AR order of `max_ar`, keeping what the order does not
    /// touch: with the `once` schedule, the IV stage up to its convergence (the switch), where
    /// the noise model is fitted again under the new cap; the stepper then stands where
    /// [`InstrumentalStepper::step`] would have left it at the switch, so running it on gives
    /// the run from θ⁰ exactly. None when there is no converged IV stage to keep.
    pub fn with_max_ar(&self, max_ar: usize) -> Option<Self> {
        if self.schedule != NoiseSchedule::Once {
            return None;
        }
        let switch = self
            .records
            .iter()
            .position(|r| r.stage == Stage::Iv && r.change < self.settings.tolerance)?;
        let iteration = switch + 1;
        let mut s = self.clone();
        s.settings.max_ar = max_ar;
        s.records.truncate(iteration);
        s.theta = s.records[switch].estimate.theta.clone();
        s.noise = ArModel::identity();
        s.noise_from = None;
        s.stage = Stage::Iv;
        s.stop = None;
        let residual = s.regression.residual(&s.theta);
        match s.fit_noise_model(&residual, iteration) {
            Ok(m) => {
                s.records[switch].ar_order_chosen = Some(m.order);
                s.noise = m;
                s.noise_from = Some(iteration);
                s.stage = Stage::NoiseModelFixed;
                s.stop = s.cycling().or_else(|| {
                    (iteration >= s.settings.max_iter).then_some(StopReason::CapReached)
                });
            }
            Err(e) => {
                s.records[switch].ar_order_chosen = None;
                s.stop = Some(StopReason::Diverged {
                    iteration,
                    why: e.to_string(),
                });
            }
        }
        Some(s)
    }

    /// Period 2..=4 repetition of the iterates without convergence.
    fn cycling(&self) -> Option<StopReason> {
        let last = self.records.last()?;
        if last.change < self.settings.tolerance {
            return None;
        }
        let n = self.records.len();
        let back = |period: usize| {
            let older = &self.records[n.checked_sub(period + 1)?];
            (older.stage == last.stage).then_some(&older.estimate.theta[..])
        };
        cycle_period(&last.estimate.theta, back, self.settings.tolerance)
            .map(|period| StopReason::Cycling { period })
    }

    /// The final result: the last iterate with the stop reason.
    pub fn result(&self) -> Option<EstimateSummary> {
        let last = self.records.last()?;
        let mut estimate = last.estimate.clone();
        estimate.stop = StopSummary {
            iterations: Some(self.records.len()),
            stop_reason: self.stop.clone().unwrap_or(StopReason::InProgress),
        };
        Some(estimate)
    }
}

/// The period, 2 to 4, with which the iterate `last` repeats an earlier one of its stage
/// (`back(period)`: the iterate `period` iterations before it, None before the stage's
/// start): their relative change below `tolerance`. The axis and the robots stop on it
/// ([`StopReason::Cycling`]) when the last change did not converge.
pub fn cycle_period<'a>(
    last: &[f64],
    back: impl Fn(usize) -> Option<&'a [f64]>,
    tolerance: f64,
) -> Option<usize> {
    (2..=4)
        .find(|&period| back(period).is_some_and(|older| relative_change(last, older) < tolerance))
}

/// max_j |θ_j − θ_j^prev| / max(|θ_j^prev|, floor) (eq. S14).
pub fn relative_change(theta: &[f64], previous: &[f64]) -> f64 {
    theta
        .iter()
        .zip(previous)
        .map(|(t, p)| (t - p).abs() / p.abs().max(CHANGE_FLOOR))
        .fold(0.0, f64::max)
}

fn filter_columns(d: &[f64], m: &DMatrix<f64>) -> DMatrix<f64> {
    let cols: Vec<Vec<f64>> = m
        .column_iter()
        .map(|c| prefilter(d, c.as_slice()))
        .collect();
    let rows = cols[0].len();
    DMatrix::from_fn(rows, cols.len(), |i, j| cols[j][i])
}

fn condition_of(w: DMatrix<f64>) -> f64 {
    super::linear::condition(&w.qr().r())
}
