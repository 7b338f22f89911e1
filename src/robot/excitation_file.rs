//! The trajectory a robot runs, as a file: written by `idim robot excite --out`, read by
//! `idim simulate --robot … --excitation FILE` and `idim montecarlo --robot … --excitation
//! FILE`.
//!
//! CSV, `#` comment lines first (the command, the design, each joint's Fourier
//! coefficients), then a header `t, qg_<joint>…, dqg_<joint>…, ddqg_<joint>…` (positions,
//! velocities and accelerations of the reference, chain order) and one row per sample at
//! the controller's rate. A reader takes `t` and the `qg_` columns (a file another tool
//! wrote may leave the derivatives out); `t` must start at 0 and step by the simulator's
//! period.

use std::path::Path;

use super::excitation_design::FourierTrajectory;
use crate::error::{Error, Result};

/// The file's text: `samples` samples at `ts` of `trajectory`, joints named `joints`,
/// `header` written as comment lines before each joint's coefficients.
pub fn trajectory_csv(
    trajectory: &FourierTrajectory,
    joints: &[String],
    ts: f64,
    samples: usize,
    header: &[String],
) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    for line in header {
        let _ = writeln!(out, "# {line}");
    }
    let _ = writeln!(
        out,
        "# Fourier series at {} Hz: q(t) = centre + Σₗ (a_l/(ω l)) sin(ω l t) − (b_l/(ω l)) (cos(ω l t) − 1), ω = 2π·{}",
        trajectory.frequency, trajectory.frequency
    );
    for (name, series) in joints.iter().zip(&trajectory.joints) {
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            out,
            "# {name}: centre = {:e}, a = [{}], b = [{}]",
            series.centre,
            list(&series.a),
            list(&series.b)
        );
    }
    let names: Vec<String> = std::iter::once("t".to_string())
        .chain(
            ["qg_", "dqg_", "ddqg_"]
                .iter()
                .flat_map(|prefix| joints.iter().map(move |j| format!("{prefix}{j}"))),
        )
        .collect();
    let _ = writeln!(out, "{}", names.join(","));
    let motion = trajectory.sampled(ts, samples);
    for k in 0..samples {
        let _ = write!(out, "{}", k as f64 * ts);
        for series in motion.iter() {
            for joint in series {
                let _ = write!(out, ",{}", joint[k]);
            }
        }
        out.push('\n');
    }
    out
}

/// The reference of every joint of `joints` in the file at `path` (its `qg_<joint>`
/// columns), checked to be sampled at `ts` from t = 0.
pub fn read_reference(path: &Path, joints: &[String], ts: f64) -> Result<Vec<Vec<f64>>> {
    let error = |what: String| Error::Data {
        path: path.to_path_buf(),
        what,
    };
    let bytes = crate::dataset::read_bounded(path)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        error(format!(
            "not UTF-8 text at byte {} (expected the CSV of a trajectory)",
            e.utf8_error().valid_up_to()
        ))
    })?;
    let wanted: Vec<String> = std::iter::once("t".to_string())
        .chain(joints.iter().map(|j| format!("qg_{j}")))
        .collect();
    let mut table = crate::csv_table::read_numeric_table(
        &text,
        |name| wanted.iter().any(|w| w == name),
        |names| match wanted.iter().find(|w| !names.contains(w)) {
            Some(missing) => Err(format!(
                "no column `{missing}` (a trajectory has t and qg_<joint> for each of {})",
                joints.join(", ")
            )),
            None => Ok(()),
        },
        crate::csv_table::Numbers::Finite,
    )
    .map_err(error)?;
    let t = table.take("t").expect("checked in the header");
    check_time(&t, &table.line_numbers, ts).map_err(error)?;
    Ok(joints
        .iter()
        .map(|j| {
            table
                .take(&format!("qg_{j}"))
                .expect("checked in the header")
        })
        .collect())
}

/// `t` (read from the lines `lines`) starts at 0 and steps by `ts` (to a part in 10⁶ of a
/// step), at least 4 samples.
fn check_time(t: &[f64], lines: &[usize], ts: f64) -> Result<(), String> {
    if t.len() < 4 {
        return Err(format!(
            "{} samples: a trajectory needs at least 4",
            t.len()
        ));
    }
    let tolerance = 1e-6 * ts;
    if let Some(k) =
        (0..t.len()).find(|&k| (t[k] - k as f64 * ts).abs() > tolerance.max(1e-9 * t[k].abs()))
    {
        return Err(format!(
            "line {}: t is {}, expected {} (a trajectory starts at 0 and steps by the simulator's period, {} s)",
            lines[k],
            t[k],
            k as f64 * ts,
            ts
        ));
    }
    Ok(())
}
