//! The checks that turn [`RawSettings`] into [`Settings`], one function per group: the
//! filters, the controller, the model, the iterations, the measurement. Each names the
//! setting at fault and what was expected.

use super::{DEFAULT_BORDER, DEFAULT_MAX_AR, DEFAULT_MAX_ITER, DEFAULT_TOLERANCE};
use super::{DerivativeSource, Preset, RawSettings, default_theta0};
use crate::dataset::FileScalars;
use crate::diagnostics::WhitenessSettings;
use crate::error::{Error, Result};
use crate::estimation::{IterationSettings, NoiseSchedule, VarianceConvention};
use crate::model::{Friction, Model};
use crate::number_format::number_text;
use crate::signal::{DECIMATE_EDGE, FilterForm};
use crate::simulation::{ControlLaw, Controller, MAX_DELAY, law_text};

/// The largest AR order a search may go to.
pub const MAX_AR_ORDER: usize = 100;

/// The derivative and decimation filters.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Filters {
    pub fq: f64,
    pub nd: usize,
    pub fp: f64,
    pub fp_requested: Option<f64>,
    pub border: (usize, usize),
    pub filter_form: FilterForm,
}

/// The cut-offs of a preset: (fq, fp, nd); every preset sets fp or nd.
fn preset_filters(preset: Preset) -> (f64, Option<f64>, Option<usize>) {
    match preset {
        Preset::Good => (60.0, Some(40.0), None),
        Preset::Poor => (180.0, Some(120.0), None),
        Preset::Benchmark => (100.0, None, Some(10)),
    }
}

/// fq, fp and nd against the data's Nyquist frequency; fp and nd default from each other.
pub(super) fn filters(raw: &RawSettings, preset: Preset, fs: f64) -> Result<Filters> {
    let nyquist = fs / 2.0;
    let (preset_fq, preset_fp, preset_nd) = preset_filters(preset);
    let fq = raw.fq.unwrap_or(preset_fq);
    check_frequency("fq", fq, nyquist, raw.fq.is_none().then_some(preset))?;
    let (fp_requested, nd) = match (raw.fp, raw.nd, preset_fp, preset_nd) {
        (fp, Some(nd), _, _) => (fp, nd),
        (Some(fp), None, _, _) | (None, None, Some(fp), None) => {
            (Some(fp), factor_for_cutoff(fp, nyquist)?)
        }
        (None, None, _, Some(nd)) => (None, nd),
        (None, None, None, None) => unreachable!("every preset sets fp or nd"),
    };
    if let Some(fp) = fp_requested {
        check_frequency("fp", fp, nyquist, raw.fp.is_none().then_some(preset))?;
    }
    if nd == 0 {
        return Err(Error::setting(
            "nd",
            "the decimation factor must be at least 1 (found 0)",
        ));
    }
    let fp = match (raw.fp, raw.nd) {
        (Some(fp), Some(nd)) if fp >= nyquist / nd as f64 => {
            return Err(Error::setting(
                "fp",
                format!(
                    "cut-off {} Hz is not below the decimated Nyquist frequency {} Hz (fs/2/nd with nd = {nd})",
                    number_text(fp),
                    number_text(nyquist / nd as f64)
                ),
            ));
        }
        (Some(fp), Some(_)) => fp,
        _ => DECIMATE_EDGE * nyquist / nd as f64,
    };
    let (border, filter_form) = match preset {
        Preset::Benchmark => ((49, 0), FilterForm::TransferFunction),
        _ => ((DEFAULT_BORDER, DEFAULT_BORDER), FilterForm::Sos),
    };
    Ok(Filters {
        fq,
        nd,
        fp,
        fp_requested,
        border,
        filter_form,
    })
}

/// The PD controller and drive: each gain from the settings, else the data file, else the
/// EMPS values; the law must suit data sampled every `ts` seconds (a velocity filter below
/// Nyquist).
pub fn controller(raw: &RawSettings, file: &FileScalars, ts: f64) -> Result<Controller> {
    let controller = Controller {
        kp: gain("kp", raw.kp.or(file.kp).unwrap_or(Controller::EMPS.kp))?,
        kv: gain("kv", raw.kv.or(file.kv).unwrap_or(Controller::EMPS.kv))?,
        gtau: gain(
            "gtau",
            raw.gtau.or(file.gtau).unwrap_or(Controller::EMPS.gtau),
        )?,
        delay: match raw.delay.unwrap_or(0) {
            d if d <= MAX_DELAY => d,
            d => {
                return Err(Error::setting(
                    "delay",
                    format!("the controller delay is 0 to {MAX_DELAY} samples, found {d}"),
                ));
            }
        },
        saturation: Controller::EMPS.saturation,
        law: ControlLaw::default(),
    }
    .with_law(declared_law(raw)?);
    crate::simulation::check_law_at(&controller.law, ts)
        .map_err(|e| Error::setting("controller", e))?;
    if controller.law.gravity != crate::simulation::GravityCompensation::None {
        return Err(Error::setting(
            "controller",
            "`gravity = urdf` is a robot joint's law (it adds the URDF links' gravity \
             efforts, from a joint's `controller` in a robot description): the axis has no links",
        ));
    }
    Ok(controller)
}

/// The declared law; its delay, if it gives one, must not contradict `delay`.
fn declared_law(raw: &RawSettings) -> Result<ControlLaw> {
    let law = raw.controller.unwrap_or_default();
    match (law.delay, raw.delay) {
        (Some(a), Some(b)) if a != b => Err(Error::setting(
            "delay",
            format!(
                "the delay is given twice: {b} by the delay setting and {a} by the controller law \
                 `{}`; give it once",
                law_text(&law)
            ),
        )),
        _ => Ok(law),
    }
}

/// The parameters identified: the declared terms (`inertia + viscous + coulomb` when none
/// are), then the two shorthands: `friction` splits viscous and Coulomb friction by
/// direction or not, `offset` adds or drops the offset. Without a declared model the
/// benchmark preset identifies an offset unless friction is asymmetric.
pub(super) fn model(raw: &RawSettings, preset: Preset) -> Result<Model> {
    model_with_offset_default(raw, |m| {
        preset == Preset::Benchmark && m.friction() == Friction::Symmetric
    })
}

/// The declared model (or the default one) with the shorthands applied; where neither a
/// model nor `offset` is given, `offset_default` of the model says whether it has one.
pub fn model_with_offset_default(
    raw: &RawSettings,
    offset_default: impl FnOnce(&Model) -> bool,
) -> Result<Model> {
    let declared = match &raw.model {
        Some(terms) => Model::new(terms.0.clone())?,
        None => Model::default(),
    };
    let model = match raw.friction {
        Some(friction) => declared.with_friction(friction)?,
        None => declared,
    };
    let offset = match (raw.offset, &raw.model) {
        (Some(offset), _) => offset,
        (None, Some(_)) => model.has_offset(),
        (None, None) => offset_default(&model),
    };
    model.with_offset(offset)
}

/// The IV/AIV iterations: θ⁰, caps, the AR order and the whiteness diagnostics.
pub(super) fn iteration(
    raw: &RawSettings,
    preset: Preset,
    model: &Model,
) -> Result<IterationSettings> {
    let max_ar = at_least_one("max_ar", "the maximum AR order", raw.max_ar, DEFAULT_MAX_AR)?;
    if max_ar > MAX_AR_ORDER {
        return Err(Error::setting(
            "max_ar",
            format!(
                "{max_ar} is above the largest AR order searched, {MAX_AR_ORDER}: a noise model that long \
                 whitens away the decimate filter itself"
            ),
        ));
    }
    let max_iter = at_least_one(
        "max_iter",
        "the iteration cap",
        raw.max_iter,
        DEFAULT_MAX_ITER,
    )?;
    let theta0 = match &raw.theta0 {
        Some(v) => model.parameters(v).map_err(|e| match e {
            Error::Setting { what, .. } => Error::setting("theta0", what),
            other => other,
        })?,
        None => default_theta0(model),
    };
    /// The most autocorrelation lags a run reports: bounded so that a mistyped count is
    /// refused instead of allocated.
    const MAX_ACF_LAGS: usize = 1000;
    let whiteness = match raw.acf_lags {
        None => WhitenessSettings::default(),
        Some(k) if !(1..=MAX_ACF_LAGS).contains(&k) => {
            return Err(Error::setting(
                "acf_lags",
                format!(
                    "expected from 1 to {MAX_ACF_LAGS} autocorrelation lags, found {k} (the \
                     residual has a few thousand decimated rows; lags past them are all zero)"
                ),
            ));
        }
        Some(k) => WhitenessSettings {
            acf_lags: k,
            ..WhitenessSettings::default()
        },
    };
    Ok(IterationSettings {
        theta0,
        max_iter,
        tolerance: DEFAULT_TOLERANCE,
        max_ar,
        variance: match preset {
            Preset::Benchmark => VarianceConvention::SampleStd,
            _ => VarianceConvention::Unbiased,
        },
        whiteness,
        didim_jacobian: raw.didim_jacobian.unwrap_or_default(),
        covariance: raw.covariance.unwrap_or_default(),
    })
}

/// The AIV noise-model schedule (`none` is IV, not a schedule of AIV).
pub(super) fn noise_model(raw: &RawSettings) -> Result<NoiseSchedule> {
    match raw.noise_model.unwrap_or(NoiseSchedule::Once) {
        NoiseSchedule::None => Err(Error::setting(
            "noise_model",
            "AIV needs a noise model: `every` or `once`",
        )),
        s => Ok(s),
    }
}

/// The derivative sources of (LS and IV, AIV).
pub(super) fn derivatives(raw: &RawSettings) -> (DerivativeSource, DerivativeSource) {
    (
        raw.derivatives.unwrap_or(DerivativeSource::Butterworth),
        raw.derivatives.unwrap_or(DerivativeSource::Irwsm),
    )
}

/// The encoder step the measured position is requantised to.
pub(super) fn encoder_step(raw: &RawSettings) -> Result<Option<f64>> {
    match raw.encoder_step {
        Some(step) if !(step > 0.0 && step.is_finite()) => Err(Error::setting(
            "encoder_step",
            format!("expected a positive step in metres, found {step}"),
        )),
        other => Ok(other),
    }
}

/// n_d = round(0.8·(fs/2)/fp), at least 1 (MATLAB's convention, [BIRDy-init]).
pub fn factor_for_cutoff(fp: f64, nyquist: f64) -> Result<usize> {
    check_frequency("fp", fp, nyquist, None)?;
    let factor = (DECIMATE_EDGE * nyquist / fp).round();
    if factor > crate::dataset::MAX_SAMPLES as f64 {
        return Err(Error::setting(
            "fp",
            format!(
                "{} Hz asks for a decimation factor of {:.1e} (0.8·fs/2/fp), more than a data set \
                 has samples: raise fp",
                number_text(fp),
                factor
            ),
        ));
    }
    Ok((factor as usize).max(1))
}

fn at_least_one(name: &'static str, what: &str, v: Option<usize>, default: usize) -> Result<usize> {
    match v.unwrap_or(default) {
        0 => Err(Error::setting(
            name,
            format!("{what} must be at least 1 (found 0)"),
        )),
        n => Ok(n),
    }
}

/// A cut-off within (0, Nyquist); `preset` names where a value not given came from.
pub fn check_frequency(
    name: &'static str,
    f: f64,
    nyquist: f64,
    preset: Option<Preset>,
) -> Result<()> {
    if f.is_finite() && f > 0.0 && f < nyquist {
        return Ok(());
    }
    let (f, nyquist_text) = (number_text(f), number_text(nyquist));
    let what = match preset {
        None => format!(
            "{f} Hz is outside (0, {nyquist_text}) Hz: it must be positive and below the Nyquist frequency of the data"
        ),
        Some(p) => format!(
            "the {} preset's {f} Hz is above the Nyquist frequency of the data, {nyquist_text} Hz \
             (sampled at {} Hz: is the time column in seconds?)",
            crate::choice::Choice::name(p),
            2.0 * nyquist
        ),
    };
    Err(Error::setting(name, what))
}

/// The range a controller gain or drive gain is taken from. Outside it the loop is no
/// controller of a real axis (a gain of 1e-300 makes the instruments' regression singular;
/// 1e300 makes every force overflow), so it is refused as a mistyped value.
pub const GAIN_RANGE: (f64, f64) = (1e-6, 1e6);

fn gain(name: &'static str, v: f64) -> Result<f64> {
    let v = positive(name, v)?;
    if v < GAIN_RANGE.0 || v > GAIN_RANGE.1 {
        return Err(Error::setting(
            name,
            format!(
                "expected a gain from {:e} to {:e}, found {v:e} (are the units those of the \
                 knob: 1/s, V/(m/s), N/V?)",
                GAIN_RANGE.0, GAIN_RANGE.1
            ),
        ));
    }
    Ok(v)
}

fn positive(name: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(Error::setting(
            name,
            format!("expected a positive number, found {}", number_text(v)),
        ))
    }
}

/// The most rows the low-speed margin may leave out on each side of a row below the cut.
const MAX_LOW_SPEED_MARGIN: usize = 100;

/// The low-speed margin, decimated rows on each side of a row below the cut, at most
/// [`MAX_LOW_SPEED_MARGIN`].
pub(super) fn low_speed_margin(raw: &RawSettings) -> Result<usize> {
    let rows = raw.low_speed_margin.unwrap_or(0);
    if rows > MAX_LOW_SPEED_MARGIN {
        return Err(Error::setting(
            "low_speed_margin",
            format!(
                "expected from 0 to {MAX_LOW_SPEED_MARGIN} decimated rows, found {rows} (the \
                 decimate filter's response spans a few rows)"
            ),
        ));
    }
    Ok(rows)
}

/// Default fraction of the top speed below which rows are not solved on.
pub const DEFAULT_LOW_SPEED: f64 = 0.1;

/// The low-speed cut, a fraction of the top speed in [0, 0.5) (off with the benchmark
/// preset).
pub(super) fn low_speed(raw: &RawSettings, preset: Preset) -> Result<f64> {
    let fraction = raw.low_speed.unwrap_or(match preset {
        Preset::Benchmark => 0.0,
        _ => DEFAULT_LOW_SPEED,
    });
    if !(0.0..0.5).contains(&fraction) {
        return Err(Error::setting(
            "low_speed",
            format!(
                "expected a fraction of the top speed in [0, 0.5), found {fraction}: above that \
                 too few rows remain to separate M from the friction"
            ),
        ));
    }
    Ok(fraction)
}
