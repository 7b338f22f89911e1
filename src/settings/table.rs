//! The settings, each declared once.
//!
//! One entry gives a setting its field in [`RawSettings`], its TOML key, its flag, its
//! help, its default, what it invalidates and its knob; [`SETTINGS`] lists them all, and
//! [`RawSettings::overridden_by`] (the override order: file, then flags) follows from the
//! same list. Checking a value against the others is the business of
//! `checks`. The README's contributor section walks through adding one.

use serde::{Deserialize, Serialize};

use super::Settings;
use super::spec::{Element, KnobSpec, Scope, Shown, Spec, Step};
use super::value::{Kind, SettingType, Value};
use super::{DerivativeSource, Preset};
use crate::estimation::{CovarianceForm, DidimJacobian, NoiseSchedule};
use crate::method::Method;
use crate::model::{CoulombColumn, Friction, Terms};
use crate::simulation::ControlLaw;
use crate::smoothing::SlopeAlignment;

/// Declares [`RawSettings`] and [`SETTINGS`] from one list: `field: Type { spec fields }`,
/// each with a one-line doc comment that is its help.
macro_rules! declare_settings {
    ($( #[doc = $help:literal] $field:ident : $ty:ty { $($name:ident : $value:expr),* $(,)? } )*) => {
        /// Settings as a user gives them: every field optional, nothing checked yet.
        #[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct RawSettings {
            $( #[doc = $help] pub $field: Option<$ty>, )*
        }

        /// Every setting, in declaration order.
        #[allow(clippy::needless_update)]
        pub static SETTINGS: &[Spec] = &[$(
            Spec {
                key: stringify!($field),
                help: $help,
                kind: <$ty as SettingType>::KIND,
                get: |r| r.$field.as_ref().map(SettingType::to_value),
                set: |r, v| {
                    r.$field = match v {
                        Some(v) => <$ty as SettingType>::from_value(&v),
                        None => None,
                    }
                },
                parse: |t| <$ty as SettingType>::parse(t).map(|x| x.to_value()),
                $($name: $value,)*
                ..PLAIN
            },
        )*];

        impl RawSettings {
            /// Values of `other` that are set replace those of `self`.
            pub fn overridden_by(&self, other: &RawSettings) -> RawSettings {
                RawSettings { $( $field: other.$field.clone().or_else(|| self.$field.clone()), )* }
            }
        }
    };
}

/// Every method: what shapes the data, the model or the rows solved on (DIDIM's rows too
/// are chosen by the measured speed).
const ALL: &[Method] = &Method::EVERY;
/// The methods that simulate the closed loop.
const ITERATIVE: &[Method] = &[Method::Iv, Method::Aiv, Method::Didim];
const AIV: &[Method] = &[Method::Aiv];
const DIDIM: &[Method] = &[Method::Didim];

/// What an entry leaves out: no `unset` text, nothing reset or coupled with it, no knob.
/// The names, help, kind and accessors are always given by the declaration.
const PLAIN: Spec = Spec {
    key: "",
    scope: Scope::AxisOnly,
    flag: "",
    value_name: "",
    help: "",
    unit: "",
    default: "",
    kind: Kind::Count,
    unset: None,
    affects: ALL,
    reset_with: &[],
    couple: None,
    knob: None,
    get: |_| None,
    set: |_, _| {},
    parse: |_| Err(String::new()),
};

const fn knob(
    rank: u8,
    label: &'static str,
    step: Step,
    shown: Shown,
    current: fn(&Settings, &super::RawSettings) -> Option<Value>,
) -> Option<KnobSpec> {
    Some(KnobSpec {
        rank,
        label,
        step,
        shown,
        current,
        elements: &[],
    })
}

declare_settings! {
    /// Group of defaults: good = 60/40 Hz, poor = 180/120 Hz, benchmark = the EMPS script.
    preset: Preset {
        flag: "preset", value_name: "NAME", unit: "", default: "good",
        affects: ALL, knob: None
    }
    /// Butterworth cut-off of the LS/IV derivatives.
    fq: f64 {
        scope: Scope::Shared,
        flag: "fq", value_name: "HZ", unit: "Hz", default: "preset: 60 (good), 180 (poor), 100 (benchmark) (a robot record without references: 10·the motion's band, unless fp or nd is given)",
        affects: ALL,
        knob: knob(1, "fq Butterworth Hz", Step::Add { by: 5.0, round: Some(5.0) }, Shown::Fixed(1),
            |s, _| Some(Value::Number(s.fq()))),
    }
    /// Decimate cut-off (sets nd = round(0.8·fs/2/fp) unless nd is given).
    fp: f64 {
        scope: Scope::Shared,
        flag: "fp", value_name: "HZ", unit: "Hz", default: "preset: 40 (good), 120 (poor); else 0.8·fs/2/nd (a robot record without references: 5·the motion's band, unless fq or nd is given)",
        affects: ALL, unset: None, reset_with: &["nd"], couple: Some(|before, after| {
            if !(before.fp.is_some() && before.nd.is_some()) { after.nd = None; }
        }),
        knob: knob(2, "fp decimate Hz", Step::Add { by: 5.0, round: Some(5.0) }, Shown::Fixed(1),
            |s, _| Some(Value::Number(s.fp()))),
    }
    /// Decimation factor (sets fp = 0.8·fs/2/nd unless fp is given).
    nd: usize {
        scope: Scope::Shared,
        flag: "nd", value_name: "N", unit: "", default: "from fp; 10 (benchmark)",
        affects: ALL, unset: None, reset_with: &["fp"], couple: Some(|before, after| {
            if !(before.fp.is_some() && before.nd.is_some()) { after.fp = None; }
        }),
        knob: knob(3, "nd decimate factor", Step::Count, Shown::Plain,
            |s, _| Some(Value::Count(s.nd()))),
    }
    /// Largest AR order searched by AIC (AIV).
    max_ar: usize {
        scope: Scope::Shared,
        flag: "max-ar", value_name: "P", unit: "", default: "10",
        affects: AIV,
        knob: knob(5, "max AR order", Step::Count, Shown::Plain,
            |s, _| Some(Value::Count(s.iteration().max_ar))),
    }
    /// The model's terms, joined by `+` (--friction and --offset then adjust it).
    model: Terms {
        flag: "model", value_name: "TERMS", unit: "", default: "inertia + viscous + coulomb",
        affects: ALL, unset: None, reset_with: &["theta0"], couple: Some(|_, after| {
            // θ⁰ has one value per parameter: start the new model from its default.
            after.theta0 = None;
        }),
    }
    /// Identify a constant offset force.
    offset: bool {
        flag: "offset", value_name: "", unit: "", default: "off (on with the benchmark preset and symmetric friction)",
        affects: ALL,
        knob: knob(8, "offset", Step::Toggle, Shown::Plain,
            |s, _| Some(Value::Switch(s.model().has_offset()))),
    }
    /// Friction model.
    friction: Friction {
        flag: "friction", value_name: "MODEL", unit: "", default: "symmetric",
        affects: ALL, unset: None, reset_with: &["theta0"], couple: Some(|_, after| {
            // θ⁰ has one value per parameter: start the new model from its default; an
            // offset cannot be identified with asymmetric Coulomb friction.
            after.theta0 = None;
            if after.friction == Some(Friction::Asymmetric) { after.offset = Some(false); }
        }),
        knob: knob(9, "friction", Step::Among(&["symmetric", "asymmetric"]), Shown::Plain,
            |s, _| Some(s.model().friction().to_value())),
    }
    /// Derivative estimator of every method (auto: Butterworth for LS/IV, IRWSM for AIV).
    derivatives: DerivativeSource {
        flag: "derivatives", value_name: "SOURCE", unit: "", default: "auto",
        affects: ALL, unset: Some("auto"), reset_with: &[], couple: None,
        knob: knob(4, "derivatives", Step::Among(&["auto", "butterworth", "irwsm"]), Shown::Plain,
            |_, r| r.derivatives.map(|d| d.to_value())),
    }
    /// Position gain kp of the PD controller.
    kp: f64 {
        flag: "kp", value_name: "X", unit: "1/s", default: "the data file's, else 160.18",
        affects: ITERATIVE,
        knob: knob(10, "kp (1/s)", Step::Add { by: 1.0, round: Some(0.01) }, Shown::Plain,
            |s, _| Some(Value::Number(s.controller().kp))),
    }
    /// Velocity gain kv of the PD controller.
    kv: f64 {
        flag: "kv", value_name: "X", unit: "V/(m/s)", default: "the data file's, else 243.45",
        affects: ITERATIVE,
        knob: knob(11, "kv (V/(m/s))", Step::Add { by: 1.0, round: Some(0.01) }, Shown::Plain,
            |s, _| Some(Value::Number(s.controller().kv))),
    }
    /// Drive gain from controller output to force.
    gtau: f64 {
        flag: "gtau", value_name: "X", unit: "N/V", default: "the data file's, else 35.15",
        affects: ALL,
        knob: knob(12, "gtau (N/V)", Step::Add { by: 0.01, round: Some(1e-4) }, Shown::Fixed(4),
            |s, _| Some(Value::Number(s.controller().gtau))),
    }
    /// The control law's form (velocity estimate, integral, feedforward, saturation, delay).
    controller: ControlLaw {
        flag: "controller", value_name: "LAW", unit: "", default: "pd(velocity = two-step)",
        affects: ITERATIVE,
    }
    /// Controller output delay of the instrument simulation, samples (0 or 1).
    delay: usize {
        flag: "delay", value_name: "0|1", unit: "samples", default: "0",
        affects: ITERATIVE,
        knob: knob(13, "delay (samples)", Step::Among(&["0", "1"]), Shown::Plain,
            |s, _| Some(Value::Count(s.controller().delay))),
    }
    /// Iteration cap of IV, AIV and DIDIM.
    max_iter: usize {
        scope: Scope::Shared,
        flag: "max-iter", value_name: "N", unit: "", default: "50 (robots: 30)",
        affects: ITERATIVE,
        knob: knob(15, "max iterations", Step::Count, Shown::Plain,
            |s, _| Some(Value::Count(s.iteration().max_iter))),
    }
    /// DIDIM's Gauss–Newton Jacobian: the simulated regressor (the paper's), or the simulated force's sensitivity (for a term that changes fast with position, as a ripple does).
    didim_jacobian: DidimJacobian {
        flag: "didim-jacobian", value_name: "FORM", unit: "", default: "regressor",
        affects: DIDIM,
        knob: knob(20, "DIDIM Jacobian", Step::Among(&["regressor", "sensitivity"]), Shown::Plain,
            |s, _| Some(s.iteration().didim_jacobian.to_value())),
    }
    /// How the σ of every method are computed: white takes the decimated residual for white (the paper); lag-window uses its own autocorrelation over 20 lags (Newey–West), which the decimate filter gives even white noise (docs/validation.md, docs/robots.md).
    covariance: CovarianceForm {
        scope: Scope::Shared,
        flag: "covariance", value_name: "FORM", unit: "", default: "white (robots: lag-window)",
        affects: ALL,
        knob: knob(21, "covariance", Step::Among(&["white", "lag-window"]), Shown::Plain,
            |s, _| Some(s.iteration().covariance.to_value())),
    }
    /// Starting estimate of IV, AIV and DIDIM, comma-separated in parameter order.
    theta0: Vec<f64> {
        flag: "theta0", value_name: "M,Fv,Fc", unit: "", default: "100,0,0 (M 100 kg, friction 0)",
        affects: ITERATIVE,
        knob: Some(KnobSpec {
            rank: 14, label: "θ⁰", step: Step::Count, shown: Shown::Plain,
            current: |s, _| Some(Value::Numbers(s.iteration().theta0.clone())),
            elements: &[
                Element { name: "m0", label: "M0 (kg)", by: 5.0 },
                Element { name: "fv0", label: "Fv0 (N/(m/s))", by: 10.0 },
                Element { name: "fc0", label: "Fc0 (N)", by: 1.0 },
            ],
        }),
    }
    /// When AIV identifies its noise model: every iteration (the paper) or once after IV.
    noise_model: NoiseSchedule {
        flag: "noise-model", value_name: "WHEN", unit: "", default: "once",
        affects: AIV,
        knob: knob(6, "noise model (AIV)", Step::Among(&["once", "every"]), Shown::Plain,
            |s, _| Some(s.noise_model().to_value())),
    }
    /// Alignment of the derivatives in time (IRW slopes; Butterworth and instruments too, except with the benchmark preset).
    alignment: SlopeAlignment {
        scope: Scope::Shared,
        flag: "alignment", value_name: "ALIGN", unit: "", default: "zoh",
        affects: ALL,
        knob: knob(7, "alignment", Step::Among(&["centred", "forward", "zoh", "zoh4"]), Shown::Plain,
            |s, _| Some(s.alignment().to_value())),
    }
    /// Requantise the measured position to a coarser encoder step (e.g. 5e-6).
    encoder_step: f64 {
        flag: "requantise", value_name: "M", unit: "m", default: "off (as recorded)",
        affects: ALL, unset: Some("off"), reset_with: &[], couple: None,
        knob: knob(16, "requantise qm (m)", Step::Among(&["off", "5e-8", "1e-6", "5e-6", "1e-5"]),
            Shown::Exp, |s, _| s.encoder_step().map(Value::Number)),
    }
    /// Coulomb column of the regressors and instruments: sign of the sample, or its mean over the period.
    coulomb_column: CoulombColumn {
        flag: "coulomb-column", value_name: "FORM", unit: "", default: "sign",
        affects: ALL,
        knob: knob(17, "Coulomb column", Step::Among(&["sign", "interval"]), Shown::Plain,
            |s, _| Some(s.coulomb_column().to_value())),
    }
    /// Leave out of the solve the rows whose decimated speed is below this fraction of the top (95th-percentile) speed (0: none).
    low_speed: f64 {
        scope: Scope::Shared,
        flag: "low-speed", value_name: "FRACTION", unit: "", default: "0.1 (0 with the benchmark preset)",
        affects: ALL,
        knob: knob(18, "low-speed cut", Step::Add { by: 0.01, round: Some(0.01) }, Shown::Fixed(2),
            |s, _| Some(Value::Number(s.low_speed()))),
    }
    /// Also leave out this many decimated rows on each side of a row below the low-speed cut: the decimate filter spreads the force at rest, which the model does not describe, into its neighbours (0: none; docs/model.md).
    low_speed_margin: usize {
        flag: "low-speed-margin", value_name: "ROWS", unit: "rows", default: "0",
        affects: ALL,
        knob: knob(19, "low-speed margin", Step::Count, Shown::Plain,
            |s, _| Some(Value::Count(s.low_speed_margin()))),
    }
    /// Autocorrelation lags in the whiteness diagnostics (Ljung–Box uses 20).
    acf_lags: usize {
        flag: "acf-lags", value_name: "K", unit: "", default: "50",
        affects: ALL, knob: None
    }
}

/// The setting of a key.
pub fn spec(key: &str) -> Option<&'static Spec> {
    SETTINGS.iter().find(|s| s.key == key)
}
