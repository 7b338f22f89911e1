//! The instruments of IV, AIV and DIDIM on a robot: the closed loop simulated at the last
//! estimate under the described controllers and the measured references, its base
//! columns built, filtered and decimated exactly like the observation matrix (the axis's
//! method, [P eq. 9], with a block per joint), and one iteration's solve against them.
//!
//! The simulation needs standard parameters; the base parameters give them exactly: the
//! standard vector whose leading parameters are the base values and whose regrouped ones
//! are zero has the same efforts at every state (W χ = W₁ β), hence the same inertia matrix
//! and the same motion. Each joint's rows keep the weight 1/σⱼ of the LS fit, and the rows
//! the low-speed cut left in the data's regressor are the instruments' rows too.

use std::sync::atomic::AtomicBool;

use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use super::base_columns::BaseColumns;
use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{
    Fit, JointRows, RobotSettings, lag_window_fit, least_squares, stacked, window,
};
use super::plant::{DEFAULT_SMOOTH_SIGN, INSTRUMENT_INERTIA_FLOOR, RobotPlant};
use super::simulate::{InertiaUpdate, Stepping, simulate_robot_abandonable};
use crate::error::{Error, Result};
use crate::estimation::{ArModel, prefilter};
use crate::estimation::{aligned_derivatives, aligned_position};
use crate::signal::Decimator;
use crate::smoothing::SlopeAlignment;
use crate::synthetic::Noise;

pub use super::physical::standard_of_base;
use super::physical::{PHYSICAL_CHECK_POSTURES, postures_along};

/// When the IV iterations stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotIteration {
    pub max_iter: usize,
    /// On the largest relative change of a parameter between iterations.
    pub tolerance: f64,
    /// Or on the largest change of a parameter in its own σ: an iteration that moves no
    /// estimate by more than this fraction of its standard deviation changes nothing a
    /// user can read (on UR5 it stops IV after 3 iterations instead of 6, DIDIM after 5
    /// instead of 9: docs/robot-evidence.md, Speed).
    pub sigma_tolerance: f64,
    /// RK4 steps per sample of the instruments' simulation: 2 unless asked (on UR5, IV and
    /// DIDIM at 2 are within 6e-6 of their σ of the run at 4, and at 1 within 2e-4, but 1 is
    /// near RK4's stability edge there: docs/robot-evidence.md, Speed).
    pub substeps: usize,
    /// The velocity scale ε of the instruments' smooth sign tanh(q̇/ε), in the joint's unit
    /// per second ([`DEFAULT_SMOOTH_SIGN`] unless asked). With the axis's 1e-4 and 10 steps
    /// a sample, the one-joint robot's IV, AIV and DIDIM on DATA_EMPS are the axis's to
    /// 6e-5 of their σ (`tests/robot_methods.rs`): what separates the two halves there is
    /// the plant's sign, not the methods.
    pub smooth_sign: f64,
}

impl Default for RobotIteration {
    fn default() -> Self {
        RobotIteration {
            max_iter: 30,
            tolerance: 1e-6,
            sigma_tolerance: 1e-3,
            substeps: 2,
            smooth_sign: DEFAULT_SMOOTH_SIGN,
        }
    }
}

/// The instruments' side of IV and AIV: the closed loop simulated at an estimate under the
/// described controllers and the measured references, its base columns decimated as the
/// data's.
pub(crate) struct InstrumentLoop<'a> {
    robot: &'a RobotDescription,
    base: &'a BaseParameters,
    reference: &'a [Vec<f64>],
    settings: &'a RobotSettings,
    control: super::control_loop::ControlLoop,
    /// Each joint's decimate filter, as its rows were decimated.
    decimators: Vec<Decimator>,
    stepping: Stepping,
    /// The plant's smooth sign's velocity scale ([`RobotIteration::smooth_sign`]).
    smooth_sign: f64,
    /// When set, a simulation in progress gives up ([`Error::Abandoned`]).
    abandon: Option<&'a AtomicBool>,
}

/// How an iteration solves for θ once the closed loop is simulated at the last estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RobotSolver {
    /// IV: θ = (ZᵀW)⁻¹Zᵀy, the simulated regressor as instruments.
    Instrumental,
    /// DIDIM's Gauss–Newton step: the simulated effort Zθ is linear in θ, θ = (ZᵀZ)⁻¹Zᵀy.
    OutputError,
}

/// One iteration's solve: θ, σ and the condition of the system solved; the periods of its
/// simulation in which the inertia matrix was floored; and for DIDIM the simulated
/// regressor on every decimated row, unweighted (its residual, the measured effort less
/// the simulated one, is the one to report).
#[derive(Debug, Clone)]
pub(crate) struct Solved {
    pub(crate) fit: Fit,
    pub(crate) floored: usize,
    /// For DIDIM, the simulated base columns on every decimated row, per joint
    /// (`[joint][column][row]`, unweighted): the model's efforts it fits to the measured.
    pub(crate) simulated_rows: Option<Vec<Vec<Vec<f64>>>>,
}

impl<'a> InstrumentLoop<'a> {
    pub(crate) fn new(
        robot: &'a RobotDescription,
        base: &'a BaseParameters,
        data: &'a RobotData,
        settings: &'a RobotSettings,
        iteration: &RobotIteration,
    ) -> Result<Self> {
        Ok(InstrumentLoop {
            robot,
            base,
            reference: data.reference("the instruments' closed-loop simulation")?,
            settings,
            control: robot.control_loop()?,
            decimators: settings.decimators(robot.model.chain.dof())?,
            stepping: Stepping {
                ts: data.ts(),
                substeps: iteration.substeps,
                inertia: InertiaUpdate::EveryStep,
            },
            smooth_sign: iteration.smooth_sign,
            abandon: None,
        })
    }

    /// This loop, its simulations given up soon after `abandon` is set.
    pub(crate) fn abandoned_when(self, abandon: Option<&'a AtomicBool>) -> Self {
        InstrumentLoop { abandon, ..self }
    }

    /// The closed loop simulated at base values `theta`: its base columns, every joint's
    /// trimmed and decimated, and the periods in which the plant's inertia matrix was
    /// floored.
    pub(crate) fn simulate(&self, theta: &[f64]) -> Result<SimulatedColumns> {
        let chi = standard_of_base(self.base, theta);
        let plant = RobotPlant::new(&self.robot.model, &chi, self.smooth_sign)?
            .with_inertia_floor(INSTRUMENT_INERTIA_FLOOR);
        let never = AtomicBool::new(false);
        let run = simulate_robot_abandonable(
            &plant,
            &self.control,
            self.reference,
            (self.stepping, self.abandon.unwrap_or(&never)),
            &Noise::default(),
            0,
        )
        .map_err(|e| self.explained(e, &plant))?;
        let motion: Vec<[Vec<f64>; 3]> = (0..run.q_true.len())
            .map(|j| {
                aligned_motion(
                    &run.q_true[j],
                    &run.qd_true[j],
                    &run.qdd_true[j],
                    self.stepping.ts,
                    self.settings.alignment,
                )
            })
            .collect();
        let b = self.settings.border;
        let all = BaseColumns::of_motion(&self.robot.model, self.base, &motion);
        // Each joint's on a core of its own: while AIV runs alone, the other core idles.
        let columns = (self.decimators.par_iter().enumerate())
            .map(|(j, decimator)| all.decimated(j, &[], b, decimator))
            .collect::<Result<_>>()?;
        Ok(SimulatedColumns {
            theta: theta.to_vec(),
            columns,
            floored: run.inertia_floored,
        })
    }

    /// A failed simulation's error, with the reason when the parameters are not a physical
    /// robot's: an inertia matrix that is not positive definite along the reference (the
    /// plant floors it, but a loop at such parameters need not be stable, and a short
    /// record's LS gives them: a wrist's armature of −0.03 kg·m² on 4 s of UR5).
    fn explained(&self, error: Error, plant: &RobotPlant) -> Error {
        let Error::NonFinite { stage, what } = error else {
            return error;
        };
        let joints = plant.non_physical_postures(&postures_along(self.reference));
        let Some(&first) = joints.first() else {
            return Error::NonFinite { stage, what };
        };
        let names = self.robot.model.chain.joint_names();
        Error::NonFinite {
            stage,
            what: format!(
                "{what}; at these parameters the inertia matrix is not positive definite at {} of \
                 {PHYSICAL_CHECK_POSTURES} postures of the reference (first along {}): they are not a \
                 physical robot's, and the loop simulated at them diverges. The record does not \
                 determine them well enough: use a longer or richer one",
                joints.len(),
                names[first]
            ),
        }
    }

    /// One iteration of `solver` at `theta`: the closed loop simulated there (or taken
    /// from `simulated` when that is of the same `theta`), its instruments built like the
    /// stage's rows (each joint's weighted and filtered as they are), solved against them.
    pub(crate) fn solve_once(
        &self,
        solver: RobotSolver,
        rows: &StageRows,
        theta: &[f64],
        simulated: Option<&SimulatedColumns>,
    ) -> Result<Solved> {
        let StageRows {
            blocks,
            weights,
            filters,
            w,
            y,
        } = rows;
        let given = simulated.filter(|s| s.theta == theta);
        let own = match given {
            Some(_) => None,
            None => Some(self.simulate(theta)?),
        };
        let simulated = given.or(own.as_ref()).expect("given, or simulated here");
        let z = instrument_matrix(&simulated.columns, blocks, weights, filters);
        let window = window(self.settings.covariance, blocks);
        let fit = match solver {
            RobotSolver::Instrumental => iv_solve(&z, w, y, window.as_deref())?,
            RobotSolver::OutputError => least_squares(&z, y, "robot DIDIM", window.as_deref())?,
        };
        let floored = simulated.floored;
        let simulated_rows = match (solver, own) {
            (RobotSolver::Instrumental, _) => None,
            (RobotSolver::OutputError, Some(own)) => Some(own.columns),
            (RobotSolver::OutputError, None) => given.map(|g| g.columns.clone()),
        };
        Ok(Solved {
            fit,
            floored,
            simulated_rows,
        })
    }
}

/// The rows an iteration solves on, their weights and filters, stacked once per stage.
#[derive(Debug, Clone)]
pub(crate) struct StageRows {
    pub(crate) blocks: Vec<JointRows>,
    pub(crate) weights: Vec<f64>,
    /// Each joint's noise model (the identity before AIV's second stage).
    pub(crate) filters: Vec<ArModel>,
    pub(crate) w: DMatrix<f64>,
    pub(crate) y: DVector<f64>,
}

impl StageRows {
    pub(crate) fn new(blocks: Vec<JointRows>, weights: Vec<f64>, filters: Vec<ArModel>) -> Self {
        let (w, y) = stacked(&blocks, &weights);
        StageRows {
            blocks,
            weights,
            filters,
            w,
            y,
        }
    }
}

/// The closed loop simulated at base values `theta`: per joint, its base columns trimmed
/// and decimated (`[joint][column][decimated row]`), and the periods in which the plant's
/// inertia matrix was floored. IV's and DIDIM's first iterations simulate at the same LS
/// estimate and can share one.
#[derive(Debug, Clone)]
pub(crate) struct SimulatedColumns {
    theta: Vec<f64>,
    columns: Vec<Vec<Vec<f64>>>,
    floored: usize,
}

/// A simulated joint's position, velocity and acceleration standing for the instant or
/// period the measured derivatives do, as the axis's instruments
/// ([`aligned_derivatives`], [`aligned_position`]).
fn aligned_motion(
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    ts: f64,
    alignment: SlopeAlignment,
) -> [Vec<f64>; 3] {
    let (v, a) = aligned_derivatives(q, qd, qdd, ts, alignment);
    [aligned_position(q, alignment), v, a]
}

/// The instruments' rows: each joint's decimated simulated columns, filtered as its rows
/// are, the rows solved on picked, and weighted as the data's.
fn instrument_matrix(
    columns: &[Vec<Vec<f64>>],
    blocks: &[JointRows],
    weights: &[f64],
    filters: &[ArModel],
) -> DMatrix<f64> {
    let rows: usize = blocks.iter().map(|block| block.y.len()).sum();
    let r = columns[0].len();
    let mut z = DMatrix::zeros(rows, r);
    let mut at = 0;
    for (((joint, block), &weight), filter) in columns.iter().zip(blocks).zip(weights).zip(filters)
    {
        for (c, column) in joint.iter().enumerate() {
            let filtered = prefilter(&filter.d, column);
            for (row, &k) in block.keep.iter().enumerate() {
                z[(at + row, c)] = filtered[k] * weight;
            }
        }
        at += block.keep.len();
    }
    z
}

/// θ = (ZᵀW)⁻¹Zᵀy, its covariance σ²(ZᵀW)⁻¹ZᵀZ(WᵀZ)⁻¹ and σ, and the condition number of
/// ZᵀW.
fn iv_solve(
    z: &DMatrix<f64>,
    w: &DMatrix<f64>,
    y: &DVector<f64>,
    window: Option<&[usize]>,
) -> Result<Fit> {
    let zw = z.transpose() * w;
    let condition = crate::estimation::condition(&zw);
    let inverse = zw
        .clone()
        .try_inverse()
        .filter(|_| condition.is_finite() && condition < 1e14)
        .ok_or(Error::Singular {
            method: "robot IV",
            iteration: 0,
            rcond: 1.0 / condition,
        })?;
    let theta = &inverse * (z.transpose() * y);
    let residual = y - w * &theta;
    if let Some(blocks) = window {
        let (std, covariance) = lag_window_fit(&inverse, z, &residual, blocks);
        return Ok(Fit {
            theta,
            std,
            covariance,
            condition,
        });
    }
    let (rows, r) = (w.nrows(), w.ncols());
    let variance = residual.norm_squared() / (rows - r) as f64;
    let covariance = &inverse * (z.transpose() * z) * inverse.transpose() * variance;
    let std = (0..r).map(|i| covariance[(i, i)].sqrt()).collect();
    Ok(Fit {
        theta,
        std,
        covariance,
        condition,
    })
}
