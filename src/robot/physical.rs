//! Whether an estimate is a physical robot's along a record: its inertia matrix (the links'
//! and the joint terms') positive definite at postures spread along the motion.
//!
//! Why: LS on a short or weakly exciting record can give inertias no robot has (a wrist's
//! armature below zero); the closed-loop simulations that start from such an estimate (IV's
//! instruments, AIV's, DIDIM's, `validate`'s) then diverge. LS's report says so before any
//! simulation is tried, and a diverged simulation's error gives the same reason. A base
//! estimate is checked through the standard parameters it leads ([`standard_of_base`]): the
//! base parameters reproduce the model's dynamics, its inertia matrix among them.

use super::RobotModel;
use super::base_parameters::BaseParameters;
use super::plant::{DEFAULT_SMOOTH_SIGN, RobotPlant};
use crate::error::Result;

/// Postures along a record at which an estimate's inertia matrix is checked.
pub(crate) const PHYSICAL_CHECK_POSTURES: usize = 16;

/// [`PHYSICAL_CHECK_POSTURES`] postures spread evenly along the joints' `series`.
pub(crate) fn postures_along(series: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let samples = series.first().map_or(0, Vec::len);
    if samples == 0 {
        return Vec::new();
    }
    (0..PHYSICAL_CHECK_POSTURES)
        .map(|i| {
            let k = i * (samples - 1) / (PHYSICAL_CHECK_POSTURES - 1);
            series.iter().map(|r| r[k]).collect()
        })
        .collect()
}

/// For each posture along the record `q` at which the base estimate `theta` gives an
/// inertia matrix (links and joint terms) that is not positive definite, the joint that
/// leads its weakest direction; empty when the estimate is a physical robot's there.
pub(crate) fn non_physical_along(
    model: &RobotModel,
    base: &BaseParameters,
    theta: &[f64],
    q: &[Vec<f64>],
) -> Result<Vec<usize>> {
    let plant = RobotPlant::new(model, &standard_of_base(base, theta), DEFAULT_SMOOTH_SIGN)?;
    Ok(plant.non_physical_postures(&postures_along(q)))
}

/// The standard parameters of base values `theta`: the leading ones, the others zero.
pub fn standard_of_base(base: &BaseParameters, theta: &[f64]) -> Vec<f64> {
    let mut chi = vec![0.0; base.standard_names.len()];
    for (p, &value) in base.parameters.iter().zip(theta) {
        chi[p.leading] = value;
    }
    chi
}
