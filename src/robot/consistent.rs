//! The physically consistent LS estimate (`identify --consistent`): the full set of standard
//! parameters nearest LS's that a real robot can have, its base parameters, and what it
//! costs in each joint's residual.
//!
//! Why: LS's base parameters are the data's best, but a simulation, a controller's
//! feed-forward or another tool needs standard parameters, and those of a real body. The
//! nearest physical robot in LS's own covariance metric ([`super::nearest_physical`]) is
//! the constrained least squares (exactly so with white-residual σ): where LS's estimate
//! is physical it is LS's (distance 0) with the directions the data do not see taken near
//! the URDF's; where it is not, it gives up the least fit. Its σ are LS's: the constraints
//! that hold are the boundary of a cone, and a covariance of an estimate on a boundary is
//! not a normal's; the report says so.

use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::identify::{RobotEstimate, RobotSettings, regression_blocks, unexplained_shares};
use super::model::RobotModel;
use super::nearest_physical::{PhysicalDistance, physical_distance};
use crate::error::{Error, Result};

/// The consistent estimate and its cost.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsistentEstimate {
    /// Its standard parameters, in the model's order ([`RobotModel::parameter_names`]).
    pub standard: Vec<f64>,
    /// Its base parameters, in LS's order.
    pub base: Vec<f64>,
    /// How far LS's estimate is from it.
    pub distance: PhysicalDistance,
    /// Each joint's share of its effort it leaves unexplained on LS's rows, and LS's.
    pub joint_unexplained: Vec<f64>,
    pub ls_joint_unexplained: Vec<f64>,
}

/// The consistent estimate nearest `ls`, LS's estimate of `model`'s base parameters on
/// `data` at `settings`.
pub fn consistent_ls(
    model: &RobotModel,
    base: &BaseParameters,
    data: &RobotData,
    settings: &RobotSettings,
    ls: &RobotEstimate,
) -> Result<ConsistentEstimate> {
    let distance = physical_distance(model, base, ls);
    if distance.nearest.standard.is_empty() {
        return Err(Error::NonFinite {
            stage: "the consistent estimate",
            what: "LS's estimate or its covariance has a value that is not a number".into(),
        });
    }
    let blocks = regression_blocks(model, base, data, settings)?;
    let standard = distance.nearest.standard.clone();
    let base_values = base.values(&standard);
    Ok(ConsistentEstimate {
        joint_unexplained: unexplained_shares(&blocks, &base_values),
        ls_joint_unexplained: unexplained_shares(&blocks, &ls.theta),
        standard,
        base: base_values,
        distance,
    })
}
