//! The knobs of the interface: each a named setting with a display, a step and a parser.
//! Turning a knob changes the raw settings; the core validates the result.

use crate::estimation::NoiseSchedule;
use crate::model::Friction;
use crate::settings::{DerivativeSource, RawSettings, Settings, default_theta0};
use crate::smoothing::SlopeAlignment;

/// One adjustable setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Knob {
    Fq,
    Fp,
    Nd,
    Derivatives,
    MaxAr,
    NoiseModel,
    Alignment,
    Offset,
    Friction,
    Kp,
    Kv,
    Gtau,
    Delay,
    M0,
    Fv0,
    Fc0,
    MaxIter,
    EncoderStep,
}

impl Knob {
    /// Every knob, in screen order.
    pub const ALL: [Knob; 18] = [
        Knob::Fq,
        Knob::Fp,
        Knob::Nd,
        Knob::Derivatives,
        Knob::MaxAr,
        Knob::NoiseModel,
        Knob::Alignment,
        Knob::Offset,
        Knob::Friction,
        Knob::Kp,
        Knob::Kv,
        Knob::Gtau,
        Knob::Delay,
        Knob::M0,
        Knob::Fv0,
        Knob::Fc0,
        Knob::MaxIter,
        Knob::EncoderStep,
    ];

    /// The name used by scripts (`set NAME VALUE`) and the config file.
    pub fn name(self) -> &'static str {
        match self {
            Knob::Fq => "fq",
            Knob::Fp => "fp",
            Knob::Nd => "nd",
            Knob::Derivatives => "derivatives",
            Knob::MaxAr => "max_ar",
            Knob::NoiseModel => "noise_model",
            Knob::Alignment => "alignment",
            Knob::Offset => "offset",
            Knob::Friction => "friction",
            Knob::Kp => "kp",
            Knob::Kv => "kv",
            Knob::Gtau => "gtau",
            Knob::Delay => "delay",
            Knob::M0 => "m0",
            Knob::Fv0 => "fv0",
            Knob::Fc0 => "fc0",
            Knob::MaxIter => "max_iter",
            Knob::EncoderStep => "encoder_step",
        }
    }

    /// The label on screen.
    pub fn label(self) -> &'static str {
        match self {
            Knob::Fq => "fq Butterworth Hz",
            Knob::Fp => "fp decimate Hz",
            Knob::Nd => "nd decimate factor",
            Knob::Derivatives => "derivatives",
            Knob::MaxAr => "max AR order",
            Knob::NoiseModel => "noise model (AIV)",
            Knob::Alignment => "IRW slopes",
            Knob::Offset => "offset",
            Knob::Friction => "friction",
            Knob::Kp => "kp (1/s)",
            Knob::Kv => "kv (V/(m/s))",
            Knob::Gtau => "gtau (N/V)",
            Knob::Delay => "delay (samples)",
            Knob::M0 => "M0 (kg)",
            Knob::Fv0 => "Fv0 (N/(m/s))",
            Knob::Fc0 => "Fc0 (N)",
            Knob::MaxIter => "max iterations",
            Knob::EncoderStep => "requantise qm (m)",
        }
    }

    /// Looks a knob up by its script name.
    pub fn by_name(name: &str) -> Option<Knob> {
        Knob::ALL.into_iter().find(|k| k.name() == name)
    }

    /// The value in force, as shown.
    pub fn value(self, s: &Settings, raw: &RawSettings) -> String {
        let t0 = &s.iteration.theta0;
        match self {
            Knob::Fq => format!("{:.1}", s.fq),
            Knob::Fp => format!("{:.1}", s.fp),
            Knob::Nd => s.nd.to_string(),
            Knob::Derivatives => match raw.derivatives {
                None => "auto".into(),
                Some(DerivativeSource::Butterworth) => "butterworth".into(),
                Some(DerivativeSource::Irwsm) => "irwsm".into(),
            },
            Knob::MaxAr => s.iteration.max_ar.to_string(),
            Knob::NoiseModel => schedule_name(s.noise_model).into(),
            Knob::Alignment => alignment_name(s.alignment).into(),
            Knob::Offset => if s.model.offset { "on" } else { "off" }.into(),
            Knob::Friction => friction_name(s.model.friction).into(),
            Knob::Kp => format!("{}", s.controller.kp),
            Knob::Kv => format!("{}", s.controller.kv),
            Knob::Gtau => format!("{:.4}", s.controller.gtau),
            Knob::Delay => s.controller.delay.to_string(),
            Knob::M0 => format!("{}", t0[0]),
            Knob::Fv0 => format!("{}", t0[1]),
            Knob::Fc0 => format!("{}", t0[2]),
            Knob::MaxIter => s.iteration.max_iter.to_string(),
            Knob::EncoderStep => s.encoder_step.map_or("off".into(), |v| format!("{v:e}")),
        }
    }

    /// Raw settings with this knob moved one step (`up` = increase / next choice).
    pub fn step(self, raw: &RawSettings, s: &Settings, up: bool) -> RawSettings {
        let sign = if up { 1.0 } else { -1.0 };
        let int = |v: usize| if up { v + 1 } else { v.saturating_sub(1) };
        let mut r = raw.clone();
        match self {
            Knob::Fq => r.fq = Some(round_to(s.fq + sign * 5.0, 5.0)),
            Knob::Fp => set_fp(&mut r, round_to(s.fp + sign * 5.0, 5.0)),
            Knob::Nd => set_nd(&mut r, int(s.nd)),
            Knob::Derivatives => {
                r.derivatives = cycle(
                    &[
                        None,
                        Some(DerivativeSource::Butterworth),
                        Some(DerivativeSource::Irwsm),
                    ],
                    &raw.derivatives,
                    up,
                )
            }
            Knob::MaxAr => r.max_ar = Some(int(s.iteration.max_ar)),
            Knob::NoiseModel => {
                r.noise_model = Some(*cycle_value(
                    &[NoiseSchedule::Once, NoiseSchedule::Every],
                    &s.noise_model,
                    up,
                ))
            }
            Knob::Alignment => {
                r.alignment = Some(*cycle_value(
                    &[
                        SlopeAlignment::Centred,
                        SlopeAlignment::Forward,
                        SlopeAlignment::Zoh,
                    ],
                    &s.alignment,
                    up,
                ))
            }
            Knob::Offset => r.offset = Some(!s.model.offset),
            Knob::Friction => {
                let f = *cycle_value(
                    &[Friction::Symmetric, Friction::Asymmetric],
                    &s.model.friction,
                    up,
                );
                r.friction = Some(f);
                // θ⁰ has one value per parameter: start the new model from its default.
                r.theta0 = None;
                if f == Friction::Asymmetric {
                    r.offset = Some(false);
                }
            }
            Knob::Kp => r.kp = Some(round_to(s.controller.kp + sign, 0.01)),
            Knob::Kv => r.kv = Some(round_to(s.controller.kv + sign, 0.01)),
            Knob::Gtau => r.gtau = Some(round_to(s.controller.gtau + sign * 0.01, 1e-4)),
            Knob::Delay => r.delay = Some(1 - s.controller.delay.min(1)),
            Knob::M0 => set_theta0(&mut r, s, 0, s.iteration.theta0[0] + sign * 5.0),
            Knob::Fv0 => set_theta0(&mut r, s, 1, s.iteration.theta0[1] + sign * 10.0),
            Knob::Fc0 => set_theta0(&mut r, s, 2, s.iteration.theta0[2] + sign),
            Knob::MaxIter => r.max_iter = Some(int(s.iteration.max_iter)),
            Knob::EncoderStep => r.encoder_step = *cycle_value(&ENCODER_STEPS, &s.encoder_step, up),
        }
        r
    }

    /// Raw settings with this knob set from typed text; the error says what was expected.
    pub fn parse(self, raw: &RawSettings, s: &Settings, text: &str) -> Result<RawSettings, String> {
        let text = text.trim();
        let mut r = raw.clone();
        let float = || {
            text.parse::<f64>()
                .map_err(|_| format!("{}: `{text}` is not a number", self.name()))
        };
        let int = || {
            text.parse::<usize>()
                .map_err(|_| format!("{}: `{text}` is not a whole number", self.name()))
        };
        match self {
            Knob::Fq => r.fq = Some(float()?),
            Knob::Fp => set_fp(&mut r, float()?),
            Knob::Nd => set_nd(&mut r, int()?),
            Knob::Derivatives => {
                r.derivatives = match text {
                    "auto" => None,
                    "butterworth" => Some(DerivativeSource::Butterworth),
                    "irwsm" => Some(DerivativeSource::Irwsm),
                    _ => {
                        return Err(format!(
                            "derivatives: `{text}`; expected auto, butterworth or irwsm"
                        ));
                    }
                }
            }
            Knob::MaxAr => r.max_ar = Some(int()?),
            Knob::NoiseModel => {
                r.noise_model = Some(match text {
                    "once" => NoiseSchedule::Once,
                    "every" => NoiseSchedule::Every,
                    _ => return Err(format!("noise_model: `{text}`; expected once or every")),
                })
            }
            Knob::Alignment => {
                r.alignment = Some(match text {
                    "centred" | "centered" => SlopeAlignment::Centred,
                    "forward" => SlopeAlignment::Forward,
                    "zoh" => SlopeAlignment::Zoh,
                    _ => {
                        return Err(format!(
                            "alignment: `{text}`; expected centred, forward or zoh"
                        ));
                    }
                })
            }
            Knob::Offset => {
                r.offset = Some(match text {
                    "on" | "true" | "1" => true,
                    "off" | "false" | "0" => false,
                    _ => return Err(format!("offset: `{text}`; expected on or off")),
                })
            }
            Knob::Friction => {
                let f = match text {
                    "symmetric" => Friction::Symmetric,
                    "asymmetric" => Friction::Asymmetric,
                    _ => {
                        return Err(format!(
                            "friction: `{text}`; expected symmetric or asymmetric"
                        ));
                    }
                };
                r.friction = Some(f);
                r.theta0 = None;
                if f == Friction::Asymmetric {
                    r.offset = Some(false);
                }
            }
            Knob::Kp => r.kp = Some(float()?),
            Knob::Kv => r.kv = Some(float()?),
            Knob::Gtau => r.gtau = Some(float()?),
            Knob::Delay => r.delay = Some(int()?),
            Knob::M0 => set_theta0(&mut r, s, 0, float()?),
            Knob::Fv0 => set_theta0(&mut r, s, 1, float()?),
            Knob::Fc0 => set_theta0(&mut r, s, 2, float()?),
            Knob::MaxIter => r.max_iter = Some(int()?),
            Knob::EncoderStep => r.encoder_step = if text == "off" { None } else { Some(float()?) },
        }
        Ok(r)
    }

    /// Raw settings with this knob back at its default (the value of `base`).
    pub fn reset(self, raw: &RawSettings, base: &RawSettings) -> RawSettings {
        let mut r = raw.clone();
        match self {
            Knob::Fq => r.fq = base.fq,
            Knob::Fp | Knob::Nd => {
                r.fp = base.fp;
                r.nd = base.nd;
            }
            Knob::Derivatives => r.derivatives = base.derivatives,
            Knob::MaxAr => r.max_ar = base.max_ar,
            Knob::NoiseModel => r.noise_model = base.noise_model,
            Knob::Alignment => r.alignment = base.alignment,
            Knob::Offset => r.offset = base.offset,
            Knob::Friction => {
                r.friction = base.friction;
                r.theta0 = base.theta0.clone();
            }
            Knob::Kp => r.kp = base.kp,
            Knob::Kv => r.kv = base.kv,
            Knob::Gtau => r.gtau = base.gtau,
            Knob::Delay => r.delay = base.delay,
            Knob::M0 | Knob::Fv0 | Knob::Fc0 => r.theta0 = base.theta0.clone(),
            Knob::MaxIter => r.max_iter = base.max_iter,
            Knob::EncoderStep => r.encoder_step = base.encoder_step,
        }
        r
    }
}

/// Encoder steps the knob steps through: as recorded, the benchmark's, and coarser ones
/// (the paper's EMPS had a 4000-count encoder).
const ENCODER_STEPS: [Option<f64>; 5] = [None, Some(5e-8), Some(1e-6), Some(5e-6), Some(1e-5)];

/// Setting fp lets nd follow (fp = 0.8·fs/2/nd) unless both were set.
fn set_fp(r: &mut RawSettings, fp: f64) {
    let both = r.fp.is_some() && r.nd.is_some();
    r.fp = Some(fp);
    if !both {
        r.nd = None;
    }
}

/// Setting nd lets fp follow unless both were set.
fn set_nd(r: &mut RawSettings, nd: usize) {
    let both = r.fp.is_some() && r.nd.is_some();
    r.nd = Some(nd);
    if !both {
        r.fp = None;
    }
}

fn set_theta0(r: &mut RawSettings, s: &Settings, j: usize, v: f64) {
    let mut t = r.theta0.clone().unwrap_or_else(|| {
        if s.iteration.theta0.len() == s.model.len() {
            s.iteration.theta0.clone()
        } else {
            default_theta0(&s.model)
        }
    });
    t[j] = v;
    r.theta0 = Some(t);
}

fn round_to(v: f64, unit: f64) -> f64 {
    (v / unit).round() * unit
}

fn cycle<T: Clone + PartialEq>(choices: &[T], current: &T, up: bool) -> T {
    cycle_value(choices, current, up).clone()
}

fn cycle_value<'a, T: PartialEq>(choices: &'a [T], current: &T, up: bool) -> &'a T {
    let i = choices.iter().position(|c| c == current).unwrap_or(0);
    let n = choices.len();
    &choices[if up { (i + 1) % n } else { (i + n - 1) % n }]
}

/// Display name of a noise schedule.
pub fn schedule_name(s: NoiseSchedule) -> &'static str {
    match s {
        NoiseSchedule::None => "none",
        NoiseSchedule::Every => "every",
        NoiseSchedule::Once => "once",
    }
}

/// Display name of an alignment.
pub fn alignment_name(a: SlopeAlignment) -> &'static str {
    match a {
        SlopeAlignment::Forward => "forward",
        SlopeAlignment::Centred => "centred",
        SlopeAlignment::Zoh => "zoh",
    }
}

/// Display name of a friction model.
pub fn friction_name(f: Friction) -> &'static str {
    match f {
        Friction::Symmetric => "symmetric",
        Friction::Asymmetric => "asymmetric",
    }
}
