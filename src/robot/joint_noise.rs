//! The parts of AIV that are per joint: each joint's IRWSM derivatives, its AR noise model
//! of the residual and the whitening by that model's inverse, and the innovation weights.
//! [`super::stepper`] takes AIV from its IV stage to its whitened one with them.

use rayon::prelude::*;

use super::data::RobotData;
use super::identify::{JointRows, RobotSettings};
use crate::error::Result;
use crate::estimation::rows_with_whole_window;
use crate::estimation::{ArModel, aligned_position, ar_order_by_aic, prefilter};
use crate::smoothing::{NvrSearch, irw_derivatives};

/// The noise model's settings: the largest AR order AIC may choose and the IRWSM's NVR
/// search (the axis's defaults unless asked).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotNoiseSettings {
    pub max_ar: usize,
    pub nvr: NvrSearch,
}

impl RobotNoiseSettings {
    /// The axis's defaults.
    pub const DEFAULT: RobotNoiseSettings = RobotNoiseSettings {
        max_ar: crate::settings::DEFAULT_MAX_AR,
        nvr: NvrSearch::DEFAULT,
    };
}

impl Default for RobotNoiseSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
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
