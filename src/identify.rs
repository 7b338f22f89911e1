//! The whole identification of one data set: observation matrices from the measured
//! position, the decimated torque, and the three estimators on them (docs/method.md §5.7).
//!
//! [`Problem`] holds what every method shares (built once per settings); LS is a single
//! solve, IV and AIV are [`InstrumentalStepper`]s that a caller may step or run.

use std::sync::Arc;

use nalgebra::DVector;
use serde::Serialize;

use crate::controller_fit::{ControllerFit, controller_fit, controller_warnings};
use crate::dataset::Dataset;
use crate::derivatives::{butterworth_derivatives, requantised_position, source_of};
use crate::error::{Error, Result};
use crate::estimation::instruments::{aligned_position, decimated_regressor};
use crate::estimation::{
    InstrumentSimulator, InstrumentalStepper, NoiseSchedule, Regression, ls_result,
};
use crate::identifiability;
use crate::method::Estimator;
use crate::result::{CrossCheck, IrwInfo, Method, MethodResult, Warning};
use crate::settings::{DerivativeSource, Settings};
use crate::signal::{Decimator, FilterForm, decimated_len, trim};
use crate::smoothing::{IrwDerivatives, irw_derivatives};
use crate::warnings::{self, lap_repeat_share_of_kept, reference_period};

/// What a data set is, for reports.
#[derive(Debug, Clone, Serialize)]
pub struct DataSummary {
    pub path: String,
    pub samples: usize,
    pub sample_rate: f64,
    pub ts_jitter: f64,
    /// Period of the reference in samples, if it repeats exactly.
    pub reference_period: Option<usize>,
    /// How well the declared controller explains the recorded output (identification
    /// data only; None where no controller was declared for these data).
    pub controller_fit: Option<ControllerFit>,
}

impl DataSummary {
    /// Summary of a data set.
    pub fn of(data: &Dataset) -> Self {
        Self::with_period(data, reference_period(&data.qg))
    }

    fn with_period(data: &Dataset, reference_period: Option<usize>) -> Self {
        DataSummary {
            path: data.source.clone(),
            samples: data.len(),
            sample_rate: data.sample_rate(),
            ts_jitter: data.ts_jitter,
            reference_period,
            controller_fit: None,
        }
    }
}

/// Full result of `identify`.
#[derive(Debug, Clone, Serialize)]
pub struct Identification {
    pub data: DataSummary,
    pub settings: Settings,
    /// The methods that gave a result, in table order.
    pub results: Vec<MethodResult>,
    /// The methods asked for that gave none, each with its error.
    pub failures: Vec<MethodFailure>,
}

/// A method that gave no result, and why.
#[derive(Debug, Clone, Serialize)]
pub struct MethodFailure {
    pub method: Method,
    pub error: String,
}

/// Everything the methods share for one data set and one settings value.
#[derive(Debug, Clone)]
pub struct Problem {
    settings: Settings,
    /// What the data and each regression can support (see
    /// [`identifiability`](crate::identifiability)), found once when they are built.
    data_warnings: Vec<Warning>,
    butterworth_warnings: Vec<Warning>,
    irwsm_warnings: Vec<Warning>,
    /// How well the declared controller explains the recorded output, and its warning
    /// where the record contradicts it (IV and AIV simulate that controller).
    controller_fit: Option<ControllerFit>,
    controller_warnings: Vec<Warning>,
    butterworth: Option<Arc<Regression>>,
    irwsm: Option<(Arc<Regression>, IrwInfo)>,
    reference_period: Option<usize>,
    /// Compute each instrumental result's noise-free twin (`derivative_bias`); off for a
    /// caller that reads no warnings ([`Problem::without_twin`]).
    twin: bool,
}

impl Problem {
    /// Builds the regressions the `methods` need.
    pub fn new(data: &Dataset, settings: &Settings, methods: &[Method]) -> Result<Self> {
        Self::with_derivatives(data, settings, methods, None)
    }

    /// As [`Problem::new`], reusing IRWSM derivatives already computed for this data set
    /// with the same alignment and encoder step (they do not depend on the other settings;
    /// the Monte Carlo shares them between its filter settings).
    pub fn with_derivatives(
        data: &Dataset,
        settings: &Settings,
        methods: &[Method],
        irw: Option<&IrwDerivatives>,
    ) -> Result<Self> {
        let requantised = requantised_position(&data.qm, settings)?;
        let qm: &[f64] = requantised.as_deref().unwrap_or(&data.qm);
        let (b0, b1) = settings.border();
        check_rows(
            decimated_len(data.len().saturating_sub(b0 + b1), settings.nd()),
            settings,
        )?;
        let decimator = decimator_for(settings)?;
        let y = decimated_force(data, settings, &decimator)?;
        let simulator = Arc::new(instrument_simulator(data, settings, &decimator));
        let needs =
            |source: DerivativeSource| methods.iter().any(|m| source_of(settings, *m) == source);
        let regression = |q: &[f64], qd: &[f64], qdd: &[f64]| {
            build_regression(settings, &y, &decimator, &simulator, (q, qd, qdd))
        };
        let butterworth = || -> Result<Option<(Arc<Regression>, Vec<Warning>)>> {
            if !needs(DerivativeSource::Butterworth) {
                return Ok(None);
            }
            let ((qf, qd, qdd), warnings) = butterworth_derivatives(qm, settings)?;
            let q = aligned_position(&qf, settings.pipeline_alignment());
            Ok(Some((regression(&q, &qd, &qdd)?, warnings)))
        };
        let irwsm = || -> Result<Option<(Arc<Regression>, IrwInfo)>> {
            if !needs(DerivativeSource::Irwsm) {
                return Ok(None);
            }
            let computed;
            let d = match irw {
                Some(d) => d,
                None => {
                    computed = irw_derivatives(
                        qm,
                        settings.ts(),
                        settings.nvr_search(),
                        settings.alignment(),
                    )?;
                    &computed
                }
            };
            Ok(Some((
                regression(
                    &aligned_position(&d.position, settings.alignment()),
                    &d.velocity,
                    &d.acceleration,
                )?,
                irw_info(d, settings),
            )))
        };
        // The two derivative sources are independent: build them on two threads, the
        // controller fit beside the shorter (Butterworth).
        let ((butterworth, fit), irwsm) = rayon::join(
            || (butterworth(), recorded_controller_fit(data, settings)),
            irwsm,
        );
        Ok(Self::from_regressions(
            data,
            settings,
            qm,
            (butterworth?, irwsm?),
            fit,
        ))
    }

    /// The problem of the regressions built, with what the data and each regression can
    /// support.
    fn from_regressions(
        data: &Dataset,
        settings: &Settings,
        qm: &[f64],
        (butterworth, irwsm): BuiltSources,
        fit: Option<ControllerFit>,
    ) -> Self {
        let model = settings.model();
        let (butterworth, butterworth_warnings) = match butterworth {
            Some((r, mut w)) => {
                w.extend(identifiability::regression_warnings(model, &r.w));
                (Some(r), w)
            }
            None => (None, vec![]),
        };
        let irwsm_warnings = irwsm.as_ref().map_or_else(Vec::new, |(r, _)| {
            identifiability::regression_warnings(model, &r.w)
        });
        Problem {
            settings: settings.clone(),
            data_warnings: identifiability::data_warnings(qm, settings.ts()),
            butterworth_warnings,
            irwsm_warnings,
            controller_warnings: fit.as_ref().map_or_else(Vec::new, controller_warnings),
            controller_fit: fit,
            butterworth,
            irwsm,
            reference_period: reference_period(&data.qg),
            twin: true,
        }
    }

    /// The regression (y, W and the instrument simulator) a method works on.
    pub fn regression_of(&self, method: Method) -> Arc<Regression> {
        self.regression(method).0
    }

    /// The same regressions under other settings, for settings that do not enter the
    /// regressions or the instrument simulation (those of the iterations and of the AIV
    /// noise model); the caller guarantees that nothing else changed.
    pub fn with_settings(&self, settings: Settings) -> Problem {
        Problem {
            settings,
            ..self.clone()
        }
    }

    /// The problem for `settings`, which differ from this one's at most in what the
    /// Butterworth derivatives read (see [`Settings::differs_only_for_butterworth`]): the
    /// Butterworth regression is built again, the IRWSM one is kept.
    pub fn with_butterworth_settings(&self, data: &Dataset, settings: &Settings) -> Result<Self> {
        let needs_butterworth: Vec<Method> = Method::ALL
            .into_iter()
            .filter(|&m| self.source(m) == DerivativeSource::Butterworth)
            .collect();
        let fresh = Problem::new(data, settings, &needs_butterworth)?;
        Ok(Problem {
            irwsm: self.irwsm.clone(),
            irwsm_warnings: self.irwsm_warnings.clone(),
            ..fresh
        })
    }

    /// True if `method` works on the Butterworth derivatives.
    pub fn uses_butterworth(&self, method: Method) -> bool {
        self.source(method) == DerivativeSource::Butterworth
    }

    /// True if the regression `method` works on was built (the problem was built for the
    /// methods asked, and builds only the derivatives they need).
    pub fn has_regression(&self, method: Method) -> bool {
        match self.source(method) {
            DerivativeSource::Butterworth => self.butterworth.is_some(),
            DerivativeSource::Irwsm => self.irwsm.is_some(),
        }
    }

    /// The report's summary of `data`, the data this problem was built on, from what the
    /// problem found of it (the reference's period, the controller's fit).
    pub fn data_summary(&self, data: &Dataset) -> DataSummary {
        DataSummary {
            controller_fit: self.controller_fit.clone(),
            ..DataSummary::with_period(data, self.reference_period)
        }
    }

    /// The settings this problem was built with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    fn source(&self, method: Method) -> DerivativeSource {
        source_of(&self.settings, method)
    }

    fn regression(&self, method: Method) -> (Arc<Regression>, Option<IrwInfo>) {
        match self.source(method) {
            DerivativeSource::Butterworth => (
                self.butterworth
                    .clone()
                    .expect("built for the methods asked"),
                None,
            ),
            DerivativeSource::Irwsm => {
                let (r, info) = self.irwsm.clone().expect("built for the methods asked");
                (r, Some(info))
            }
        }
    }

    /// IDIM-LS.
    pub fn ls(&self) -> Result<MethodResult> {
        let (reg, irw) = self.regression(Method::Ls);
        let (y, w) = reg.solved_rows();
        let (estimate, _) = ls_result(
            &w,
            &y,
            (
                self.settings.iteration().variance,
                self.settings.iteration().covariance,
            ),
            &self.settings.iteration().whiteness,
        )?;
        let theta = estimate.theta.clone();
        let residual_map = residual_map_of(&reg, &theta, self.settings.fp());
        let mut identifiability = self.identifiability(Method::Ls, &theta);
        identifiability.extend(self.position_warning(residual_map.as_ref()));
        identifiability.extend(self.offset_warning(&reg, &theta));
        Ok(MethodResult {
            method: Method::Ls,
            derivatives: self.source(Method::Ls),
            noise_schedule: None,
            names: self.settings.model().names(),
            estimate,
            noise_model: None,
            irw,
            history: vec![],
            warnings: vec![],
            identifiability,
            iv_cross_check: None,
            model_error_share: self.lap_share(&reg, &theta),
            derivative_bias: None,
            regressor_lead_samples: regressor_lead(&reg.y, &reg.w, &theta, self.settings.nd()),
            residual_map,
        })
    }

    /// What the data, the regression of `method` and its estimate `theta` can support.
    fn identifiability(&self, method: Method, theta: &[f64]) -> Vec<Warning> {
        let mut out = self.data_warnings.clone();
        out.extend_from_slice(match self.source(method) {
            DerivativeSource::Butterworth => &self.butterworth_warnings,
            DerivativeSource::Irwsm => &self.irwsm_warnings,
        });
        out.extend(identifiability::estimate_warnings(
            self.settings.model(),
            theta,
        ));
        if method != Method::Ls {
            out.extend(self.controller_warnings.iter().cloned());
        }
        out.extend(self.stribeck_warnings(method));
        out.extend(self.ripple_alignment_warning(method));
        out
    }

    /// A ripple term whose columns take derivatives aligned `zoh`
    /// ([`crate::warnings::ripple_alignment_warning`]; LS, IV and AIV: DIDIM's columns are the
    /// simulated loop's, whose velocity at the samples is exact).
    fn ripple_alignment_warning(&self, method: Method) -> Option<Warning> {
        if method.info().estimator == Estimator::OutputError {
            return None;
        }
        let s = &self.settings;
        let alignment = match self.source(method) {
            DerivativeSource::Butterworth => s.pipeline_alignment(),
            DerivativeSource::Irwsm => s.alignment(),
        };
        crate::warnings::ripple_alignment_warning(s.model(), alignment, s.fp(), s.fs())
    }

    /// A Stribeck term whose speeds the low-speed cut leaves out ([`crate::warnings::stribeck_cut_warning`]),
    /// or whose column takes a Butterworth velocity filtered too close to the decimate
    /// band ([`crate::warnings::stribeck_fq_warning`]; LS and IV: DIDIM's columns are the simulated loop's).
    fn stribeck_warnings(&self, method: Method) -> Vec<Warning> {
        let model = self.settings.model();
        // Most models have none: no sort of the rows' speeds for them.
        let stribeck =
            |c: &crate::model::Column| matches!(c.kind, crate::model::ColumnKind::Stribeck { .. });
        if !model.columns().iter().any(stribeck) {
            return vec![];
        }
        let (reg, _) = self.regression(method);
        let cut = low_speed_cut(model, &reg.w, self.settings.low_speed());
        let measured_velocity = self.source(method) == DerivativeSource::Butterworth
            && method.info().estimator != Estimator::OutputError;
        let s = &self.settings;
        let mut out: Vec<Warning> = cut
            .and_then(|cut| crate::warnings::stribeck_cut_warning(model, cut, s.low_speed()))
            .into_iter()
            .collect();
        if cut.is_some() {
            out.extend(crate::warnings::stribeck_margin_warning(
                s.low_speed_margin(),
            ));
        }
        if measured_velocity {
            out.extend(crate::warnings::stribeck_fq_warning(
                s.fq(),
                s.fp(),
                s.butterworth_order(),
            ));
        }
        out
    }

    /// The residual's position-periodic part the model lacks, if any.
    fn position_warning(&self, map: Option<&crate::residual_map::ResidualMap>) -> Option<Warning> {
        crate::warnings::position_periodic_warning(self.settings.model(), map?)
    }

    /// The constant force the model lacks, if it has no offset and the residual of the rows
    /// solved on has one.
    fn offset_warning(&self, reg: &Regression, theta: &[f64]) -> Option<Warning> {
        let (y, w) = reg.solved_rows();
        let e = y.as_ref() - w.as_ref() * DVector::from_column_slice(theta);
        crate::warnings::offset_missing_warning(
            self.settings.model(),
            crate::omitted_offset::omitted_offset(&w, &e),
        )
    }

    /// The problem without the noise-free twin of each instrumental result: its
    /// `derivative_bias` is None and its warning never given. For the Monte Carlo, which
    /// reads estimates and σ only (the twin is a sixth of an identification's work).
    pub fn without_twin(mut self) -> Self {
        self.twin = false;
        self
    }

    /// The bias an instrumental method's own derivatives give its estimate `theta` with the
    /// noise model `noise`: the estimate on the record's noise-free twin minus `theta`
    /// ([`derivative_bias`](crate::estimation::derivative_bias)).
    fn derivative_bias(
        &self,
        (reg, irw): (&Regression, Option<&IrwInfo>),
        theta: &[f64],
        noise: &crate::estimation::ArModel,
    ) -> Option<Vec<f64>> {
        let derivatives =
            |qm: &[f64]| crate::derivatives::same_derivatives_of(qm, &self.settings, irw);
        crate::estimation::derivative_bias(reg, theta, (&noise.d, noise.order), &derivatives)
    }

    /// A stepper for an iterative method at θ⁰, as its registry entry says (LS has none:
    /// use [`Problem::ls`]; asked for one, it gets IV's).
    pub fn stepper(&self, method: Method) -> InstrumentalStepper {
        let (reg, _) = self.regression(method);
        let settings = self.settings.iteration().clone();
        match method.info().estimator {
            Estimator::OutputError => InstrumentalStepper::output_error(reg, settings),
            Estimator::Instrumental { noise_model: true } => {
                InstrumentalStepper::new(reg, settings, self.settings.noise_model())
            }
            Estimator::Instrumental { noise_model: false } | Estimator::LeastSquares => {
                InstrumentalStepper::new(reg, settings, NoiseSchedule::None)
            }
        }
    }

    /// The result of a stepper, as far as it has gone (None before the first iteration).
    pub fn result_of(&self, method: Method, stepper: &InstrumentalStepper) -> Option<MethodResult> {
        let estimate = stepper.result()?;
        let (reg, irw) = self.regression(method);
        let model_error_share = self.lap_share(&reg, &estimate.theta);
        let last = stepper.records().last()?;
        let regressor_lead_samples =
            regressor_lead(&reg.y, &reg.w, &estimate.theta, self.settings.nd());
        let residual_map = residual_map_of(&reg, &estimate.theta, self.settings.fp());
        let mut identifiability = self.identifiability(method, &estimate.theta);
        identifiability.extend(self.position_warning(residual_map.as_ref()));
        identifiability.extend(self.offset_warning(&reg, &estimate.theta));
        let stopped = estimate.stop.stop_reason != crate::estimation::StopReason::InProgress;
        let instrumental = matches!(method.info().estimator, Estimator::Instrumental { .. });
        let derivative_bias = (self.twin && stopped && instrumental)
            .then(|| self.derivative_bias((&reg, irw.as_ref()), &estimate.theta, &last.noise_model))
            .flatten();
        if let Some(bias) = &derivative_bias {
            identifiability.extend(crate::warnings::derivative_bias_warning(
                method,
                &self.settings.model().names(),
                &estimate,
                bias,
            ));
        }
        if method.info().estimator == Estimator::OutputError {
            identifiability.extend(crate::warnings::didim_jacobian_warning(
                self.settings.iteration().didim_jacobian,
                &estimate.stop.stop_reason,
                stepper.records(),
            ));
        }
        Some(MethodResult {
            method,
            derivatives: self.source(method),
            noise_schedule: (method == Method::Aiv).then_some(stepper.schedule()),
            names: self.settings.model().names(),
            estimate,
            noise_model: (method == Method::Aiv).then(|| last.noise_model.clone()),
            irw,
            history: stepper.records().to_vec(),
            warnings: vec![],
            identifiability,
            iv_cross_check: None,
            model_error_share,
            derivative_bias,
            regressor_lead_samples,
            residual_map,
        })
    }

    /// Runs one method to its stop.
    pub fn run(&self, method: Method) -> Result<MethodResult> {
        self.run_kept(method).map(|(r, _)| r)
    }

    /// [`Problem::run`], with the stepper run (None for LS).
    fn run_kept(&self, method: Method) -> Result<(MethodResult, Option<InstrumentalStepper>)> {
        if !method.is_iterative() {
            return Ok((self.ls()?, None));
        }
        let mut stepper = self.stepper(method);
        stepper.run()?;
        let result = self
            .result_of(method, &stepper)
            .expect("a run has at least one iteration");
        Ok((result, Some(stepper)))
    }

    /// Runs `methods` (in table order) on two threads: AIV, the longest, on one; LS and IV
    /// on the other. The first method that fails fails the whole.
    pub fn run_all(&self, methods: &[Method]) -> Result<Vec<MethodResult>> {
        self.run_each(methods, false)
            .0
            .into_iter()
            .map(|(_, r)| r)
            .collect()
    }

    /// Each of `methods` run (in table order) with its own outcome, so that one failure
    /// does not hide the others' results, and the IV cross-check of AIV (see
    /// [`Problem::iv_cross_check`]) when `cross_check` is set, on the thread that is not
    /// running AIV (None if it cannot be made).
    pub fn run_each(
        &self,
        methods: &[Method],
        cross_check: bool,
    ) -> (Vec<(Method, Result<MethodResult>)>, Option<CrossCheck>) {
        let lane = |own: bool| -> Vec<Method> {
            methods
                .iter()
                .copied()
                .filter(|m| m.info().own_thread == own)
                .collect()
        };
        let run_all = |lane: Vec<Method>| -> Vec<_> {
            lane.into_iter().map(|m| (m, self.run_kept(m))).collect()
        };
        let (alone, others) = rayon::join(|| run_all(lane(true)), || run_all(lane(false)));
        let mut aiv = None;
        let mut outcomes: Vec<(Method, Result<MethodResult>)> = alone
            .into_iter()
            .chain(others)
            .map(|(m, outcome)| match outcome {
                Ok((result, stepper)) => {
                    if m == Method::Aiv {
                        aiv = stepper;
                    }
                    (m, Ok(result))
                }
                Err(e) => (m, Err(e)),
            })
            .collect();
        outcomes.sort_by_key(|(m, _)| m.index());
        // AIV's IV stage is the cross-check's IV run; read after AIV, not run beside it.
        let cross = cross_check
            .then(|| {
                self.iv_cross_check_after(methods, aiv.as_ref())
                    .ok()
                    .flatten()
            })
            .flatten();
        (outcomes, cross)
    }

    /// IV on AIV's derivatives, when AIV is among `methods` and IV uses other derivatives:
    /// what AIV is checked against (one more IV run). None when IV already uses them.
    pub fn iv_cross_check(&self, methods: &[Method]) -> Result<Option<CrossCheck>> {
        self.iv_cross_check_after(methods, None)
    }

    /// [`Problem::iv_cross_check`], read off AIV's run (`aiv`) where its IV stage converged:
    /// that stage is the IV run on AIV's regression, iteration for iteration
    /// ([`InstrumentalStepper::converged_iv_stage`]); run again only where it did not.
    pub fn iv_cross_check_after(
        &self,
        methods: &[Method],
        aiv: Option<&InstrumentalStepper>,
    ) -> Result<Option<CrossCheck>> {
        let source = self.source(Method::Aiv);
        if !methods.contains(&Method::Aiv) || self.source(Method::Iv) == source {
            return Ok(None);
        }
        let stepper = match aiv.and_then(InstrumentalStepper::converged_iv_stage) {
            Some(stage) => stage,
            None => {
                let (reg, _) = self.regression(Method::Aiv);
                let mut stepper = InstrumentalStepper::new(
                    reg,
                    self.settings.iteration().clone(),
                    NoiseSchedule::None,
                );
                stepper.run()?;
                stepper
            }
        };
        let residual_rms = stepper.records().last().map(|r| r.residual_rms);
        Ok(stepper
            .result()
            .zip(residual_rms)
            .map(|(e, residual_rms)| CrossCheck {
                derivatives: source,
                theta: e.theta,
                std: e.std,
                iterations: e.stop.iterations,
                stop_reason: e.stop.stop_reason.name(),
                residual_rms,
            }))
    }

    /// Share of the decimated residual on the rows solved on that repeats from lap to lap,
    /// for a periodic reference (the rows left out of the solve do not count).
    fn lap_share(&self, reg: &Regression, theta: &[f64]) -> Option<f64> {
        let period = self.reference_period?;
        let residual = reg.residual(theta);
        let kept = reg.kept_mask();
        (period % self.settings.nd() == 0)
            .then(|| {
                lap_repeat_share_of_kept(&residual, period / self.settings.nd(), kept.as_deref())
            })
            .flatten()
    }
}

/// Lead of the model force m = Wθ over y, in full-rate samples: the least-squares δ of
/// y(k) ≈ m(k) − δ·Δm(k), with Δm the central difference of m per full-rate sample.
pub fn regressor_lead(
    y: &DVector<f64>,
    w: &nalgebra::DMatrix<f64>,
    theta: &[f64],
    nd: usize,
) -> f64 {
    let m = w * DVector::from_column_slice(theta);
    let n = m.len();
    if n < 3 {
        return f64::NAN;
    }
    let (mut num, mut den) = (0.0, 0.0);
    for k in 1..n - 1 {
        let dm = (m[k + 1] - m[k - 1]) / (2.0 * nd as f64);
        num += (m[k] - y[k]) * dm;
        den += dm * dm;
    }
    if den > 0.0 { num / den } else { f64::NAN }
}

/// The residual y − Wθ of a regression against its rows' position and velocity (the
/// decimate filter passing up to `fp`).
fn residual_map_of(
    reg: &Regression,
    theta: &[f64],
    fp: f64,
) -> Option<crate::residual_map::ResidualMap> {
    let (q, qd) = reg.motion.as_ref()?;
    Some(crate::residual_map::residual_map(
        &reg.residual(theta),
        q,
        qd,
        fp,
    ))
}

/// The quantile of the decimated speed the low-speed cut is a fraction of.
pub const TOP_SPEED_QUANTILE: f64 = 0.95;

/// Each row's decimated speed, the viscous columns' velocity (infinite for a model without a
/// viscous term: it has no speed among its columns), and the top speed, their 95th
/// percentile, so that a glitch in qm (which a filter spreads over tens of rows) does not
/// set it.
fn row_speeds(model: &crate::model::Model, w: &nalgebra::DMatrix<f64>) -> (Vec<f64>, f64) {
    let velocity = model.velocity_columns();
    let speed: Vec<f64> = (0..w.nrows())
        .map(|i| match velocity[..] {
            [] => f64::INFINITY,
            [j] => w[(i, j)].abs(),
            _ => velocity.iter().map(|&j| w[(i, j)]).sum::<f64>().abs(),
        })
        .collect();
    let mut sorted = speed.clone();
    sorted.sort_by(f64::total_cmp);
    let top = sorted
        .get((TOP_SPEED_QUANTILE * sorted.len().saturating_sub(1) as f64).round() as usize)
        .copied()
        .unwrap_or(f64::INFINITY);
    (speed, top)
}

/// The speed below which the low-speed cut leaves rows out: `fraction` of the top speed
/// (`row_speeds`); None when `fraction` is 0 or the model has no speed column.
pub fn low_speed_cut(
    model: &crate::model::Model,
    w: &nalgebra::DMatrix<f64>,
    fraction: f64,
) -> Option<f64> {
    let top = row_speeds(model, w).1;
    (fraction > 0.0 && top.is_finite()).then_some(fraction * top)
}

/// The rows whose decimated speed (the viscous columns' velocity) is at least `fraction`
/// of the top speed (`row_speeds`) and that are more than `margin` rows from any row below
/// it; None when `fraction` is 0 (every row).
///
/// Why a margin: at rest the force is whatever holds the axis, which no column describes,
/// and the decimate filter, zero-phase, spreads it into the rows on both sides. Those rows
/// sit where a start or a stop is, where the Coulomb and Stribeck columns change, and AIV's
/// prefilter, a high-pass, weighs them most (docs/model.md, "The Stribeck term's bias").
pub fn low_speed_rows(
    model: &crate::model::Model,
    w: &nalgebra::DMatrix<f64>,
    fraction: f64,
    margin: usize,
) -> Option<Vec<usize>> {
    if fraction <= 0.0 {
        return None;
    }
    let (speed, top) = row_speeds(model, w);
    let fast: Vec<bool> = speed.iter().map(|&v| v >= fraction * top).collect();
    let kept = away_from_left_out(&fast, margin);
    Some((0..w.nrows()).filter(|&i| kept[i]).collect())
}

/// The rows of `kept` that are more than `margin` rows from every row it leaves out.
fn away_from_left_out(kept: &[bool], margin: usize) -> Vec<bool> {
    if margin == 0 {
        return kept.to_vec();
    }
    // Distance to the nearest left-out row before (and at) each row, then after it.
    let n = kept.len();
    let mut since = vec![usize::MAX; n];
    let mut last: Option<usize> = None;
    for i in 0..n {
        if !kept[i] {
            last = Some(i);
        }
        since[i] = last.map_or(usize::MAX, |j| i - j);
    }
    let mut next: Option<usize> = None;
    (0..n)
        .rev()
        .map(|i| {
            if !kept[i] {
                next = Some(i);
            }
            let until = next.map_or(usize::MAX, |j| j - i);
            since[i].min(until) > margin
        })
        .collect::<Vec<bool>>()
        .into_iter()
        .rev()
        .collect()
}

/// The measured force gτ·vir, trimmed and decimated as the regressor rows are.
fn decimated_force(
    data: &Dataset,
    settings: &Settings,
    decimator: &Decimator,
) -> Result<DVector<f64>> {
    let (b0, b1) = settings.border();
    let torque: Vec<f64> = data
        .vir
        .iter()
        .map(|v| settings.controller().gtau * v)
        .collect();
    let y = DVector::from_vec(decimator.apply(trim(&torque, b0, b1))?);
    finite("the decimated force gτ·vir", y.as_slice())?;
    Ok(y)
}

/// The closed loop the instruments are simulated with: the data's reference (and pulses),
/// the settings' controller, model and plant law.
fn instrument_simulator(
    data: &Dataset,
    settings: &Settings,
    decimator: &Decimator,
) -> InstrumentSimulator {
    InstrumentSimulator {
        reference: data.qg.clone(),
        ts: settings.ts(),
        controller: *settings.controller(),
        model: settings.model().clone(),
        integration: *settings.integration(),
        border: settings.border(),
        decimator: decimator.clone(),
        extra_volts: data.pulses.clone(),
        coulomb_column: settings.coulomb_column(),
        alignment: settings.pipeline_alignment(),
    }
}

/// What the IRW derivatives say of themselves, for the result.
fn irw_info(d: &IrwDerivatives, settings: &Settings) -> IrwInfo {
    IrwInfo {
        alignment: settings.alignment(),
        pass1: d.pass1,
        pass2: d.pass2,
        velocity_lead_samples: d.velocity_lead,
        acceleration_lead_samples: d.acceleration_lead,
    }
}

/// The regressions of the two derivative sources as built: Butterworth's with its
/// warnings, IRWSM's with what the smoother says of itself (None where no method needs one).
type BuiltSources = (
    Option<(Arc<Regression>, Vec<Warning>)>,
    Option<(Arc<Regression>, IrwInfo)>,
);

/// Identifies `data` with `methods`, in table order, and attaches the warnings.
pub fn identify(data: &Dataset, settings: &Settings, methods: &[Method]) -> Result<Identification> {
    let (outcomes, cross, summary) = match Problem::new(data, settings, methods) {
        Ok(problem) => {
            let (outcomes, cross) = problem.run_each(methods, true);
            (outcomes, cross, problem.data_summary(data))
        }
        Err(e) if methods.len() <= 1 => return Err(e),
        // One derivative source failed: find the methods it fails, run the others.
        Err(_) => {
            let (outcomes, cross) = each_method_apart(data, settings, methods);
            let summary = DataSummary {
                controller_fit: recorded_controller_fit(data, settings),
                ..DataSummary::of(data)
            };
            (outcomes, cross, summary)
        }
    };
    let (mut results, mut failures) = (vec![], vec![]);
    let mut first_error = None;
    for (method, outcome) in outcomes {
        match outcome {
            Ok(r) => results.push(r),
            Err(e) => {
                failures.push(MethodFailure {
                    method,
                    error: e.to_string(),
                });
                first_error.get_or_insert(e);
            }
        }
    }
    if let (true, Some(e)) = (results.is_empty(), first_error) {
        return Err(e);
    }
    warnings::attach(&mut results, cross);
    Ok(Identification {
        data: summary,
        settings: settings.clone(),
        results,
        failures,
    })
}

/// The fit of the declared controller to the recorded output, over the whole record.
fn recorded_controller_fit(data: &Dataset, settings: &Settings) -> Option<ControllerFit> {
    let recorded = crate::controller_fit::Recorded {
        qm: &data.qm,
        qg: &data.qg,
        vir: &data.vir,
        extra: data.pulses.as_deref(),
    };
    controller_fit(recorded, data.ts, settings.controller())
}

/// Each method on a problem of its own (what a failure of one derivative source leaves to
/// run), with AIV's IV cross-check on AIV's problem.
fn each_method_apart(
    data: &Dataset,
    settings: &Settings,
    methods: &[Method],
) -> (Vec<(Method, Result<MethodResult>)>, Option<CrossCheck>) {
    let mut cross = None;
    let outcomes = Method::EVERY
        .into_iter()
        .filter(|m| methods.contains(m))
        .map(|m| {
            let problem = Problem::new(data, settings, &[m]);
            if let (Method::Aiv, Ok(p)) = (m, &problem) {
                cross = p.iv_cross_check(methods).ok().flatten();
            }
            (m, problem.and_then(|p| p.run(m)))
        })
        .collect();
    (outcomes, cross)
}

/// The decimate filter of the settings; a filter that cannot be designed names fp and nd.
fn decimator_for(settings: &Settings) -> Result<Decimator> {
    Decimator::with_edge(
        settings.nd(),
        settings.fp() / (settings.fs() / 2.0),
        settings.filter_form(),
    )
    .map_err(|e| {
        Error::setting(
            "fp",
            format!(
                "no decimate filter for fp = {} Hz with nd = {} at {} Hz ({e}): {}",
                crate::number_format::number_text(settings.fp()),
                settings.nd(),
                settings.fs(),
                match settings.filter_form() {
                    FilterForm::TransferFunction => "use a smaller nd, or a preset other than benchmark (whose filters are the script's transfer functions)",
                    FilterForm::Sos => "choose a cut-off nearer 0.8·fs/2/nd",
                }
            ),
        )
    })
}

/// Decimated rows needed per parameter for the estimates and their diagnostics to mean
/// anything (the Ljung–Box statistic alone uses 20 lags).
pub const MIN_ROWS_PER_PARAMETER: usize = 10;
/// Decimated rows needed in any case.
pub const MIN_ROWS: usize = 60;

/// Rows a regression needs for the settings' model and the diagnostics.
fn rows_needed(settings: &Settings) -> usize {
    MIN_ROWS.max(MIN_ROWS_PER_PARAMETER * settings.model().len())
}

/// The decimated regression must have enough rows for the model and the diagnostics.
fn check_rows(rows: usize, settings: &Settings) -> Result<()> {
    let needed = rows_needed(settings);
    if rows < needed {
        return Err(Error::setting(
            "nd",
            format!(
                "decimating by {} leaves {rows} rows of the regression; at least {needed} are needed: \
                 lower nd (or raise fp), or use a longer record",
                settings.nd()
            ),
        ));
    }
    Ok(())
}

/// The regression of one derivative source: W from (q, q̇, q̈), the rows solved on after
/// the low-speed cut, and the shared y and instrument simulator.
fn build_regression(
    settings: &Settings,
    y: &DVector<f64>,
    decimator: &Decimator,
    simulator: &Arc<InstrumentSimulator>,
    motion: (&[f64], &[f64], &[f64]),
) -> Result<Arc<Regression>> {
    let w = decimated_regressor(
        settings.model(),
        motion,
        settings.border(),
        decimator,
        (settings.coulomb_column(), settings.ts()),
    )?;
    finite("the decimated regressors (derivatives of qm)", w.as_slice())?;
    let rows = low_speed_rows(
        settings.model(),
        &w,
        settings.low_speed(),
        settings.low_speed_margin(),
    );
    if let Some(r) = &rows {
        check_kept_rows(r.len(), w.nrows(), settings)?;
    }
    let (b0, b1) = settings.border();
    let mut regression = Regression::new(y.clone(), w, simulator.clone(), rows);
    regression.motion = Some((
        decimator.subsample(trim(motion.0, b0, b1)),
        decimator.subsample(trim(motion.1, b0, b1)),
    ));
    Ok(Arc::new(regression))
}

/// The rows left after the low-speed cut must still be enough.
fn check_kept_rows(kept: usize, rows: usize, settings: &Settings) -> Result<()> {
    let needed = rows_needed(settings);
    if kept < needed {
        return Err(Error::setting(
            "low_speed",
            match settings.low_speed_margin() {
                0 => format!(
                    "the low-speed cut at {} of the top speed leaves {kept} of {rows} rows; at \
                     least {needed} are needed: lower it (0 turns it off)",
                    settings.low_speed()
                ),
                m => format!(
                    "the low-speed cut at {} of the top speed with a margin of {m} rows \
                     (low_speed_margin) leaves {kept} of {rows} rows; at least {needed} are \
                     needed: lower either (0 turns it off)",
                    settings.low_speed()
                ),
            },
        ));
    }
    Ok(())
}

/// A stage's output must be finite: data of an absurd scale or filters that do not suit the
/// data end here, with the stage named, instead of in a linear solve that never returns.
fn finite(stage: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(Error::NonFinite {
            stage: "regression",
            what: format!(
                "{stage} are not finite (value {} at index {k}): the data's scale or the filter \
                 cut-offs do not suit each other",
                values[k]
            ),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::away_from_left_out;

    #[test]
    fn the_margin_leaves_out_the_rows_beside_a_left_out_one() {
        let kept: Vec<bool> = "1111011111100111".chars().map(|c| c == '1').collect();
        let text = |m: &[bool]| {
            m.iter()
                .map(|&k| if k { '1' } else { '0' })
                .collect::<String>()
        };
        assert_eq!(text(&away_from_left_out(&kept, 0)), "1111011111100111");
        assert_eq!(text(&away_from_left_out(&kept, 1)), "1110001111000011");
        assert_eq!(text(&away_from_left_out(&kept, 2)), "1100000110000001");
        assert_eq!(text(&away_from_left_out(&kept, 9)), "0000000000000000");
        assert_eq!(text(&away_from_left_out(&[true; 5], 3)), "11111");
    }
}
