//! `idim robot describe`: a robot's chain, its standard parameters as the URDF gives them,
//! and its base parameters with their definitions and the URDF's values of them.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use rayon::prelude::*;
use serde::Serialize;

use super::format::write_aligned;
use crate::choice::Choice;
use crate::estimation::{ArModel, CovarianceForm, StopReason};
use crate::method::Method;
use crate::model::terms_text;
use crate::montecarlo::ParameterSummary;
use crate::robot::band::MotionBand;
use crate::robot::consistent::ConsistentEstimate;
use crate::robot::identify::RobotEstimate;
use crate::robot::montecarlo::RobotMcSummary;
use crate::robot::nearest_physical::{PhysicalDistance, physical_distance};
use crate::robot::validate::RobotValidation;
use crate::robot::verdict::{Candidate, robot_verdict};
use crate::robot::{BaseParameters, JointKind, RobotDescription};
use crate::simulation::law_text;

#[derive(Serialize)]
struct JointReport<'a> {
    name: &'a str,
    #[serde(rename = "type")]
    kind: &'static str,
    parent: Option<&'a str>,
    axis: [f64; 3],
    limits: Option<[f64; 2]>,
    terms: String,
    controller: ControllerReport,
}

#[derive(Serialize)]
struct ControllerReport {
    law: String,
    kp: Option<f64>,
    kv: Option<f64>,
    gtau: Option<f64>,
    umax: Option<f64>,
}

#[derive(Serialize)]
struct ParameterReport {
    name: String,
    unit: String,
    value: f64,
}

#[derive(Serialize)]
struct BaseReport {
    name: String,
    value: f64,
    definition: BTreeMap<String, f64>,
}

#[derive(Serialize)]
struct DescribeReport<'a> {
    robot: &'a str,
    description: String,
    urdf: String,
    gravity: [f64; 3],
    joints: Vec<JointReport<'a>>,
    standard_parameters: Vec<ParameterReport>,
    base_parameters: Vec<BaseReport>,
    base_rank: usize,
    base_tolerance: f64,
    /// The smallest |Rii| kept and the largest left out, relative to the largest.
    base_smallest_kept: f64,
    base_largest_left_out: f64,
    base_rows: usize,
}

fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

fn report<'a>(robot: &'a RobotDescription, base: &BaseParameters) -> DescribeReport<'a> {
    let chain = &robot.model.chain;
    let joints = chain
        .joints
        .iter()
        .zip(&robot.joints)
        .map(|(j, d)| JointReport {
            name: &j.name,
            kind: kind_name(j.kind),
            parent: j.parent.map(|p| chain.joints[p].name.as_str()),
            axis: [j.axis.x, j.axis.y, j.axis.z],
            limits: j.limits.map(|(lo, hi)| [lo, hi]),
            terms: terms_text(&d.terms),
            controller: ControllerReport {
                law: law_text(&d.law),
                kp: d.kp,
                kv: d.kv,
                gtau: d.gtau,
                umax: d.umax,
            },
        })
        .collect();
    let values = robot.model.urdf_parameters();
    let standard_parameters = robot
        .model
        .parameter_names()
        .into_iter()
        .zip(robot.model.parameter_units())
        .zip(&values)
        .map(|((name, unit), &value)| ParameterReport { name, unit, value })
        .collect();
    let base_values = base.values(&values);
    let base_parameters = base
        .parameters
        .iter()
        .zip(base_values)
        .map(|(p, value)| BaseReport {
            name: p.name.clone(),
            value,
            definition: p
                .terms
                .iter()
                .map(|&(i, c)| (base.standard_names[i].clone(), c))
                .collect(),
        })
        .collect();
    let g = chain.gravity;
    DescribeReport {
        robot: &chain.name,
        description: robot.path.display().to_string(),
        urdf: robot.urdf.display().to_string(),
        gravity: [g.x, g.y, g.z],
        joints,
        standard_parameters,
        base_parameters,
        base_rank: base.rank(),
        base_tolerance: base.tolerance,
        base_smallest_kept: base.smallest_kept,
        base_largest_left_out: base.largest_left_out,
        base_rows: base.rows,
    }
}

/// The description as JSON (stable key order).
pub fn describe_json(robot: &RobotDescription, base: &BaseParameters) -> String {
    super::pretty_json(&report(robot, base))
}

/// The description as text tables.
pub fn describe_table(robot: &RobotDescription, base: &BaseParameters) -> String {
    let r = report(robot, base);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "robot {} ({}, from {}), {} moving joint{}, gravity {:?} m/s²\n",
        r.robot,
        r.urdf,
        r.description,
        r.joints.len(),
        if r.joints.len() == 1 { "" } else { "s" },
        r.gravity
    );
    joints_table(&mut out, &r.joints);
    record_layout_text(&mut out, robot);
    transmission_text(&mut out, robot);
    let _ = writeln!(
        out,
        "\nstandard parameters: {} (the URDF's bodies; the joints' terms are 0 until identified)\n",
        r.standard_parameters.len()
    );
    let width = name_width(r.standard_parameters.iter().map(|p| p.name.as_str()));
    for p in &r.standard_parameters {
        let _ = writeln!(
            out,
            "{:<width$}  {:>13}  {}",
            p.name,
            number(p.value),
            p.unit
        );
    }
    let _ = writeln!(
        out,
        "\nbase parameters: {} of {} (QR with column pivoting of the regressor at {} random states, {} rows; |Rii| > {:.2e}, √ε of the largest; the smallest kept is {:.1e} of it, the largest left out {:.1e})\n",
        r.base_rank,
        r.standard_parameters.len(),
        r.base_rows / r.joints.len().max(1),
        r.base_rows,
        r.base_tolerance,
        r.base_smallest_kept,
        r.base_largest_left_out
    );
    if !robot.model.preferred_leading.is_empty() {
        let names = robot.model.parameter_names();
        let asked: Vec<&str> = robot
            .model
            .preferred_leading
            .iter()
            .map(|&i| names[i].as_str())
            .collect();
        let _ = writeln!(
            out,
            "leading first, as the description's [base] asks: {}\n",
            asked.join(", ")
        );
    }
    let width = name_width(r.base_parameters.iter().map(|p| p.name.as_str()));
    for (p, definition) in r.base_parameters.iter().zip(&base.parameters) {
        let _ = writeln!(
            out,
            "{:<width$}  {:>13}  = {}",
            p.name,
            number(p.value),
            base.definition_text(definition)
        );
    }
    out
}

/// Where the description reads each signal from, when it names the record's files.
use crate::number_format::number_text;

/// `table` with the line of the filters chosen from the motion after its title.
fn with_band_line(table: String, band: Option<&MotionBand>) -> String {
    let Some(band) = band else {
        return table;
    };
    match table.split_once('\n') {
        Some((title, rest)) => format!("{title}\n{}\n{rest}", band.describe()),
        None => format!("{table}\n{}\n", band.describe()),
    }
}

fn record_layout_text(out: &mut String, robot: &RobotDescription) {
    let Some(layout) = &robot.record_layout else {
        return;
    };
    let _ = writeln!(
        out,
        "\nrecord: read from its own files (the description's [record]):"
    );
    for file in layout.files() {
        let read: Vec<String> = layout
            .columns
            .iter()
            .filter(|c| c.file.as_deref() == file)
            .map(|c| {
                let column = match (c.per_sample, c.by_position) {
                    (Some(k), _) => format!("value {} of each {k} (one a line)", c.column),
                    (None, true) => format!("column {}", c.column),
                    (None, false) => c.column.clone(),
                };
                match c.scale {
                    1.0 => format!("{} ← {column}", c.name),
                    scale => format!("{} ← {column} × {}", c.name, number_text(scale)),
                }
            })
            .collect();
        let _ = writeln!(
            out,
            "  {}: {}",
            file.unwrap_or("the data file given"),
            read.join(", ")
        );
    }
    if let Some(rate) = robot.record_rate {
        let _ = writeln!(
            out,
            "  time: no column, sample k at k / {} Hz",
            number_text(rate)
        );
    }
}

/// A motor-side record's transmission: the matrix, the offsets, and the coupled motors.
fn transmission_text(out: &mut String, robot: &RobotDescription) {
    let Some(t) = &robot.transmission else {
        return;
    };
    let joints = robot.model.chain.joint_names();
    let _ = writeln!(
        out,
        "\nmotor side: joint angles = R⁻¹ · motor angles + offset, joint efforts = Rᵀ · motor efforts{}",
        if t.is_coupled() {
            " (a coupled transmission)"
        } else {
            ""
        }
    );
    let mut rows = vec![
        std::iter::once("R (motor \\ joint)".to_string())
            .chain(joints.iter().cloned())
            .collect::<Vec<_>>(),
    ];
    for (m, joint) in joints.iter().enumerate() {
        rows.push(
            std::iter::once(joint.clone())
                .chain((0..joints.len()).map(|j| number_text(t.matrix()[(m, j)])))
                .collect(),
        );
    }
    rows.push(
        std::iter::once("offset".to_string())
            .chain(t.offset().iter().map(|o| number(*o)))
            .collect(),
    );
    write_aligned(out, &rows, "  ");
    for motor in &robot.model.motor_terms {
        let velocity: Vec<String> = motor
            .weights
            .iter()
            .map(|&(j, w)| format!("{}·q̇({})", number_text(w), joints[j]))
            .collect();
        let terms: Vec<&str> = motor.terms.iter().map(|t| t.name()).collect();
        let _ = writeln!(
            out,
            "  motor of {}: {} on its velocity {} (parameters named with an m: Iam, Fvm, Fcm)",
            joints[motor.joint],
            terms.join(" + "),
            velocity.join(" + ")
        );
    }
}

fn joints_table(out: &mut String, joints: &[JointReport<'_>]) {
    let rows: Vec<[String; 6]> = joints
        .iter()
        .map(|j| {
            let axis = format!(
                "[{}, {}, {}]",
                short(j.axis[0]),
                short(j.axis[1]),
                short(j.axis[2])
            );
            let limits = j
                .limits
                .map(|[lo, hi]| format!("{} … {}", short(lo), short(hi)))
                .unwrap_or_else(|| "none".into());
            let c = &j.controller;
            let gains: String = [
                ("kp", c.kp),
                ("kv", c.kv),
                ("gtau", c.gtau),
                ("umax", c.umax),
            ]
            .iter()
            .filter_map(|(k, v)| v.map(|v| format!(" {k} {}", short(v))))
            .collect();
            let parent = j.parent.unwrap_or("(base)").to_string();
            let controller = format!("{}; {}{gains}", j.terms, c.law);
            [
                j.name.to_string(),
                j.kind.to_string(),
                parent,
                axis,
                limits,
                controller,
            ]
        })
        .collect();
    let header = [
        "joint",
        "type",
        "parent",
        "axis",
        "limits",
        "terms; controller",
    ]
    .map(String::from);
    let table: Vec<Vec<String>> = std::iter::once(header)
        .chain(rows)
        .map(|r| r.to_vec())
        .collect();
    write_aligned(out, &table, "");
}

fn name_width<'a>(names: impl Iterator<Item = &'a str>) -> usize {
    names.map(|n| n.chars().count()).max().unwrap_or(0)
}

/// Six significant digits, fixed where that reads (1e-3 ≤ |v| < 1e4), else exponent.
fn number(v: f64) -> String {
    let magnitude = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&magnitude) {
        let decimals = (5 - magnitude.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.5e}")
    }
}

fn short(v: f64) -> String {
    crate::number_format::number_text((v * 1e6).round() / 1e6)
}

/// One method's result on a robot, for the report.
#[derive(Debug, Clone, Copy)]
pub struct RobotResult<'a> {
    pub method: &'static str,
    pub estimate: &'a RobotEstimate,
    /// An iterative method's iterations and why it stopped.
    pub iterations: Option<(usize, &'a StopReason)>,
    /// AIV's noise model of each joint's residual.
    pub noise_models: Option<&'a [ArModel]>,
}

#[derive(Serialize)]
struct EstimateParameter<'a> {
    name: &'a str,
    value: f64,
    std: f64,
    relative_std_pct: f64,
}

#[derive(Serialize)]
struct JointFit<'a> {
    joint: &'a str,
    residual_std: f64,
    rows: usize,
    /// The share of the joint's effort the estimate leaves unexplained on its rows,
    /// ‖y − Wθ‖/‖y‖.
    effort_unexplained: f64,
    /// The share of the joint's effort variance above the decimate filter's pass band.
    effort_above_passband: f64,
    /// Ljung–Box p-value of the residual (whitened for AIV) on the rows solved on.
    ljung_box_p: Option<f64>,
    /// AIV's AR order of the joint's noise model.
    ar_order: Option<usize>,
}

#[derive(Serialize)]
struct MethodReport<'a> {
    method: &'static str,
    base_parameters: Vec<EstimateParameter<'a>>,
    joints: Vec<JointFit<'a>>,
    condition_number: f64,
    iterations: Option<usize>,
    converged: Option<bool>,
    /// Why it stopped, for the table (the JSON says `converged`).
    #[serde(skip)]
    stop: Option<&'a StopReason>,
    /// Periods of the last instruments' simulation whose inertia matrix was floored.
    inertia_floored: usize,
    /// How `std` was computed from the residual: `lag-window` (a robot's default) or `white`.
    covariance: &'static str,
    /// The base parameters' covariance, row by row in `base_parameters`' order.
    covariance_matrix: &'a [Vec<f64>],
    /// How far the estimate is from every physical robot.
    physical: PhysicalReport<'a>,
}

/// The estimate's distance to the nearest physical robot
/// ([`crate::robot::nearest_physical`]): links of positive semidefinite pseudo-inertia,
/// armature and friction ≥ 0.
#[derive(Serialize)]
struct PhysicalReport<'a> {
    /// √((Kφ − θ)ᵀ C⁻¹ (Kφ − θ)) at the nearest physical standard parameters φ: 0 when a
    /// physical robot gives the estimate itself.
    distance_sigmas: f64,
    /// At most the chance that a physical robot's estimate is this far (a χ² bound over
    /// the constraints' dimensions).
    p_value: f64,
    /// When the distance is above 3 σ, each joint with the distance left when its link and
    /// terms are not constrained.
    joints: Vec<JointDistance<'a>>,
}

#[derive(Serialize)]
struct JointDistance<'a> {
    joint: &'a str,
    distance_without_its_constraints_sigmas: f64,
}

#[derive(Serialize)]
struct BaseDefinition<'a> {
    name: &'a str,
    /// The reported method's estimate (the verdict's, else the first method's) and σ.
    value: f64,
    std: f64,
    relative_std_pct: f64,
    /// Which method `value` is.
    method: &'static str,
    urdf_value: f64,
    definition: BTreeMap<String, f64>,
}

/// How well the data's excitation separates the base parameters.
#[derive(Serialize)]
struct ExcitationReport<'a> {
    /// The condition number of LS's weighted regressor with unit-norm columns.
    scaled_condition_number: f64,
    /// The base parameters of its worst determined direction.
    worst_determined: &'a [String],
}

#[derive(Serialize)]
struct EstimateReport<'a> {
    data: &'a str,
    robot: &'a str,
    /// The filters chosen from the record's motion, when the user chose none.
    #[serde(skip_serializing_if = "Option::is_none")]
    filters_from_motion: Option<&'a MotionBand>,
    warnings: Vec<crate::robot::warnings::RobotWarning>,
    /// The method to report and why (none when no method could be recommended).
    verdict: Option<VerdictReport>,
    excitation: Option<ExcitationReport<'a>>,
    base_parameters: Vec<BaseDefinition<'a>>,
    results: Vec<MethodReport<'a>>,
    /// The physically consistent LS estimate (`--consistent`).
    #[serde(skip_serializing_if = "Option::is_none")]
    consistent: Option<super::consistent::ConsistentReport<'a>>,
}

/// The physically consistent estimate and the LS estimate it is nearest, when asked.
pub type ConsistentOfLs<'a> = Option<(&'a RobotEstimate, &'a ConsistentEstimate)>;

#[derive(Serialize)]
struct VerdictReport {
    report: &'static str,
    why: String,
    /// Per joint, AIV's largest gap to IV (empty unless both converged).
    joints: Vec<JointGapReport>,
}

#[derive(Serialize)]
struct JointGapReport {
    joint: String,
    parameter: String,
    gap_sigmas: f64,
    disagrees: bool,
}

/// The verdict over `results` ([`robot_verdict`]).
/// The results as the verdict sees them.
fn candidates_of<'a>(robot: &RobotDescription, results: &[RobotResult<'a>]) -> Vec<Candidate<'a>> {
    results
        .iter()
        .filter_map(|r| {
            let method = Method::EVERY.into_iter().find(|m| m.key() == r.method)?;
            Some(Candidate {
                method,
                estimate: r.estimate,
                converged: r.iterations.map(|(_, stop)| *stop == StopReason::Converged),
                implausible: !crate::robot::warnings::implausible_warnings(
                    robot, method, r.estimate,
                )
                .is_empty(),
            })
        })
        .collect()
}

fn verdict_of(candidates: &[Candidate<'_>]) -> Option<VerdictReport> {
    robot_verdict(candidates).map(|v| VerdictReport {
        report: v.method.key(),
        why: v.why,
        joints: v
            .joints
            .into_iter()
            .map(|j| JointGapReport {
                joint: j.joint,
                parameter: j.parameter,
                gap_sigmas: j.sigmas,
                disagrees: j.disagrees,
            })
            .collect(),
    })
}

fn method_report<'a>(
    robot: &'a RobotDescription,
    result: &RobotResult<'a>,
    physical: &PhysicalDistance,
) -> MethodReport<'a> {
    let e = result.estimate;
    MethodReport {
        physical: physical_report(robot, physical),
        covariance_matrix: &e.covariance_matrix,
        method: result.method,
        base_parameters: parameters_of(e),
        joints: robot
            .model
            .chain
            .joints
            .iter()
            .zip(&e.joint_sigma)
            .zip(&e.joint_rows)
            .zip(&e.effort_above_passband)
            .enumerate()
            .map(
                |(k, (((j, &residual_std), &rows), &effort_above_passband))| JointFit {
                    joint: &j.name,
                    residual_std,
                    rows,
                    effort_unexplained: e.joint_unexplained.get(k).copied().unwrap_or(f64::NAN),
                    effort_above_passband,
                    ljung_box_p: e.joint_whiteness_p.get(k).copied().flatten(),
                    // None too when AIV stopped before fitting them (its first stage).
                    ar_order: result.noise_models.and_then(|m| m.get(k)).map(|m| m.order),
                },
            )
            .collect(),
        condition_number: e.condition,
        iterations: result.iterations.map(|(n, _)| n),
        converged: result
            .iterations
            .map(|(_, stop)| *stop == StopReason::Converged),
        stop: result.iterations.map(|(_, stop)| stop),
        inertia_floored: e.inertia_floored,
        covariance: e.covariance.name(),
    }
}

/// Each base parameter's estimate and σ.
fn parameters_of(e: &RobotEstimate) -> Vec<EstimateParameter<'_>> {
    e.names
        .iter()
        .zip(&e.theta)
        .zip(&e.std)
        .map(|((name, &value), &std)| EstimateParameter {
            name,
            value,
            std,
            relative_std_pct: 100.0 * std / value.abs(),
        })
        .collect()
}

fn physical_report<'a>(robot: &'a RobotDescription, d: &PhysicalDistance) -> PhysicalReport<'a> {
    PhysicalReport {
        distance_sigmas: d.nearest.sigmas,
        p_value: d.p_value(),
        joints: robot
            .model
            .chain
            .joints
            .iter()
            .zip(&d.without_joint)
            .map(|(j, &sigmas)| JointDistance {
                joint: &j.name,
                distance_without_its_constraints_sigmas: sigmas,
            })
            .collect(),
    }
}

fn estimate_report<'a>(
    data: &'a str,
    robot: &'a RobotDescription,
    base: &'a BaseParameters,
    results: &[RobotResult<'a>],
    consistent: ConsistentOfLs<'a>,
) -> EstimateReport<'a> {
    let candidates = candidates_of(robot, results);
    let verdict = verdict_of(&candidates);
    // LS's distance is the consistent estimate's own search when one was asked.
    let physical: Vec<PhysicalDistance> = results
        .par_iter()
        .map(|r| match consistent {
            Some((ls, c)) if std::ptr::eq(r.estimate, ls) => c.distance.clone(),
            _ => physical_distance(&robot.model, base, r.estimate),
        })
        .collect();
    let reported = verdict
        .as_ref()
        .and_then(|v| results.iter().find(|r| r.method == v.report))
        .or(results.first());
    EstimateReport {
        data,
        filters_from_motion: None,
        robot: &robot.model.chain.name,
        warnings: results
            .first()
            .map(|r| crate::robot::warnings::data_warnings(robot, r.estimate))
            .unwrap_or_default()
            .into_iter()
            .chain(crate::robot::warnings::ls_bias_warning(&candidates))
            .chain(candidates.iter().flat_map(|c| {
                crate::robot::warnings::implausible_warnings(robot, c.method, c.estimate)
            }))
            .chain(results.iter().zip(&physical).filter_map(|(r, d)| {
                let method = Method::EVERY.into_iter().find(|m| m.key() == r.method)?;
                crate::robot::warnings::inconsistent_warning(robot, method, d)
            }))
            .collect(),
        verdict,
        excitation: results.first().map(|r| ExcitationReport {
            scaled_condition_number: r.estimate.scaled_condition,
            worst_determined: &r.estimate.tangled,
        }),
        base_parameters: definitions(robot, base, reported),
        consistent: consistent.map(|(ls, c)| super::consistent::consistent_report(robot, ls, c)),
        results: results
            .iter()
            .zip(&physical)
            .map(|(r, d)| method_report(robot, r, d))
            .collect(),
    }
}

/// Each base parameter's definition, URDF value and the reported method's estimate.
fn definitions<'a>(
    robot: &RobotDescription,
    base: &'a BaseParameters,
    reported: Option<&RobotResult<'_>>,
) -> Vec<BaseDefinition<'a>> {
    let urdf = base.values(&robot.model.urdf_parameters());
    base.parameters
        .iter()
        .zip(urdf)
        .enumerate()
        .map(|(k, (p, urdf_value))| {
            let (value, std) = reported.map_or((f64::NAN, f64::NAN), |r| {
                (r.estimate.theta[k], r.estimate.std[k])
            });
            BaseDefinition {
                name: &p.name,
                value,
                std,
                relative_std_pct: 100.0 * std / value.abs(),
                method: reported.map_or("", |r| r.method),
                urdf_value,
                definition: p
                    .terms
                    .iter()
                    .map(|&(i, c)| (base.standard_names[i].clone(), c))
                    .collect(),
            }
        })
        .collect()
}

/// A robot's estimates as JSON.
pub fn estimate_json(
    data: &str,
    band: Option<&MotionBand>,
    robot: &RobotDescription,
    base: &BaseParameters,
    results: &[RobotResult<'_>],
    consistent: ConsistentOfLs<'_>,
) -> String {
    let report = EstimateReport {
        filters_from_motion: band,
        ..estimate_report(data, robot, base, results, consistent)
    };
    super::pretty_json(&report)
}

/// The verdict's lines of the table: the method to report and why, and the AIV–IV gap per
/// joint when there is one.
fn write_verdict(out: &mut String, verdict: Option<&VerdictReport>) {
    match verdict {
        Some(v) => {
            let _ = writeln!(out, "report {}: {}", v.report.to_uppercase(), v.why);
            if !v.joints.is_empty() {
                let gaps: Vec<String> = v
                    .joints
                    .iter()
                    .map(|j| {
                        let mark = if j.disagrees { " (disagrees)" } else { "" };
                        format!("{} {:.1} σ on {}{mark}", j.joint, j.gap_sigmas, j.parameter)
                    })
                    .collect();
                let _ = writeln!(out, "AIV against IV per joint: {}", gaps.join(", "));
            }
            let _ = writeln!(out);
        }
        None => {
            let _ = writeln!(
                out,
                "no method to report: none of the iterative methods converged to a physical estimate\n"
            );
        }
    }
}

/// A robot's estimates as a table: each base parameter by each method with its σ, and the
/// URDF's value (the links' only: the joints' terms are not in a URDF).
pub fn estimate_table(
    data: &str,
    band: Option<&MotionBand>,
    robot: &RobotDescription,
    base: &BaseParameters,
    results: &[RobotResult<'_>],
    consistent: ConsistentOfLs<'_>,
) -> String {
    let r = estimate_report(data, robot, base, results, consistent);
    let mut out = String::new();

    let methods: Vec<String> = r.results.iter().map(|m| m.method.to_uppercase()).collect();
    let titles: Vec<String> = methods
        .iter()
        .map(|m| match m.as_str() {
            "DIDIM" => m.clone(),
            _ => format!("IDIM-{m}"),
        })
        .collect();
    let sigmas = match results.first().map(|m| m.estimate.covariance) {
        Some(form @ CovarianceForm::White) => {
            format!("; σ from {} (--covariance white)", sigma_source(form))
        }
        Some(form) => format!("; σ from {}", sigma_source(form)),
        None => String::new(),
    };
    let _ = writeln!(
        out,
        "{} of robot {} on {}: {} base parameters, each joint's rows weighted by 1/σ of its LS residual (AIV's: of its whitened residual){sigmas}\n",
        titles.join(", "),
        r.robot,
        r.data,
        r.base_parameters.len()
    );
    for w in &r.warnings {
        let _ = writeln!(out, "warning: {}\n", w.message);
    }
    write_verdict(&mut out, r.verdict.as_ref());
    let width = name_width(r.base_parameters.iter().map(|p| p.name)).max(4);
    let mut header = format!("{:<width$}", "name");
    for m in &methods {
        let _ = write!(header, "  {:>13}  {:>8}", m, "σ %");
    }
    let _ = writeln!(out, "{header}  {:>13}", "URDF");
    for (k, p) in r.base_parameters.iter().enumerate() {
        let mut line = format!("{:<width$}", p.name);
        for m in &r.results {
            let e = &m.base_parameters[k];
            let _ = write!(
                line,
                "  {:>13}  {:>8.3}",
                number(e.value),
                e.relative_std_pct
            );
        }
        let _ = writeln!(out, "{line}  {:>13}", number(p.urdf_value));
    }
    for m in &r.results {
        write_method_fit(&mut out, m);
    }
    if let Some(report) = &r.consistent {
        super::consistent::write_consistent(&mut out, report);
    }
    with_band_line(out, band)
}

/// One method's fit in the table: the condition number of the system it solved, its stop,
/// and each joint's residual σ, rows, share above the pass band and whiteness.
fn write_method_fit(out: &mut String, m: &MethodReport<'_>) {
    let stop = match (m.iterations, m.stop) {
        (Some(n), Some(StopReason::Converged)) => format!(", converged in {n} iterations"),
        (Some(n), Some(StopReason::Cycling { period })) => {
            format!(", NOT converged: cycling with period {period} after {n} iterations")
        }
        (Some(n), Some(StopReason::Diverged { iteration, why })) => format!(
            ", NOT converged: iteration {iteration} failed ({why}); its last good iterate after {n} iterations"
        ),
        (Some(n), _) => format!(", NOT converged after {n} iterations"),
        _ => String::new(),
    };
    // The systems differ, and so do their condition numbers: IV's and AIV's ZᵀW is a
    // product of two regressors, about the square of W's (1e8 beside LS's 1e4).
    let system = match m.method {
        "iv" | "aiv" => "ZᵀW (a product of two regressors: about the square of W's)",
        "didim" => "the regressor of its simulated motion",
        _ => "W",
    };
    let _ = writeln!(
        out,
        "\n{}: condition number of {system} {:.1}{stop}; each joint's residual σ (effort units), rows, the residual's share of its effort, its effort's share above the pass band, whiteness:",
        m.method.to_uppercase(),
        m.condition_number
    );
    let _ = writeln!(
        out,
        "  the nearest physical robot (links of positive semidefinite pseudo-inertia, armature and friction ≥ 0): {:.2} σ away (a physical robot's estimate is as far with p ≤ {})",
        m.physical.distance_sigmas,
        crate::number_format::p_value_text(Some(m.physical.p_value))
    );
    if m.inertia_floored > 0 {
        let _ = writeln!(
            out,
            "  warning: at this estimate the inertia matrix is not positive definite in {} of the instruments' periods (floored there): the estimate is not a physical robot's",
            m.inertia_floored
        );
    }
    for j in &m.joints {
        let noise = j
            .ar_order
            .map(|p| format!(", whitened by AR({p})"))
            .unwrap_or_default();
        let white = match j.ljung_box_p.filter(|p| p.is_finite()) {
            Some(p) => format!(
                "Ljung–Box p {}",
                crate::number_format::p_value_text(Some(p))
            ),
            None => "Ljung–Box p n/a".into(),
        };
        let _ = writeln!(
            out,
            "  {}: {} ({} rows; {:.1} % of its effort; {:.2} % above; {white}{noise})",
            j.joint,
            number(j.residual_std),
            j.rows,
            100.0 * j.effort_unexplained,
            100.0 * j.effort_above_passband
        );
    }
}

/// What a robot's σ are computed from, in the words of the reports.
fn sigma_source(form: CovarianceForm) -> &'static str {
    match form {
        CovarianceForm::White => "the residual taken as white",
        CovarianceForm::LagWindow => "each joint's residual over a lag window",
    }
}

/// What a robot Monte Carlo was run on, for its report.
#[derive(Debug, Clone, Serialize)]
pub struct RobotMcSetup {
    pub noise: String,
    pub duration_s: f64,
    /// The excitation, described ([`crate::robot::excitation::Excitation::describe`]).
    pub excitation: String,
    /// The form of the σ whose ratios are reported (`lag-window`, a robot's default, or
    /// `white`).
    pub covariance: String,
}

#[derive(Serialize)]
struct McParameter<'a> {
    name: &'a str,
    #[serde(flatten)]
    summary: &'a ParameterSummary,
    /// The empirical σ relative to the truth, %.
    relative_std_pct: f64,
}

#[derive(Serialize)]
struct McMethod<'a> {
    method: &'static str,
    used: usize,
    failures: &'a BTreeMap<String, usize>,
    base_parameters: Vec<McParameter<'a>>,
}

#[derive(Serialize)]
struct McReport<'a> {
    robot: &'a str,
    runs: usize,
    first_seed: u64,
    #[serde(flatten)]
    setup: &'a RobotMcSetup,
    methods: Vec<McMethod<'a>>,
}

fn mc_report<'a>(
    robot: &'a RobotDescription,
    summary: &'a RobotMcSummary,
    setup: &'a RobotMcSetup,
) -> McReport<'a> {
    McReport {
        robot: &robot.model.chain.name,
        runs: summary.runs,
        first_seed: summary.first_seed,
        setup,
        methods: summary
            .methods
            .iter()
            .map(|m| McMethod {
                method: m.method.key(),
                used: m.used,
                failures: &m.failures,
                base_parameters: summary
                    .names
                    .iter()
                    .zip(&m.parameters)
                    .map(|(name, p)| McParameter {
                        name,
                        summary: p,
                        relative_std_pct: 100.0 * p.emp_std / p.truth.abs(),
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// A robot Monte Carlo as JSON.
pub fn montecarlo_json(
    robot: &RobotDescription,
    summary: &RobotMcSummary,
    setup: &RobotMcSetup,
) -> String {
    super::pretty_json(&mc_report(robot, summary, setup))
}

/// A robot Monte Carlo as a table: per base parameter and method the bias of the mean, the
/// empirical relative σ and the σ ratio with its 95 % interval.
pub fn montecarlo_table(
    robot: &RobotDescription,
    summary: &RobotMcSummary,
    setup: &RobotMcSetup,
) -> String {
    let r = mc_report(robot, summary, setup);
    let mut out = mc_heading(&r, setup);
    let width = name_width(summary.names.iter().map(String::as_str)).max(4);
    let mut header = format!("{:<width$}  {:>12}", "name", "truth");
    for m in &r.methods {
        let title = m.method.to_uppercase();
        let _ = write!(
            header,
            "  {:>8}  {:>7}  {:<18}",
            format!("{title} bias"),
            "σ %",
            "ratio [95 %]"
        );
    }
    let _ = writeln!(out, "{}", header.trim_end());
    for (k, name) in summary.names.iter().enumerate() {
        let mut line = format!("{name:<width$}  {:>12}", number(summary.truth[k]));
        for m in &r.methods {
            line.push_str(&mc_cells(&m.base_parameters[k]));
        }
        let _ = writeln!(out, "{}", line.trim_end());
    }
    for m in &r.methods {
        out.push_str(&mc_runs_used(m, r.runs));
    }
    out
}

/// The table's first lines: what was run, and what its columns are.
fn mc_heading(r: &McReport<'_>, setup: &RobotMcSetup) -> String {
    let sigmas: &str = match CovarianceForm::from_name(&setup.covariance) {
        Some(form) => sigma_source(form),
        None => &setup.covariance,
    };
    format!(
        "Monte Carlo of robot {}: {} runs (noise seeds {}…{}), noise {}, {} s of the {}\n\
         per method: bias of the mean (% of the truth), σ % (the runs' spread over |truth|), and the σ ratio (mean reported σ / the runs' spread; σ from {sigmas}) with its 95 % interval\n\n",
        r.robot,
        r.runs,
        r.first_seed,
        r.first_seed + r.runs.saturating_sub(1) as u64,
        setup.noise,
        setup.duration_s,
        setup.excitation
    )
}

/// One method's cells on a parameter's line: bias, σ % and the ratio with its interval
/// (as the axis's table, `–` where there is no ratio: no converged run, one run).
fn mc_cells(p: &McParameter<'_>) -> String {
    let s = p.summary;
    let ratio = match [s.ratio, s.ratio_ci[0], s.ratio_ci[1]]
        .iter()
        .all(|v| v.is_finite())
    {
        true => format!(
            "{:.2} [{:.2}, {:.2}]",
            s.ratio, s.ratio_ci[0], s.ratio_ci[1]
        ),
        false => percent(s.ratio),
    };
    format!(
        "  {:>8}  {:>7}  {:<18}",
        percent(s.bias_pct),
        percent(p.relative_std_pct),
        ratio
    )
}

/// A method's closing line: how many runs it used, and why it left the others out.
fn mc_runs_used(m: &McMethod<'_>, runs: usize) -> String {
    let failures: Vec<String> = m
        .failures
        .iter()
        .map(|(why, n)| format!("{n} {why}"))
        .collect();
    let left_out = if failures.is_empty() {
        String::new()
    } else {
        format!("; left out: {}", failures.join(", "))
    };
    format!(
        "\n{}: {} of {runs} runs used{left_out}\n",
        m.method.to_uppercase(),
        m.used
    )
}

/// A percentage with two decimals, or – when there is none (no runs, zero truth).
fn percent(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "–".into()
    }
}

#[derive(Serialize)]
struct JointValidationReport<'a> {
    joint: &'a str,
    torque_rel_error_pct: f64,
    simulated_position_rel_error_pct: f64,
    simulated_torque_rel_error_pct: f64,
}

#[derive(Serialize)]
struct MethodValidationReport<'a> {
    method: &'static str,
    base_parameters: Vec<EstimateParameter<'a>>,
    torque_rel_error_pct: f64,
    joints: Vec<JointValidationReport<'a>>,
    inertia_floored: usize,
    /// Why the closed loop was not simulated (left out when it was).
    #[serde(skip_serializing_if = "Option::is_none")]
    not_simulated: Option<&'a str>,
    /// The distance in σ of the physical robot simulated in the estimate's place (left out
    /// when the estimate's own values were simulated).
    #[serde(skip_serializing_if = "Option::is_none")]
    simulated_physical_sigmas: Option<f64>,
}

#[derive(Serialize)]
struct ValidationReport<'a> {
    identified_on: &'a str,
    validated_on: &'a str,
    robot: &'a str,
    /// The filters chosen from the identification record's motion, when the user chose none.
    #[serde(skip_serializing_if = "Option::is_none")]
    filters_from_motion: Option<&'a MotionBand>,
    results: Vec<MethodValidationReport<'a>>,
}

fn validation_report<'a>(
    (train, test): &'a (String, String),
    robot: &'a RobotDescription,
    results: &[RobotResult<'a>],
    validations: &'a [RobotValidation],
) -> ValidationReport<'a> {
    ValidationReport {
        identified_on: train,
        validated_on: test,
        robot: &robot.model.chain.name,
        filters_from_motion: None,
        results: results
            .iter()
            .zip(validations)
            .map(|(r, v)| MethodValidationReport {
                method: r.method,
                base_parameters: parameters_of(r.estimate),
                torque_rel_error_pct: v.torque_rel_error_pct,
                joints: robot
                    .model
                    .chain
                    .joints
                    .iter()
                    .zip(&v.joints)
                    .map(|(j, e)| JointValidationReport {
                        joint: &j.name,
                        torque_rel_error_pct: e.torque_rel_error_pct,
                        simulated_position_rel_error_pct: e.simulated_position_rel_error_pct,
                        simulated_torque_rel_error_pct: e.simulated_torque_rel_error_pct,
                    })
                    .collect(),
                inertia_floored: v.inertia_floored,
                not_simulated: v.not_simulated.as_deref(),
                simulated_physical_sigmas: v.simulated_physical_sigmas,
            })
            .collect(),
    }
}

/// A robot's cross-validation as JSON.
pub fn validation_json(
    names: &(String, String),
    band: Option<&MotionBand>,
    robot: &RobotDescription,
    results: &[RobotResult<'_>],
    validations: &[RobotValidation],
) -> String {
    let report = ValidationReport {
        filters_from_motion: band,
        ..validation_report(names, robot, results, validations)
    };
    super::pretty_json(&report)
}

/// A robot's cross-validation as a table: per method and joint, the inverse model's effort
/// error and the closed-loop simulation's position and effort errors.
pub fn validation_table(
    names: &(String, String),
    band: Option<&MotionBand>,
    robot: &RobotDescription,
    results: &[RobotResult<'_>],
    validations: &[RobotValidation],
) -> String {
    let r = validation_report(names, robot, results, validations);
    let mut out = String::new();

    let _ = writeln!(
        out,
        "robot {}: identified on {}, validated on {}",
        r.robot, r.identified_on, r.validated_on
    );
    let _ = writeln!(
        out,
        "relative errors, % of the measured signal's norm: the effort the inverse model predicts from the measured motion, \
         and a closed-loop simulation of the validation experiment (its references, the described controllers)\n"
    );
    let width = name_width(robot.model.chain.joints.iter().map(|j| j.name.as_str())).max(5);
    let _ = writeln!(
        out,
        "{:<6}  {:<width$}  {:>14}  {:>20}  {:>18}",
        "method", "joint", "effort (IDM) %", "simulated position %", "simulated effort %"
    );
    for m in &r.results {
        let title = m.method.to_uppercase();
        for j in &m.joints {
            let simulated = |v: f64, digits: usize| {
                if v.is_finite() {
                    format!("{v:.digits$}")
                } else {
                    "–".into()
                }
            };
            let _ = writeln!(
                out,
                "{title:<6}  {:<width$}  {:>14.3}  {:>20}  {:>18}",
                j.joint,
                j.torque_rel_error_pct,
                simulated(j.simulated_position_rel_error_pct, 4),
                simulated(j.simulated_torque_rel_error_pct, 3)
            );
        }
        let _ = writeln!(
            out,
            "{title:<6}  {:<width$}  {:>14.3}",
            "(all)", m.torque_rel_error_pct
        );
        if let Some(sigmas) = m.simulated_physical_sigmas {
            let _ = writeln!(
                out,
                "{title}: simulated at the physical robot nearest the estimate ({sigmas:.2} σ away): the estimate's inertia matrix is not positive definite along this record"
            );
        }
        if let Some(why) = m.not_simulated {
            let _ = writeln!(out, "{title}: no closed-loop simulation: {why}");
        }
        if m.inertia_floored > 0 {
            let _ = writeln!(
                out,
                "{title}: warning: the estimate's inertia matrix is not positive definite in {} periods of the simulation (floored there)",
                m.inertia_floored
            );
        }
    }
    with_band_line(out, band)
}
