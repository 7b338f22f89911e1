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

use rayon::prelude::*;

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::description::RobotDescription;
use super::identify::{JointRows, RobotEstimate, RobotSettings};
use super::instrumental::{RobotIteration, at_least_one_iteration};
use super::stepper::{RobotProblem, RobotStepper};
use crate::error::Result;
use crate::estimation::rows_with_whole_window;
use crate::estimation::{ArModel, aligned_position, ar_order_by_aic, prefilter};
use crate::method::Method;
use crate::smoothing::{NvrSearch, irw_derivatives};

/// The noise model's settings: the largest AR order AIC may choose and the IRWSM's NVR
/// search (the axis's defaults unless asked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotNoiseSettings {
    pub max_ar: usize,
    pub nvr: NvrSearch,
}

impl Default for RobotNoiseSettings {
    fn default() -> Self {
        RobotNoiseSettings {
            max_ar: crate::settings::DEFAULT_MAX_AR,
            nvr: NvrSearch::default(),
        }
    }
}

/// AIV's estimate and how it got there.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotAivRun {
    /// LS on the IRWSM derivatives, the start.
    pub ls: RobotEstimate,
    pub aiv: RobotEstimate,
    /// θ after each iteration, both stages (the first is LS's).
    pub history: Vec<Vec<f64>>,
    /// Iterations of the IV stage, before the noise models were fitted.
    pub iv_stage_iterations: usize,
    /// Each joint's noise model (AR order 0: white).
    pub noise_models: Vec<ArModel>,
    /// Each joint's IRWSM 50 % frequency, Hz, of its position's pass and its velocity's (the
    /// NVR the likelihood chose, as a pass band).
    pub smoother_f50_hz: Vec<(f64, f64)>,
    /// Both stages converged within the iteration cap.
    pub converged: bool,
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
    };
    let stepper = RobotStepper::start(Method::Aiv, problem)?.run(problem)?;
    let stepper = at_least_one_iteration(stepper)?;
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
        converged: stepper.converged(),
    })
}

/// One joint's position, velocity and acceleration.
type JointMotion = [Vec<f64>; 3];

/// A pass band of each of the two IRWSM passes, Hz.
type PassBands = (f64, f64);

/// Every joint's position, velocity and acceleration by IRWSM, aligned as the settings ask,
/// and the smoother's pass bands (the joints in parallel).
pub(crate) fn irwsm_motion(
    data: &RobotData,
    settings: &RobotSettings,
    search: &NvrSearch,
) -> Result<(Vec<JointMotion>, Vec<PassBands>)> {
    let ts = data.ts();
    let per_joint: Vec<(JointMotion, PassBands)> = data
        .q
        .par_iter()
        .map(|q| {
            let d = irw_derivatives(q, ts, search, settings.alignment)?;
            let f50 = (d.pass1.f50_hz, d.pass2.f50_hz);
            let position = aligned_position(&d.position, settings.alignment);
            Ok(([position, d.velocity, d.acceleration], f50))
        })
        .collect::<Result<_>>()?;
    Ok(per_joint.into_iter().unzip())
}

/// Each joint's AR model of its residual at θ over every decimated row, centred, its
/// left-out rows zeroed (their misfit is the low-speed model error, not noise), the order
/// chosen by AIC up to `max_ar`.
pub(crate) fn joint_noise_models(
    blocks: &[JointRows],
    theta: &[f64],
    max_ar: usize,
) -> Result<Vec<ArModel>> {
    blocks
        .iter()
        .map(|block| {
            let residual = block.residual_of_all(theta);
            let mean = residual.iter().sum::<f64>() / residual.len() as f64;
            let kept = block.kept_mask();
            let centred: Vec<f64> = residual
                .iter()
                .zip(&kept)
                .map(|(e, &k)| if k { e - mean } else { 0.0 })
                .collect();
            ar_order_by_aic(&centred, max_ar)
        })
        .collect()
}

/// A joint's rows filtered by the inverse of its noise model: every series through the
/// FIR D(q), and of the filtered rows those whose window lies wholly in the rows solved on.
pub(crate) fn whiten(block: &JointRows, model: &ArModel) -> JointRows {
    let all_y = prefilter(&model.d, &block.all_y);
    let all_w = block.all_w.iter().map(|c| prefilter(&model.d, c)).collect();
    let keep = rows_with_whole_window(&block.kept_mask(), model.d.len() - 1);
    JointRows::of_series(all_y, all_w, keep)
}

/// 1/σⱼ of each joint's whitened residual at θ: its innovation's σ.
pub(crate) fn innovation_weights(whitened: &[JointRows], theta: &[f64]) -> Vec<f64> {
    whitened
        .iter()
        .map(|b| {
            let e = b.residual(theta);
            let sigma = (e.iter().map(|v| v * v).sum::<f64>() / e.len().max(1) as f64).sqrt();
            if sigma > 0.0 { 1.0 / sigma } else { 1.0 }
        })
        .collect()
}
