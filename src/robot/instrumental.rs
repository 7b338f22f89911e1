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
    JointRows, RobotEstimate, RobotSettings, base_columns, ls_of_blocks, regression_blocks,
    residual_sigma, stacked,
};
use super::plant::{DEFAULT_SMOOTH_SIGN, RobotPlant};
use super::simulate::{Stepping, simulate_robot};
use crate::error::{Error, Result};
use crate::estimation::relative_change;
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
    let blocks = regression_blocks(&robot.model, base, data, settings)?;
    let (ls, weights) = ls_of_blocks(&blocks, base, data, settings)?;
    let (w, y) = stacked(&blocks, &weights);
    let controllers = robot.controllers()?;
    let decimator = Decimator::new(settings.nd)?;
    let stepping = Stepping {
        ts: data.ts(),
        substeps: iteration.substeps,
    };
    let mut theta = ls.theta.clone();
    let mut history = vec![theta.clone()];
    let mut converged = false;
    let mut fit = None;
    for _ in 0..iteration.max_iter {
        let chi = standard_of_base(base, &theta);
        let plant = RobotPlant::new(&robot.model, &chi, DEFAULT_SMOOTH_SIGN)?;
        let run = simulate_robot(
            &plant,
            &controllers,
            &data.qg,
            stepping,
            &Noise::default(),
            0,
        )?;
        let motion: Vec<[Vec<f64>; 3]> = (0..run.q_true.len())
            .map(|j| {
                aligned_motion(
                    &run.q_true[j],
                    &run.qd_true[j],
                    &run.qdd_true[j],
                    stepping.ts,
                    settings.alignment,
                )
            })
            .collect();
        let z = instrument_matrix(
            &base_columns(&robot.model, base, &motion),
            &blocks,
            &weights,
            settings,
            &decimator,
        )?;
        let next = iv_solve(&z, &w, &y)?;
        let change = relative_change(next.0.as_slice(), &theta);
        theta = next.0.as_slice().to_vec();
        history.push(theta.clone());
        fit = Some(next);
        if change < iteration.tolerance {
            converged = true;
            break;
        }
    }
    let (theta_v, std, condition) = fit
        .ok_or_else(|| Error::setting("max_iter", "expected at least one IV iteration, found 0"))?;
    let rows: usize = blocks.iter().map(|b| b.y.len()).sum();
    let joint_sigma = blocks
        .iter()
        .map(|b| residual_sigma(b, &theta_v, base.rank(), rows))
        .collect();
    let iv = RobotEstimate {
        theta: theta_v.as_slice().to_vec(),
        std,
        condition,
        joint_sigma,
        ..ls.clone()
    };
    Ok(RobotIvRun {
        ls,
        iv,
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

/// The instruments' rows: the simulated base columns of each joint, trimmed, decimated,
/// the data's rows kept, and weighted as the data's.
fn instrument_matrix(
    columns: &[Vec<Vec<f64>>],
    blocks: &[JointRows],
    weights: &[f64],
    settings: &RobotSettings,
    decimator: &Decimator,
) -> Result<DMatrix<f64>> {
    let b = settings.border;
    let rows: usize = blocks.iter().map(|block| block.y.len()).sum();
    let r = columns[0].len();
    let mut z = DMatrix::zeros(rows, r);
    let mut at = 0;
    for ((joint, block), &weight) in columns.iter().zip(blocks).zip(weights) {
        let series: Vec<&[f64]> = joint.iter().map(|c| trim(c, b, b)).collect();
        let decimated = decimator.apply_columns(&series)?;
        for (row, &k) in block.keep.iter().enumerate() {
            for (c, column) in decimated.iter().enumerate() {
                z[(at + row, c)] = column[k] * weight;
            }
        }
        at += block.keep.len();
    }
    Ok(z)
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
