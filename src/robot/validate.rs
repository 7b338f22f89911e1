//! Cross-validation on a robot: base parameters identified on one experiment, judged on
//! another, per joint.
//!
//! Two predictions of the other experiment's efforts, as the axis's `validate` gives
//! them. The inverse model's: each joint's effort predicted from the measured motion
//! (filtered and differentiated as the identification does), 100·‖τ − W θ‖/‖τ‖ on the rows
//! the identification would solve on, which is what a model-based controller's feedforward
//! would see. The direct model's: the closed loop simulated at θ under the described
//! controllers on the other experiment's references, started at rest on their first
//! sample, its positions and efforts against the measured ones; this judges the model and
//! the controllers together, and drifts where the model is wrong. The inverse model's is
//! always given; the simulation's only when it can run (the record has references and the
//! loop at the estimate stays finite), and otherwise the validation says why not.

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{RobotEstimate, RobotSettings, regression_blocks};
use super::nearest_physical::simulation_values;
use super::physical::{non_physical_along, standard_of_base};
use super::plant::{DEFAULT_SMOOTH_SIGN, INSTRUMENT_INERTIA_FLOOR, RobotPlant};
use super::simulate::{Stepping, simulate_robot};
use crate::error::Result;
use crate::synthetic::Noise;

/// One joint's errors on the validation experiment, in % of the measured signal's norm.
#[derive(Debug, Clone, PartialEq)]
pub struct JointValidation {
    /// The inverse model's effort from the measured motion.
    pub torque_rel_error_pct: f64,
    /// The closed-loop simulation's position and effort (NaN when it did not run).
    pub simulated_position_rel_error_pct: f64,
    pub simulated_torque_rel_error_pct: f64,
}

/// The validation of one estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotValidation {
    pub joints: Vec<JointValidation>,
    /// The inverse model's effort error over every joint's rows together.
    pub torque_rel_error_pct: f64,
    /// Periods of the simulation whose inertia matrix was floored (the estimate is not a
    /// physical robot's there).
    pub inertia_floored: usize,
    /// Why the closed loop was not simulated (no references, or it diverged).
    pub not_simulated: Option<String>,
    /// When the estimate's inertia matrix is not positive definite along the validation
    /// record, the loop is simulated at the physical robot nearest it instead: that robot's
    /// distance from the estimate, in its σ.
    pub simulated_physical_sigmas: Option<f64>,
}

/// Validates `estimate` (of `base`) on the experiment `test`: the inverse model at its
/// values, the closed loop at them or, where they are no physical robot's along the
/// validation record, at the physical robot nearest them ([`simulation_values`]).
pub fn validate_robot(
    robot: &RobotDescription,
    base: &BaseParameters,
    estimate: &RobotEstimate,
    test: &RobotData,
    settings: &RobotSettings,
) -> Result<RobotValidation> {
    let theta = estimate.theta.as_slice();
    let blocks = regression_blocks(&robot.model, base, test, settings)?;
    let (mut error_sum, mut norm_sum) = (0.0, 0.0);
    let inverse: Vec<f64> = blocks
        .iter()
        .map(|b| {
            let e: f64 = b.residual(theta).iter().map(|v| v * v).sum();
            let y: f64 = b.y.iter().map(|v| v * v).sum();
            error_sum += e;
            norm_sum += y;
            relative_pct(e, y)
        })
        .collect();
    // Whether the values are a physical robot's is judged along the validation record,
    // whose loop is the one simulated (a stepped method's estimate carries no such check).
    let judged = RobotEstimate {
        non_physical_postures: non_physical_along(&robot.model, base, theta, &test.q)?,
        ..estimate.clone()
    };
    let (simulated_at, simulated_physical_sigmas) = simulation_values(&robot.model, base, &judged);
    let (run, not_simulated) = match simulated(robot, base, &simulated_at, test)? {
        Ok(run) => (Some(run), None),
        Err(why) => (None, Some(why)),
    };
    let joints = inverse
        .into_iter()
        .enumerate()
        .map(|(j, torque_rel_error_pct)| JointValidation {
            torque_rel_error_pct,
            simulated_position_rel_error_pct: run
                .as_ref()
                .map_or(f64::NAN, |r| series_error_pct(&r.q_true[j], &test.q[j])),
            simulated_torque_rel_error_pct: run
                .as_ref()
                .map_or(f64::NAN, |r| series_error_pct(&r.tau[j], &test.tau[j])),
        })
        .collect();
    Ok(RobotValidation {
        joints,
        torque_rel_error_pct: relative_pct(error_sum, norm_sum),
        inertia_floored: run.as_ref().map_or(0, |r| r.inertia_floored),
        not_simulated,
        simulated_physical_sigmas,
    })
}

/// The closed loop at `theta` on the test's references, or why it cannot be simulated
/// (an error of the description or the estimate is the validation's).
fn simulated(
    robot: &RobotDescription,
    base: &BaseParameters,
    theta: &[f64],
    test: &RobotData,
) -> Result<std::result::Result<super::simulate::RobotRun, String>> {
    let Some(reference) = &test.qg else {
        return Ok(Err(format!(
            "{} has no references (qg_<joint> columns) to run the described controllers on",
            test.source
        )));
    };
    let plant = RobotPlant::new(
        &robot.model,
        &standard_of_base(base, theta),
        DEFAULT_SMOOTH_SIGN,
    )?
    .with_inertia_floor(INSTRUMENT_INERTIA_FLOOR);
    let stepping = Stepping {
        ts: test.ts(),
        ..Stepping::default()
    };
    let control = robot.control_loop()?;
    Ok(
        simulate_robot(&plant, &control, reference, stepping, &Noise::default(), 0)
            .map_err(|e| format!("the loop simulated at this estimate failed: {e}")),
    )
}

/// 100·√(error² / norm²), NaN for a zero norm.
fn relative_pct(error_squared: f64, norm_squared: f64) -> f64 {
    if norm_squared > 0.0 {
        100.0 * (error_squared / norm_squared).sqrt()
    } else {
        f64::NAN
    }
}

/// 100·‖a − b‖/‖b‖.
fn series_error_pct(a: &[f64], b: &[f64]) -> f64 {
    let e: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    relative_pct(e, n)
}
