//! The physically consistent LS estimate in the robot's report (`identify --consistent`):
//! the JSON's `consistent` and the table's section, from the same report struct.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use crate::robot::consistent::ConsistentEstimate;
use crate::robot::identify::RobotEstimate;
use crate::robot::{BodyInertia, RobotDescription};

#[derive(Serialize)]
pub(crate) struct ConsistentReport<'a> {
    /// The estimate it is nearest (LS's) and how far: in LS's σ, with the χ² bound on the
    /// chance a physical robot's estimate is as far.
    nearest_to: &'static str,
    distance_sigmas: f64,
    p_value: f64,
    /// Each base parameter: the consistent value, LS's, and LS's σ (the consistent
    /// estimate's own σ are not a normal's where a constraint holds).
    base_parameters: Vec<ConsistentBase<'a>>,
    /// Each joint's link (mass, centre of mass and inertia about it, in the joint's frame)
    /// and terms.
    links: Vec<ConsistentLink<'a>>,
    /// Every standard parameter, in the model's order.
    standard_parameters: Vec<StandardValue>,
    /// Each joint's share of its effort left unexplained on LS's rows, consistent and LS's.
    joints: Vec<ConsistentJoint<'a>>,
}

#[derive(Serialize)]
struct ConsistentBase<'a> {
    name: &'a str,
    value: f64,
    ls_value: f64,
    ls_std: f64,
}

#[derive(Serialize)]
struct ConsistentLink<'a> {
    joint: &'a str,
    mass: f64,
    centre_of_mass: [f64; 3],
    /// About the centre of mass: xx, yy, zz, xy, xz, yz.
    inertia: [f64; 6],
    terms: BTreeMap<String, f64>,
}

#[derive(Serialize)]
struct StandardValue {
    name: String,
    value: f64,
}

#[derive(Serialize)]
struct ConsistentJoint<'a> {
    joint: &'a str,
    effort_unexplained: f64,
    ls_effort_unexplained: f64,
}

/// The report of `consistent`, nearest LS's estimate `ls` of `robot`.
pub(crate) fn consistent_report<'a>(
    robot: &'a RobotDescription,
    ls: &'a RobotEstimate,
    consistent: &ConsistentEstimate,
) -> ConsistentReport<'a> {
    let joints = &robot.model.chain.joints;
    ConsistentReport {
        nearest_to: "ls",
        distance_sigmas: consistent.distance.nearest.sigmas,
        p_value: consistent.distance.p_value(),
        base_parameters: ls
            .names
            .iter()
            .zip(&consistent.base)
            .zip(ls.theta.iter().zip(&ls.std))
            .map(|((name, &value), (&ls_value, &ls_std))| ConsistentBase {
                name,
                value,
                ls_value,
                ls_std,
            })
            .collect(),
        links: links(robot, &consistent.standard),
        standard_parameters: robot
            .model
            .parameter_names()
            .into_iter()
            .zip(&consistent.standard)
            .map(|(name, &value)| StandardValue { name, value })
            .collect(),
        joints: joints
            .iter()
            .zip(&consistent.joint_unexplained)
            .zip(&consistent.ls_joint_unexplained)
            .map(
                |((j, &effort_unexplained), &ls_effort_unexplained)| ConsistentJoint {
                    joint: &j.name,
                    effort_unexplained,
                    ls_effort_unexplained,
                },
            )
            .collect(),
    }
}

/// Each joint's link in its centre-of-mass form and its terms, from the standard
/// parameters `standard` laid out as the model lays them.
fn links<'a>(robot: &'a RobotDescription, standard: &[f64]) -> Vec<ConsistentLink<'a>> {
    let model = &robot.model;
    let offsets = model.parameter_offsets();
    model
        .chain
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| {
            let at = offsets[j];
            let body: [f64; 10] = standard[at..at + 10]
                .try_into()
                .expect("a body has ten parameters");
            let (mass, com, i) = BodyInertia::from_dynamic_parameters(&body).about_com();
            let columns = model.joint_columns(j);
            let terms = columns
                .iter()
                .enumerate()
                .map(|(k, c)| (c.name.clone(), standard[at + 10 + k]))
                .collect();
            ConsistentLink {
                joint: &joint.name,
                mass,
                centre_of_mass: [com.x, com.y, com.z],
                inertia: [
                    i[(0, 0)],
                    i[(1, 1)],
                    i[(2, 2)],
                    i[(0, 1)],
                    i[(0, 2)],
                    i[(1, 2)],
                ],
                terms,
            }
        })
        .collect()
}

/// The table's section of the consistent estimate.
pub(crate) fn write_consistent(out: &mut String, r: &ConsistentReport<'_>) {
    let _ = writeln!(
        out,
        "\nphysically consistent LS (--consistent): the physical robot nearest LS's estimate, {:.2} σ from it (p ≤ {}); σ are LS's. Each joint's residual share of its effort, consistent (LS):",
        r.distance_sigmas,
        crate::number_format::p_value_text(Some(r.p_value))
    );
    for j in &r.joints {
        let _ = writeln!(
            out,
            "  {}: {:.2} % ({:.2} %)",
            j.joint,
            100.0 * j.effort_unexplained,
            100.0 * j.ls_effort_unexplained
        );
    }
    let rows: Vec<Vec<String>> = std::iter::once(
        ["name", "consistent", "LS", "LS σ"]
            .map(String::from)
            .to_vec(),
    )
    .chain(r.base_parameters.iter().map(|p| {
        vec![
            p.name.to_string(),
            number(p.value),
            number(p.ls_value),
            number(p.ls_std),
        ]
    }))
    .collect();
    super::format::write_aligned(out, &rows, "  ");
    let _ = writeln!(
        out,
        "links (in each joint's frame: mass kg; centre of mass m; inertia about it, xx yy zz xy xz yz; terms):"
    );
    for l in &r.links {
        let terms: Vec<String> = l
            .terms
            .iter()
            .map(|(name, v)| format!("{name} {}", number(*v)))
            .collect();
        let _ = writeln!(
            out,
            "  {}: m {}; c ({}); I ({}){}",
            l.joint,
            number(l.mass),
            l.centre_of_mass.map(number).join(", "),
            l.inertia.map(number).join(" "),
            if terms.is_empty() {
                String::new()
            } else {
                format!("; {}", terms.join(", "))
            }
        );
    }
}

fn number(v: f64) -> String {
    crate::number_format::number_text(crate::number_format::round_to_significant(v, 5))
}
