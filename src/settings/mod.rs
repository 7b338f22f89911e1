//! Identification settings: raw values from the command line, a TOML file or the interface
//! are checked once into [`Settings`]; the core accepts only that.
//!
//! Each setting is declared once, in [`table`]: its field of [`RawSettings`], TOML key,
//! flag, help, default, what it invalidates and its knob. The command line, the settings
//! file, the interface and the README's settings reference are made from that table;
//! `checks` holds the validation, one function per group.
//!
//! Presets (docs/method.md §2 and "What the real data showed", item 3):
//! - `good`: the paper's good a-priori knowledge, Butterworth 60 Hz, decimate 40 Hz (n_d 10);
//! - `poor`: the paper's poor case, 180 Hz / 120 Hz (n_d = round(0.8·500/120) = 3);
//! - `benchmark`: the EMPS benchmark script `Script_IDIM_LS.m`: Butterworth 100 Hz, n_d 10,
//!   offset on (off with asymmetric friction), only the first 49 samples trimmed, σ from
//!   MATLAB's `std` of the residual.
//!
//! Explicit values override a preset's.

mod checks;
pub mod file;
pub mod reference;
pub mod spec;
pub mod table;
pub mod value;

use serde::Serialize;

pub use checks::{
    GAIN_RANGE, check_frequency, controller, factor_for_cutoff, model_with_offset_default,
};
pub use spec::{KnobSpec, Scope, Shown, Spec, Step};
pub use table::{RawSettings, SETTINGS, spec};
pub use value::{Kind, SettingType, Value};

use crate::choice_enum;
use crate::dataset::FileScalars;
use crate::error::Result;
use crate::estimation::{IterationSettings, NoiseSchedule};
use crate::model::{CoulombColumn, Model};
use crate::signal::{DECIMATE_EDGE, FilterForm};
use crate::simulation::{Controller, Integration};
use crate::smoothing::{NvrSearch, SlopeAlignment};

choice_enum! {
    /// Where the derivatives of the measured position come from.
    pub enum DerivativeSource {
        /// Butterworth zero-phase low-pass, then central differences twice.
        Butterworth = "butterworth",
        /// Integrated-random-walk smoother applied twice.
        Irwsm = "irwsm",
    }
}

choice_enum! {
    /// A named group of defaults.
    pub enum Preset default Good {
        /// Butterworth 60 Hz, decimate 40 Hz (the paper's Table 1).
        Good = "good",
        /// Butterworth 180 Hz, decimate 120 Hz (the paper's Table 2).
        Poor = "poor",
        /// The EMPS benchmark script's exact LS conventions.
        Benchmark = "benchmark",
    }
}

/// Validated settings of one identification; read through its methods.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    preset: Preset,
    fs: f64,
    controller: Controller,
    model: Model,
    derivatives_ls_iv: DerivativeSource,
    derivatives_aiv: DerivativeSource,
    butterworth_order: usize,
    fq: f64,
    nd: usize,
    fp: f64,
    fp_requested: Option<f64>,
    border: (usize, usize),
    filter_form: FilterForm,
    iteration: IterationSettings,
    noise_model: NoiseSchedule,
    alignment: SlopeAlignment,
    integration: Integration,
    nvr_search: NvrSearch,
    encoder_step: Option<f64>,
    coulomb_column: CoulombColumn,
    low_speed: f64,
    /// Left out of the report at its default (0), so that the default JSON is unchanged.
    #[serde(skip_serializing_if = "crate::choice::is_default")]
    low_speed_margin: usize,
}

/// Default IV/AIV tolerance on the relative change.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;
/// Default iteration cap.
pub const DEFAULT_MAX_ITER: usize = 50;
/// Default largest AR order.
pub const DEFAULT_MAX_AR: usize = 10;
/// Default border trimmed at both ends, samples.
pub const DEFAULT_BORDER: usize = 50;
/// Order of the Butterworth low-pass of the LS/IV derivatives [P §5].
pub const BUTTERWORTH_ORDER: usize = 4;

impl RawSettings {
    /// Checks everything against the data's sampling rate; scalars from the data file are
    /// the controller defaults.
    pub fn validate(&self, fs: f64, file: &FileScalars) -> Result<Settings> {
        let preset = self.preset.unwrap_or_default();
        let filters = checks::filters(self, preset, fs)?;
        let model = checks::model(self, preset)?;
        let controller = checks::controller(self, file, 1.0 / fs)?;
        let iteration = checks::iteration(self, preset, &model)?;
        let noise_model = checks::noise_model(self)?;
        let (derivatives_ls_iv, derivatives_aiv) = checks::derivatives(self);
        Ok(Settings {
            preset,
            fs,
            controller,
            model,
            derivatives_ls_iv,
            derivatives_aiv,
            butterworth_order: BUTTERWORTH_ORDER,
            fq: filters.fq,
            nd: filters.nd,
            fp: filters.fp,
            fp_requested: filters.fp_requested,
            border: filters.border,
            filter_form: filters.filter_form,
            iteration,
            noise_model,
            alignment: self.alignment.unwrap_or_default(),
            integration: Integration::default(),
            nvr_search: NvrSearch::default(),
            encoder_step: checks::encoder_step(self)?,
            coulomb_column: self.coulomb_column.unwrap_or_default(),
            low_speed: checks::low_speed(self, preset)?,
            low_speed_margin: checks::low_speed_margin(self)?,
        })
    }
}

impl Settings {
    /// The preset the defaults came from.
    pub fn preset(&self) -> Preset {
        self.preset
    }
    /// Sampling rate of the data, Hz.
    pub fn fs(&self) -> f64 {
        self.fs
    }
    /// Sampling period, s.
    pub fn ts(&self) -> f64 {
        1.0 / self.fs
    }
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// Derivatives of LS and IV.
    pub fn derivatives_ls_iv(&self) -> DerivativeSource {
        self.derivatives_ls_iv
    }
    /// Derivatives of AIV.
    pub fn derivatives_aiv(&self) -> DerivativeSource {
        self.derivatives_aiv
    }
    pub fn butterworth_order(&self) -> usize {
        self.butterworth_order
    }
    /// Butterworth cut-off, Hz.
    pub fn fq(&self) -> f64 {
        self.fq
    }
    /// Decimation factor.
    pub fn nd(&self) -> usize {
        self.nd
    }
    /// Pass-band edge of the decimate filter actually used, Hz.
    pub fn fp(&self) -> f64 {
        self.fp
    }
    /// The cut-off asked for, if one was (it sets `nd` when `nd` is not given).
    pub fn fp_requested(&self) -> Option<f64> {
        self.fp_requested
    }
    /// Samples trimmed at the start and at the end of every full-rate series.
    pub fn border(&self) -> (usize, usize) {
        self.border
    }
    /// Realisation of the Butterworth and decimate filters.
    pub fn filter_form(&self) -> FilterForm {
        self.filter_form
    }
    pub fn iteration(&self) -> &IterationSettings {
        &self.iteration
    }
    /// AIV noise-model schedule.
    pub fn noise_model(&self) -> NoiseSchedule {
        self.noise_model
    }
    /// Alignment of the IRW slopes.
    pub fn alignment(&self) -> SlopeAlignment {
        self.alignment
    }
    /// Alignment of the Butterworth derivatives and of the instruments: the setting's,
    /// except with the benchmark preset, which keeps the script's central differences and
    /// sampled instruments.
    pub fn pipeline_alignment(&self) -> SlopeAlignment {
        match self.preset {
            Preset::Benchmark => SlopeAlignment::Centred,
            _ => self.alignment,
        }
    }
    /// How the Coulomb columns are formed.
    pub fn coulomb_column(&self) -> CoulombColumn {
        self.coulomb_column
    }
    /// Rows with a decimated speed below this fraction of the top speed are not solved on.
    pub fn low_speed(&self) -> f64 {
        self.low_speed
    }
    /// Decimated rows left out on each side of a row below the low-speed cut.
    pub fn low_speed_margin(&self) -> usize {
        self.low_speed_margin
    }
    pub fn integration(&self) -> &Integration {
        &self.integration
    }
    pub fn nvr_search(&self) -> &NvrSearch {
        &self.nvr_search
    }
    /// Encoder step the measured position is requantised to, m (None: as recorded).
    pub fn encoder_step(&self) -> Option<f64> {
        self.encoder_step
    }

    /// True if `other` differs from these settings at most in what only AIV reads: the
    /// largest AR order and the noise-model schedule.
    pub fn differs_only_for_aiv(&self, other: &Settings) -> bool {
        let mut aligned = other.clone();
        aligned.iteration.max_ar = self.iteration.max_ar;
        aligned.noise_model = self.noise_model;
        aligned == *self
    }

    /// True if `other` differs from these settings at most in what only the Butterworth
    /// derivatives read: the cut-off and the order.
    pub fn differs_only_for_butterworth(&self, other: &Settings) -> bool {
        let mut aligned = other.clone();
        aligned.fq = self.fq;
        aligned.butterworth_order = self.butterworth_order;
        aligned == *self
    }

    /// True when the decimate filter follows MATLAB's tie of cut-off to factor.
    pub fn decimate_cutoff_is_derived(&self) -> bool {
        (self.fp - DECIMATE_EDGE * self.fs / 2.0 / self.nd as f64).abs() < 1e-9
    }
}

/// θ⁰ of [P §5]: M = 100 kg, all friction (and offset) zero.
pub fn default_theta0(model: &Model) -> Vec<f64> {
    let mut t = vec![0.0; model.len()];
    t[0] = 100.0;
    t
}
