//! Parameters someone else gives — a paper's table, another tool's URDF — read as the
//! base parameters of a described robot, so that `validate --params FILE` scores them
//! through the same filters and decimation as idim's own estimates.
//!
//! A `.urdf` gives the links: its moving joints must be the description's (names and
//! order); the joints' terms keep the description's `values`. Any other file is a table,
//! one `name value` a line (`name,value`, `name = value` and `#` comments read too), in the
//! names idim prints: either every base parameter (`mxR.shoulder`), or standard ones
//! (`m.shoulder`, `Fv.elbow`), the others then taken from the description.

use std::collections::BTreeMap;
use std::path::Path;

use super::RobotDescription;
use super::base_parameters::BaseParameters;
use crate::error::{Error, Result};

/// Base parameter values read from a file, and what was taken from the description.
#[derive(Debug, Clone, PartialEq)]
pub struct GivenParameters {
    pub theta: Vec<f64>,
    /// What the file gave and what came from elsewhere, for the report.
    pub note: String,
}

/// The base values of `base` that the file at `path` gives for `robot`.
pub fn given_base_values(
    robot: &RobotDescription,
    base: &BaseParameters,
    path: &Path,
) -> Result<GivenParameters> {
    let is_urdf = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
    if is_urdf {
        return of_urdf(robot, base, path);
    }
    let text = crate::input::read_named_text(path)?;
    of_table(robot, base, &text).map_err(|what| Error::Data {
        path: path.to_path_buf(),
        what,
    })
}

/// The links of another URDF of the same chain, the terms' values the description's.
fn of_urdf(
    robot: &RobotDescription,
    base: &BaseParameters,
    path: &Path,
) -> Result<GivenParameters> {
    let chain = super::urdf::read_chain(path, robot.model.chain.gravity)?;
    let (theirs, ours) = (chain.joint_names(), robot.model.chain.joint_names());
    if theirs != ours {
        return Err(Error::Data {
            path: path.to_path_buf(),
            what: format!(
                "its moving joints are {}; the description's are {} (the same, in order, are needed)",
                theirs.join(", "),
                ours.join(", ")
            ),
        });
    }
    let mut other = robot.clone();
    for (mine, given) in other.model.chain.joints.iter_mut().zip(&chain.joints) {
        mine.body = given.body;
    }
    Ok(GivenParameters {
        theta: base.values(&other.true_parameters()),
        note: format!(
            "the links of {}, the joints' terms the description's values",
            path.display()
        ),
    })
}

/// A table of base or of standard parameters (module docs); the error names the line.
fn of_table(
    robot: &RobotDescription,
    base: &BaseParameters,
    text: &str,
) -> Result<GivenParameters, String> {
    let given = read_pairs(text)?;
    let (base_names, standard_names) = (base.names(), robot.model.parameter_names());
    let is_base = |n: &str| base_names.iter().any(|b| b == n);
    let is_standard = |n: &str| standard_names.iter().any(|s| s == n);
    if let Some((line, name)) = given
        .iter()
        .find(|(_, (n, _))| !is_base(n) && !is_standard(n))
        .map(|(line, (n, _))| (line, n))
    {
        return Err(format!(
            "line {line}: `{name}` is neither a base parameter ({}, …) nor a standard one ({}, …) of the description",
            base_names
                .iter()
                .take(3)
                .cloned()
                .collect::<Vec<_>>()
                .join(", "),
            standard_names
                .iter()
                .take(3)
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let values: BTreeMap<&str, f64> = given.values().map(|(n, v)| (n.as_str(), *v)).collect();
    let all_base = values.keys().all(|n| is_base(n));
    let missing: Vec<&str> = base_names
        .iter()
        .map(String::as_str)
        .filter(|n| !values.contains_key(n))
        .collect();
    if all_base && missing.is_empty() {
        return Ok(GivenParameters {
            theta: base_names.iter().map(|n| values[n.as_str()]).collect(),
            note: format!("{} base parameters", base_names.len()),
        });
    }
    if values.keys().all(|n| is_standard(n)) {
        return Ok(standard_table(robot, base, &values));
    }
    if all_base {
        return Err(format!(
            "a table of base parameters gives every one; missing: {}",
            missing.join(", ")
        ));
    }
    let regrouped = values
        .keys()
        .find(|n| !is_standard(n))
        .expect("not all standard");
    Err(format!(
        "`{regrouped}` is a base parameter (a regrouped one), the others standard ones: give one kind"
    ))
}

/// A table of standard parameters: those it does not give are the description's.
fn standard_table(
    robot: &RobotDescription,
    base: &BaseParameters,
    values: &BTreeMap<&str, f64>,
) -> GivenParameters {
    let names = robot.model.parameter_names();
    let mut standard = robot.true_parameters();
    for (k, name) in names.iter().enumerate() {
        if let Some(v) = values.get(name.as_str()) {
            standard[k] = *v;
        }
    }
    GivenParameters {
        theta: base.values(&standard),
        note: format!(
            "{} standard parameters given, the other {} the description's",
            values.len(),
            names.len() - values.len()
        ),
    }
}

/// The table's `name value` pairs by line number; a name given twice, a value that is not
/// a finite number, or a line of another shape is an error naming the line.
fn read_pairs(text: &str) -> Result<BTreeMap<usize, (String, f64)>, String> {
    let mut pairs = BTreeMap::new();
    let mut seen = BTreeMap::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c == '=' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let [name, value] = fields[..] else {
            return Err(format!(
                "line {}: expected `name value`, found {line:?}",
                k + 1
            ));
        };
        let value: f64 = value
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite())
            .ok_or_else(|| format!("line {}: `{value}` is not a finite number", k + 1))?;
        if let Some(first) = seen.insert(name.to_string(), k + 1) {
            return Err(format!(
                "line {}: `{name}` is given again (first on line {first})",
                k + 1
            ));
        }
        pairs.insert(k + 1, (name.to_string(), value));
    }
    if pairs.is_empty() {
        return Err("no parameters (expected `name value` lines)".into());
    }
    Ok(pairs)
}
