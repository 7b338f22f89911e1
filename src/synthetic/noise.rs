//! The noise of a synthetic experiment: what the sensor and the environment add to the
//! closed loop. A [`Noise`] is made of parts — encoder step, white position noise, a white
//! and an AR(1) force disturbance, a position-periodic ripple force — and is written either
//! as a preset name or as a spec of its parts (`encoder=5e-8,ar1=2@0.95`, or a preset with
//! parts changed: `real,ripple=1.5@0.02`). The same text is read back, so a data set's
//! header and a Monte Carlo record say exactly what made them.

use std::fmt;
use std::str::FromStr;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

crate::choice_enum! {
    /// Named noise settings (docs/method.md §3.2 and "What the real data showed", item 4).
    pub enum NoisePreset {
        /// Exact position, no disturbance.
        None = "none",
        /// The benchmark file's encoder step, 5e-8 m; no force disturbance.
        Emps = "emps",
        /// The paper's effects: 5e-6 m encoder step, AR(1) force disturbance, 2 N std, pole 0.95.
        Paper = "paper",
        /// 5e-6 m encoder step, white force disturbance of 10 N std per sample.
        White = "white",
        /// A real bench: the benchmark's 5e-8 m encoder with the paper's coloured force
        /// disturbance (AR(1), 2 N std, pole 0.95).
        Real = "real",
    }
}

/// The paper's force disturbance: AR(1), 2 N std, pole 0.95 per sample at 1 kHz.
pub const PAPER_AR1: Ar1 = Ar1 {
    std: 2.0,
    pole: 0.95,
};

impl NoisePreset {
    /// The parts of this preset.
    pub fn noise(self) -> Noise {
        let paper_ar1 = Some(PAPER_AR1);
        let base = Noise::default();
        match self {
            NoisePreset::None => base,
            NoisePreset::Emps => Noise {
                encoder_step: Some(5e-8),
                ..base
            },
            NoisePreset::Paper => Noise {
                encoder_step: Some(5e-6),
                force_ar1: paper_ar1,
                ..base
            },
            NoisePreset::White => Noise {
                encoder_step: Some(5e-6),
                force_white: 10.0,
                ..base
            },
            NoisePreset::Real => Noise {
                encoder_step: Some(5e-8),
                force_ar1: paper_ar1,
                ..base
            },
        }
    }
}

/// A stationary AR(1) force disturbance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ar1 {
    /// Standard deviation, N.
    pub std: f64,
    /// Pole per sample, in [0, 1).
    pub pole: f64,
}

/// A force that repeats with the position: `amplitude·sin(2π q / period)` (cogging, a
/// screw's or a rail's ripple), held over each sampling period at its start position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ripple {
    /// Amplitude, N.
    pub amplitude: f64,
    /// Spatial period, m.
    pub period: f64,
}

/// What a synthetic experiment adds to the closed loop.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct Noise {
    /// Encoder step, m (None: exact position).
    pub encoder_step: Option<f64>,
    /// White noise on the position read by the controller and recorded, before the
    /// encoder's rounding, m (std).
    pub position_std: f64,
    /// White force disturbance on the plant, N (std per sample).
    pub force_white: f64,
    /// Coloured force disturbance on the plant.
    pub force_ar1: Option<Ar1>,
    /// Position-periodic force on the plant.
    pub ripple: Option<Ripple>,
}

impl From<NoisePreset> for Noise {
    fn from(preset: NoisePreset) -> Self {
        preset.noise()
    }
}

impl Noise {
    /// The force disturbance series for `n` samples, seeded (None when there is none). The
    /// AR(1) part, then the white part, are drawn from the seed's stream, so the presets'
    /// series are those of earlier releases.
    pub fn disturbance(&self, n: usize, seed: u64) -> Option<Vec<f64>> {
        if self.force_ar1.is_none() && self.force_white == 0.0 {
            return None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut normal = move || -> f64 { StandardNormal.sample(&mut rng) };
        let mut d = vec![0.0; n];
        if let Some(Ar1 { std, pole }) = self.force_ar1 {
            let innovation = std * (1.0 - pole * pole).sqrt();
            let mut x = std * normal();
            for v in d.iter_mut() {
                *v = x;
                x = pole * x + innovation * normal();
            }
        }
        if self.force_white > 0.0 {
            for v in d.iter_mut() {
                *v += self.force_white * normal();
            }
        }
        Some(d)
    }

    /// The white position noise for `n` samples, seeded (its own stream of the seed).
    pub fn position_noise(&self, n: usize, seed: u64) -> Option<Vec<f64>> {
        if self.position_std == 0.0 {
            return None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(1);
        Some(
            (0..n)
                .map(|_| {
                    let e: f64 = StandardNormal.sample(&mut rng);
                    self.position_std * e
                })
                .collect(),
        )
    }

    /// True when nothing in it is drawn from the seed (only the encoder's rounding).
    pub fn is_deterministic(&self) -> bool {
        self.position_std == 0.0 && self.force_white == 0.0 && self.force_ar1.is_none()
    }

    /// A start position offset in [0, step) drawn from the seed (its own stream), so that
    /// runs whose noise is only the encoder's rounding still differ: the rounding errors of
    /// a bench depend on where the axis starts within a step.
    pub fn start_offset(&self, seed: u64) -> f64 {
        use rand::RngExt;
        let Some(step) = self.encoder_step else {
            return 0.0;
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(2);
        step * rng.random::<f64>()
    }

    /// The preset this noise is, if any.
    pub fn preset(&self) -> Option<NoisePreset> {
        use crate::choice::Choice;
        NoisePreset::VARIANTS
            .iter()
            .copied()
            .find(|p| p.noise() == *self)
    }

    /// One-line description, for help texts and data-set headers.
    pub fn describe(&self) -> String {
        let mut parts = vec![];
        match self.encoder_step {
            Some(step) => parts.push(format!("encoder step {step:e} m")),
            None => parts.push("exact position".to_string()),
        }
        if self.position_std > 0.0 {
            parts.push(format!(
                "white position noise {:e} m std",
                self.position_std
            ));
        }
        if let Some(Ar1 { std, pole }) = self.force_ar1 {
            parts.push(format!(
                "AR(1) force disturbance {std} N std with pole {pole}"
            ));
        }
        if self.force_white > 0.0 {
            parts.push(format!(
                "white force disturbance {} N std",
                self.force_white
            ));
        }
        if let Some(Ripple { amplitude, period }) = self.ripple {
            parts.push(format!("ripple force {amplitude} N every {period} m"));
        }
        if self.force_ar1.is_none() && self.force_white == 0.0 && self.ripple.is_none() {
            parts.push("no force disturbance".to_string());
        }
        parts.join(", ")
    }

    fn check(&self) -> Result<(), String> {
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("{what} must be a finite value ≥ 0, found {v}"))
            }
        };
        if let Some(step) = self.encoder_step
            && !(step.is_finite() && step > 0.0)
        {
            return Err(format!("encoder step must be > 0 m, found {step}"));
        }
        positive("position noise", self.position_std)?;
        positive("white force", self.force_white)?;
        if let Some(Ar1 { std, pole }) = self.force_ar1 {
            positive("AR(1) std", std)?;
            if !(0.0..1.0).contains(&pole) {
                return Err(format!(
                    "AR(1) pole must be in [0, 1) for a stationary disturbance, found {pole}"
                ));
            }
        }
        if let Some(Ripple { amplitude, period }) = self.ripple {
            positive("ripple amplitude", amplitude)?;
            if !(period.is_finite() && period > 0.0) {
                return Err(format!("ripple period must be > 0 m, found {period}"));
            }
        }
        Ok(())
    }
}

/// The spec's parts, for messages.
const PARTS: &str = "a preset (none, emps, paper, white, real) and/or encoder=M|off, \
                     position=M, white=N, ar1=N@POLE|off, ripple=N@M|off, comma-separated";

fn number(key: &str, text: &str) -> Result<f64, String> {
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("{key}: expected a number, found {text:?}"))
}

fn pair(key: &str, text: &str) -> Result<(f64, f64), String> {
    let (a, b) = text
        .split_once('@')
        .ok_or_else(|| format!("{key}: expected VALUE@VALUE, found {text:?}"))?;
    Ok((number(key, a)?, number(key, b)?))
}

impl FromStr for Noise {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        use crate::choice::Choice;
        let mut noise = Noise::default();
        for (i, part) in text.split(',').map(str::trim).enumerate() {
            let Some((key, value)) = part.split_once('=') else {
                match NoisePreset::from_name(part) {
                    Some(p) if i == 0 => noise = p.noise(),
                    Some(_) => return Err(format!("the preset {part:?} must come first")),
                    None => return Err(format!("unknown noise part {part:?}; expected {PARTS}")),
                }
                continue;
            };
            let (key, value) = (key.trim(), value.trim());
            let off = value == "off";
            match key {
                "encoder" => noise.encoder_step = (!off).then(|| number(key, value)).transpose()?,
                "position" => noise.position_std = number(key, value)?,
                "white" => noise.force_white = number(key, value)?,
                "ar1" => {
                    noise.force_ar1 = (!off)
                        .then(|| pair(key, value).map(|(std, pole)| Ar1 { std, pole }))
                        .transpose()?
                }
                "ripple" => {
                    noise.ripple = (!off)
                        .then(|| {
                            pair(key, value).map(|(amplitude, period)| Ripple { amplitude, period })
                        })
                        .transpose()?
                }
                _ => return Err(format!("unknown noise part {key:?}; expected {PARTS}")),
            }
        }
        noise.check()?;
        Ok(noise)
    }
}

impl fmt::Display for Noise {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use crate::choice::Choice;
        if let Some(p) = self.preset() {
            return f.write_str(p.name());
        }
        let mut parts = vec![match self.encoder_step {
            Some(step) => format!("encoder={step:e}"),
            None => "encoder=off".to_string(),
        }];
        if self.position_std > 0.0 {
            parts.push(format!("position={:e}", self.position_std));
        }
        if self.force_white > 0.0 {
            parts.push(format!("white={}", self.force_white));
        }
        if let Some(Ar1 { std, pole }) = self.force_ar1 {
            parts.push(format!("ar1={std}@{pole}"));
        }
        if let Some(Ripple { amplitude, period }) = self.ripple {
            parts.push(format!("ripple={amplitude}@{period}"));
        }
        f.write_str(&parts.join(","))
    }
}

impl From<Noise> for String {
    fn from(noise: Noise) -> String {
        noise.to_string()
    }
}

impl TryFrom<String> for Noise {
    type Error = String;
    fn try_from(text: String) -> Result<Self, String> {
        text.parse()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn specs_read_back_as_written() {
        for text in [
            "none",
            "emps",
            "paper",
            "white",
            "real",
            "encoder=5e-7,ar1=1.5@0.9",
            "encoder=off,position=1e-7,white=3,ripple=1.5@0.02",
        ] {
            let noise: Noise = text.parse().unwrap();
            assert_eq!(noise.to_string(), text);
            assert_eq!(noise.to_string().parse::<Noise>().unwrap(), noise);
        }
        let changed: Noise = "real,ripple=1@0.01".parse().unwrap();
        assert_eq!(changed.encoder_step, Some(5e-8));
        assert_eq!(changed.ripple.unwrap().period, 0.01);
        assert_eq!(
            "emps,ar1=2@0.95".parse::<Noise>().unwrap(),
            NoisePreset::Real.noise()
        );
    }

    #[test]
    fn bad_specs_say_what_was_expected() {
        for (text, says) in [
            ("loud", "unknown noise part"),
            ("ar1=2", "VALUE@VALUE"),
            ("ar1=2@1.0", "stationary"),
            ("encoder=-1", "> 0 m"),
            ("encoder=5e-8,paper", "must come first"),
            ("white=x", "expected a number"),
        ] {
            let err = text.parse::<Noise>().unwrap_err();
            assert!(err.contains(says), "{text}: {err}");
        }
    }

    /// The AR(1) series has the std and the lag-1 correlation it was asked for.
    #[test]
    fn ar1_disturbance_has_its_std_and_pole() {
        let d = NoisePreset::Real.noise().disturbance(200_000, 7).unwrap();
        let n = d.len() as f64;
        let mean = d.iter().sum::<f64>() / n;
        let var = d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let lag1 = d
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>()
            / n
            / var;
        assert!((var.sqrt() - 2.0).abs() < 0.1, "std {}", var.sqrt());
        assert!((lag1 - 0.95).abs() < 0.01, "pole {lag1}");
    }
}
