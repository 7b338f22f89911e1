//! Identification settings: raw values from the command line, a TOML file or the interface
//! are checked once into [`Settings`]; the core accepts only that.
//!
//! Presets (ALGORITHMS.md §2 and "Read this first", item 3):
//! - `good`: the paper's good a-priori knowledge, Butterworth 60 Hz, decimate 40 Hz (n_d 10);
//! - `poor`: the paper's poor case, 180 Hz / 120 Hz (n_d = round(0.8·500/120) = 3);
//! - `benchmark`: the EMPS benchmark script `Script_IDIM_LS.m`: Butterworth 100 Hz, n_d 10,
//!   offset on (off with asymmetric friction), only the first 49 samples trimmed, σ from
//!   MATLAB's `std` of the residual.
//!
//! Explicit values override a preset's.

use serde::{Deserialize, Serialize};

use crate::dataset::FileScalars;
use crate::diagnostics::WhitenessSettings;
use crate::error::{Error, Result};
use crate::estimation::{IterationSettings, NoiseSchedule, VarianceConvention};
use crate::model::{Friction, ModelSpec};
use crate::signal::FilterForm;
use crate::simulation::{Controller, Integration};
use crate::smoothing::{NvrSearch, SlopeAlignment};

/// Where the derivatives of the measured position come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum DerivativeSource {
    /// Butterworth zero-phase low-pass, then central differences twice.
    Butterworth,
    /// Integrated-random-walk smoother applied twice.
    Irwsm,
}

/// A named group of defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum, Default)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// Butterworth 60 Hz, decimate 40 Hz (the paper's Table 1).
    #[default]
    Good,
    /// Butterworth 180 Hz, decimate 120 Hz (the paper's Table 2).
    Poor,
    /// The EMPS benchmark script's exact LS conventions.
    Benchmark,
}

/// Settings as a user gives them: every field optional, nothing checked yet.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawSettings {
    pub preset: Option<Preset>,
    pub fq: Option<f64>,
    pub fp: Option<f64>,
    pub nd: Option<usize>,
    pub max_ar: Option<usize>,
    pub offset: Option<bool>,
    pub friction: Option<Friction>,
    pub derivatives: Option<DerivativeSource>,
    pub kp: Option<f64>,
    pub kv: Option<f64>,
    pub gtau: Option<f64>,
    pub delay: Option<usize>,
    pub max_iter: Option<usize>,
    pub theta0: Option<Vec<f64>>,
    pub noise_model: Option<NoiseSchedule>,
    pub alignment: Option<SlopeAlignment>,
    /// Requantise the measured position to this encoder step, m (coarser-encoder emulation).
    pub encoder_step: Option<f64>,
    /// Autocorrelation lags reported in the whiteness diagnostics.
    pub acf_lags: Option<usize>,
}

/// Validated settings of one identification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    pub preset: Preset,
    /// Sampling rate of the data, Hz.
    pub fs: f64,
    pub controller: Controller,
    pub model: ModelSpec,
    /// Derivatives of LS and IV.
    pub derivatives_ls_iv: DerivativeSource,
    /// Derivatives of AIV.
    pub derivatives_aiv: DerivativeSource,
    pub butterworth_order: usize,
    /// Butterworth cut-off, Hz.
    pub fq: f64,
    /// Decimation factor.
    pub nd: usize,
    /// Pass-band edge of the decimate filter actually used, Hz.
    pub fp: f64,
    /// The cut-off asked for, if one was (it sets `nd` when `nd` is not given).
    pub fp_requested: Option<f64>,
    /// Samples trimmed at the start and at the end of every full-rate series.
    pub border: (usize, usize),
    /// Realisation of the Butterworth and decimate filters.
    pub filter_form: FilterForm,
    pub iteration: IterationSettings,
    /// AIV noise-model schedule.
    pub noise_model: NoiseSchedule,
    pub alignment: SlopeAlignment,
    pub integration: Integration,
    pub nvr_search: NvrSearch,
    /// Encoder step the measured position is requantised to, m (None: as recorded).
    pub encoder_step: Option<f64>,
}

/// Default IV/AIV tolerance on the relative change.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;
/// Default iteration cap.
pub const DEFAULT_MAX_ITER: usize = 50;
/// Default largest AR order.
pub const DEFAULT_MAX_AR: usize = 10;
/// Default border trimmed at both ends, samples.
pub const DEFAULT_BORDER: usize = 50;

impl RawSettings {
    /// Values of `other` that are set replace those of `self`.
    pub fn overridden_by(&self, other: &RawSettings) -> RawSettings {
        macro_rules! pick {
            ($($f:ident),*) => { RawSettings { $($f: other.$f.clone().or_else(|| self.$f.clone()),)* } };
        }
        pick!(
            preset,
            fq,
            fp,
            nd,
            max_ar,
            offset,
            friction,
            derivatives,
            kp,
            kv,
            gtau,
            delay,
            max_iter,
            theta0,
            noise_model,
            alignment,
            encoder_step,
            acf_lags
        )
    }

    /// Checks everything against the data's sampling rate; scalars from the data file are
    /// the controller defaults.
    pub fn validate(&self, fs: f64, file: &FileScalars) -> Result<Settings> {
        let preset = self.preset.unwrap_or_default();
        let nyquist = fs / 2.0;
        let (preset_fq, preset_fp, preset_nd) = match preset {
            Preset::Good => (60.0, Some(40.0), None),
            Preset::Poor => (180.0, Some(120.0), None),
            Preset::Benchmark => (100.0, None, Some(10)),
        };
        let fq = self.fq.unwrap_or(preset_fq);
        check_frequency("fq", fq, nyquist)?;
        // fp and nd default from each other; a preset supplies one of them.
        let (fp_given, nd_given) = (self.fp, self.nd);
        let (fp_requested, nd) = match (fp_given, nd_given) {
            (_, Some(nd)) => (fp_given, nd),
            (Some(fp), None) => (Some(fp), factor_for_cutoff(fp, nyquist)?),
            (None, None) => match (preset_fp, preset_nd) {
                (_, Some(nd)) => (None, nd),
                (Some(fp), None) => (Some(fp), factor_for_cutoff(fp, nyquist)?),
                (None, None) => unreachable!("every preset sets fp or nd"),
            },
        };
        if let Some(fp) = fp_requested {
            check_frequency("fp", fp, nyquist)?;
        }
        if nd == 0 {
            return Err(Error::setting(
                "nd",
                "the decimation factor must be at least 1 (found 0)",
            ));
        }
        let fp = match (fp_given, nd_given) {
            (Some(fp), Some(nd)) => {
                if fp >= nyquist / nd as f64 {
                    return Err(Error::setting(
                        "fp",
                        format!(
                            "cut-off {fp} Hz is not below the decimated Nyquist frequency {} Hz (fs/2/nd with nd = {nd})",
                            nyquist / nd as f64
                        ),
                    ));
                }
                fp
            }
            _ => 0.8 * nyquist / nd as f64,
        };
        let friction = self.friction.unwrap_or_default();
        let offset = match self.offset {
            Some(v) => v,
            None => preset == Preset::Benchmark && friction == Friction::Symmetric,
        };
        let model = ModelSpec::new(friction, offset)?;
        let controller = Controller {
            kp: positive("kp", self.kp.or(file.kp).unwrap_or(Controller::EMPS.kp))?,
            kv: positive("kv", self.kv.or(file.kv).unwrap_or(Controller::EMPS.kv))?,
            gtau: positive(
                "gtau",
                self.gtau.or(file.gtau).unwrap_or(Controller::EMPS.gtau),
            )?,
            delay: match self.delay.unwrap_or(0) {
                d @ (0 | 1) => d,
                d => {
                    return Err(Error::setting(
                        "delay",
                        format!("the controller delay is 0 or 1 sample, found {d}"),
                    ));
                }
            },
            saturation: Controller::EMPS.saturation,
        };
        let max_ar = self.max_ar.unwrap_or(DEFAULT_MAX_AR);
        if max_ar == 0 {
            return Err(Error::setting(
                "max_ar",
                "the maximum AR order must be at least 1 (found 0)",
            ));
        }
        let max_iter = self.max_iter.unwrap_or(DEFAULT_MAX_ITER);
        if max_iter == 0 {
            return Err(Error::setting(
                "max_iter",
                "the iteration cap must be at least 1 (found 0)",
            ));
        }
        let theta0 = match &self.theta0 {
            Some(v) => model.parameters(v).map_err(|e| match e {
                Error::Setting { what, .. } => Error::setting("theta0", what),
                other => other,
            })?,
            None => default_theta0(&model),
        };
        let (border, variance, filter_form) = match preset {
            Preset::Benchmark => (
                (49, 0),
                VarianceConvention::SampleStd,
                FilterForm::TransferFunction,
            ),
            _ => (
                (DEFAULT_BORDER, DEFAULT_BORDER),
                VarianceConvention::Unbiased,
                FilterForm::Sos,
            ),
        };
        let noise_model = match self.noise_model.unwrap_or(NoiseSchedule::Once) {
            NoiseSchedule::None => {
                return Err(Error::setting(
                    "noise_model",
                    "AIV needs a noise model: `every` or `once`",
                ));
            }
            s => s,
        };
        Ok(Settings {
            preset,
            fs,
            controller,
            model,
            derivatives_ls_iv: self.derivatives.unwrap_or(DerivativeSource::Butterworth),
            derivatives_aiv: self.derivatives.unwrap_or(DerivativeSource::Irwsm),
            butterworth_order: 4,
            fq,
            nd,
            fp,
            fp_requested,
            border,
            filter_form,
            iteration: IterationSettings {
                theta0,
                max_iter,
                tolerance: DEFAULT_TOLERANCE,
                max_ar,
                variance,
                whiteness: match self.acf_lags {
                    None => WhitenessSettings::default(),
                    Some(0) => {
                        return Err(Error::setting(
                            "acf_lags",
                            "at least one autocorrelation lag is needed",
                        ));
                    }
                    Some(k) => WhitenessSettings {
                        acf_lags: k,
                        ..WhitenessSettings::default()
                    },
                },
            },
            noise_model,
            alignment: self.alignment.unwrap_or_default(),
            integration: Integration::default(),
            nvr_search: NvrSearch::default(),
            encoder_step: match self.encoder_step {
                Some(step) if !(step > 0.0 && step.is_finite()) => {
                    return Err(Error::setting(
                        "encoder_step",
                        format!("expected a positive step in metres, found {step}"),
                    ));
                }
                other => other,
            },
        })
    }
}

impl Settings {
    /// Sampling period, s.
    pub fn ts(&self) -> f64 {
        1.0 / self.fs
    }

    /// True when the decimate filter follows MATLAB's tie of cut-off to factor.
    pub fn decimate_cutoff_is_derived(&self) -> bool {
        (self.fp - 0.8 * self.fs / 2.0 / self.nd as f64).abs() < 1e-9
    }
}

/// θ⁰ of [P §5]: M = 100 kg, all friction (and offset) zero.
pub fn default_theta0(model: &ModelSpec) -> Vec<f64> {
    let mut t = vec![0.0; model.len()];
    t[0] = 100.0;
    t
}

/// n_d = round(0.8·(fs/2)/fp), at least 1 (MATLAB's convention, [BIRDy-init]).
pub fn factor_for_cutoff(fp: f64, nyquist: f64) -> Result<usize> {
    check_frequency("fp", fp, nyquist)?;
    Ok(((0.8 * nyquist / fp).round() as usize).max(1))
}

fn check_frequency(name: &'static str, f: f64, nyquist: f64) -> Result<()> {
    if !(f.is_finite() && f > 0.0 && f < nyquist) {
        return Err(Error::setting(
            name,
            format!(
                "{f} Hz is outside (0, {nyquist}) Hz: it must be positive and below the Nyquist frequency"
            ),
        ));
    }
    Ok(())
}

fn positive(name: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::setting(
            name,
            format!("expected a positive number, found {v}"),
        ))
    }
}
