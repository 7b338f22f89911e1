//! IDIM-IV and DIDIM on a robot, run to their stop: LS on the filtered data, then the
//! iterations of [`RobotStepper`], each on instruments simulated at the last estimate
//! ([`super::instruments`]).

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{RobotEstimate, RobotSettings, regression_blocks};
use super::instruments::InstrumentLoop;
pub use super::instruments::{RobotIteration, standard_of_base};
use super::stepper::{LsOnRows, RobotProblem, RobotStepper};
use crate::error::{Error, Result};
use crate::estimation::StopReason;
use crate::method::Method;

/// IV's estimate, the iterates from LS's, and how it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotIvRun {
    pub ls: RobotEstimate,
    pub iv: RobotEstimate,
    /// θ after each iteration (the first is the start: LS's, or the physical robot nearest it when LS's is none along the record).
    pub history: Vec<Vec<f64>>,
    pub stop: StopReason,
}

impl RobotIvRun {
    pub fn converged(&self) -> bool {
        self.stop == StopReason::Converged
    }
}

/// IDIM-LS, then IDIM-IV from it, of `robot`'s base parameters on `data`.
pub fn identify_robot_iv(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
) -> Result<RobotIvRun> {
    let stepper = stepped_to_stop(Method::Iv, problem(robot, base, data, settings, iteration))?;
    Ok(iv_run(stepper))
}

fn iv_run(stepper: RobotStepper) -> RobotIvRun {
    RobotIvRun {
        ls: stepper.ls().clone(),
        iv: stepper.estimate(),
        history: stepper.history().to_vec(),
        stop: stepper.stop_reason(),
    }
}

/// IV and DIDIM of the same data together: both start from the LS of the filtered data's
/// rows, and their first iterations simulate the loop at that same estimate, so the LS
/// and that simulation are done once (then each runs to its stop, on both cores). An error
/// of the shared part is each method's.
pub fn identify_robot_iv_and_didim(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
) -> (Result<RobotIvRun>, Result<RobotDidimRun>) {
    let p = problem(robot, base, data, settings, iteration);
    let shared = || -> Result<(RobotStepper, RobotStepper)> {
        let blocks = regression_blocks(&robot.model, base, data, settings)?;
        let ls = LsOnRows::solve(blocks, p)?;
        let mut iv = RobotStepper::start_with(Method::Iv, Some(ls.clone()), p)?;
        let mut didim = RobotStepper::start_with(Method::Didim, Some(ls), p)?;
        if !iv.stopped() {
            let simulated = InstrumentLoop::new(robot, base, data, settings, iteration)?
                .simulate(iv.theta())?;
            iv.step_sharing(p, Some(&simulated))?;
            didim.step_sharing(p, Some(&simulated))?;
        }
        Ok((iv, didim))
    };
    match shared() {
        Ok((iv, didim)) => {
            let (iv, didim) = rayon::join(
                || at_least_one_iteration(iv.run(p)?).map(iv_run),
                || at_least_one_iteration(didim.run(p)?).map(didim_run),
            );
            (iv, didim)
        }
        // The same failure, found again by each (LS or the first simulation).
        Err(_) => (
            identify_robot_iv(robot, base, data, settings, iteration),
            identify_robot_didim(robot, base, data, settings, iteration),
        ),
    }
}

/// IV's and DIDIM's runs as asked (`iv`, `didim`): together when both are, sharing LS and
/// the first simulation ([`identify_robot_iv_and_didim`]), else each alone, on both cores.
pub fn identify_robot_iv_didim_asked(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
    (iv, didim): (bool, bool),
) -> (Option<Result<RobotIvRun>>, Option<Result<RobotDidimRun>>) {
    if iv && didim {
        let (iv, didim) = identify_robot_iv_and_didim(robot, base, data, settings, iteration);
        return (Some(iv), Some(didim));
    }
    rayon::join(
        || iv.then(|| identify_robot_iv(robot, base, data, settings, iteration)),
        || didim.then(|| identify_robot_didim(robot, base, data, settings, iteration)),
    )
}

/// The LS IV and DIDIM started from, when either ran (the LS of the same rows).
pub fn ls_of_runs(
    iv: Option<&Result<RobotIvRun>>,
    didim: Option<&Result<RobotDidimRun>>,
) -> Option<RobotEstimate> {
    match (iv, didim) {
        (Some(Ok(run)), _) => Some(run.ls.clone()),
        (_, Some(Ok(run))) => Some(run.ls.clone()),
        _ => None,
    }
}

/// `method` run to its stop from LS, with at least one iteration.
pub(crate) fn stepped_to_stop(method: Method, problem: RobotProblem<'_>) -> Result<RobotStepper> {
    at_least_one_iteration(RobotStepper::start(method, problem)?.run(problem)?)
}

/// The problem of IV's and DIDIM's batch runs (the noise settings are AIV's only).
fn problem<'a>(
    robot: &'a RobotDescription,
    base: &'a BaseParameters,
    data: &'a RobotData,
    settings: &'a RobotSettings,
    iteration: &'a RobotIteration,
) -> RobotProblem<'a> {
    const NOISE: super::joint_noise::RobotNoiseSettings =
        super::joint_noise::RobotNoiseSettings::DEFAULT;
    RobotProblem {
        robot,
        base,
        data,
        settings,
        iteration,
        noise: &NOISE,
        abandon: None,
    }
}

/// The stepper, or the error of a cap that allowed no iteration.
fn at_least_one_iteration(stepper: RobotStepper) -> Result<RobotStepper> {
    if stepper.iterations() == 0 {
        return Err(Error::setting(
            "max_iter",
            "expected at least one IV iteration, found 0",
        ));
    }
    Ok(stepper)
}

/// DIDIM's estimate, the iterates from LS's, and how it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDidimRun {
    pub ls: RobotEstimate,
    pub didim: RobotEstimate,
    /// θ after each iteration (the first is the start: LS's, or the physical robot nearest it when LS's is none along the record).
    pub history: Vec<Vec<f64>>,
    pub stop: StopReason,
}

impl RobotDidimRun {
    pub fn converged(&self) -> bool {
        self.stop == StopReason::Converged
    }
}

/// IDIM-LS, then DIDIM from it (Gautier, Janot & Vandanjon 2013): each iteration simulates
/// the closed loop at the last estimate under the described controllers and the measured
/// references, and fits the measured efforts by the simulated ones, which are linear in θ
/// (the simulated motion's regressor). The rows and weights are LS's.
pub fn identify_robot_didim(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
) -> Result<RobotDidimRun> {
    let stepper = stepped_to_stop(
        Method::Didim,
        problem(robot, base, data, settings, iteration),
    )?;
    Ok(didim_run(stepper))
}

fn didim_run(stepper: RobotStepper) -> RobotDidimRun {
    RobotDidimRun {
        ls: stepper.ls().clone(),
        didim: stepper.estimate(),
        history: stepper.history().to_vec(),
        stop: stepper.stop_reason(),
    }
}
