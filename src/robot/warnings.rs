//! What a robot's estimates cannot be trusted for, as data: the batch report prints and
//! writes these, and the interface's warnings window lists them, so both say the same.
//!
//! Two kinds: the data's, judged on LS's estimate (a joint whose sampled loop rings, an
//! excitation that cannot tell base parameters apart), and each method's own (an estimate
//! whose inertia matrix had to be floored in its simulation, a residual that is not white
//! where the σ assume it is).

use serde::Serialize;

use super::RobotDescription;
use super::identify::{RINGING_SHARE, RobotEstimate};
use super::nearest_physical::PhysicalDistance;
use crate::estimation::CovarianceForm;
use crate::identifiability::MAX_SCALED_CONDITION;
use crate::method::Method;
use crate::warnings::WHITENESS_P_LIMIT;

/// One warning: a stable code, the joint it is about (empty when about the robot), and
/// what it means.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotWarning {
    pub code: &'static str,
    pub joint: String,
    pub message: String,
}

/// The warnings of a robot's data: each joint whose loop rings, and an excitation that
/// cannot tell base parameters apart.
pub fn data_warnings(robot: &RobotDescription, estimate: &RobotEstimate) -> Vec<RobotWarning> {
    let mut out = ringing_warnings(robot, estimate);
    out.extend(unexplained_warnings(robot, estimate));
    out.extend(offset_warnings(robot, estimate));
    out.extend(coulomb_offset_warnings(robot));
    out.extend(ripple_warnings(robot, estimate));
    out.extend(not_physical_warning(robot, estimate));
    if estimate.scaled_condition > MAX_SCALED_CONDITION {
        out.push(RobotWarning {
            code: "ill_conditioned",
            joint: String::new(),
            message: format!(
                "the data cannot tell {} apart (condition number {:.1e} of the normalised regression): \
                 their estimates and σ are not to be trusted; excite the robot with a richer trajectory \
                 (another --excitation-seed, more harmonics, larger motion)",
                estimate.tangled.join(" and "),
                estimate.scaled_condition
            ),
        });
    }
    out
}

/// LS's estimate whose inertia matrix is not positive definite along the record: not a
/// physical robot's, and a simulation from it (IV's, AIV's, DIDIM's, `validate`'s) can
/// diverge.
fn not_physical_warning(
    robot: &RobotDescription,
    estimate: &RobotEstimate,
) -> Option<RobotWarning> {
    let first = *estimate.non_physical_postures.first()?;
    let joint = robot.model.chain.joints[first].name.clone();
    Some(RobotWarning {
        code: "not_physical",
        message: format!(
            "joint `{joint}`: at LS's estimate the inertia matrix (links and joint terms) is not positive definite at {} of {} postures along the record, its weakest direction led by this joint: the estimate is not a physical robot's, and a simulation from it (IV, AIV, DIDIM, validate) can diverge; the record does not determine the inertias: record a longer or richer motion, or leave out terms it cannot tell apart",
            estimate.non_physical_postures.len(),
            super::physical::PHYSICAL_CHECK_POSTURES
        ),
        joint,
    })
}

/// Each joint whose terms' base parameters take a value no physical joint has: friction or
/// armature more than [`super::verdict::AGREEMENT_SIGMAS`] of its σ below zero (each
/// column's sign constraint, the axis's `implausible`); a value within them of zero is
/// not determined, not implausible. A regrouped parameter (`R`) holds link inertia too and
/// is not judged.
pub fn implausible_warnings(
    robot: &RobotDescription,
    method: Method,
    estimate: &RobotEstimate,
) -> Vec<RobotWarning> {
    let index = |name: &str| estimate.names.iter().position(|n| n == name);
    (0..robot.model.chain.dof())
        .filter_map(|j| {
            let joint = &robot.model.chain.joints[j].name;
            let negative: Vec<String> = robot
                .model
                .joint_columns(j)
                .iter()
                .filter(|c| c.sign == crate::model::SignConstraint::NonNegative)
                .filter_map(|c| {
                    let name = format!("{}.{joint}", c.name);
                    let k = index(&name)?;
                    // Below zero by more than its σ can explain: a value within them of zero
                    // is a term the record does not determine, and on data of a simulator
                    // that is not idim's a positive armature came out −1 σ so (UR5's wrists).
                    let below = -estimate.theta[k] / estimate.std[k];
                    (below > super::verdict::AGREEMENT_SIGMAS).then(|| {
                        format!(
                            "{name} = {} (σ {}, {below:.1} σ below zero)",
                            crate::number_format::number_text(
                                crate::number_format::round_to_significant(estimate.theta[k], 4)
                            ),
                            crate::number_format::number_text(
                                crate::number_format::round_to_significant(estimate.std[k], 2)
                            )
                        )
                    })
                })
                .collect();
            (!negative.is_empty()).then(|| RobotWarning {
                code: "implausible",
                joint: joint.clone(),
                message: format!(
                    "{}: joint `{joint}`: {}: no physical joint has a negative friction or armature; the term takes up what another force does (an offset, a ripple, a velocity the filters delay), or the record does not excite it",
                    method.title(),
                    negative.join(", ")
                ),
            })
        })
        .collect()
}

/// The chance below which an estimate is called too far from every physical robot: the
/// two-sided tail of a normal beyond 3 σ, as [`super::verdict::AGREEMENT_SIGMAS`].
pub const INCONSISTENT_P_LIMIT: f64 = 0.0027;

/// An estimate farther from every physical robot than noise can take a physical robot's
/// ([`PhysicalDistance::p_value`] below [`INCONSISTENT_P_LIMIT`]): it names the joints
/// whose link and terms hold the distance by the same bound on their own part (else the
/// one that holds most).
pub fn inconsistent_warning(
    robot: &RobotDescription,
    method: Method,
    distance: &PhysicalDistance,
) -> Option<RobotWarning> {
    let p = distance.p_value();
    if p.is_nan() || p >= INCONSISTENT_P_LIMIT {
        return None;
    }
    let names = &robot.model.chain.joints;
    let joints = 0..distance.without_joint.len();
    let mut holding: Vec<usize> = joints
        .clone()
        .filter(|&j| {
            distance
                .joint_p_value(j)
                .is_some_and(|p| p < INCONSISTENT_P_LIMIT)
        })
        .collect();
    // The joint that holds most first: the one whose freedom leaves least.
    let least_left =
        |a: &usize, b: &usize| distance.without_joint[*a].total_cmp(&distance.without_joint[*b]);
    holding.sort_by(least_left);
    if holding.is_empty() {
        holding.extend(joints.min_by(least_left));
    }
    let held = holding
        .iter()
        .map(|&j| {
            format!(
                "joint `{}` ({:.1} σ without its link's and terms' constraints)",
                names[j].name, distance.without_joint[j]
            )
        })
        .collect::<Vec<_>>()
        .join(", ");
    Some(RobotWarning {
        code: "inconsistent",
        message: format!(
            "{}: the estimate is {:.1} σ from the nearest physical robot (links whose pseudo-inertia is positive semidefinite, armature and friction ≥ 0), farther than noise takes a physical robot's (p ≤ {}); held by {held}: its inertias there are no real body's — the record does not determine them, or a term takes up what another force does",
            method.title(),
            distance.nearest.sigmas,
            crate::number_format::p_value_text(Some(p)),
        ),
        joint: holding
            .first()
            .map(|&j| names[j].name.clone())
            .unwrap_or_default(),
    })
}

/// Each joint whose residual has a position-periodic part its terms have no ripple for
/// (the axis's `position_periodic`, per joint, in the joint's own unit): it names the term
/// to add.
fn ripple_warnings(robot: &RobotDescription, estimate: &RobotEstimate) -> Vec<RobotWarning> {
    robot
        .model
        .chain
        .joints
        .iter()
        .zip(&robot.joints)
        .zip(&estimate.joint_ripple)
        .filter_map(|((joint, d), peak)| {
            let peak = peak.as_ref()?;
            if !crate::warnings::is_ripple(peak)
                || crate::warnings::ripple_modelled(&d.terms, peak.period_m)
            {
                return None;
            }
            let (position, effort) = match joint.kind {
                super::chain::JointKind::Prismatic => ("m", "N"),
                super::chain::JointKind::Revolute => ("rad", "N·m"),
            };
            Some(RobotWarning {
                code: "position_periodic",
                joint: joint.name.clone(),
                message: format!(
                    "joint `{}`: a {} {position} position-periodic residual of {} {effort} ({:.0} % of its residual where it shows, F = {:.0}): a force its terms lack (cogging, a gear's mesh); add `ripple(period = {:.3e})` to its terms in the description",
                    joint.name,
                    crate::number_format::number_text(crate::number_format::round_to_significant(peak.period_m, 3)),
                    crate::number_format::number_text(crate::number_format::round_to_significant(peak.amplitude_n, 3)),
                    100.0 * peak.variance_share,
                    peak.f_statistic,
                    peak.period_m
                ),
            })
        })
        .collect()
}

/// LS's σ do not cover its closed-loop bias: it differs from the instrumental estimate by
/// more than [`super::verdict::AGREEMENT_SIGMAS`] of its own σ on a well-determined base
/// parameter ([`super::verdict::ls_bias`]).
pub fn ls_bias_warning(candidates: &[super::verdict::Candidate<'_>]) -> Option<RobotWarning> {
    let (name, gap, relative) = super::verdict::ls_bias(candidates)?;
    Some(RobotWarning {
        code: "ls_bias",
        joint: super::base_parameters::joint_of_name(&name).to_string(),
        message: format!(
            "IDIM-LS is {gap:.1} of its σ ({relative:+.1} %) from the instrumental estimate on {name}: its σ do not cover the bias the closed loop gives it (the noise the loop feeds back); report IV or AIV"
        ),
    })
}

/// Each joint with Coulomb friction by direction: its Fc+ and Fc− columns sum to a
/// constant wherever the joint moves, so they take in any offset of its effort (gravity
/// the links do not explain, a bias of the torque sensor): they are friction plus and
/// minus the offset, not friction alone, and the report must say so.
fn coulomb_offset_warnings(robot: &RobotDescription) -> Vec<RobotWarning> {
    robot
        .model
        .chain
        .joints
        .iter()
        .zip(&robot.joints)
        .filter(|(_, d)| {
            d.terms
                .iter()
                .any(|t| matches!(t, crate::model::Term::Coulomb { directions: 2 }))
        })
        .map(|(joint, _)| RobotWarning {
            code: "coulomb_takes_offset",
            joint: joint.name.clone(),
            message: format!(
                "joint `{}`: with coulomb(directions = 2), Fc+ and Fc− take in any constant offset of its effort (their columns sum to one wherever it moves): they are the friction plus and minus the offset, not the friction alone",
                joint.name
            ),
        })
        .collect()
}

/// Each joint whose terms have no offset while one would take more than
/// [`crate::warnings::OFFSET_VARIANCE_SHARE`] of its residual (the axis's `offset_missing`).
fn offset_warnings(robot: &RobotDescription, estimate: &RobotEstimate) -> Vec<RobotWarning> {
    robot
        .model
        .chain
        .joints
        .iter()
        .zip(&estimate.joint_offset)
        .filter_map(|(joint, offset)| {
            let o = offset.filter(|o| o.share > crate::warnings::OFFSET_VARIANCE_SHARE)?;
            let unit = match joint.kind {
                super::chain::JointKind::Revolute => "N·m",
                super::chain::JointKind::Prismatic => "N",
            };
            Some(RobotWarning {
                code: "offset_missing",
                joint: joint.name.clone(),
                message: format!(
                    "joint `{}`: an offset of {} {unit} would take {:.0} % of its residual's variance, and its terms have none: \
                     add `offset` to its terms in the description",
                    joint.name,
                    crate::number_format::number_text(crate::number_format::round_to_significant(o.force, 3)),
                    100.0 * o.share
                ),
            })
        })
        .collect()
}

/// A warning `code` for each joint whose share in `shares` (a fraction) is above `limit`;
/// `message` says it of the joint's name and the share in %.
fn joints_above(
    robot: &RobotDescription,
    shares: &[f64],
    limit: f64,
    code: &'static str,
    message: impl Fn(&str, f64) -> String,
) -> Vec<RobotWarning> {
    robot
        .model
        .chain
        .joints
        .iter()
        .zip(shares)
        .filter(|(_, share)| **share > limit)
        .map(|(j, share)| RobotWarning {
            code,
            joint: j.name.clone(),
            message: message(&j.name, 100.0 * share),
        })
        .collect()
}

/// Each joint whose loop rings.
fn ringing_warnings(robot: &RobotDescription, estimate: &RobotEstimate) -> Vec<RobotWarning> {
    joints_above(
        robot,
        &estimate.effort_above_passband,
        RINGING_SHARE,
        "loop_rings",
        |joint, pct| {
            format!(
                "joint `{joint}`: {pct:.0} % of its effort's variance is above the decimate filter's pass band: \
                 the sampled loop rings (its gains are too high for the joint's inertia at this rate), \
                 and its estimates are not to be trusted"
            )
        },
    )
}

/// The share of a joint's effort that, left unexplained by LS, is warned of (issue 33 names
/// 20 %): above it the filters' band holds mostly noise, or the joint's terms miss a force.
pub const MAX_UNEXPLAINED_SHARE: f64 = 0.2;

/// Each joint whose effort LS leaves more than [`MAX_UNEXPLAINED_SHARE`] of unexplained.
fn unexplained_warnings(robot: &RobotDescription, estimate: &RobotEstimate) -> Vec<RobotWarning> {
    joints_above(
        robot,
        &estimate.joint_unexplained,
        MAX_UNEXPLAINED_SHARE,
        "effort_unexplained",
        |joint, pct| {
            format!(
                "joint `{joint}`: the model leaves {pct:.0} % of its effort unexplained (‖residual‖/‖effort‖ on its rows): \
                 above a slow motion the filters' band may hold mostly noise (try a lower fq and fp), or its terms \
                 miss a force (an offset, a Coulomb law by direction, a spring); its estimates are not to be trusted"
            )
        },
    )
}

/// A method's own warnings: its simulation floored the estimate's inertia matrix (IV, AIV,
/// DIDIM), or a joint's residual is not white while the method's σ assume it is (LS, IV,
/// DIDIM: Ljung–Box p below [`WHITENESS_P_LIMIT`]; not with the lag-window covariance).
pub fn method_warnings(
    robot: &RobotDescription,
    method: Method,
    estimate: &RobotEstimate,
) -> Vec<RobotWarning> {
    let title = method.title();
    let mut out = implausible_warnings(robot, method, estimate);
    if estimate.inertia_floored > 0 {
        out.push(RobotWarning {
            code: "inertia_floored",
            joint: String::new(),
            message: format!(
                "{title}: at this estimate the inertia matrix is not positive definite in {} periods of \
                 its simulation (floored there): the estimate is not a physical robot's",
                estimate.inertia_floored
            ),
        });
    }
    // AIV's σ account for the colour through its noise models, the lag window's for
    // every method through the residual's autocorrelation.
    if method == Method::Aiv || estimate.covariance == CovarianceForm::LagWindow {
        return out;
    }
    for (joint, p) in robot
        .model
        .chain
        .joints
        .iter()
        .zip(&estimate.joint_whiteness_p)
    {
        if let Some(p) = p.filter(|p| *p < WHITENESS_P_LIMIT) {
            out.push(RobotWarning {
                code: "not_white",
                joint: joint.name.clone(),
                message: format!(
                    "{title}, joint `{}`: the residual is not white (Ljung–Box p {}): the σ assume white \
                     noise and understate the uncertainty; AIV's account for it",
                    joint.name,
                    crate::number_format::p_value_text(Some(p))
                ),
            });
        }
    }
    out
}
