//! Data of an n-joint experiment: CSV with the columns `t`, then per moving joint
//! `q_<joint>` (measured position), `qg_<joint>` (reference) and either `tau_<joint>` (the
//! effort, N·m or N) or `vir_<joint>` (the controller output, turned into effort with the
//! description's `gtau`). Lines starting with `#` are comments (the header of a simulated
//! file says how it was made).

use std::path::Path;

use super::description::RobotDescription;
use crate::error::{Error, Result};

/// The recorded series of every moving joint, in the chain's order.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotData {
    pub source: String,
    pub t: Vec<f64>,
    pub q: Vec<Vec<f64>>,
    pub qg: Vec<Vec<f64>>,
    /// The joints' efforts (from `tau_` columns, or `vir_` times gτ).
    pub tau: Vec<Vec<f64>>,
}

/// The header must name `t` and every joint's columns, before any row is read.
fn check_header(names: &[&str], robot: &RobotDescription) -> Result<(), String> {
    let has = |name: &str| names.contains(&name);
    let missing = |name: &str| format!("no column `{name}`; the header has {}", names.join(", "));
    if !has("t") {
        return Err(missing("t"));
    }
    for joint in &robot.model.chain.joints {
        let j = &joint.name;
        for name in [format!("q_{j}"), format!("qg_{j}")] {
            if !has(&name) {
                return Err(missing(&name));
            }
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

    /// The sampling period, from the first two samples.
    pub fn ts(&self) -> f64 {
        self.t[1] - self.t[0]
    }

    /// Reads a CSV file for the joints of `robot`.
    pub fn load_csv(path: &Path, robot: &RobotDescription) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|cause| Error::Io {
            path: path.to_path_buf(),
            cause,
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
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim_start().starts_with('#') && !l.trim().is_empty());
        let (_, header) = lines.next().ok_or(
            "no header line (expected t, q_<joint>, qg_<joint>, tau_<joint> or vir_<joint>)",
        )?;
        let names: Vec<&str> = header.split(',').map(str::trim).collect();
        check_header(&names, robot)?;
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
        for (index, line) in lines {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            if cells.len() != names.len() {
                return Err(format!(
                    "line {}: {} values, expected {} (one per column of the header)",
                    index + 1,
                    cells.len(),
                    names.len()
                ));
            }
            for ((column, cell), name) in columns.iter_mut().zip(&cells).zip(&names) {
                let value: f64 = cell
                    .parse()
                    .ok()
                    .filter(|v: &f64| v.is_finite())
                    .ok_or_else(|| {
                        format!(
                            "line {}, column `{name}`: expected a finite number, found `{cell}`",
                            index + 1
                        )
                    })?;
                column.push(value);
            }
        }
        let find = |name: &str| names.iter().position(|n| *n == name);
        let take = |name: &str| find(name).map(|i| columns[i].clone());
        let missing =
            |name: &str| format!("no column `{name}`; the header has {}", names.join(", "));
        let t = take("t").ok_or_else(|| missing("t"))?;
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
        let (mut q, mut qg, mut tau) = (Vec::new(), Vec::new(), Vec::new());
        for (joint, description) in robot.model.chain.joints.iter().zip(&robot.joints) {
            let j = &joint.name;
            q.push(take(&format!("q_{j}")).ok_or_else(|| missing(&format!("q_{j}")))?);
            qg.push(take(&format!("qg_{j}")).ok_or_else(|| missing(&format!("qg_{j}")))?);
            let effort = match (take(&format!("tau_{j}")), take(&format!("vir_{j}"))) {
                (Some(tau), _) => tau,
                (None, Some(vir)) => {
                    let gtau = description.gtau.ok_or_else(|| {
                        format!("column `vir_{j}` needs joint `{j}`'s `gtau` in the robot description (or give `tau_{j}`)")
                    })?;
                    vir.iter().map(|v| v * gtau).collect()
                }
                (None, None) => return Err(missing(&format!("tau_{j}` or `vir_{j}"))),
            };
            tau.push(effort);
        }
        Ok(RobotData {
            source: source.to_string(),
            t,
            q,
            qg,
            tau,
        })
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
            names.extend([format!("q_{j}"), format!("qg_{j}"), format!("tau_{j}")]);
        }
        let _ = writeln!(out, "{}", names.join(","));
        for k in 0..self.samples() {
            let _ = write!(out, "{}", self.t[k]);
            for j in 0..joints.len() {
                let _ = write!(
                    out,
                    ",{},{},{}",
                    self.q[j][k], self.qg[j][k], self.tau[j][k]
                );
            }
            out.push('\n');
        }
        out
    }
}
