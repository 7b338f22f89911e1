//! IDIM-AIV on a robot: the axis's automated IV with a block per joint.
//!
//! Each joint's velocity and acceleration come from two IRWSM passes on its own position
//! (the smoother's NVR chosen by likelihood per joint: the joints move and are measured
//! differently). IV then runs to convergence as on the robot's IV; at its estimate each
//! joint's residual, over every decimated row with the left-out rows zeroed, is fitted an AR
//! model whose order AIC chooses, and the inverse of that model whitens the joint's rows and
//! its instruments (the axis's `once` schedule, Ljung's IV4 stages). A joint's noise is its
//! own drive's: the models are not shared, and each joint's whitened block is weighted by its
//! innovation σ, so the stacked whitened residual has unit variance and the IV covariance
//! σ²(ZᵀW)⁻¹ZᵀZ(WᵀZ)⁻¹ on the whitened rows is that of a white residual, not of a coloured
//! one treated as white (which is what makes LS's and IV's σ too small on a robot whose
//! torque disturbance is coloured).
use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{RobotEstimate, RobotSettings};
use super::instrumental::{RobotIteration, stepped_to_stop};
pub use super::joint_noise::RobotNoiseSettings;
use super::stepper::RobotProblem;
use crate::error::Result;
use crate::estimation::{ArModel, StopReason};
use crate::method::Method;

/// AIV's estimate and how it got there.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotAivRun {
    /// LS on the IRWSM derivatives, the start.
    pub ls: RobotEstimate,
    pub aiv: RobotEstimate,
    /// θ after each iteration, both stages (the first is the start: LS's, or the physical robot nearest it when LS's is none along the record).
    pub history: Vec<Vec<f64>>,
    /// Iterations of the IV stage, before the noise models were fitted.
    pub iv_stage_iterations: usize,
    /// Each joint's noise model (AR order 0: white).
    pub noise_models: Vec<ArModel>,
    /// Each joint's IRWSM 50 % frequency, Hz, of its position's pass and its velocity's (the
    /// NVR the likelihood chose, as a pass band).
    pub smoother_f50_hz: Vec<(f64, f64)>,
    /// Why it stopped (converged: both stages within the iteration cap).
    pub stop: StopReason,
}

impl RobotAivRun {
    pub fn converged(&self) -> bool {
        self.stop == StopReason::Converged
    }
}

/// IDIM-AIV of `robot`'s base parameters on `data`.
pub fn identify_robot_aiv(
    robot: &RobotDescription,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    iteration: &RobotIteration,
    noise: &RobotNoiseSettings,
) -> Result<RobotAivRun> {
    let problem = RobotProblem {
        robot,
        base,
        data,
        settings,
        iteration,
        noise,
        abandon: None,
    };
    let stepper = stepped_to_stop(Method::Aiv, problem)?;
    Ok(RobotAivRun {
        ls: stepper.ls().clone(),
        aiv: stepper.estimate(),
        history: stepper.history().to_vec(),
        iv_stage_iterations: stepper
            .iv_stage_iterations()
            .unwrap_or(stepper.iterations()),
        noise_models: stepper
            .noise_models()
            .map(<[ArModel]>::to_vec)
            .unwrap_or_default(),
        smoother_f50_hz: stepper.smoother_f50_hz().to_vec(),
        stop: stepper.stop_reason(),
    })
}
