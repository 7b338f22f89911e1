//! Which of the axis's settings a robot identification takes, from the same flags and
//! settings file.
//!
//! A robot's gains, drive gains, control laws and terms are per joint, in its description;
//! what is shared by every joint is the filtering (fq, fp or nd, unless the description
//! gives a joint its own fq or fp), the low-speed cut, the
//! alignment of the derivatives, the iteration cap, the largest AR order and the form of
//! the covariance. Any other
//! setting given with `--robot` is refused by name rather than ignored, so that a tuned
//! axis settings file does not silently mean nothing.

use std::path::Path;

use super::description::RobotDescription;
use super::identify::RobotSettings;
use super::instruments::RobotIteration;
use super::joint_noise::RobotNoiseSettings;
use crate::error::{Error, Result};
use crate::number_format::number_text;
use crate::settings::{RawSettings, SETTINGS, Scope};

/// The settings a robot identification reads: those of the table's [`Scope::Shared`].
pub fn robot_setting_keys() -> Vec<&'static str> {
    SETTINGS
        .iter()
        .filter(|s| s.scope == Scope::Shared)
        .map(|s| s.key)
        .collect()
}

/// The decimate filter's cut-off when neither `fp` nor `nd` is given, Hz: the axis's
/// `good` preset's, which gives the decimation by 10 at 1 kHz.
pub const DEFAULT_FP: f64 = 40.0;

/// Everything a robot identification is tuned by.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotOptions {
    /// The settings at 1 kHz; [`RobotOptions::settings_at`] gives them at a data set's rate.
    pub settings: RobotSettings,
    /// The decimation factor asked for (`nd`), else found from `fp` at the data's rate.
    pub nd: Option<usize>,
    pub fp: f64,
    /// Whether `fp` was given (not the default): given with `nd`, it must lie below the
    /// decimated Nyquist frequency, as the axis requires.
    pub fp_given: bool,
    /// Whether `fq` was given (not the default): a band from the data is chosen only when
    /// none of fq, fp and nd is ([`super::band`]).
    pub fq_given: bool,
    pub iteration: RobotIteration,
    pub noise: RobotNoiseSettings,
}

impl Default for RobotOptions {
    fn default() -> Self {
        RobotOptions {
            settings: RobotSettings::default(),
            nd: None,
            fp: DEFAULT_FP,
            fp_given: false,
            fq_given: false,
            iteration: RobotIteration::default(),
            noise: RobotNoiseSettings::default(),
        }
    }
}

impl RobotOptions {
    /// The settings for data sampled every `ts` seconds: the decimation factor `nd` as
    /// asked, or round(0.8·(fs/2)/fp) as the axis finds it (10 at 1 kHz with fp 40 Hz).
    pub fn settings_at(&self, ts: f64) -> Result<RobotSettings> {
        let nyquist = 0.5 / ts;
        let nd = match self.nd {
            Some(nd) if self.fp_given && !(self.fp < nyquist / nd as f64) => {
                return Err(Error::setting(
                    "fp",
                    format!(
                        "cut-off {} Hz is not below the decimated Nyquist frequency {} Hz (fs/2/nd with nd = {nd})",
                        number_text(self.fp),
                        number_text(nyquist / nd as f64)
                    ),
                ));
            }
            Some(nd) => nd,
            None => crate::settings::factor_for_cutoff(self.fp, nyquist)?,
        };
        Ok(RobotSettings {
            nd,
            ..self.settings.clone()
        })
    }

    /// [`RobotOptions::settings_at`] with the cut-offs `robot` describes per joint: a
    /// joint's own `fp` gives its own decimation factor, as the shared one is found.
    pub fn settings_for(&self, robot: &RobotDescription, ts: f64) -> Result<RobotSettings> {
        let names = robot.model.chain.joint_names();
        let joint_nd = robot
            .joints
            .iter()
            .zip(&names)
            .map(|(j, name)| {
                j.fp.map(|fp| crate::settings::factor_for_cutoff(fp, 0.5 / ts))
                    .transpose()
                    .map_err(|e| joint_setting_error(&robot.path, name, "fp", e))
            })
            .collect::<Result<_>>()?;
        for (j, name) in robot.joints.iter().zip(&names) {
            crate::simulation::check_law_at(&j.law, ts).map_err(|e| {
                joint_setting_error(
                    &robot.path,
                    name,
                    "controller",
                    Error::setting("controller", e),
                )
            })?;
            if let Some(fq) = j.fq {
                crate::settings::check_frequency("fq", fq, 0.5 / ts, None)
                    .map_err(|e| joint_setting_error(&robot.path, name, "fq", e))?;
            }
        }
        Ok(RobotSettings {
            joint_fq: robot.joints.iter().map(|j| j.fq).collect(),
            joint_nd,
            ..self.settings_at(ts)?
        })
    }
}

/// The robot options of `raw`, the defaults where it is silent; an error naming the first
/// setting a robot does not take, or a value out of range.
pub fn robot_options(raw: &RawSettings) -> Result<RobotOptions> {
    if let Some(spec) = SETTINGS
        .iter()
        .find(|s| (s.get)(raw).is_some() && s.scope != Scope::Shared)
    {
        return Err(Error::setting(
            spec.key,
            format!(
                "expected none with a robot: gains, control laws and terms are per joint in the robot description, \
                 and the settings every joint shares are {}",
                robot_setting_keys().join(", ")
            ),
        ));
    }
    let defaults = RobotOptions::default();
    let nd = raw.nd.map(|nd| positive("nd", Some(nd), nd)).transpose()?;
    let settings = RobotSettings {
        fq: raw.fq.unwrap_or(defaults.settings.fq),
        nd: nd.unwrap_or(defaults.settings.nd),
        low_speed: fraction("low_speed", raw.low_speed, defaults.settings.low_speed)?,
        alignment: raw.alignment.unwrap_or(defaults.settings.alignment),
        covariance: raw.covariance.unwrap_or(defaults.settings.covariance),
        ..defaults.settings
    };
    Ok(RobotOptions {
        settings,
        nd,
        fp: raw.fp.unwrap_or(DEFAULT_FP),
        fp_given: raw.fp.is_some(),
        fq_given: raw.fq.is_some(),
        iteration: RobotIteration {
            max_iter: positive("max_iter", raw.max_iter, defaults.iteration.max_iter)?,
            ..defaults.iteration
        },
        noise: RobotNoiseSettings {
            max_ar: positive("max_ar", raw.max_ar, defaults.noise.max_ar)?,
            ..defaults.noise
        },
    })
}

/// A setting's error, said of joint `joint`'s own value of it (`[joints.NAME] key` in the
/// description at `path`).
fn joint_setting_error(path: &Path, joint: &str, key: &'static str, error: Error) -> Error {
    match error {
        Error::Setting { what, .. } => Error::setting(
            key,
            format!("[joints.{joint}] {key} in {}: {what}", path.display()),
        ),
        other => other,
    }
}

fn positive(name: &'static str, value: Option<usize>, default: usize) -> Result<usize> {
    match value {
        Some(0) => Err(Error::setting(name, "expected at least 1, found 0")),
        Some(v) => Ok(v),
        None => Ok(default),
    }
}

fn fraction(name: &'static str, value: Option<f64>, default: f64) -> Result<f64> {
    match value {
        Some(v) if !(0.0..1.0).contains(&v) => Err(Error::setting(
            name,
            format!("expected a fraction of the top speed in [0, 1), found {v}"),
        )),
        Some(v) => Ok(v),
        None => Ok(default),
    }
}
