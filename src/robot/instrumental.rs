//! IDIM-IV on a robot: instruments from a closed-loop simulation of the robot at the
//! previous estimate, under the described controllers and the measured references, built
//! and decimated exactly like the observation matrix (the axis's method, [P eq. 9], with a
//! block per joint).
//!
//! The simulation needs standard parameters; the base parameters give them exactly: the
//! standard vector whose leading parameters are the base values and whose regrouped ones
//! are zero has the same efforts at every state (W χ = W₁ β), hence the same inertia matrix
//! and the same motion. Each joint's rows keep the weight 1/σⱼ of the LS fit, and the rows
//! the low-speed cut left in the data's regressor are the instruments' rows too.

use nalgebra::{DMatrix, DVector};

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{
    JointRows, RobotEstimate, RobotSettings, base_columns, joint_whiteness, ls_of_blocks,
    regression_blocks, residual_sigma, stacked,
};
use super::plant::{DEFAULT_SMOOTH_SIGN, INSTRUMENT_INERTIA_FLOOR, RobotPlant};
use super::simulate::{Stepping, simulate_robot};
use crate::error::{Error, Result};
use crate::estimation::{ArModel, prefilter, relative_change};
use crate::estimation::{aligned_derivatives, aligned_position};
use crate::signal::{Decimator, trim};
use crate::smoothing::SlopeAlignment;
use crate::synthetic::Noise;

/// When the IV iterations stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotIteration {
    pub max_iter: usize,
    /// On the largest relative change of a parameter between iterations.
    pub tolerance: f64,
    /// RK4 steps per sample of the instruments' simulation: 2 unless asked (on UR5 with 4
    /// the estimates moved by 2e-7 of their σ, 2026-12-19, and the run took 30 s, not 22).
    pub substeps: usize,
}

impl Default for RobotIteration {
    fn default() -> Self {
        RobotIteration {
            max_iter: 30,
            tolerance: 1e-6,
            substeps: 2,
        }
    }
}

/// IV's estimate, the iterates from LS's, and how it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotIvRun {
    pub ls: RobotEstimate,
    pub iv: RobotEstimate,
    /// θ after each iteration (the first is LS's).
    pub history: Vec<Vec<f64>>,
    pub converged: bool,
}

/// The standard parameters of base values `theta`: the leading ones, the others zero.
pub fn standard_of_base(base: &BaseParameters, theta: &[f64]) -> Vec<f64> {
    let mut chi = vec![0.0; base.standard_names.len()];
    for (p, &value) in base.parameters.iter().zip(theta) {
        chi[p.leading] = value;
    }
    chi
}

/// IDIM-LS, then IDIM-IV from it, of `robot`'s base parameters on `data`.
pub fn identify_robot_iv(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
) -> Result<RobotIvRun> {
    let (ls, iv, history, converged) = iterated_from_ls(
        RobotSolver::Instrumental,
        robot,
        base,
        data,
        settings,
        iteration,
    )?;
    Ok(RobotIvRun {
        ls,
        iv,
        history,
        converged,
    })
}

/// LS on the measured rows, then `solver`'s iterations from its estimate with LS's rows and
/// weights: LS's estimate, the last, the iterates (LS's first) and whether they converged.
fn iterated_from_ls(
    solver: RobotSolver,
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
) -> Result<(RobotEstimate, RobotEstimate, Vec<Vec<f64>>, bool)> {
    let blocks = regression_blocks(&robot.model, base, data, settings)?;
    let (ls, weights) = ls_of_blocks(&blocks, base, data, settings)?;
    let instruments = InstrumentLoop::new(robot, base, data, settings, iteration)?;
    let filters = vec![ArModel::identity(); blocks.len()];
    let stage = instruments.iterate_with(
        solver,
        &blocks,
        &weights,
        &filters,
        &ls.theta,
        iteration.max_iter,
    )?;
    let last = stage.estimate(&blocks, base.rank(), &filters, &ls);
    let mut history = vec![ls.theta.clone()];
    history.extend(stage.history);
    Ok((ls, last, history, stage.converged))
}

/// The instruments' side of IV and AIV: the closed loop simulated at an estimate under the
/// described controllers and the measured references, its base columns decimated as the
/// data's.
pub(crate) struct InstrumentLoop<'a> {
    robot: &'a RobotDescription,
    base: &'a BaseParameters,
    reference: &'a [Vec<f64>],
    settings: &'a RobotSettings,
    controllers: Vec<crate::simulation::Controller>,
    decimator: Decimator,
    stepping: Stepping,
    tolerance: f64,
}

/// How an iteration solves for θ once the closed loop is simulated at the last estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RobotSolver {
    /// IV: θ = (ZᵀW)⁻¹Zᵀy, the simulated regressor as instruments.
    Instrumental,
    /// DIDIM's Gauss–Newton step: the simulated effort Zθ is linear in θ, θ = (ZᵀZ)⁻¹Zᵀy.
    OutputError,
}

/// The iterations of one stage: the last solve (θ, σ, condition of ZᵀW), every iterate, and
/// whether the relative change fell below the tolerance.
pub(crate) struct StageRun {
    pub(crate) fit: (DVector<f64>, Vec<f64>, f64),
    pub(crate) history: Vec<Vec<f64>>,
    pub(crate) converged: bool,
    /// Periods of the last iteration's simulation in which the inertia matrix was floored.
    pub(crate) inertia_floored: usize,
    /// The last iteration's simulated regressor, unweighted, when DIDIM's residual (the
    /// measured effort less the simulated one) is the one to report.
    pub(crate) output_error_z: Option<DMatrix<f64>>,
}

impl StageRun {
    /// The stage's estimate on `blocks` (σⱼ unweighted there, whiteness with each joint's
    /// noise-model order), what does not depend on the solve taken from `ls`.
    pub(crate) fn estimate(
        &self,
        blocks: &[JointRows],
        parameters: usize,
        filters: &[ArModel],
        ls: &RobotEstimate,
    ) -> RobotEstimate {
        let (theta, std, condition) = &self.fit;
        let rows: usize = blocks.iter().map(|b| b.y.len()).sum();
        let orders: Vec<usize> = filters.iter().map(|f| f.order).collect();
        // DIDIM's residual is the measured effort less the simulated one: the rows of its
        // simulated regressor stand for W in each joint's block.
        let simulated;
        let blocks = match &self.output_error_z {
            Some(z) => {
                simulated = blocks_with_regressor(blocks, z);
                &simulated[..]
            }
            None => blocks,
        };
        RobotEstimate {
            theta: theta.as_slice().to_vec(),
            std: std.clone(),
            condition: *condition,
            joint_sigma: blocks
                .iter()
                .map(|b| residual_sigma(b, theta, parameters, rows))
                .collect(),
            joint_rows: blocks.iter().map(|b| b.y.len()).collect(),
            joint_whiteness_p: joint_whiteness(blocks, theta.as_slice(), &orders),
            inertia_floored: self.inertia_floored,
            ..ls.clone()
        }
    }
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
            reference: &data.qg,
            settings,
            controllers: robot.controllers()?,
            decimator: Decimator::new(settings.nd)?,
            stepping: Stepping {
                ts: data.ts(),
                substeps: iteration.substeps,
            },
            tolerance: iteration.tolerance,
        })
    }

    /// The simulated base columns at base values `theta`, every joint's trimmed and
    /// decimated: `[joint][column][decimated row]`; and the periods in which the plant's
    /// inertia matrix was floored.
    fn simulated_columns(&self, theta: &[f64]) -> Result<(Vec<Vec<Vec<f64>>>, usize)> {
        let chi = standard_of_base(self.base, theta);
        let plant = RobotPlant::new(&self.robot.model, &chi, DEFAULT_SMOOTH_SIGN)?
            .with_inertia_floor(INSTRUMENT_INERTIA_FLOOR);
        let run = simulate_robot(
            &plant,
            &self.controllers,
            self.reference,
            self.stepping,
            &Noise::default(),
            0,
        )?;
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
        let columns = base_columns(&self.robot.model, self.base, &motion)
            .iter()
            .map(|joint| {
                let series: Vec<&[f64]> = joint.iter().map(|c| trim(c, b, b)).collect();
                self.decimator.apply_columns(&series)
            })
            .collect::<Result<_>>()?;
        Ok((columns, run.inertia_floored))
    }

    /// IV iterations from `theta0` on `blocks` (each joint's weighted by `weights` and its
    /// rows filtered by `filters`, the instruments alike), at most `max_iter`.
    pub(crate) fn iterate(
        &self,
        blocks: &[JointRows],
        weights: &[f64],
        filters: &[ArModel],
        theta0: &[f64],
        max_iter: usize,
    ) -> Result<StageRun> {
        self.iterate_with(
            RobotSolver::Instrumental,
            blocks,
            weights,
            filters,
            theta0,
            max_iter,
        )
    }

    /// Iterations of `solver` from `theta0`: each simulates the closed loop at the last
    /// estimate and solves on the rows of `blocks`.
    pub(crate) fn iterate_with(
        &self,
        solver: RobotSolver,
        blocks: &[JointRows],
        weights: &[f64],
        filters: &[ArModel],
        theta0: &[f64],
        max_iter: usize,
    ) -> Result<StageRun> {
        let (w, y) = stacked(blocks, weights);
        let mut theta = theta0.to_vec();
        let mut history = Vec::new();
        let mut fit = None;
        let mut converged = false;
        let mut inertia_floored = 0;
        let mut last_z = None;
        for _ in 0..max_iter {
            let (columns, floored) = self.simulated_columns(&theta)?;
            inertia_floored = floored;
            let z = instrument_matrix(&columns, blocks, weights, filters);
            let next = match solver {
                RobotSolver::Instrumental => iv_solve(&z, &w, &y)?,
                RobotSolver::OutputError => output_error_solve(&z, &y)?,
            };
            if solver == RobotSolver::OutputError {
                last_z = Some(unweighted(z, blocks, weights));
            }
            let change = relative_change(next.0.as_slice(), &theta);
            theta = next.0.as_slice().to_vec();
            history.push(theta.clone());
            fit = Some(next);
            if change < self.tolerance {
                converged = true;
                break;
            }
        }
        let fit = fit.ok_or_else(|| {
            Error::setting("max_iter", "expected at least one IV iteration, found 0")
        })?;
        Ok(StageRun {
            fit,
            history,
            converged,
            inertia_floored,
            output_error_z: last_z,
        })
    }
}

/// DIDIM's estimate, the iterates from LS's, and how it stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotDidimRun {
    pub ls: RobotEstimate,
    pub didim: RobotEstimate,
    /// θ after each iteration (the first is LS's).
    pub history: Vec<Vec<f64>>,
    pub converged: bool,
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
    let (ls, didim, history, converged) = iterated_from_ls(
        RobotSolver::OutputError,
        robot,
        base,
        data,
        settings,
        iteration,
    )?;
    Ok(RobotDidimRun {
        ls,
        didim,
        history,
        converged,
    })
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

/// The stacked rows `z`, each joint's block divided by its weight again.
fn unweighted(mut z: DMatrix<f64>, blocks: &[JointRows], weights: &[f64]) -> DMatrix<f64> {
    let mut at = 0;
    for (block, &weight) in blocks.iter().zip(weights) {
        let rows = block.y.len();
        z.rows_mut(at, rows).scale_mut(1.0 / weight);
        at += rows;
    }
    z
}

/// `blocks` with their regressor rows replaced by the stacked rows `z` (their effort and
/// rows kept).
fn blocks_with_regressor(blocks: &[JointRows], z: &DMatrix<f64>) -> Vec<JointRows> {
    let mut at = 0;
    blocks
        .iter()
        .map(|block| {
            let rows = block.y.len();
            let w = (0..z.ncols())
                .map(|c| (at..at + rows).map(|k| z[(k, c)]).collect())
                .collect();
            at += rows;
            JointRows { w, ..block.clone() }
        })
        .collect()
}

/// DIDIM's step: θ = (ZᵀZ)⁻¹Zᵀy, its σ from σ²(ZᵀZ)⁻¹ (the output error taken for white),
/// and the condition number of Z.
fn output_error_solve(z: &DMatrix<f64>, y: &DVector<f64>) -> Result<(DVector<f64>, Vec<f64>, f64)> {
    let svd = z.clone().svd(true, true);
    let (largest, smallest) = (svd.singular_values.max(), svd.singular_values.min());
    let singular = Error::Singular {
        method: "robot DIDIM",
        iteration: 0,
        rcond: smallest / largest,
    };
    if !(smallest > largest * 1e-12) {
        return Err(singular);
    }
    let theta = svd.solve(y, 0.0).map_err(|e| Error::NonFinite {
        stage: "robot DIDIM",
        what: e.to_string(),
    })?;
    let residual = y - z * &theta;
    let (rows, r) = (z.nrows(), z.ncols());
    let variance = residual.norm_squared() / (rows - r) as f64;
    let inverse = (z.transpose() * z).try_inverse().ok_or(singular)?;
    let std = (0..r)
        .map(|i| (variance * inverse[(i, i)]).sqrt())
        .collect();
    Ok((theta, std, largest / smallest))
}

/// θ = (ZᵀW)⁻¹Zᵀy, its σ from σ²(ZᵀW)⁻¹ZᵀZ(WᵀZ)⁻¹, and the condition number of ZᵀW.
fn iv_solve(
    z: &DMatrix<f64>,
    w: &DMatrix<f64>,
    y: &DVector<f64>,
) -> Result<(DVector<f64>, Vec<f64>, f64)> {
    let zw = z.transpose() * w;
    let singular = zw.singular_values();
    let condition = singular.max() / singular.min();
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
    let (rows, r) = (w.nrows(), w.ncols());
    let variance = residual.norm_squared() / (rows - r) as f64;
    let covariance = &inverse * (z.transpose() * z) * inverse.transpose() * variance;
    let std = (0..r).map(|i| covariance[(i, i)].sqrt()).collect();
    Ok((theta, std, condition))
}
