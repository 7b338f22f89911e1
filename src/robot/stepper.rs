//! A robot's IV, AIV or DIDIM one iteration at a time.
//!
//! The batch commands run a method to its stop; the interface steps through the same
//! iterations one by one to show why a run converges or does not. Both go through this
//! stepper, so a stepped run and a batch run are the same arithmetic: the batch
//! `identify_robot_*` functions are [`RobotStepper::run`].
//!
//! Every iteration simulates the closed loop at the last estimate (`InstrumentLoop`) and
//! solves on the rows of its stage. IV and DIDIM have one stage, on LS's rows and weights.
//! AIV has two: IV on the IRWSM rows until it stops, then each joint's AR noise model is
//! fitted at that estimate and the iterations go on with the rows and instruments
//! whitened by it, each joint weighted by its innovation σ, with what is left of the
//! iteration cap (at least one).
//!
//! The stop rule is the axis's ([`StopReason`]): converged (the relative change, or the
//! change in σ, below its tolerance), the cap, cycling (an iterate repeats one 2 to 4
//! iterations back in the same stage without converging), or diverged (an iteration after
//! the first failed: its simulation diverged or its system was singular; the last good
//! iterate is kept). A failure at the first iteration is an error: there is nothing to keep.

use std::borrow::Cow;
use std::sync::atomic::AtomicBool;

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{
    JointRows, RobotEstimate, RobotSettings, blocks_of_motion, joint_whiteness, ls_of_blocks,
    regression_blocks, residual_sigma, unexplained_shares,
};
use super::instruments::{
    InstrumentLoop, RobotIteration, RobotSolver, SimulatedColumns, Solved, StageRows,
};
use super::joint_noise::{
    RobotNoiseSettings, innovation_weights, irwsm_motion, joint_noise_models, whiten,
};
use crate::error::{Error, Result};
use crate::estimation::{ArModel, StopReason, cycle_period, relative_change};
use crate::method::Method;

/// What a method reads: the robot, its base parameters, the data and the settings.
#[derive(Debug, Clone, Copy)]
pub struct RobotProblem<'a> {
    pub robot: &'a RobotDescription,
    pub base: &'a BaseParameters,
    pub data: &'a RobotData,
    pub settings: &'a RobotSettings,
    pub iteration: &'a RobotIteration,
    pub noise: &'a RobotNoiseSettings,
    /// When set, the iteration in progress gives up with [`Error::Abandoned`] (the
    /// interface's run a newer tuning superseded); None in batch commands.
    pub abandon: Option<&'a AtomicBool>,
}

/// LS solved on a method's rows: the rows, the estimate and each joint's weight.
#[derive(Debug, Clone)]
pub(crate) struct LsOnRows {
    pub(crate) blocks: Vec<JointRows>,
    pub(crate) ls: RobotEstimate,
    pub(crate) weights: Vec<f64>,
}

impl LsOnRows {
    pub(crate) fn solve(blocks: Vec<JointRows>, p: RobotProblem<'_>) -> Result<Self> {
        let (ls, weights) = ls_of_blocks(&p.robot.model, &blocks, p.base, p.data, p.settings)?;
        Ok(LsOnRows {
            blocks,
            ls,
            weights,
        })
    }
}

/// Where the iterations start: LS's estimate, or, when its inertia matrix is not positive
/// definite along the record (no physical robot's: a simulation from it can diverge), the
/// physical robot nearest it ([`super::nearest_physical`]). A consistent LS estimate is a
/// physical robot's, so on such data nothing changes.
fn physical_start(p: &RobotProblem<'_>, ls: &RobotEstimate) -> Vec<f64> {
    super::nearest_physical::simulation_values(&p.robot.model, p.base, ls).0
}

/// Where a stepped method is.
#[derive(Debug, Clone, PartialEq)]
pub enum StepperState {
    /// More iterations to take; `whitened` once AIV's noise models are in.
    Running { whitened: bool },
    /// Stopped, and why (never [`StopReason::Direct`] or [`StopReason::InProgress`]).
    Stopped(StopReason),
}

impl StepperState {
    /// Stopped by convergence (both stages for AIV).
    pub fn converged(&self) -> bool {
        *self == StepperState::Stopped(StopReason::Converged)
    }
}

/// One method's iterations from LS's estimate, one [`RobotStepper::step`] at a time.
#[derive(Debug, Clone)]
pub struct RobotStepper {
    method: Method,
    ls: RobotEstimate,
    rows: StageRows,
    /// θ after each iteration, every stage (the first is the start: LS's, or the physical robot nearest it when LS's is none along the record).
    history: Vec<Vec<f64>>,
    /// Iterations of the current stage, and of AIV's first stage once it ended.
    stage_iterations: usize,
    iv_stage_iterations: Option<usize>,
    /// The first stage converged (AIV's second stage needs both).
    first_converged: bool,
    last: Option<Solved>,
    state: StepperState,
    smoother_f50_hz: Vec<(f64, f64)>,
}

impl RobotStepper {
    /// LS on the method's rows (the filtered data's for IV and DIDIM, the IRWSM
    /// derivatives' for AIV), ready for the first iteration.
    pub fn start(method: Method, p: RobotProblem<'_>) -> Result<Self> {
        Self::start_with(method, None, p)
    }

    /// [`RobotStepper::start`], IV's and DIDIM's LS given when it is already solved (its
    /// rows, its estimate and its weights: the same for both).
    pub(crate) fn start_with(
        method: Method,
        solved_ls: Option<LsOnRows>,
        p: RobotProblem<'_>,
    ) -> Result<Self> {
        if method != Method::Ls {
            p.data.reference(method.title())?;
        }
        let (
            LsOnRows {
                blocks,
                ls,
                weights,
            },
            smoother_f50_hz,
        ) = match (method, solved_ls) {
            (Method::Iv | Method::Didim, Some(given)) => (given, Vec::new()),
            (Method::Iv | Method::Didim, None) => {
                let blocks = regression_blocks(&p.robot.model, p.base, p.data, p.settings)?;
                (LsOnRows::solve(blocks, p)?, Vec::new())
            }
            (Method::Aiv, _) => {
                let (motion, f50) = irwsm_motion(p.data, p.settings, &p.noise.nvr)?;
                let blocks = blocks_of_motion(&p.robot.model, p.base, p.data, &motion, p.settings)?;
                (LsOnRows::solve(blocks, p)?, f50)
            }
            (Method::Ls, _) => {
                return Err(Error::setting(
                    "method",
                    "expected an iterative method (iv, aiv or didim), found ls",
                ));
            }
        };
        let white = vec![ArModel::identity(); blocks.len()];
        let start = physical_start(&p, &ls);
        let state = if p.iteration.max_iter == 0 {
            StepperState::Stopped(StopReason::CapReached)
        } else {
            StepperState::Running { whitened: false }
        };
        Ok(RobotStepper {
            method,
            history: vec![start],
            ls,
            rows: StageRows::new(blocks, weights, white),
            stage_iterations: 0,
            iv_stage_iterations: None,
            first_converged: false,
            last: None,
            state,
            smoother_f50_hz,
        })
    }

    /// One iteration: the closed loop simulated at the last estimate, solved on the
    /// stage's rows. Nothing happens once stopped.
    pub fn step(&mut self, p: RobotProblem<'_>) -> Result<()> {
        self.step_sharing(p, None)
    }

    /// [`RobotStepper::step`], the simulation taken from `simulated` when it is at this
    /// stepper's last estimate.
    pub(crate) fn step_sharing(
        &mut self,
        p: RobotProblem<'_>,
        simulated: Option<&SimulatedColumns>,
    ) -> Result<()> {
        let StepperState::Running { whitened } = self.state else {
            return Ok(());
        };
        let solver = match self.method {
            Method::Didim => RobotSolver::OutputError,
            _ => RobotSolver::Instrumental,
        };
        let instruments = InstrumentLoop::new(p.robot, p.base, p.data, p.settings, p.iteration)?
            .abandoned_when(p.abandon);
        let theta = self.theta().to_vec();
        let solved = match instruments.solve_once(solver, &self.rows, &theta, simulated) {
            Ok(solved) => solved,
            Err(e) => return self.failed(e),
        };
        let next = solved.fit.theta.as_slice().to_vec();
        let converged = relative_change(&next, &theta) < p.iteration.tolerance
            || change_in_sigmas(&next, &theta, &solved.fit.std) < p.iteration.sigma_tolerance;
        self.history.push(next);
        self.last = Some(solved);
        self.stage_iterations += 1;
        let cap = match self.iv_stage_iterations {
            Some(first) => p.iteration.max_iter.saturating_sub(first).max(1),
            None => p.iteration.max_iter,
        };
        if !converged && let Some(period) = self.cycle_period(p.iteration.tolerance) {
            self.state = StepperState::Stopped(StopReason::Cycling { period });
        } else if converged || self.stage_iterations >= cap {
            self.end_stage(converged, whitened, p)?;
        }
        Ok(())
    }

    /// An iteration failed: an error at the first (nothing to keep), else the method stops
    /// diverged at its last good iterate.
    fn failed(&mut self, error: Error) -> Result<()> {
        if self.iterations() == 0 || matches!(error, Error::Abandoned) {
            return Err(error);
        }
        self.state = StepperState::Stopped(StopReason::Diverged {
            iteration: self.iterations() + 1,
            why: error.to_string(),
        });
        Ok(())
    }

    /// The period (2 to 4) with which the last iterate repeats an earlier one of its stage
    /// (relative change below `tolerance`), as the axis finds cycling.
    fn cycle_period(&self, tolerance: f64) -> Option<usize> {
        let last = self.history.len() - 1;
        // The history's first entry is the start (LS's), not an iteration; AIV's whitened stage
        // starts after its first stage's iterations.
        let stage_start = self.iv_stage_iterations.map_or(1, |first| first + 1);
        let back = |period: usize| {
            let earlier = last.checked_sub(period).filter(|&e| e >= stage_start)?;
            Some(&self.history[earlier][..])
        };
        cycle_period(&self.history[last], back, tolerance)
    }

    /// A stage stopped: AIV's first goes on to the whitened stage, any other stops.
    fn end_stage(&mut self, converged: bool, whitened: bool, p: RobotProblem<'_>) -> Result<()> {
        if self.method != Method::Aiv || whitened {
            let converged =
                converged && (self.iv_stage_iterations.is_none() || self.first_converged);
            self.state = StepperState::Stopped(if converged {
                StopReason::Converged
            } else {
                StopReason::CapReached
            });
            return Ok(());
        }
        let theta_iv = self.theta().to_vec();
        let models = match joint_noise_models(&self.rows.blocks, &theta_iv, p.noise.max_ar) {
            Ok(models) => models,
            Err(e) => return self.failed(e),
        };
        let blocks: Vec<JointRows> = self
            .rows
            .blocks
            .iter()
            .zip(&models)
            .map(|(b, m)| whiten(b, m))
            .collect();
        let weights = innovation_weights(&blocks, &theta_iv);
        self.rows = StageRows::new(blocks, weights, models);
        self.first_converged = converged;
        self.iv_stage_iterations = Some(self.stage_iterations);
        self.stage_iterations = 0;
        self.state = StepperState::Running { whitened: true };
        Ok(())
    }

    /// Steps until the method stops.
    pub fn run(mut self, p: RobotProblem<'_>) -> Result<Self> {
        while !self.stopped() {
            self.step(p)?;
        }
        Ok(self)
    }

    pub fn method(&self) -> Method {
        self.method
    }

    pub fn state(&self) -> &StepperState {
        &self.state
    }

    pub fn stopped(&self) -> bool {
        matches!(self.state, StepperState::Stopped { .. })
    }

    /// Stopped by convergence (both stages for AIV).
    pub fn converged(&self) -> bool {
        self.state.converged()
    }

    /// Why the method stopped; [`StopReason::InProgress`] while it runs.
    pub fn stop_reason(&self) -> StopReason {
        match &self.state {
            StepperState::Stopped(reason) => reason.clone(),
            StepperState::Running { .. } => StopReason::InProgress,
        }
    }

    /// The last iterate (LS's before the first iteration).
    pub fn theta(&self) -> &[f64] {
        self.history
            .last()
            .expect("the history starts with the start's θ")
    }

    /// θ after each iteration (the first is the start: LS's, or the physical robot nearest it when LS's is none along the record).
    pub fn history(&self) -> &[Vec<f64>] {
        &self.history
    }

    pub fn ls(&self) -> &RobotEstimate {
        &self.ls
    }

    /// Iterations taken, every stage.
    pub fn iterations(&self) -> usize {
        self.history.len() - 1
    }

    /// AIV's iterations before its noise models were fitted (None before then).
    pub fn iv_stage_iterations(&self) -> Option<usize> {
        self.iv_stage_iterations
    }

    /// AIV's noise models, once fitted.
    pub fn noise_models(&self) -> Option<&[ArModel]> {
        // The second stage's filters are the models.
        self.iv_stage_iterations.map(|_| &self.rows.filters[..])
    }

    /// AIV's IRWSM pass bands per joint (empty for IV and DIDIM).
    pub fn smoother_f50_hz(&self) -> &[(f64, f64)] {
        &self.smoother_f50_hz
    }

    /// The estimate at the last iteration, on the rows of its stage (σⱼ unweighted there,
    /// the whiteness with each joint's noise-model order); LS's before the first.
    pub fn estimate(&self) -> RobotEstimate {
        let Some(last) = &self.last else {
            return self.ls.clone();
        };
        let crate::robot::identify::Fit {
            theta,
            std,
            covariance,
            condition,
        } = &last.fit;
        let blocks = self.residual_blocks();
        let rows: usize = blocks.iter().map(|b| b.y.len()).sum();
        let parameters = self.ls.theta.len();
        let orders: Vec<usize> = self.rows.filters.iter().map(|f| f.order).collect();
        RobotEstimate {
            theta: theta.as_slice().to_vec(),
            std: std.clone(),
            covariance: self.ls.covariance,
            covariance_matrix: crate::robot::identify::rows_of(covariance),
            condition: *condition,
            joint_sigma: blocks
                .iter()
                .map(|b| residual_sigma(b, theta, parameters, rows))
                .collect(),
            joint_rows: blocks.iter().map(|b| b.y.len()).collect(),
            joint_unexplained: unexplained_shares(&blocks, theta.as_slice()),
            joint_whiteness_p: joint_whiteness(&blocks, theta.as_slice(), &orders),
            inertia_floored: last.floored,
            // Not checked here: the instruments' simulation at this estimate floors such an
            // inertia matrix and counts it (`inertia_floored`).
            non_physical_postures: Vec::new(),
            ..self.ls.clone()
        }
    }

    /// The rows the residual is reported on: the stage's, and for DIDIM the simulated
    /// regressor in place of the measured one (its residual is the output error).
    fn residual_blocks(&self) -> Cow<'_, [JointRows]> {
        match self.last.as_ref().and_then(|l| l.simulated_rows.as_ref()) {
            Some(columns) => Cow::Owned(
                self.rows
                    .blocks
                    .iter()
                    .zip(columns)
                    .map(|(b, joint)| {
                        JointRows::of_series(b.all_y.clone(), joint.clone(), b.keep.clone())
                    })
                    .collect(),
            ),
            None => Cow::Borrowed(&self.rows.blocks),
        }
    }

    /// Each joint's residual at the last iterate on the rows solved on (whitened in AIV's
    /// second stage, the output error for DIDIM): what the whiteness is judged on.
    pub fn joint_residuals(&self) -> Vec<Vec<f64>> {
        let theta = self.theta();
        self.residual_blocks()
            .iter()
            .map(|b| b.residual(theta))
            .collect()
    }

    /// Each joint's measured effort and the model's at the last iterate, on every decimated
    /// row of the stage (whitened in AIV's second stage): the inverse model on the measured
    /// motion, and for DIDIM the efforts of the last iteration's simulated motion, the
    /// output its residual is the error of.
    pub fn joint_efforts(&self) -> Vec<(Vec<f64>, Vec<f64>)> {
        let theta = self.theta();
        self.residual_blocks()
            .iter()
            .map(|b| b.efforts_of_all(theta))
            .collect()
    }
}

/// The largest change of a parameter between iterations in units of its σ; infinite when a
/// σ is zero or not finite, or a change is not a number (then only the relative change can
/// stop the iterations).
fn change_in_sigmas(theta: &[f64], previous: &[f64], std: &[f64]) -> f64 {
    theta
        .iter()
        .zip(previous)
        .zip(std)
        .map(|((t, p), s)| {
            let change = (t - p).abs() / s;
            if *s > 0.0 && change.is_finite() {
                change
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::change_in_sigmas;
    use crate::estimation::cycle_period;

    /// The iterate `period` before the last of `history`, within the stage from `start`.
    fn back_in<'a>(history: &'a [Vec<f64>], start: usize) -> impl Fn(usize) -> Option<&'a [f64]> {
        move |period| {
            let earlier = (history.len() - 1)
                .checked_sub(period)
                .filter(|&e| e >= start)?;
            Some(&history[earlier][..])
        }
    }

    /// The axis's rule, on a robot's history: an iterate that comes back 2 to 4 iterations
    /// later in the same stage is a cycle; one from before the stage's start is not.
    #[test]
    fn a_cycle_is_an_iterate_repeated_within_its_stage() {
        let history = vec![
            vec![1.0, 2.0],
            vec![1.5, 2.5],
            vec![1.2, 2.2],
            vec![1.5, 2.5],
        ];
        assert_eq!(
            cycle_period(&history[3], back_in(&history, 1), 1e-6),
            Some(2)
        );
        // The repeated iterate lies before the stage's start (AIV's whitened stage).
        assert_eq!(cycle_period(&history[3], back_in(&history, 2), 1e-6), None);
        // Nothing repeats within the tolerance, or it does within a looser one.
        let drifting = [1.5 + 1e-3, 2.5];
        assert_eq!(cycle_period(&drifting, back_in(&history, 1), 1e-6), None);
        assert_eq!(cycle_period(&drifting, back_in(&history, 1), 1e-2), Some(2));
    }

    #[test]
    fn a_change_is_measured_in_its_own_sigma() {
        let change = change_in_sigmas(&[1.0, 10.5], &[1.1, 10.0], &[1.0, 0.01]);
        assert!((change - 50.0).abs() < 1e-9, "{change}");
        // A σ of zero, or a change that is not a number, never stops the iterations.
        assert_eq!(change_in_sigmas(&[1.0], &[1.0], &[0.0]), f64::INFINITY);
        assert_eq!(change_in_sigmas(&[f64::NAN], &[1.0], &[1.0]), f64::INFINITY);
        assert_eq!(change_in_sigmas(&[1.0], &[1.0], &[f64::NAN]), f64::INFINITY);
    }
}
