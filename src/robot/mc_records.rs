//! The per-run file of a robot Monte Carlo and the merge of shards.
//!
//! A UR5 Monte Carlo of 100 runs takes minutes on two cores. Split into shards (`--seed S
//! --runs N --per-run FILE.jsonl` on as many machines), it merges into exactly the summary
//! of one run over the same seeds, as the axis's does. The file is JSON lines: a header
//! that says what every run shares, then one line per run with each method's estimate.
//! Shards merge only when their headers are equal and describe the robot the merge is
//! given: the header holds a digest of the parsed description (the model, every joint's
//! controller and terms' values), not its path, so the same robot on another machine
//! merges.

use serde::{Deserialize, Serialize};

use super::description::RobotDescription;
use super::montecarlo::{RobotMcConfig, RobotOutcome, RobotRunRecord};
use crate::error::{Error, Result};
use crate::method::Method;
use crate::montecarlo::{
    HeaderOrRun, LocatedRecord, estimate_problem, headers_and_runs, jsonl_lines, missing_seeds,
};

/// What every run of a shard shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotMcHeader {
    /// [`description_digest`] of the robot the runs simulated.
    pub description: String,
    /// The noise, excitation, length, stepping and identification settings, as text.
    pub configuration: String,
    /// The methods of every run, in the order of its outcomes.
    pub methods: Vec<Method>,
    /// The base parameters of each estimate.
    pub parameters: usize,
    /// The noise, described, for the report.
    pub noise: String,
    /// The excitation, described, for the report.
    pub excitation: String,
    /// The experiment's length, s.
    pub duration_s: f64,
    /// The form of the runs' σ (shards written before it was recorded had the white form).
    #[serde(default = "white_form")]
    pub covariance: String,
}

fn white_form() -> String {
    "white".into()
}

/// One line of a per-run file, tagged as the axis's lines are (`kind`), with kinds of its
/// own so that neither merge takes the other's file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RobotJsonlLine {
    RobotHeader { header: Box<RobotMcHeader> },
    RobotRun { record: RobotRunRecord },
}

/// A digest of the robot as parsed (the model and every joint's description, not the
/// files' paths): 64-bit FNV-1a of their debug text, which prints every number so that it
/// reads back exactly.
pub fn description_digest(robot: &RobotDescription) -> String {
    let text = format!("{:?}{:?}", robot.model, robot.joints);
    let hash = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{hash:016x}")
}

/// The header of a shard of `config` on `robot`.
pub fn header_of(
    robot: &RobotDescription,
    config: &RobotMcConfig,
    parameters: usize,
    (noise, excitation, duration_s): (String, String, f64),
) -> RobotMcHeader {
    let configuration = format!(
        "noise {:?}; reference {}; {:?} s; stepping {:?}; settings {:?}; iteration {:?}; noise model {:?}",
        config.noise,
        excitation,
        duration_s,
        config.stepping,
        config.settings,
        config.iteration,
        config.noise_model
    );
    RobotMcHeader {
        description: description_digest(robot),
        configuration,
        methods: config.methods.clone(),
        parameters,
        noise,
        excitation,
        duration_s,
        covariance: crate::choice::Choice::name(config.settings.covariance).to_string(),
    }
}

/// The per-run file: the header, then one line per record.
pub fn jsonl_text(header: &RobotMcHeader, records: &[RobotRunRecord]) -> Result<String> {
    let line = |l: &RobotJsonlLine| {
        serde_json::to_string(l).map_err(|e| Error::Setting {
            name: "per_run",
            what: format!("a record cannot be written as JSON ({e})"),
        })
    };
    let mut text = line(&RobotJsonlLine::RobotHeader {
        header: Box::new(header.clone()),
    })? + "\n";
    for r in records {
        text += &(line(&RobotJsonlLine::RobotRun { record: r.clone() })? + "\n");
    }
    Ok(text)
}

/// Reads shards `(path, text)` of one robot Monte Carlo on `robot`: their common header
/// and every record, in seed order. Refused, naming the file and line: a line that is not
/// a record, headers that differ or describe another robot, a record of the wrong shape or
/// with a value no run gives, a seed twice.
pub fn read_robot_jsonl(
    robot: &RobotDescription,
    files: &[(String, String)],
) -> Result<(RobotMcHeader, Vec<RobotRunRecord>)> {
    let (header, mut records) = lines_of(files)?;
    let first = files
        .first()
        .map_or("merge".to_string(), |(p, _)| p.clone());
    let header = header.ok_or_else(|| Error::Data {
        path: first.clone().into(),
        what:
            "no robot header line in any file: not written by `idim montecarlo --robot … --per-run`"
                .into(),
    })?;
    if header.description != description_digest(robot) {
        return Err(Error::Data {
            path: first.into(),
            what: format!(
                "its runs are of another robot than {} (description digest {} against {}): merge with the description the shards were run with",
                robot.path.display(),
                header.description,
                description_digest(robot)
            ),
        });
    }
    for (path, line, record) in &records {
        if let Some(what) = record_problem(&header, record) {
            return Err(Error::Data {
                path: path.into(),
                what: format!("line {line}: {what}"),
            });
        }
    }
    records.sort_by_key(|(_, _, r)| r.seed);
    if let Some(pair) = records.windows(2).find(|w| w[0].2.seed == w[1].2.seed) {
        return Err(Error::Data {
            path: pair[1].0.clone().into(),
            what: format!(
                "line {}: the run of seed {} appears twice (also {} line {}): the shards overlap",
                pair[1].1, pair[1].2.seed, pair[0].0, pair[0].1
            ),
        });
    }
    if records.is_empty() {
        return Err(Error::Data {
            path: first.into(),
            what: "the files hold a header but no run".into(),
        });
    }
    if let Some(gap) = missing_seeds(records.iter().map(|(_, _, r)| r.seed)) {
        return Err(Error::Data {
            path: first.into(),
            what: gap,
        });
    }
    Ok((header, records.into_iter().map(|(_, _, r)| r).collect()))
}

/// A record's file and line, and the record.
type Located = LocatedRecord<RobotRunRecord>;

/// Every file's header (all equal) and records.
fn lines_of(files: &[(String, String)]) -> Result<(Option<RobotMcHeader>, Vec<Located>)> {
    let lines = jsonl_lines::<RobotJsonlLine>(
        files,
        |kind| {
            (!kind.starts_with("robot_"))
                .then_some("an axis Monte Carlo's record: merge it without --robot")
        },
        "a robot Monte Carlo record",
    )?;
    headers_and_runs(lines, |l| match l {
        RobotJsonlLine::RobotHeader { header } => HeaderOrRun::Header(*header),
        RobotJsonlLine::RobotRun { record } => HeaderOrRun::Run(record),
    })
}

/// What is wrong with one record for `header`, if anything: an outcome per method, and
/// each estimate as [`estimate_problem`] checks the axis's.
fn record_problem(header: &RobotMcHeader, r: &RobotRunRecord) -> Option<String> {
    if r.outcomes.len() != header.methods.len() {
        return Some(format!(
            "run of seed {}: {} outcomes, expected one per method ({})",
            r.seed,
            r.outcomes.len(),
            header.methods.len()
        ));
    }
    r.outcomes
        .iter()
        .zip(&header.methods)
        .find_map(|(o, method)| match o {
            RobotOutcome::Estimate {
                theta,
                std,
                converged,
            } => estimate_problem(
                &format!("run of seed {}, {}", r.seed, method.title()),
                (theta, std),
                (header.parameters, "the base parameters"),
                *converged,
            ),
            RobotOutcome::Failed(_) => None,
        })
}
