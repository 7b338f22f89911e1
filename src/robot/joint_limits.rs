//! The limits a joint's motion must stay within: its position range, speed, acceleration
//! and effort, from the URDF, narrowed by the description.
//!
//! ```toml
//! [defaults]
//! limits = { acceleration = 8.0 }          # every joint's, unless its own says
//! [joints.elbow_joint]
//! limits = { lower = -2.0, upper = 2.0, speed = 1.5, effort = 60.0 }
//! ```
//!
//! A URDF gives position, speed and effort limits (urdf-rs also reads a non-standard
//! `acceleration`); a description may narrow any of them and add an acceleration limit, but
//! not widen them: a bench's limits are inside the maker's. A joint without position limits
//! (continuous, or none given) moves within ±π, as random states and excitations do.

use serde::Deserialize;

use super::chain::ChainJoint;
use crate::number_format::number_text;

/// The `limits` table of a joint or of `[defaults]`.
#[derive(Debug, Default, Clone, Copy, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RawLimits {
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    pub speed: Option<f64>,
    pub acceleration: Option<f64>,
    pub effort: Option<f64>,
}

impl RawLimits {
    /// This table's keys, `defaults`' where it gives none.
    pub fn over(&self, defaults: &RawLimits) -> RawLimits {
        RawLimits {
            lower: self.lower.or(defaults.lower),
            upper: self.upper.or(defaults.upper),
            speed: self.speed.or(defaults.speed),
            acceleration: self.acceleration.or(defaults.acceleration),
            effort: self.effort.or(defaults.effort),
        }
    }
}

/// The limits in force on one joint (None: no limit on that quantity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: f64,
    pub upper: f64,
    /// Joint unit per second.
    pub speed: Option<f64>,
    /// Joint unit per second².
    pub acceleration: Option<f64>,
    /// N·m or N.
    pub effort: Option<f64>,
}

/// The joint's limits: the URDF's, narrowed by the description's `raw`; the error names
/// the joint and the key, what was found and what was expected.
pub fn joint_limits(joint: &ChainJoint, raw: &RawLimits) -> Result<JointLimits, String> {
    let (urdf_lower, urdf_upper) = joint.sampling_range();
    let urdf = joint.motion_limits;
    let at_most = |key: &str, asked: Option<f64>, urdf: Option<f64>| match (asked, urdf) {
        (Some(v), _) if !(v > 0.0 && v.is_finite()) => Err(format!(
            "joint `{}`, limits.{key}: expected a positive number, found {}",
            joint.name,
            number_text(v)
        )),
        (Some(v), Some(u)) if v > u => Err(format!(
            "joint `{}`, limits.{key} = {}: above the URDF's {} (a description narrows the URDF's limits)",
            joint.name,
            number_text(v),
            number_text(u)
        )),
        (Some(v), _) => Ok(Some(v)),
        (None, u) => Ok(u),
    };
    let limits = JointLimits {
        lower: raw.lower.unwrap_or(urdf_lower),
        upper: raw.upper.unwrap_or(urdf_upper),
        speed: at_most("speed", raw.speed, urdf.speed)?,
        acceleration: at_most("acceleration", raw.acceleration, urdf.acceleration)?,
        effort: at_most("effort", raw.effort, urdf.effort)?,
    };
    check_range(joint, &limits, (urdf_lower, urdf_upper))?;
    Ok(limits)
}

/// The position range is a finite interval inside the URDF's (or ±π).
fn check_range(
    joint: &ChainJoint,
    limits: &JointLimits,
    (urdf_lower, urdf_upper): (f64, f64),
) -> Result<(), String> {
    let (lower, upper) = (limits.lower, limits.upper);
    if !(lower.is_finite() && upper.is_finite() && lower < upper) {
        return Err(format!(
            "joint `{}`, limits: expected finite lower < upper, found lower {} and upper {}",
            joint.name,
            number_text(lower),
            number_text(upper)
        ));
    }
    if lower < urdf_lower || upper > urdf_upper {
        return Err(format!(
            "joint `{}`, limits: [{}, {}] reaches outside the joint's range [{}, {}] {} (the URDF's, within ±π; a description narrows it)",
            joint.name,
            number_text(lower),
            number_text(upper),
            number_text(urdf_lower),
            number_text(urdf_upper),
            joint.kind.position_unit()
        ));
    }
    Ok(())
}
