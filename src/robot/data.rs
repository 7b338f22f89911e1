//! Data of an n-joint experiment: CSV with the columns `t`, then per moving joint
//! `q_<joint>` (measured position), `qg_<joint>` (reference) and either `tau_<joint>` (the
//! effort, N·m or N) or `vir_<joint>` (the controller output, turned into effort with the
//! description's `gtau`). The references may be left out, all of them (a measured log
//! without its controller's reference): LS needs only positions and efforts, the methods
//! that simulate the loop refuse such data by name. Lines starting with `#` are comments (the header of a simulated
//! file says how it was made). The CSV is read by the axis's reader
//! ([`crate::csv_table`]): `;` or tab, quotes, a byte-order mark and columns of other
//! names (left unread) are taken as there; a column named twice is refused.

use std::path::Path;

use super::description::RobotDescription;
use crate::error::{Error, Result};

/// The recorded series of every moving joint, in the chain's order.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotData {
    pub source: String,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    /// Each joint's reference, None when the record has none (every joint's, or none).
    pub qg: Option<Vec<Vec<f64>>>,
    /// The joints' efforts (from `tau_` columns, or `vir_` times gτ).
    pub tau: Vec<Vec<f64>>,
    /// What was done to the record to read it (repeated rows dropped, irregular time
    /// resampled), for the user; empty when it was read as it is.
    pub notes: Vec<String>,
}

/// The header must name `t` and every joint's columns, before any row is read.
fn check_header(names: &[&str], robot: &RobotDescription) -> Result<(), String> {
    let one_joint = robot.model.chain.dof() == 1;
    let has = |name: &str| {
        names.contains(&name)
            || (one_joint && one_joint_alias(name).is_some_and(|a| names.contains(&a)))
    };
    let missing = |name: &str| format!("no column `{name}`; the header has {}", names.join(", "));
    if !has("t") && robot.record_rate.is_none() {
        return Err(missing("t"));
    }
    for joint in &robot.model.chain.joints {
        let j = &joint.name;
        if !has(&format!("q_{j}")) {
            return Err(missing(&format!("q_{j}")));
        }
        if !has(&format!("tau_{j}")) && !has(&format!("vir_{j}")) {
            return Err(missing(&format!("tau_{j}` or `vir_{j}")));
        }
    }
    Ok(())
}

impl RobotData {
    pub fn samples(&self) -> usize {
        self.t.len()
    }

    /// The sampling period: the time grid's span over its intervals, as the axis's data
    /// (the first interval alone carries the clock's jitter).
    pub fn ts(&self) -> f64 {
        (self.t[self.t.len() - 1] - self.t[0]) / (self.t.len() - 1) as f64
    }

    /// Each joint's reference, or an error saying that `what` needs it and the record has
    /// none.
    pub fn reference(&self, what: &str) -> Result<&[Vec<f64>]> {
        self.qg.as_deref().ok_or_else(|| {
            Error::setting(
                "method",
                format!(
                    "{what} simulates the closed loop on the reference, and {} has no `qg_<joint>` \
                     columns: LS needs only positions and efforts (--method ls)",
                    self.source
                ),
            )
        })
    }

    /// Reads a CSV file for the joints of `robot`.
    pub fn load_csv(path: &Path, robot: &RobotDescription) -> Result<Self> {
        let bytes = crate::dataset::read_bounded(path)?;
        let text = String::from_utf8(bytes).map_err(|e| Error::Data {
            path: path.to_path_buf(),
            what: format!(
                "not UTF-8 text at byte {} (expected CSV, or a .mat file)",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Self::from_csv_text(&text, robot, &path.display().to_string()).map_err(|what| Error::Data {
            path: path.to_path_buf(),
            what,
        })
    }

    /// Reads CSV text; the error names the line, the column and what was expected.
    pub fn from_csv_text(
        text: &str,
        robot: &RobotDescription,
        source: &str,
    ) -> Result<Self, String> {
        // The columns a robot reads; any other (a label, a note, another joint's) is left
        // unread, as the axis's reader does.
        let wanted = |name: &str| {
            name == "t"
                || ["q_", "qg_", "tau_", "vir_"]
                    .iter()
                    .any(|p| name.strip_prefix(p).is_some_and(|j| !j.is_empty()))
                || (robot.model.chain.dof() == 1 && matches!(name, "qm" | "qg" | "vir"))
        };
        let table = crate::csv_table::read_numeric_table(
            text,
            wanted,
            |names| {
                if names.iter().all(|n| n.is_empty()) {
                    return Err("no header line (expected t, q_<joint>, qg_<joint>, tau_<joint> or vir_<joint>)".into());
                }
                check_header(&names.iter().map(String::as_str).collect::<Vec<_>>(), robot)
            },
            crate::csv_table::Numbers::Finite,
        )?;
        let names: Vec<&str> = table.names.iter().map(String::as_str).collect();
        let columns = table
            .columns
            .iter()
            .map(|c| c.clone().unwrap_or_default())
            .collect();
        Self::from_named_columns(&names, columns, robot, source)
    }

    /// Reads a MAT v5 file whose variables have the CSV's column names (`t`, and per joint
    /// `q_<joint>`, `qg_<joint>`, `tau_<joint>` or `vir_<joint>`), each a vector.
    pub fn load_mat(path: &Path, robot: &RobotDescription) -> Result<Self> {
        let bad = |what: String| Error::Data {
            path: path.to_path_buf(),
            what,
        };
        let bytes = crate::dataset::read_bounded(path)?;
        let variables = crate::matv5::read(&bytes).map_err(bad)?;
        let mut names = Vec::new();
        let mut columns = Vec::new();
        for v in &variables {
            let crate::matv5::Contents::Numbers(x) = &v.contents else {
                continue;
            };
            if v.dims.iter().filter(|d| **d > 1).count() > 1 {
                let dims: Vec<String> = v.dims.iter().map(|d| d.to_string()).collect();
                return Err(bad(format!(
                    "variable `{}` is a {} matrix; expected a vector",
                    v.name,
                    dims.join("×")
                )));
            }
            names.push(v.name.as_str());
            columns.push(x.clone());
        }
        Self::from_named_columns(&names, columns, robot, &path.display().to_string()).map_err(bad)
    }

    /// Reads a robot data file, CSV or MAT by its extension; or, when the description says
    /// where the signals are (`[record.q]`, …), the files it names in the folder `path` (or
    /// in the folder of the file `path`).
    pub fn load(path: &Path, robot: &RobotDescription) -> Result<Self> {
        if let Some(layout) = &robot.record_layout {
            let (names, columns) = layout.read(path)?;
            let names: Vec<&str> = names.iter().map(String::as_str).collect();
            let source = path.display().to_string();
            return Self::from_named_columns(&names, columns, robot, &source).map_err(|what| {
                Error::Data {
                    path: path.to_path_buf(),
                    what,
                }
            });
        }
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("mat") => Self::load_mat(path, robot),
            _ => Self::load_csv(path, robot),
        }
    }

    /// The data of the columns `names` hold: the robot's joints' columns picked, checked
    /// for length and time (the time made from the description's `[record] rate` when the
    /// record has no `t`).
    fn from_named_columns(
        names: &[&str],
        columns: Vec<Vec<f64>>,
        robot: &RobotDescription,
        source: &str,
    ) -> Result<Self, String> {
        let table = NamedColumns {
            names,
            columns: &columns,
            one_joint: robot.model.chain.dof() == 1,
            used: std::cell::RefCell::new(Vec::new()),
        };
        let (mut q, qg, mut tau) = table.joint_series(robot)?;
        let mut t = match (table.take("t")?, robot.record_rate) {
            (Some(t), None) => t,
            (None, Some(rate)) => (0..q[0].len()).map(|k| k as f64 / rate).collect(),
            (Some(_), Some(rate)) => {
                return Err(format!(
                    "the record has a column `t` and the description a [record] rate = {}: give one of them",
                    crate::number_format::number_text(rate)
                ));
            }
            (None, None) => return Err(table.missing("t")),
        };
        table.check_lengths(t.len())?;
        if robot.record_time == super::RecordTime::Regular {
            check_time(&t)?;
        }
        let mut qg = every_reference_or_none(&robot.model.chain.joint_names(), qg)?;
        if let Some(transmission) = &robot.transmission {
            on_joint_side(transmission, &mut q, qg.as_deref_mut(), &mut tau);
        }
        let notes = match robot.record_time {
            super::RecordTime::Regular => Vec::new(),
            super::RecordTime::Resample => on_uniform_grid(&mut t, &mut q, &mut qg, &mut tau)?,
        };
        for ((joint, q), tau) in robot.model.chain.joints.iter().zip(&q).zip(&tau) {
            check_joint_columns(&joint.name, q, tau)?;
        }
        Ok(RobotData {
            source: source.to_string(),
            t,
            q,
            qg,
            tau,
            notes,
        })
    }

    /// The record a motor-side logger writes of these joint-side data: positions,
    /// references and efforts through `transmission` the other way.
    pub fn on_motor_side(&self, transmission: &super::transmission::Transmission) -> RobotData {
        let mut data = self.clone();
        transmission.motor_positions(&mut data.q);
        if let Some(qg) = &mut data.qg {
            transmission.motor_positions(qg);
        }
        transmission.motor_efforts(&mut data.tau);
        data
    }

    /// The data as CSV, `header` lines first as comments, with `tau_` columns.
    pub fn to_csv(&self, joints: &[String], header: &[String]) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        for line in header {
            let _ = writeln!(out, "# {line}");
        }
        let mut names = vec!["t".to_string()];
        for j in joints {
            names.push(format!("q_{j}"));
            if self.qg.is_some() {
                names.push(format!("qg_{j}"));
            }
            names.push(format!("tau_{j}"));
        }
        let _ = writeln!(out, "{}", names.join(","));
        for k in 0..self.samples() {
            let _ = write!(out, "{}", self.t[k]);
            for j in 0..joints.len() {
                let _ = write!(out, ",{}", self.q[j][k]);
                if let Some(qg) = &self.qg {
                    let _ = write!(out, ",{}", qg[j][k]);
                }
                let _ = write!(out, ",{}", self.tau[j][k]);
            }
            out.push('\n');
        }
        out
    }
}

/// A record's columns by name, and which were read (their lengths are checked together).
struct NamedColumns<'a> {
    names: &'a [&'a str],
    columns: &'a [Vec<f64>],
    one_joint: bool,
    used: std::cell::RefCell<Vec<usize>>,
}

/// Each joint's position, reference (if given) and effort.
type JointSeries = (Vec<Vec<f64>>, Vec<Option<Vec<f64>>>, Vec<Vec<f64>>);

impl NamedColumns<'_> {
    /// The column `name` (or its one-joint alias), checked finite and in range; None when
    /// the record has none.
    fn take(&self, name: &str) -> Result<Option<Vec<f64>>, String> {
        let alias = self.one_joint.then(|| one_joint_alias(name)).flatten();
        let names = self.names;
        let Some(i) = names
            .iter()
            .position(|n| *n == name)
            .or_else(|| alias.and_then(|a| names.iter().position(|n| *n == a)))
        else {
            return Ok(None);
        };
        self.used.borrow_mut().push(i);
        let column = &self.columns[i];
        if let Some(k) = column.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "column `{}`, sample {}: expected a finite number, found {}",
                names[i],
                k + 1,
                column[k]
            ));
        }
        let limit = crate::dataset::MAX_ABS_VALUE;
        if let Some(k) = column.iter().position(|v| v.abs() > limit) {
            return Err(format!(
                "column `{}`, sample {}: value {:e} is out of range (|x| ≤ {limit:e} expected: are the units s, rad or m, and N·m or N?)",
                names[i],
                k + 1,
                column[k]
            ));
        }
        Ok(Some(column.clone()))
    }

    fn missing(&self, name: &str) -> String {
        format!(
            "no column `{name}`; the data have {}",
            self.names.join(", ")
        )
    }

    /// Every joint's position, reference and effort (`vir_` times the joint's gτ).
    fn joint_series(&self, robot: &RobotDescription) -> Result<JointSeries, String> {
        let (mut q, mut qg, mut tau) = (Vec::new(), Vec::new(), Vec::new());
        for (joint, description) in robot.model.chain.joints.iter().zip(&robot.joints) {
            let j = &joint.name;
            q.push(
                self.take(&format!("q_{j}"))?
                    .ok_or_else(|| self.missing(&format!("q_{j}")))?,
            );
            qg.push(self.take(&format!("qg_{j}"))?);
            let effort = match self.take(&format!("tau_{j}"))? {
                Some(tau) => tau,
                None => {
                    let vir = self
                        .take(&format!("vir_{j}"))?
                        .ok_or_else(|| self.missing(&format!("tau_{j}` or `vir_{j}")))?;
                    let gtau = description.gtau.ok_or_else(|| {
                        format!("column `vir_{j}` needs joint `{j}`'s `gtau` in the robot description (or give `tau_{j}`)")
                    })?;
                    vir.iter().map(|v| v * gtau).collect()
                }
            };
            tau.push(effort);
        }
        Ok((q, qg, tau))
    }

    /// Every column read has `samples` values.
    fn check_lengths(&self, samples: usize) -> Result<(), String> {
        for &i in self.used.borrow().iter() {
            if self.columns[i].len() != samples {
                return Err(format!(
                    "column `{}` has {} samples, `t` has {samples}",
                    self.names[i],
                    self.columns[i].len()
                ));
            }
        }
        Ok(())
    }
}

/// A motor-side record's positions, references and efforts turned into the joints'.
fn on_joint_side(
    transmission: &super::transmission::Transmission,
    q: &mut [Vec<f64>],
    qg: Option<&mut [Vec<f64>]>,
    tau: &mut [Vec<f64>],
) {
    transmission.joint_positions(q);
    if let Some(qg) = qg {
        transmission.joint_positions(qg);
    }
    transmission.joint_efforts(tau);
}

/// A record taken as its logger stamped it (`[record] time = "resample"`): its repeated
/// rows dropped and the rest resampled linearly at the median interval; what was done.
fn on_uniform_grid(
    t: &mut Vec<f64>,
    q: &mut [Vec<f64>],
    qg: &mut Option<Vec<Vec<f64>>>,
    tau: &mut [Vec<f64>],
) -> Result<Vec<String>, String> {
    use super::irregular_time::{Series, drop_repeated_rows, median_interval, resample_linear};
    let rows = t.len();
    let mut columns: Vec<&mut Vec<f64>> = q.iter_mut().chain(tau.iter_mut()).collect();
    columns.extend(qg.iter_mut().flatten());
    let mut series = Series { t, columns };
    let dropped = drop_repeated_rows(&mut series);
    let t = &*series.t;
    if t.len() < 3 {
        return Err(format!(
            "{} samples left once repeated rows are dropped; at least 3 are needed",
            t.len()
        ));
    }
    if let Some(k) = t.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(format!(
            "column `t`: time does not increase at sample {} ({} then {}) once repeated rows are dropped",
            k + 2,
            t[k],
            t[k + 1]
        ));
    }
    let (shortest, longest) = interval_range(t);
    let ts = median_interval(t);
    let kept = t.len();
    resample_linear(&mut series, ts);
    let mut notes = Vec::new();
    if dropped > 0 {
        notes.push(format!(
            "{dropped} of {rows} rows ({:.1} %) repeat the previous row's values (the same state stamped again) and were dropped",
            100.0 * dropped as f64 / rows as f64
        ));
    }
    notes.push(format!(
        "{kept} rows stamped {} to {} s apart were resampled linearly onto {} samples every {} s (the median interval)",
        crate::number_format::number_text(crate::number_format::round_to_significant(shortest, 3)),
        crate::number_format::number_text(crate::number_format::round_to_significant(longest, 3)),
        series.t.len(),
        crate::number_format::number_text(crate::number_format::round_to_significant(ts, 6)),
    ));
    Ok(notes)
}

/// The shortest and the longest interval of `t`.
fn interval_range(t: &[f64]) -> (f64, f64) {
    t.windows(2)
        .map(|w| w[1] - w[0])
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        })
}

/// The references when every joint has one, None when none has; one joint's missing beside
/// another's given is an error naming both.
fn every_reference_or_none(
    joints: &[String],
    qg: Vec<Option<Vec<f64>>>,
) -> Result<Option<Vec<Vec<f64>>>, String> {
    let given = |want: bool| joints.iter().zip(&qg).find(|(_, r)| r.is_some() == want);
    match (given(true), given(false)) {
        (Some((with, _)), Some((without, _))) => Err(format!(
            "column `qg_{with}` is given and `qg_{without}` is not: give every joint's reference, or none (LS needs none)"
        )),
        (Some(_), None) => Ok(Some(qg.into_iter().flatten().collect())),
        _ => Ok(None),
    }
}

/// `t` has at least 3 samples, increases, and is sampled regularly: no interval departs
/// from the mean by more than the axis's [`crate::dataset::MAX_STEP_JITTER`].
/// The smallest effort magnitude that counts as an effort at all (N or N·m): below it
/// everywhere, a column holds no force to identify from (all zero gave every parameter 0
/// with σ NaN).
const MIN_EFFORT: f64 = 1e-9;

/// A joint's position moves and its effort is not zero throughout: otherwise none of its
/// parameters can be identified, and the message names the joint.
fn check_joint_columns(joint: &str, q: &[f64], tau: &[f64]) -> Result<(), String> {
    let (lo, hi) = q
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if !(hi > lo) {
        return Err(format!(
            "column `q_{joint}` never changes: joint `{joint}` does not move, so nothing can be identified from it"
        ));
    }
    if let Some((k, jump)) = position_glitch(q) {
        return Err(format!(
            "column `q_{joint}`, sample {}: the position jumps by {} and back at the next sample, \
             {GLITCH_STEPS:.0} times more than its usual largest step: a glitch of the encoder or the logger \
             (remove or repair the sample)",
            k + 1,
            crate::number_format::number_text(crate::number_format::round_to_significant(jump, 3))
        ));
    }
    if tau.iter().all(|v| !(v.abs() >= MIN_EFFORT)) {
        return Err(format!(
            "the effort of joint `{joint}` is zero everywhere (never {MIN_EFFORT:e} or more): \
             without it there is no force to identify the joint's parameters from"
        ));
    }
    Ok(())
}

/// How many of a position's usual largest steps a one-sample spike must jump to be a
/// glitch (its 99th percentile of |Δq|, or its smallest step where it barely moves).
const GLITCH_STEPS: f64 = 20.0;

/// The first sample where `q` jumps away and straight back (both steps more than
/// [`GLITCH_STEPS`] of its usual largest step, opposite, and its neighbours close to each
/// other), with the jump: one such sample made the derivatives explode and the solve
/// report a "singular system" instead of the sample.
fn position_glitch(q: &[f64]) -> Option<(usize, f64)> {
    let mut steps: Vec<f64> = q.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    steps.sort_by(f64::total_cmp);
    let usual = steps.get(steps.len() * 99 / 100).copied().unwrap_or(0.0);
    let smallest = steps.iter().copied().find(|&d| d > 0.0).unwrap_or(0.0);
    let limit = GLITCH_STEPS * usual.max(smallest);
    if !(limit > 0.0) {
        return None;
    }
    (1..q.len().saturating_sub(1)).find_map(|k| {
        let (away, back) = (q[k] - q[k - 1], q[k + 1] - q[k]);
        let spike = away.abs().min(back.abs());
        let returns = (q[k + 1] - q[k - 1]).abs() < 0.5 * spike;
        (spike > limit && away.signum() != back.signum() && returns).then_some((k, away))
    })
}

fn check_time(t: &[f64]) -> Result<(), String> {
    if t.len() < 3 {
        return Err(format!("{} samples; at least 3 are needed", t.len()));
    }
    if let Some(k) = t.windows(2).position(|w| !(w[1] > w[0])) {
        return Err(format!(
            "column `t`: time does not increase at sample {} ({} then {})",
            k + 2,
            t[k],
            t[k + 1]
        ));
    }
    let ts = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let limit = crate::dataset::MAX_STEP_JITTER;
    if let Some(k) = t
        .windows(2)
        .position(|w| ((w[1] - w[0]) - ts).abs() > limit * ts)
    {
        let (shortest, longest) = interval_range(t);
        return Err(format!(
            "column `t`: the sampling is not regular: the interval before sample {} is {} s, the mean is {ts} s (expected within {:.0} % of it; the intervals range from {} to {} s): a logger's clock is taken as it is with `[record] time = \"resample\"` in the robot description",
            k + 2,
            t[k + 1] - t[k],
            100.0 * limit,
            crate::number_format::number_text(crate::number_format::round_to_significant(
                shortest, 3
            )),
            crate::number_format::number_text(crate::number_format::round_to_significant(
                longest, 3
            )),
        ));
    }
    Ok(())
}

/// The axis's column a one-joint robot's column may be given as: `q_<joint>` as `qm`,
/// `qg_<joint>` as `qg`, `vir_<joint>` as `vir` (the EMPS files' names).
fn one_joint_alias(name: &str) -> Option<&'static str> {
    if name.starts_with("q_") {
        Some("qm")
    } else if name.starts_with("qg_") {
        Some("qg")
    } else if name.starts_with("vir_") {
        Some("vir")
    } else {
        None
    }
}
