//! A robot description: the TOML file `--robot FILE` names, with the URDF, the gravity,
//! and each joint's terms and controller.
//!
//! ```toml
//! urdf = "ur5_robot.urdf"                 # relative to this file
//! gravity = [0, 0, -9.81]
//! [defaults]                              # every moving joint unless overridden
//! terms = "armature + viscous + coulomb + offset"
//! controller = "pd(velocity = two-step)"
//! [joints.shoulder_pan_joint]
//! kp = 53.86
//! kv = 12.61
//! gtau = 15.0
//! umax = 10.0
//! fq = 30.0                               # this joint's position cut-off, Hz (else --fq)
//! fp = 20.0                               # this joint's decimate cut-off, Hz (else --fp or --nd)
//! ```
//!
//! Every key is checked: an unknown key, a joint the URDF does not have, terms or a law
//! that do not parse are errors naming the file and the key.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, Vector3};
use serde::Deserialize;

use super::joint_limits::{JointLimits, RawLimits, joint_limits};
use super::model::{MotorTerms, RobotModel};
use super::transmission::Transmission;
use super::urdf::read_chain;
use crate::error::{Error, Result};
use crate::model::{Term, parse_terms};
use crate::number_format::number_text;
use crate::simulation::{ControlLaw, Controller, parse_law};

/// The per-joint terms when the description gives none.
pub const DEFAULT_JOINT_TERMS: &str = "armature + viscous + coulomb + offset";

/// The largest gravity a description may give, m/s² (a thousand g): beyond it the dynamics'
/// squares overflow long before any bench is that far from the Earth.
const MAX_GRAVITY: f64 = 1e4;

/// The gravity when the description gives none, m/s² in the base frame.
pub const DEFAULT_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDescription {
    urdf: String,
    gravity: Option<[f64; 3]>,
    #[serde(default)]
    defaults: RawJoint,
    #[serde(default)]
    joints: BTreeMap<String, RawJoint>,
    #[serde(default)]
    record: RawRecord,
    transmission: Option<RawTransmission>,
    base: Option<RawBase>,
}

/// How the base parameters are named (`[base]`).
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBase {
    /// Standard parameters that lead base parameters where they can (a paper's
    /// representatives), in order.
    #[serde(default)]
    leading: Vec<String>,
}

/// A motor-side record's transmission (`[transmission]`, see [`super::transmission`]).
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTransmission {
    /// The reduction ratios, motor turns per joint turn, in the chain's order.
    ratio: Option<Vec<f64>>,
    /// The whole matrix (motor angles = matrix · joint angles), rows the motors.
    matrix: Option<Vec<Vec<f64>>>,
    /// Added to each joint's angle after the conversion.
    offset: Option<Vec<f64>>,
    /// A coupled motor's own terms, under the name of the joint it drives.
    #[serde(default)]
    motor: BTreeMap<String, RawMotor>,
}

/// A motor's own terms and their values for simulation.
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMotor {
    terms: String,
    values: Option<BTreeMap<String, f64>>,
}

/// How the record is read (`[record]`).
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRecord {
    /// `regular` (irregular time stamps refused, the default) or `resample`.
    time: Option<String>,
    /// The sample rate, Hz, of a record without a `t` column.
    rate: Option<f64>,
    /// Where each signal is in the record's own files ([`super::record_layout`]).
    t: Option<super::record_layout::RawTime>,
    q: Option<super::record_layout::RawSignal>,
    qg: Option<super::record_layout::RawSignal>,
    tau: Option<super::record_layout::RawSignal>,
}

/// The highest sample rate `[record] rate` takes, Hz.
pub const MAX_RECORD_RATE: f64 = 1e6;

/// How a record's time stamps are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RecordTime {
    /// Regular sampling, checked: an irregular clock is refused with its jitter measured.
    #[default]
    Regular,
    /// Taken as they are (a logger's PC clock): rows that repeat the previous one's values
    /// are dropped, and the rest resampled linearly onto a uniform grid at the median
    /// interval; the data's notes say what was done.
    Resample,
}

#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJoint {
    terms: Option<String>,
    controller: Option<String>,
    kp: Option<f64>,
    kv: Option<f64>,
    gtau: Option<f64>,
    umax: Option<f64>,
    /// The joint's own position cut-off, Hz (only under `[joints.NAME]`).
    fq: Option<f64>,
    /// The joint's own decimate filter cut-off, Hz (only under `[joints.NAME]`).
    fp: Option<f64>,
    /// The terms' values for simulation, by parameter name (`Fv = 0.8`).
    values: Option<BTreeMap<String, f64>>,
    /// Limits narrowing the URDF's ([`super::joint_limits`]).
    limits: Option<RawLimits>,
}

impl RawJoint {
    /// This joint's keys, the defaults' where it gives none.
    fn over(&self, defaults: &RawJoint) -> RawJoint {
        RawJoint {
            terms: self.terms.clone().or_else(|| defaults.terms.clone()),
            controller: self
                .controller
                .clone()
                .or_else(|| defaults.controller.clone()),
            kp: self.kp.or(defaults.kp),
            kv: self.kv.or(defaults.kv),
            gtau: self.gtau.or(defaults.gtau),
            umax: self.umax.or(defaults.umax),
            fq: self.fq,
            fp: self.fp,
            values: self.values.clone().or_else(|| defaults.values.clone()),
            limits: match (self.limits, defaults.limits) {
                (Some(own), Some(shared)) => Some(own.over(&shared)),
                (own, shared) => own.or(shared),
            },
        }
    }
}

/// One moving joint's terms and controller as described.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDescription {
    pub terms: Vec<Term>,
    /// The law's form (`pd(velocity = two-step)` unless described).
    pub law: ControlLaw,
    /// Position gain, 1/s.
    pub kp: Option<f64>,
    /// Velocity gain, controller output per unit of velocity.
    pub kv: Option<f64>,
    /// Controller output to effort (N·m or N per unit of output).
    pub gtau: Option<f64>,
    /// Output saturation, in controller output units.
    pub umax: Option<f64>,
    /// The joint's own position cut-off, Hz, in place of the shared `fq`.
    pub fq: Option<f64>,
    /// The joint's own decimate filter cut-off, Hz, in place of the shared `fp` (or `nd`):
    /// its rows are decimated by round(0.8·(fs/2)/fp).
    pub fp: Option<f64>,
    /// The terms' values a simulation uses, in the order of their columns (0 where the
    /// description gives none).
    pub values: Vec<f64>,
}

impl JointDescription {
    /// The joint's controller: its gains and law; the error names the missing key.
    pub fn controller(&self, joint: &str) -> Result<Controller, String> {
        let need = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| {
                format!("joint `{joint}` has no `{key}`: set it in [joints.{joint}] or [defaults]")
            })
        };
        let controller = Controller {
            kp: need("kp", self.kp)?,
            kv: need("kv", self.kv)?,
            gtau: need("gtau", self.gtau)?,
            delay: 0,
            saturation: self.umax.unwrap_or(Controller::EMPS.saturation),
            law: ControlLaw::EMPS,
        };
        Ok(controller.with_law(self.law))
    }
}

/// A robot described: the file, the URDF it names, the model and each joint's controller.
/// `values` per joint are the terms' parameters a simulation uses (the URDF gives the links').
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDescription {
    pub path: PathBuf,
    pub urdf: PathBuf,
    pub model: RobotModel,
    pub joints: Vec<JointDescription>,
    /// How its records' time stamps are taken.
    pub record_time: RecordTime,
    /// The sample rate of its records that have no `t` column, Hz (`[record] rate`).
    pub record_rate: Option<f64>,
    /// Where the signals are in the record's own files, when the description says.
    pub record_layout: Option<super::record_layout::RecordLayout>,
    /// How a motor-side record's signals become the joints', when it is motor-side.
    pub transmission: Option<super::transmission::Transmission>,
    /// The coupled motors' terms' values for simulation, as `model.motor_terms`.
    pub motor_values: Vec<Vec<f64>>,
    /// Each joint's limits: the URDF's, narrowed by the description's `limits`.
    pub limits: Vec<JointLimits>,
}

impl RobotDescription {
    /// The model's parameters for a simulation: the URDF's bodies and the described terms'
    /// values, in [`RobotModel::parameter_names`]' order.
    pub fn true_parameters(&self) -> Vec<f64> {
        let mut theta = Vec::with_capacity(self.model.parameter_count());
        for (j, (joint, d)) in self.model.chain.joints.iter().zip(&self.joints).enumerate() {
            theta.extend(joint.body.dynamic_parameters());
            theta.extend(&d.values);
            if let Some(m) = self.model.motor_terms.iter().position(|m| m.joint == j) {
                theta.extend(&self.motor_values[m]);
            }
        }
        theta
    }

    /// The loop the described controllers make: every joint's law and, where a law
    /// declares it, the URDF links' gravity feed-forward.
    pub fn control_loop(&self) -> Result<super::control_loop::ControlLoop> {
        Ok(super::control_loop::ControlLoop::new(
            &self.model,
            self.controllers()?,
        ))
    }

    /// Every joint's controller; the error names the file and the missing key.
    pub fn controllers(&self) -> Result<Vec<Controller>> {
        self.model
            .chain
            .joints
            .iter()
            .zip(&self.joints)
            .map(|(j, d)| {
                d.controller(&j.name).map_err(|what| Error::Data {
                    path: self.path.clone(),
                    what,
                })
            })
            .collect()
    }

    /// Reads the description at `path` and the URDF it names.
    pub fn load(path: &Path) -> Result<Self> {
        let text = crate::input::read_named_text(path)?;
        let data_error = |what: String| Error::Data {
            path: path.to_path_buf(),
            what,
        };
        let raw: RawDescription =
            toml::from_str(&text).map_err(|e| data_error(toml_message(&text, &e)))?;
        let urdf = path.parent().unwrap_or(Path::new("")).join(&raw.urdf);
        let gravity = Vector3::from(raw.gravity.unwrap_or(DEFAULT_GRAVITY));
        if gravity.iter().any(|g| !g.is_finite()) || gravity.norm() > MAX_GRAVITY {
            return Err(data_error(format!(
                "gravity: expected three finite numbers of at most {MAX_GRAVITY} m/s² together, found {:?}",
                raw.gravity.unwrap_or(DEFAULT_GRAVITY)
            )));
        }
        for (key, value) in [("fq", raw.defaults.fq), ("fp", raw.defaults.fp)] {
            if let Some(v) = value {
                return Err(data_error(format!(
                    "[defaults] {key} = {v}: the cut-off every joint shares is --{key} (or the settings file's {key}); a joint's own goes under [joints.NAME]"
                )));
            }
        }
        let chain = read_chain(&urdf, gravity)?;
        for name in raw.joints.keys() {
            if chain.joint_index(name).is_none() {
                let known: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
                return Err(data_error(format!(
                    "[joints.{name}]: the URDF {} has no moving joint `{name}`; its moving joints are {}",
                    urdf.display(),
                    known.join(", ")
                )));
            }
        }
        let (joints, limits) = joints_and_limits(&chain, &raw).map_err(data_error)?;
        let terms = joints.iter().map(|j| j.terms.clone()).collect();
        let record_time = match raw.record.time.as_deref() {
            None | Some("regular") => RecordTime::Regular,
            Some("resample") => RecordTime::Resample,
            Some(other) => {
                return Err(data_error(format!(
                    "[record] time = {other:?}: expected \"regular\" (irregular time stamps are refused) or \"resample\" (taken as they are, resampled linearly onto a uniform grid)"
                )));
            }
        };
        if let Some(rate) = raw.record.rate
            && !(rate > 0.0 && rate <= MAX_RECORD_RATE)
        {
            return Err(data_error(format!(
                "[record] rate = {rate}: expected a sample rate above 0 and at most {MAX_RECORD_RATE:e} Hz"
            )));
        }
        let joint_names = chain.joint_names();
        let record_layout = record_layout_of(&raw.record)
            .checked(&joint_names)
            .map_err(data_error)?;
        let (transmission, motors) = match &raw.transmission {
            Some(t) => transmission_of(t, &joint_names).map_err(data_error)?,
            None => (None, Vec::new()),
        };
        let (motor_terms, motor_values) = motors.into_iter().unzip();
        let model = RobotModel::new(chain, terms).with_motor_terms(motor_terms);
        let model = match &raw.base {
            Some(base) => with_leading(model, &base.leading).map_err(data_error)?,
            None => model,
        };
        Ok(RobotDescription {
            path: path.to_path_buf(),
            urdf,
            model,
            joints,
            record_time,
            record_rate: raw.record.rate,
            record_layout,
            transmission,
            motor_values,
            limits,
        })
    }
}

/// `model` with the standard parameters named in `[base] leading` leading base parameters;
/// the error names one that is not a standard parameter or cannot lead.
fn with_leading(model: RobotModel, names: &[String]) -> Result<RobotModel, String> {
    let standard = model.parameter_names();
    let preferred = names
        .iter()
        .map(|name| {
            standard.iter().position(|s| s == name).ok_or_else(|| {
                format!(
                    "[base] leading: `{name}` is not one of the model's standard parameters \
                     (`robot describe` lists them: {}, …)",
                    standard
                        .iter()
                        .take(4)
                        .cloned()
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
        })
        .collect::<Result<Vec<usize>, String>>()?;
    let model = model.with_preferred_leading(preferred);
    let base = super::base_parameters::BaseParameters::of_model(
        &model,
        super::base_parameters::BASE_STATES,
        super::base_parameters::BASE_SEED,
    );
    match base.not_leading.first() {
        Some(name) => Err(format!(
            "[base] leading: `{name}` cannot lead a base parameter: it does not act on the \
             efforts, or only in a combination with those listed before it"
        )),
        None => Ok(model),
    }
}

/// Each joint's description and limits: its own keys over `[defaults]`.
fn joints_and_limits(
    chain: &super::Chain,
    raw: &RawDescription,
) -> Result<(Vec<JointDescription>, Vec<JointLimits>), String> {
    chain
        .joints
        .iter()
        .map(|j| {
            let own = raw
                .joints
                .get(&j.name)
                .cloned()
                .unwrap_or_default()
                .over(&raw.defaults);
            Ok((
                joint_description(&j.name, &own)?,
                joint_limits(j, &own.limits.unwrap_or_default())?,
            ))
        })
        .collect::<Result<Vec<_>, String>>()
        .map(|pairs| pairs.into_iter().unzip())
}

fn record_layout_of(raw: &RawRecord) -> super::record_layout::RawLayout {
    super::record_layout::RawLayout {
        t: raw.t.clone(),
        q: raw.q.clone(),
        qg: raw.qg.clone(),
        tau: raw.tau.clone(),
    }
}

/// A coupled motor's terms with their values for simulation.
type MotorDescription = (MotorTerms, Vec<f64>);

/// The transmission and its motors' terms; the error names the key.
fn transmission_of(
    raw: &RawTransmission,
    joints: &[String],
) -> Result<(Option<Transmission>, Vec<MotorDescription>), String> {
    let n = joints.len();
    let offset = raw.offset.clone().unwrap_or_else(|| vec![0.0; n]);
    if offset.len() != n {
        return Err(format!(
            "[transmission] offset: expected {n} numbers, one per moving joint ({}), found {}",
            joints.join(", "),
            offset.len()
        ));
    }
    let matrix = match (&raw.ratio, &raw.matrix) {
        (Some(ratio), None) if ratio.len() == n => DMatrix::from_diagonal(&ratio.clone().into()),
        (Some(ratio), None) => {
            return Err(format!(
                "[transmission] ratio: expected {n} numbers, one per moving joint ({}), found {}",
                joints.join(", "),
                ratio.len()
            ));
        }
        (None, Some(rows)) => {
            if rows.len() != n || rows.iter().any(|r| r.len() != n) {
                let lengths: Vec<String> = rows.iter().map(|r| r.len().to_string()).collect();
                return Err(format!(
                    "[transmission] matrix: expected {n} rows of {n} numbers (rows the motors, columns the joints {}), found rows of {}",
                    joints.join(", "),
                    if lengths.is_empty() {
                        "none".to_string()
                    } else {
                        lengths.join(", ")
                    }
                ));
            }
            DMatrix::from_fn(n, n, |i, j| rows[i][j])
        }
        (Some(_), Some(_)) => {
            return Err(
                "[transmission]: give `ratio` (a diagonal transmission) or `matrix`, not both"
                    .into(),
            );
        }
        (None, None) => {
            return Err("[transmission]: expected `ratio` (motor turns per joint turn, one per joint) or `matrix`".into());
        }
    };
    let transmission =
        Transmission::new(matrix, offset).map_err(|e| format!("[transmission]: {e}"))?;
    let motors = raw
        .motor
        .iter()
        .map(|(name, motor)| motor_description(name, motor, joints, &transmission))
        .collect::<Result<Vec<_>, String>>()?;
    Ok((Some(transmission), motors))
}

/// One coupled motor's terms (`[transmission.motor.NAME]`).
fn motor_description(
    name: &str,
    raw: &RawMotor,
    joints: &[String],
    transmission: &Transmission,
) -> Result<MotorDescription, String> {
    let section = format!("[transmission.motor.{name}]");
    let joint = joints.iter().position(|j| j == name).ok_or_else(|| {
        format!(
            "{section}: a motor is named by the joint it drives; the moving joints are {}",
            joints.join(", ")
        )
    })?;
    let terms = parse_terms(&raw.terms).map_err(|e| format!("{section} terms: {e}"))?;
    if terms.contains(&Term::Inertia) {
        return Err(format!(
            "{section} terms: a motor's rotor inertia is `armature` (on the motor's velocity)"
        ));
    }
    let values = term_values(&format!("motor {name}"), &terms, raw.values.as_ref())
        .map_err(|e| format!("{section}: {e}"))?;
    let motor = MotorTerms {
        joint,
        weights: transmission.motor_velocity_weights(joint),
        terms,
    };
    Ok((motor, values))
}

fn joint_description(name: &str, raw: &RawJoint) -> Result<JointDescription, String> {
    let terms_text = raw.terms.as_deref().unwrap_or(DEFAULT_JOINT_TERMS);
    let terms = parse_terms(terms_text).map_err(|e| format!("joint `{name}`, terms: {e}"))?;
    if let Some(t) = terms.iter().find(|t| **t == Term::Inertia) {
        return Err(format!(
            "joint `{name}`, terms: `{}` is the axis's moving mass; a robot's links give their own inertia (the rotor's is `armature`)",
            t.name()
        ));
    }
    let law = match &raw.controller {
        Some(text) => parse_law(text).map_err(|e| format!("joint `{name}`, controller: {e}"))?,
        None => ControlLaw::EMPS,
    };
    for (key, value) in [
        ("kp", raw.kp),
        ("kv", raw.kv),
        ("gtau", raw.gtau),
        ("umax", raw.umax),
        ("fq", raw.fq),
        ("fp", raw.fp),
    ] {
        if let Some(v) = value
            && !(v > 0.0 && v.is_finite())
        {
            return Err(format!(
                "joint `{name}`, {key}: expected a positive number, found {}",
                number_text(v)
            ));
        }
    }
    // A gain outside the axis's range is no controller of a real joint (1e308 overflowed
    // to inf on the screen), as on the axis.
    let (lo, hi) = crate::settings::GAIN_RANGE;
    for (key, value) in [
        ("kp", raw.kp),
        ("kv", raw.kv),
        ("gtau", raw.gtau),
        ("umax", raw.umax),
    ] {
        if let Some(v) = value
            && !(lo..=hi).contains(&v)
        {
            return Err(format!(
                "joint `{name}`, {key}: expected a value from {} to {}, found {}",
                number_text(lo),
                number_text(hi),
                number_text(v)
            ));
        }
    }
    let values = term_values(name, &terms, raw.values.as_ref())?;
    Ok(JointDescription {
        values,
        terms,
        law,
        kp: raw.kp,
        kv: raw.kv,
        gtau: raw.gtau,
        umax: raw.umax,
        fq: raw.fq,
        fp: raw.fp,
    })
}

/// The values of the terms' columns from the `values` table; a name that is not a column
/// of the joint's terms is an error.
fn term_values(
    joint: &str,
    terms: &[Term],
    values: Option<&BTreeMap<String, f64>>,
) -> Result<Vec<f64>, String> {
    let columns: Vec<String> = terms
        .iter()
        .flat_map(|t| t.columns())
        .map(|c| c.name)
        .collect();
    let Some(values) = values else {
        return Ok(vec![0.0; columns.len()]);
    };
    if let Some(unknown) = values.keys().find(|k| !columns.contains(k)) {
        return Err(format!(
            "joint `{joint}`, values: `{unknown}` is not a parameter of its terms; they are {}",
            columns.join(", ")
        ));
    }
    Ok(columns
        .iter()
        .map(|c| values.get(c).copied().unwrap_or(0.0))
        .collect())
}

/// toml's message, at its line and column.
fn toml_message(text: &str, e: &toml::de::Error) -> String {
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("line {line}, column {column}: {}", e.message())
        }
        None => e.message().to_string(),
    }
}
