//! A robot identification held open for the interface: the data, the robot with the
//! gains the user tuned, LS and a [`RobotStepper`] per iterative method, and a snapshot of
//! what each shows (estimates, iterations, each joint's residual autocorrelation and
//! efforts) that the interface formats without computing anything itself.
//!
//! A change of tuning is a new session (LS and every stepper from the start); a step,
//! a run or a reset touches one method's stepper.

use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{JointRows, RobotEstimate, regression_blocks};
use super::nearest_physical::{PhysicalDistance, physical_distance};
use super::options::RobotOptions;
use super::stepper::{LsOnRows, RobotProblem, RobotStepper, StepperState};
use super::verdict::{Candidate, RobotVerdict, robot_verdict};
use crate::error::{Error, Result};
use crate::estimation::{CovarianceForm, StopReason};
use crate::method::Method;
use crate::smoothing::SlopeAlignment;

/// Lags of the residual autocorrelation a snapshot carries.
pub const SNAPSHOT_LAGS: usize = 50;

/// What the user tunes: the shared filters and caps, and each joint's controller gains
/// (the instruments' simulation runs the loop with them).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotTuning {
    pub fq: f64,
    pub fp: f64,
    /// The decimation factor as given (`--nd`, or the nd knob); None: found from `fp`.
    pub nd: Option<usize>,
    pub low_speed: f64,
    pub max_iter: usize,
    pub max_ar: usize,
    /// Per joint (kp, kv).
    pub gains: Vec<(f64, f64)>,
    /// Per joint, its own position cut-off (None: the shared `fq`).
    pub joint_fq: Vec<Option<f64>>,
    /// Per joint, its own decimate cut-off (None: the shared `fp`).
    pub joint_fp: Vec<Option<f64>>,
    /// The derivatives' alignment and the σ's form, as started (no knob turns them; the
    /// batch command names them).
    pub alignment: SlopeAlignment,
    pub covariance: CovarianceForm,
}

impl RobotTuning {
    /// The tuning of `options` and of the gains `robot` describes (0 where it gives none).
    pub fn of(robot: &RobotDescription, options: &RobotOptions) -> Self {
        RobotTuning {
            fq: options.settings.fq,
            fp: options.fp,
            nd: options.nd,
            low_speed: options.settings.low_speed,
            max_iter: options.iteration.max_iter,
            max_ar: options.noise.max_ar,
            gains: robot
                .joints
                .iter()
                .map(|j| (j.kp.unwrap_or(0.0), j.kv.unwrap_or(0.0)))
                .collect(),
            joint_fq: robot.joints.iter().map(|j| j.fq).collect(),
            joint_fp: robot.joints.iter().map(|j| j.fp).collect(),
            alignment: options.settings.alignment,
            covariance: options.settings.covariance,
        }
    }

    /// The settings that differ from `before`, each `name old → new` (a joint's gains and
    /// cut-offs named `kp.JOINT`, `kv.JOINT`, `fq.JOINT`, `fp.JOINT`; `joints` names them).
    pub fn moves_from(&self, before: &RobotTuning, joints: &[String]) -> Vec<String> {
        let number = crate::number_format::number_text;
        let mut out = Vec::new();
        let mut moved = |name: String, old: String, new: String| {
            if old != new {
                out.push(format!("{name} {old} → {new}"));
            }
        };
        moved("fq".into(), number(before.fq), number(self.fq));
        moved("fp".into(), number(before.fp), number(self.fp));
        let factor = |nd: Option<usize>| nd.map_or("from fp".to_string(), |n| n.to_string());
        moved("nd".into(), factor(before.nd), factor(self.nd));
        moved(
            "low_speed".into(),
            number(before.low_speed),
            number(self.low_speed),
        );
        moved(
            "max_iter".into(),
            before.max_iter.to_string(),
            self.max_iter.to_string(),
        );
        moved(
            "max_ar".into(),
            before.max_ar.to_string(),
            self.max_ar.to_string(),
        );
        let cut = |f: Option<f64>, shared: &str| f.map_or(format!("= {shared}"), number);
        for (j, joint) in joints.iter().enumerate() {
            let ((kp0, kv0), (kp, kv)) = (before.gains[j], self.gains[j]);
            moved(format!("kp.{joint}"), number(kp0), number(kp));
            moved(format!("kv.{joint}"), number(kv0), number(kv));
            moved(
                format!("fq.{joint}"),
                cut(before.joint_fq[j], "fq"),
                cut(self.joint_fq[j], "fq"),
            );
            moved(
                format!("fp.{joint}"),
                cut(before.joint_fp[j], "fp"),
                cut(self.joint_fp[j], "fp"),
            );
        }
        out
    }

    /// `robot` with these gains and cut-offs and `options` with these settings (`nd` decides
    /// the decimation when it is given, else `fp`; the check of a given `fp` against a given
    /// `nd` was made at the start, and turning either knob lets go of the other).
    fn applied(
        &self,
        robot: &RobotDescription,
        options: &RobotOptions,
    ) -> (RobotDescription, RobotOptions) {
        let mut robot = robot.clone();
        for (((joint, &(kp, kv)), &fq), &fp) in robot
            .joints
            .iter_mut()
            .zip(&self.gains)
            .zip(&self.joint_fq)
            .zip(&self.joint_fp)
        {
            joint.kp = Some(kp);
            joint.kv = Some(kv);
            joint.fq = fq;
            joint.fp = fp;
        }
        let mut options = options.clone();
        options.settings.fq = self.fq;
        options.settings.low_speed = self.low_speed;
        // A given fp is checked against a given nd only while both are as started.
        options.fp_given &= self.fp == options.fp && self.nd == options.nd;
        options.fp = self.fp;
        options.nd = self.nd;
        options.iteration.max_iter = self.max_iter;
        options.noise.max_ar = self.max_ar;
        (robot, options)
    }
}

/// One method as the interface shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodSnapshot {
    pub method: Method,
    pub estimate: RobotEstimate,
    /// θ after each iteration (the start first: LS's, or the physical robot nearest it when
    /// LS's is none along the record); LS's alone for LS.
    pub history: Vec<Vec<f64>>,
    /// None for LS.
    pub state: Option<StepperState>,
    /// AIV's iterations before its noise models, once fitted.
    pub iv_stage_iterations: Option<usize>,
    /// AIV's AR order per joint, once fitted.
    pub ar_orders: Option<Vec<usize>>,
    /// Per joint, the autocorrelation of the residual the whiteness is judged on (lags 0 to
    /// [`SNAPSHOT_LAGS`]) and its length.
    pub autocorrelation: Vec<(Vec<f64>, usize)>,
    /// Per joint, the measured effort and the model's on every decimated row.
    pub efforts: Vec<(Vec<f64>, Vec<f64>)>,
    /// Whether the iterations start from the physical robot nearest LS's estimate (LS's
    /// is none along the record) rather than from LS's.
    pub starts_physical: bool,
    /// Once the method stopped, its estimate's distance to the nearest physical robot and
    /// the chance bound of that distance (`p_value`).
    pub physical: Option<PhysicalNearness>,
}

/// How far a stopped method's estimate is from every physical robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhysicalNearness {
    /// In the estimate's σ (0: a physical robot gives it).
    pub sigmas: f64,
    /// At most the chance that a physical robot's estimate is this far.
    pub p_value: f64,
}

impl MethodSnapshot {
    /// LS, or an iterative method that ran to its stop: what the verdict, the warnings and
    /// the pin take.
    pub fn stopped(&self) -> bool {
        self.state
            .as_ref()
            .is_none_or(|s| matches!(s, StepperState::Stopped { .. }))
    }
}

/// Every method's snapshot and the verdict over those that stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotSnapshot {
    pub methods: Vec<MethodSnapshot>,
    pub verdict: Option<RobotVerdict>,
    /// The data's warnings (on LS's estimate) and those of each method that stopped.
    pub warnings: Vec<super::warnings::RobotWarning>,
    /// Each joint's decimation factor the tuning gave at the data's rate.
    pub nd: Vec<usize>,
}

/// What a session's methods read, shared with their pieces of work in progress.
struct SessionInputs {
    robot: RobotDescription,
    base: Arc<BaseParameters>,
    data: Arc<RobotData>,
    options: RobotOptions,
    settings: super::identify::RobotSettings,
    /// LS on the filtered data's rows, where IV and DIDIM start.
    ls: LsOnRows,
}

/// The problem a session's parts make.
fn problem_of<'a>(
    (robot, base, data): (&'a RobotDescription, &'a BaseParameters, &'a RobotData),
    settings: &'a super::identify::RobotSettings,
    options: &'a RobotOptions,
    abandon: Option<&'a AtomicBool>,
) -> RobotProblem<'a> {
    RobotProblem {
        robot,
        base,
        data,
        settings,
        iteration: &options.iteration,
        noise: &options.noise,
        abandon,
    }
}

impl SessionInputs {
    fn problem<'a>(&'a self, abandon: Option<&'a AtomicBool>) -> RobotProblem<'a> {
        let parts = (&self.robot, &*self.base, &*self.data);
        problem_of(parts, &self.settings, &self.options, abandon)
    }

    /// A method's stepper at its start (IV and DIDIM on LS's rows, built once).
    fn start(&self, method: Method, abandon: Option<&AtomicBool>) -> Result<RobotStepper> {
        let ls = (method != Method::Aiv).then(|| self.ls.clone());
        RobotStepper::start_with(method, ls, self.problem(abandon))
    }
}

/// LS and the iterative methods on one data set at one tuning.
pub struct RobotSession {
    inputs: Arc<SessionInputs>,
    /// Each iterative method and its stepper, once started.
    steppers: Vec<(Method, Option<RobotStepper>)>,
    /// The physical distance of each stopped method's estimate, kept with the estimate it
    /// was found for: a snapshot is taken after every step, the search costs milliseconds.
    physical: Mutex<Vec<(Method, Vec<f64>, PhysicalDistance)>>,
}

/// A method's next piece of work, taken out of its session to run on a thread of its own:
/// its start (AIV smooths every joint) or one iteration, on a copy of its stepper. The
/// session shows the stepper as it was until [`RobotSession::put`] takes the piece's back,
/// so several methods work at once and each is shown as its piece ends.
pub struct RobotPiece {
    inputs: Arc<SessionInputs>,
    method: Method,
    stepper: Option<RobotStepper>,
}

impl RobotPiece {
    /// The stepper after this piece; [`Error::Abandoned`] soon after `abandon` is set.
    pub fn run(self, abandon: &AtomicBool) -> Result<RobotStepper> {
        match self.stepper {
            None => self.inputs.start(self.method, Some(abandon)),
            Some(mut stepper) => {
                stepper.step(self.inputs.problem(Some(abandon)))?;
                Ok(stepper)
            }
        }
    }
}

impl RobotSession {
    /// LS at `tuning` (LS always runs); `methods`' steppers start when first stepped or
    /// [`RobotSession::prepare`]d (AIV's start smooths every joint: seconds on UR5).
    pub fn new(
        robot: &RobotDescription,
        base: Arc<BaseParameters>,
        data: Arc<RobotData>,
        options: &RobotOptions,
        tuning: &RobotTuning,
        methods: &[Method],
    ) -> Result<Self> {
        let (robot, options) = tuning.applied(robot, options);
        if data.qg.is_some() {
            robot.controllers()?;
        }
        let settings = options.settings_for(&robot, data.ts())?;
        let rows = regression_blocks(&robot.model, &base, &data, &settings)?;
        let problem = problem_of((&robot, &base, &data), &settings, &options, None);
        let ls = LsOnRows::solve(rows, problem)?;
        let steppers = methods
            .iter()
            .filter(|m| **m != Method::Ls)
            .map(|&m| (m, None))
            .collect();
        Ok(RobotSession {
            inputs: Arc::new(SessionInputs {
                robot,
                base,
                data,
                options,
                settings,
                ls,
            }),
            steppers,
            physical: Mutex::new(Vec::new()),
        })
    }

    /// The physical distance of `method`'s `estimate`, found once for each estimate.
    fn physical_distance(&self, method: Method, estimate: &RobotEstimate) -> PhysicalDistance {
        let mut cache = self.physical.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, _, d)) = cache
            .iter()
            .find(|(m, theta, _)| *m == method && *theta == estimate.theta)
        {
            return d.clone();
        }
        let d = physical_distance(&self.inputs.robot.model, &self.inputs.base, estimate);
        cache.retain(|(m, _, _)| *m != method);
        cache.push((method, estimate.theta.clone(), d.clone()));
        d
    }

    /// The iterative methods, in order.
    pub fn methods(&self) -> Vec<Method> {
        self.steppers.iter().map(|(m, _)| *m).collect()
    }

    fn index_of(&self, method: Method) -> Result<usize> {
        self.steppers
            .iter()
            .position(|(m, _)| *m == method)
            .ok_or_else(|| {
                Error::setting(
                    "method",
                    format!(
                        "expected a method this session runs, found {}",
                        crate::choice::Choice::name(method)
                    ),
                )
            })
    }

    /// `method`'s next piece of work: its start, or one iteration once it started (a
    /// stopped method's piece changes nothing).
    pub fn piece(&self, method: Method) -> Result<RobotPiece> {
        let k = self.index_of(method)?;
        Ok(RobotPiece {
            inputs: self.inputs.clone(),
            method,
            stepper: self.steppers[k].1.clone(),
        })
    }

    /// `method`'s stepper after a piece of its work.
    pub fn put(&mut self, method: Method, stepper: RobotStepper) -> Result<()> {
        let k = self.index_of(method)?;
        self.steppers[k].1 = Some(stepper);
        Ok(())
    }

    /// Starts `method`'s stepper if it has not started: true if it did now.
    pub fn prepare(&mut self, method: Method) -> Result<bool> {
        let k = self.index_of(method)?;
        if self.steppers[k].1.is_some() {
            return Ok(false);
        }
        self.steppers[k].1 = Some(self.inputs.start(method, None)?);
        Ok(true)
    }

    /// One iteration of `method` (started first if it has not; nothing once it stopped).
    pub fn step(&mut self, method: Method) -> Result<()> {
        self.prepare(method)?;
        let k = self.index_of(method)?;
        let stepper = self.steppers[k].1.as_mut().expect("prepared");
        stepper.step(self.inputs.problem(None))
    }

    /// `method` back at LS's estimate.
    pub fn reset(&mut self, method: Method) -> Result<()> {
        let k = self.index_of(method)?;
        self.steppers[k].1 = Some(self.inputs.start(method, None)?);
        Ok(())
    }

    /// Whether `method` started and stopped.
    pub fn stopped(&self, method: Method) -> bool {
        self.stop_of(method).is_some()
    }

    /// Why `method` stopped and after how many iterations, if it started and stopped.
    pub fn stop_of(&self, method: Method) -> Option<(StopReason, usize)> {
        let k = self.index_of(method).ok()?;
        let stepper = self.steppers[k].1.as_ref().filter(|s| s.stopped())?;
        Some((stepper.stop_reason(), stepper.iterations()))
    }

    /// What every method shows now.
    pub fn snapshot(&self) -> RobotSnapshot {
        let inputs = &self.inputs;
        let mut methods = vec![ls_snapshot(&inputs.ls.ls, &inputs.ls.blocks)];
        methods.extend(
            self.steppers
                .iter()
                .filter_map(|(_, s)| s.as_ref())
                .map(stepper_snapshot),
        );
        let candidates: Vec<Candidate<'_>> = methods
            .iter()
            .filter(|m| m.stopped())
            .map(|m| Candidate {
                method: m.method,
                estimate: &m.estimate,
                converged: m.state.as_ref().map(StepperState::converged),
                implausible: !super::warnings::implausible_warnings(
                    &inputs.robot,
                    m.method,
                    &m.estimate,
                )
                .is_empty(),
            })
            .collect();
        let mut warnings = super::warnings::data_warnings(&inputs.robot, &inputs.ls.ls);
        warnings.extend(super::warnings::ls_bias_warning(&candidates));
        for c in &candidates {
            warnings.extend(super::warnings::method_warnings(
                &inputs.robot,
                c.method,
                c.estimate,
            ));
        }
        let mut nearness = Vec::new();
        for c in &candidates {
            let distance = self.physical_distance(c.method, c.estimate);
            warnings.extend(super::warnings::inconsistent_warning(
                &inputs.robot,
                c.method,
                &distance,
            ));
            let near = PhysicalNearness {
                sigmas: distance.nearest.sigmas,
                p_value: distance.p_value(),
            };
            nearness.push((c.method, near));
        }
        let verdict = robot_verdict(&candidates);
        for m in methods.iter_mut() {
            m.physical = nearness.iter().find(|(k, _)| *k == m.method).map(|n| n.1);
        }
        RobotSnapshot {
            verdict,
            warnings,
            methods,
            nd: (0..inputs.data.q.len())
                .map(|j| inputs.settings.nd_of(j))
                .collect(),
        }
    }
}

/// LS's snapshot: its residual and efforts on its rows.
fn ls_snapshot(ls: &RobotEstimate, rows: &[JointRows]) -> MethodSnapshot {
    MethodSnapshot {
        method: Method::Ls,
        estimate: ls.clone(),
        history: vec![ls.theta.clone()],
        state: None,
        iv_stage_iterations: None,
        ar_orders: None,
        autocorrelation: rows
            .iter()
            .map(|b| residual_autocorrelation(&b.residual(&ls.theta)))
            .collect(),
        efforts: rows.iter().map(|b| b.efforts_of_all(&ls.theta)).collect(),
        starts_physical: false,
        physical: None,
    }
}

fn stepper_snapshot(s: &RobotStepper) -> MethodSnapshot {
    MethodSnapshot {
        method: s.method(),
        estimate: s.estimate(),
        history: s.history().to_vec(),
        state: Some(s.state().clone()),
        iv_stage_iterations: s.iv_stage_iterations(),
        ar_orders: s
            .noise_models()
            .map(|m| m.iter().map(|a| a.order).collect()),
        autocorrelation: joint_autocorrelation(s),
        efforts: s.joint_efforts(),
        starts_physical: s.history()[0] != s.ls().theta,
        physical: None,
    }
}

fn joint_autocorrelation(s: &RobotStepper) -> Vec<(Vec<f64>, usize)> {
    s.joint_residuals()
        .iter()
        .map(|e| residual_autocorrelation(e))
        .collect()
}

fn residual_autocorrelation(e: &[f64]) -> (Vec<f64>, usize) {
    (
        crate::diagnostics::autocorrelation(e, SNAPSHOT_LAGS),
        e.len(),
    )
}
