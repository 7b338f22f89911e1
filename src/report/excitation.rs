//! The report of `idim robot excite`: the designed motion's criterion and condition number
//! against the default excitation's, each joint's use of its limits, the Fourier
//! coefficients, and the predicted σ of every base parameter, as a table and as JSON.

use std::fmt::Write as _;

use serde::Serialize;

use super::format::significant;
use super::format::write_aligned;
use crate::robot::RobotDescription;
use crate::robot::excitation_design::Design;
use crate::robot::excitation_prediction::Prediction;

/// What the command found, for its report.
pub struct DesignOutcome<'a> {
    pub robot: &'a RobotDescription,
    pub design: &'a Design,
    pub prediction: &'a Prediction,
    /// The designed reference's base-regressor condition number over the record, and the
    /// project's default Fourier excitation's (seed 1), both as `simulate` reports it.
    pub condition: f64,
    pub default_condition: f64,
    /// The relative σ every base parameter should reach.
    pub target: f64,
    pub starts: usize,
    pub iterations: usize,
    pub seed: u64,
    /// The filters the prediction's rows are made with, as a person reads them.
    pub filters: String,
    /// Where the rows' noise was taken from.
    pub noise: String,
}

#[derive(Serialize)]
struct LimitRow {
    joint: String,
    lower: f64,
    upper: f64,
    position_margin: f64,
    speed_use: Option<f64>,
    acceleration_use: Option<f64>,
    effort_use: Option<f64>,
}

#[derive(Serialize)]
struct Coefficients {
    joint: String,
    centre: f64,
    a: Vec<f64>,
    b: Vec<f64>,
}

#[derive(Serialize)]
struct PredictedParameter {
    name: String,
    value: f64,
    std: f64,
    /// None where the value is zero (σ is then the only measure).
    relative: Option<f64>,
}

#[derive(Serialize)]
struct PredictionReport {
    duration_s: f64,
    noise: String,
    filters: String,
    joint_sd: Vec<f64>,
    rows: Vec<usize>,
    parameters: Vec<PredictedParameter>,
    target: f64,
    poorly_determined: Vec<String>,
    duration_for_target_s: f64,
}

#[derive(Serialize)]
struct DesignReport {
    robot: String,
    criterion: &'static str,
    frequency_hz: f64,
    harmonics: usize,
    starts: usize,
    iterations: usize,
    seed: u64,
    criterion_value: f64,
    start_values: Vec<f64>,
    best_start: usize,
    condition: f64,
    default_condition: f64,
    effort_shrink: f64,
    limits: Vec<LimitRow>,
    coefficients: Vec<Coefficients>,
    prediction: PredictionReport,
}

fn report(o: &DesignOutcome) -> DesignReport {
    let joints = o.robot.model.chain.joint_names();
    let trajectory = &o.design.trajectory;
    let relative = o.prediction.relative();
    DesignReport {
        robot: o.robot.path.display().to_string(),
        criterion: o.design.criterion.name(),
        frequency_hz: trajectory.frequency,
        harmonics: trajectory.joints.first().map_or(0, |s| s.a.len()),
        starts: o.starts,
        iterations: o.iterations,
        seed: o.seed,
        criterion_value: o.design.value,
        start_values: o.design.start_values.clone(),
        best_start: o.design.best_start + 1,
        condition: o.condition,
        default_condition: o.default_condition,
        effort_shrink: o.design.effort_shrink,
        limits: joints
            .iter()
            .zip(&o.robot.limits)
            .zip(&o.design.limit_use)
            .map(|((joint, l), u)| LimitRow {
                joint: joint.clone(),
                lower: l.lower,
                upper: l.upper,
                position_margin: u.position_margin,
                speed_use: u.speed,
                acceleration_use: u.acceleration,
                effort_use: u.effort,
            })
            .collect(),
        coefficients: joints
            .iter()
            .zip(&trajectory.joints)
            .map(|(joint, s)| Coefficients {
                joint: joint.clone(),
                centre: s.centre,
                a: s.a.clone(),
                b: s.b.clone(),
            })
            .collect(),
        prediction: PredictionReport {
            duration_s: o.prediction.duration,
            noise: o.noise.clone(),
            filters: o.filters.clone(),
            joint_sd: o.prediction.joint_sd.clone(),
            rows: o.prediction.rows.clone(),
            parameters: (0..o.prediction.names.len())
                .map(|i| PredictedParameter {
                    name: o.prediction.names[i].clone(),
                    value: o.prediction.nominal[i],
                    std: o.prediction.std[i],
                    relative: relative[i],
                })
                .collect(),
            target: o.target,
            poorly_determined: o
                .prediction
                .names
                .iter()
                .zip(&relative)
                .filter(|(_, r)| r.is_some_and(|r| !(r <= o.target)))
                .map(|(n, _)| n.clone())
                .collect(),
            duration_for_target_s: o.prediction.duration_for(o.target),
        },
    }
}

/// The filters a prediction's rows are made with, as a person reads them.
pub fn filters_text(settings: &crate::robot::identify::RobotSettings) -> String {
    format!(
        "fq {} Hz, nd {}{}",
        settings.fq,
        settings.nd,
        if settings.low_speed > 0.0 {
            format!(", rows below {} of top speed left out", settings.low_speed)
        } else {
            String::new()
        }
    )
}

/// The report as JSON.
pub fn design_json(outcome: &DesignOutcome) -> String {
    super::pretty_json(&report(outcome))
}

/// The report as text tables.
pub fn design_table(outcome: &DesignOutcome) -> String {
    let r = report(outcome);
    let mut out = String::new();
    design_head(&mut out, &r);
    limits_table(&mut out, &r, outcome.robot);
    prediction_table(&mut out, &r.prediction);
    out
}

fn design_head(out: &mut String, r: &DesignReport) {
    let _ = writeln!(
        out,
        "excitation of {}: Fourier {} Hz × {} harmonics, criterion {}, {} start{} of {} L-BFGS iterations, seed {}",
        r.robot,
        r.frequency_hz,
        r.harmonics,
        r.criterion,
        r.starts,
        if r.starts == 1 { "" } else { "s" },
        r.iterations,
        r.seed
    );
    let values: Vec<String> = r.start_values.iter().map(|v| significant(*v, 4)).collect();
    let _ = writeln!(
        out,
        "  each start's {} on the design grid: {} (kept: start {})",
        r.criterion,
        values.join(", "),
        r.best_start
    );
    let _ = writeln!(
        out,
        "  condition number of the base regressor: {} (the default Fourier excitation, seed 1: {})",
        significant(r.condition, 4),
        significant(r.default_condition, 4)
    );
    if r.effort_shrink < 1.0 {
        let _ = writeln!(
            out,
            "  shrunk to {:.1} % of its amplitude to hold the effort limits at 1 kHz",
            100.0 * r.effort_shrink
        );
    }
}

fn limits_table(out: &mut String, r: &DesignReport, robot: &RobotDescription) {
    let _ = writeln!(
        out,
        "\nlimits, checked at 1 kHz over one period (share of each limit used; — where none is given):"
    );
    let share = |v: Option<f64>| v.map_or("—".to_string(), |s| format!("{:.0} %", 100.0 * s));
    let mut rows = vec![
        [
            "joint",
            "range",
            "closest",
            "speed",
            "acceleration",
            "effort",
        ]
        .map(String::from)
        .to_vec(),
    ];
    for (row, joint) in r.limits.iter().zip(&robot.model.chain.joints) {
        let unit = joint.kind.position_unit();
        rows.push(vec![
            row.joint.clone(),
            format!(
                "[{}, {}] {unit}",
                significant(row.lower, 4),
                significant(row.upper, 4)
            ),
            format!("{} {unit}", significant(row.position_margin, 3)),
            share(row.speed_use),
            share(row.acceleration_use),
            share(row.effort_use),
        ]);
    }
    write_aligned(out, &rows, "  ");
}

fn prediction_table(out: &mut String, p: &PredictionReport) {
    let sd: Vec<String> = p.joint_sd.iter().map(|s| significant(*s, 3)).collect();
    let _ = writeln!(
        out,
        "\npredicted σ of LS on a {} s record ({}; {}; rows' σ per joint {})",
        significant(p.duration_s, 4),
        p.filters,
        p.noise,
        sd.join(", ")
    );
    let mut rows = vec![
        ["parameter", "value", "σ", "σ/|value|"]
            .map(String::from)
            .to_vec(),
    ];
    for q in &p.parameters {
        rows.push(vec![
            q.name.clone(),
            significant(q.value, 5),
            significant(q.std, 3),
            q.relative.map_or("— (value 0)".to_string(), |r| {
                format!("{} %", significant(100.0 * r, 3))
            }),
        ]);
    }
    write_aligned(out, &rows, "  ");
    let target = format!("{} %", significant(100.0 * p.target, 3));
    let zero = p.parameters.iter().filter(|q| q.relative.is_none()).count();
    if zero > 0 {
        let _ = writeln!(
            out,
            "{zero} base parameter{} valued 0 by the description: no relative σ (their σ is absolute)",
            if zero == 1 { " is" } else { "s are" }
        );
    }
    if p.poorly_determined.is_empty() {
        let _ = writeln!(
            out,
            "every base parameter with a value has a σ below {target} of it"
        );
    } else {
        let _ = writeln!(
            out,
            "above {target}: {} ({} of {}); every one below it needs a record of about {} s",
            p.poorly_determined.join(", "),
            p.poorly_determined.len(),
            p.parameters.len(),
            significant(p.duration_for_target_s, 3)
        );
    }
}
