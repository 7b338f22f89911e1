//! Monte Carlo check of the standard deviations: many closed-loop experiments with fresh
//! seeded noise, each identified by LS, IV and AIV, then the empirical spread of the
//! estimates against the standard deviations the methods predicted.
//!
//! Run i has seed `seed + i`, so a run's result depends only on its seed: the summary is
//! the same for any number of threads, and shards (`--seed S --runs N`) merge into exactly
//! the summary of one big run (records are aggregated in seed order).

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::error::{Error, Result};
use crate::estimation::StopReason;
use crate::identify::Problem;
use crate::model::Model;
use crate::result::Method;
use crate::settings::{DerivativeSource, RawSettings};
use crate::simulation::{Controller, Integration};
use crate::smoothing::{IrwDerivatives, SlopeAlignment, irw_derivatives};
use crate::synthetic::Experiment;
use crate::synthetic::{DEFAULT_LAPS, EMPS_TS, Noise, ReferenceShape};

/// What every run shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McConfig {
    pub noise: Noise,
    /// The simulated plant's Coulomb law (the identification's instruments keep theirs).
    #[serde(default)]
    pub plant: Integration,
    pub model: Model,
    pub truth: Vec<f64>,
    pub controller: Controller,
    /// The generated reference (the trapezoid unless declared).
    #[serde(default, skip_serializing_if = "ReferenceShape::is_trapezoid")]
    pub trajectory: ReferenceShape,
    /// Laps of the reference.
    pub laps: usize,
    /// Named identification settings, each run on the same simulated experiments.
    pub settings: Vec<(String, RawSettings)>,
    /// The methods run (LS, IV and AIV unless DIDIM is asked for too).
    #[serde(default = "the_paper_methods")]
    pub methods: Vec<Method>,
}

fn the_paper_methods() -> Vec<Method> {
    Method::ALL.to_vec()
}

/// One method's outcome in one run and setting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MethodOutcome {
    pub method: Method,
    pub theta: Vec<f64>,
    pub std: Vec<f64>,
    pub iterations: Option<usize>,
    pub stop_reason: String,
    pub ar_order: Option<usize>,
}

/// One run: its seed and every setting × method outcome (or the error of a setting).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub seed: u64,
    pub settings: Vec<SettingOutcome>,
}

/// Outcomes of one setting in one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SettingOutcome {
    pub setting: String,
    pub methods: Vec<MethodOutcome>,
    pub error: Option<String>,
}

/// Summary statistics of one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParameterSummary {
    pub truth: f64,
    pub mean: f64,
    pub bias_pct: f64,
    pub emp_std: f64,
    pub pred_std: f64,
    /// pred_std / emp_std.
    pub ratio: f64,
    /// 95 % interval of the ratio (χ² interval of the empirical σ, predicted σ held fixed).
    pub ratio_ci: [f64; 2],
}

/// Runs that did not converge, by reason.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Failures {
    pub count: usize,
    pub reasons: BTreeMap<String, usize>,
}

/// Summary of one setting and method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    pub setting: String,
    pub method: Method,
    /// Runs the statistics are over (the converged ones).
    pub runs_used: usize,
    pub failed: Failures,
    pub parameters: BTreeMap<String, ParameterSummary>,
}

/// The whole Monte Carlo report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct McSummary {
    pub runs: usize,
    pub first_seed: u64,
    pub settings: McConfig,
    pub results: Vec<MethodSummary>,
}

impl McConfig {
    /// A Monte Carlo of one settings value (the interface's current knobs): the EMPS-like
    /// experiment with the benchmark's published parameters for the settings' model
    /// (offset −3.1648 N when the model has one) and the settings' controller.
    pub fn for_settings(
        raw: &RawSettings,
        settings: &crate::settings::Settings,
        noise: Noise,
    ) -> McConfig {
        let truth = settings.model().published_parameters();
        McConfig {
            noise,
            plant: Integration::default(),
            model: settings.model().clone(),
            truth,
            controller: *settings.controller(),
            trajectory: ReferenceShape::Trapezoid,
            laps: DEFAULT_LAPS,
            settings: vec![("current".to_string(), raw.clone())],
            methods: the_paper_methods(),
        }
    }

    /// The experiment of `seed` on the configuration's reference.
    ///
    /// When the noise draws nothing from the seed (an encoder step alone), the run starts at
    /// rest at a seeded fraction of a step from the reference, so runs still differ.
    pub fn experiment(&self, seed: u64) -> Experiment {
        let reference = self.trajectory.reference(EMPS_TS, self.laps);
        let start = self
            .noise
            .is_deterministic()
            .then(|| (reference[0] + self.noise.start_offset(seed), 0.0));
        Experiment {
            reference,
            ts: EMPS_TS,
            controller: self.controller,
            model: self.model.clone(),
            theta: self.truth.clone(),
            noise: self.noise,
            seed,
            integration: self.plant,
            extra_volts: None,
            start,
        }
    }

    /// Checks the settings once (against a 1 kHz data set with the EMPS gains).
    pub fn validate(&self) -> Result<()> {
        self.model.parameters(&self.truth)?;
        let scalars = crate::dataset::FileScalars {
            kp: Some(self.controller.kp),
            kv: Some(self.controller.kv),
            gtau: Some(self.controller.gtau),
        };
        for (name, raw) in &self.settings {
            let identified = raw.validate(1000.0, &scalars)?.model().clone();
            if identified != self.model {
                return Err(Error::setting(
                    "params",
                    format!(
                        "the truth has the parameters {} but the `{name}` setting identifies {}: \
                         give --params of the identified model, or set --offset/--no-offset \
                         and --friction to match the truth",
                        self.model.names().join(","),
                        identified.names().join(",")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Simulates and identifies one run.
    pub fn run_one(&self, seed: u64) -> RunRecord {
        let experiment = self.experiment(seed);
        let settings = match experiment.run() {
            Ok(out) => {
                let data = experiment.dataset(&out, "monte carlo");
                let mut shared: Option<(SlopeAlignment, Option<f64>, IrwDerivatives)> = None;
                self.settings
                    .iter()
                    .map(|(name, raw)| {
                        identify_setting(&data, name, raw, &self.methods, &mut shared)
                    })
                    .collect()
            }
            Err(e) => self
                .settings
                .iter()
                .map(|(name, _)| SettingOutcome {
                    setting: name.clone(),
                    methods: vec![],
                    error: Some(e.to_string()),
                })
                .collect(),
        };
        RunRecord { seed, settings }
    }

    /// Runs seeds `first..first + runs` on `threads` threads (0: all cores); `progress` is
    /// called with the number of runs done after each run.
    pub fn run(
        &self,
        first: u64,
        runs: usize,
        threads: usize,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<RunRecord>> {
        self.validate()?;
        check_counts(runs, threads)?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::setting("threads", e.to_string()))?;
        let done = std::sync::atomic::AtomicUsize::new(0);
        Ok(pool.install(|| {
            (0..runs as u64)
                .into_par_iter()
                .map(|i| {
                    let record = self.run_one(first + i);
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                    record
                })
                .collect()
        }))
    }
}

/// Identifies one setting; IRWSM derivatives are computed once per run and shared by the
/// settings with the same alignment and encoder step.
fn identify_setting(
    data: &crate::dataset::Dataset,
    name: &str,
    raw: &RawSettings,
    methods: &[Method],
    shared: &mut Option<(SlopeAlignment, Option<f64>, IrwDerivatives)>,
) -> SettingOutcome {
    let outcome = raw
        .validate(data.sample_rate(), &data.scalars)
        .and_then(|settings| {
            let key = (settings.alignment(), settings.encoder_step());
            if settings.derivatives_aiv() == DerivativeSource::Irwsm
                && shared.as_ref().is_none_or(|s| (s.0, s.1) != key)
            {
                let qm = match settings.encoder_step() {
                    Some(step) => crate::derivatives::requantise(&data.qm, step),
                    None => data.qm.clone(),
                };
                let d = irw_derivatives(
                    &qm,
                    settings.ts(),
                    settings.nvr_search(),
                    settings.alignment(),
                )?;
                *shared = Some((key.0, key.1, d));
            }
            let irw = shared.as_ref().filter(|s| (s.0, s.1) == key).map(|s| &s.2);
            let problem = Problem::with_derivatives(data, &settings, methods, irw)?.without_twin();
            problem.run_all(methods)
        });
    match outcome {
        Ok(results) => SettingOutcome {
            setting: name.to_string(),
            methods: results
                .iter()
                .map(|r| MethodOutcome {
                    method: r.method,
                    theta: r.estimate.theta.clone(),
                    std: r.estimate.std.clone(),
                    iterations: r.estimate.stop.iterations,
                    stop_reason: r.estimate.stop.stop_reason.name().to_string(),
                    ar_order: r.ar_order(),
                })
                .collect(),
            error: None,
        },
        Err(e) => SettingOutcome {
            setting: name.to_string(),
            methods: vec![],
            error: Some(e.to_string()),
        },
    }
}

fn converged(o: &MethodOutcome) -> bool {
    o.stop_reason == StopReason::Converged.name() || o.stop_reason == StopReason::Direct.name()
}

/// Most runs of one Monte Carlo (about three hours on two cores; shards merge beyond it).
pub const MAX_RUNS: usize = 100_000;
/// Most worker threads.
pub const MAX_THREADS: usize = 256;

/// Shard `index` of `count` (`--shard K/N`): the K-th of N near-equal, contiguous parts of
/// a Monte Carlo's seeds, for N processes or cluster tasks whose per-run files
/// `idim montecarlo merge` puts together into exactly the one big run's summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1 ≤ index ≤ count.
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, Self::Err> {
        let expected = || format!("expected K/N with 1 ≤ K ≤ N (e.g. 2/4), found `{text}`");
        let (k, n) = text.split_once('/').ok_or_else(expected)?;
        let (index, count) = (
            k.trim().parse::<usize>().map_err(|_| expected())?,
            n.trim().parse::<usize>().map_err(|_| expected())?,
        );
        if !(1..=count).contains(&index) {
            return Err(expected());
        }
        Ok(Shard { index, count })
    }
}

impl Shard {
    /// The first seed and the number of runs of this shard of `runs` runs from
    /// `first_seed`: seeds first_seed + ⌊runs·(K−1)/N⌋ up to first_seed + ⌊runs·K/N⌋ − 1.
    pub fn seeds(&self, first_seed: u64, runs: usize) -> (u64, usize) {
        let bound = |k: usize| (runs as u128 * k as u128 / self.count as u128) as usize;
        let (start, end) = (bound(self.index - 1), bound(self.index));
        (first_seed + start as u64, end - start)
    }
}

/// Runs and threads within their limits, checked before anything is allocated.
pub fn check_counts(runs: usize, threads: usize) -> Result<()> {
    if !(2..=MAX_RUNS).contains(&runs) {
        return Err(Error::setting(
            "runs",
            format!(
                "{runs} runs; between 2 (for an empirical standard deviation) and {MAX_RUNS} are run at once \
                 (more as shards: --seed, --per-run, then `idim montecarlo merge`)"
            ),
        ));
    }
    if threads > MAX_THREADS {
        return Err(Error::setting(
            "threads",
            format!("{threads} threads; at most {MAX_THREADS} (0 means one per core)"),
        ));
    }
    Ok(())
}

/// The seeds that shards leave out between their first and last, said as an error, if any
/// (`seeds` in increasing order, none twice): the summary would claim consecutive seeds.
pub fn missing_seeds(seeds: impl Iterator<Item = u64>) -> Option<String> {
    let mut previous: Option<u64> = None;
    for seed in seeds {
        if let Some(p) = previous
            && seed > p + 1
        {
            let gap = if seed == p + 2 {
                format!("seed {}", p + 1)
            } else {
                format!("seeds {}..{}", p + 1, seed - 1)
            };
            return Some(format!(
                "the shards leave out {gap}: their runs are not one Monte Carlo's consecutive seeds"
            ));
        }
        previous = Some(seed);
    }
    None
}

/// Summarises run records (aggregated in seed order, so shards merge exactly).
pub fn summarise(config: &McConfig, records: &[RunRecord]) -> Result<McSummary> {
    let mut sorted: Vec<&RunRecord> = records.iter().collect();
    sorted.sort_by_key(|r| r.seed);
    if let Some(w) = sorted.windows(2).find(|w| w[0].seed == w[1].seed) {
        return Err(Error::setting(
            "runs",
            format!("seed {} appears twice: shards overlap", w[0].seed),
        ));
    }
    if let Some(gap) = missing_seeds(sorted.iter().map(|r| r.seed)) {
        return Err(Error::setting("runs", gap));
    }
    let names = config.model.names();
    let mut results = Vec::new();
    for (setting, _) in &config.settings {
        for &method in &config.methods {
            let mut used: Vec<&MethodOutcome> = Vec::new();
            let mut failed = Failures {
                count: 0,
                reasons: BTreeMap::new(),
            };
            for r in &sorted {
                let Some(s) = r.settings.iter().find(|s| &s.setting == setting) else {
                    continue;
                };
                match (&s.error, s.methods.iter().find(|m| m.method == method)) {
                    (None, Some(o)) if converged(o) => used.push(o),
                    (None, Some(o)) => {
                        failed.count += 1;
                        *failed.reasons.entry(o.stop_reason.clone()).or_default() += 1;
                    }
                    (Some(e), _) => {
                        failed.count += 1;
                        *failed.reasons.entry(format!("error: {e}")).or_default() += 1;
                    }
                    (None, None) => {}
                }
            }
            let parameters = names
                .iter()
                .enumerate()
                .map(|(j, name)| {
                    (
                        name.to_string(),
                        parameter_summary(config.truth[j], &used, j),
                    )
                })
                .collect();
            results.push(MethodSummary {
                setting: setting.clone(),
                method,
                runs_used: used.len(),
                failed,
                parameters,
            });
        }
    }
    Ok(McSummary {
        runs: sorted.len(),
        first_seed: sorted.first().map_or(0, |r| r.seed),
        settings: config.clone(),
        results,
    })
}

fn parameter_summary(truth: f64, used: &[&MethodOutcome], j: usize) -> ParameterSummary {
    let values: Vec<f64> = used.iter().map(|o| o.theta[j]).collect();
    let stds: Vec<f64> = used.iter().map(|o| o.std[j]).collect();
    summary_of_runs(truth, &values, &stds)
}

/// The bias, the empirical σ and the mean predicted σ of one parameter over the runs that
/// gave `values` with predicted σ `stds`, and their ratio with its 95 % interval.
pub fn summary_of_runs(truth: f64, values: &[f64], stds: &[f64]) -> ParameterSummary {
    let n = values.len();
    // With no converged run there is no mean: NaN (null in JSON, – in the table), never 0.
    let mean = values.iter().sum::<f64>() / n as f64;
    let emp_std = if n > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    let pred_std = stds.iter().sum::<f64>() / n as f64;
    // Runs that are all the same (no random part in the noise) have no spread to compare.
    let emp_std = if emp_std > 1e-12 * mean.abs() {
        emp_std
    } else {
        f64::NAN
    };
    let ratio = pred_std / emp_std;
    let ratio_ci = match ChiSquared::new((n.max(2) - 1) as f64) {
        Ok(chi) if n > 1 => {
            let dof = (n - 1) as f64;
            // σ ∈ [s·√(dof/χ²_0.975), s·√(dof/χ²_0.025)] ⇒ ratio = pred/σ in the reverse order.
            let sigma_lo = emp_std * (dof / chi.inverse_cdf(0.975)).sqrt();
            let sigma_hi = emp_std * (dof / chi.inverse_cdf(0.025)).sqrt();
            [pred_std / sigma_hi, pred_std / sigma_lo]
        }
        _ => [f64::NAN, f64::NAN],
    };
    ParameterSummary {
        truth,
        mean,
        bias_pct: 100.0 * (mean - truth) / truth,
        emp_std,
        pred_std,
        ratio,
        ratio_ci,
    }
}

/// One line of a per-run JSONL file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum JsonlLine {
    /// First line: the configuration the runs share.
    Header { config: Box<McConfig> },
    /// One run.
    Run { record: RunRecord },
}

/// The `kind` of a per-run line (`header`, `run`, or a robot's `robot_header`,
/// `robot_run`), if it has one.
pub fn line_kind(line: &str) -> Option<String> {
    #[derive(Deserialize)]
    struct Kind {
        kind: String,
    }
    serde_json::from_str::<Kind>(line).ok().map(|k| k.kind)
}

/// Every run's estimates have one value per parameter of the model.
/// The largest estimate or standard deviation a record may hold: past it the sums of the
/// summary overflow (a θ of 1e308 gave σ – and a ratio of 0.00).
pub const MAX_RECORD_VALUE: f64 = 1e100;

/// What is wrong with one record for `config`, if anything: estimates of the wrong count, a
/// negative standard deviation, or a converged estimate too large to average.
fn record_problem(config: &McConfig, r: &RunRecord) -> Option<String> {
    let b = config.model.len();
    r.settings.iter().find_map(|s| {
        if s.methods.is_empty() && s.error.is_none() {
            return Some(format!(
                "run of seed {}, {}: no method's outcome and no error (expected one of {} or the error that stopped the run)",
                r.seed,
                s.setting,
                config
                    .methods
                    .iter()
                    .map(|m| m.title())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        s.methods.iter().find_map(|m| {
            let at = format!("run of seed {}, {} {}", r.seed, s.setting, m.method.title());
            estimate_problem(
                &at,
                (&m.theta, &m.std),
                (b, "the model's parameters"),
                converged(m),
            )
        })
    })
}

/// What is wrong with one estimate of a per-run record (`at` names it), if anything: not
/// `count.0` values and σ (`count.1` says of what), a σ that is negative or not a number,
/// or, in a converged run, a value too large to average ([`MAX_RECORD_VALUE`]; a run that
/// did not converge is left out of the summary, whatever it holds).
pub fn estimate_problem(
    at: &str,
    (theta, std): (&[f64], &[f64]),
    count: (usize, &str),
    converged: bool,
) -> Option<String> {
    let (b, of) = count;
    if theta.len() != b || std.len() != b {
        return Some(format!(
            "{at}: {} estimates and {} standard deviations, expected {b} ({of})",
            theta.len(),
            std.len()
        ));
    }
    if let Some(sd) = std.iter().find(|sd| !(**sd >= 0.0)) {
        return Some(format!("{at}: standard deviation {sd} (expected ≥ 0)"));
    }
    let huge = |v: &&f64| !(v.abs() <= MAX_RECORD_VALUE);
    if converged && let Some(v) = theta.iter().chain(std).find(huge) {
        return Some(format!(
            "{at}: value {v:e} of a converged run (expected |x| ≤ {MAX_RECORD_VALUE:e})"
        ));
    }
    None
}

/// One line of per-run files, parsed: its file, its line number and what it holds.
pub struct ParsedLine<L> {
    pub path: String,
    pub line: usize,
    pub parsed: L,
}

/// Every non-empty line of the per-run `files` (path, text) as an `L`. A line that is not
/// one is an error naming its file and line: `foreign` gives what the line is instead from
/// its `kind` (the other Monte Carlo's records), else serde's reason follows `what`.
pub fn jsonl_lines<L: serde::de::DeserializeOwned>(
    files: &[(String, String)],
    foreign: impl Fn(&str) -> Option<&'static str>,
    what: &str,
) -> Result<Vec<ParsedLine<L>>> {
    let mut out = Vec::new();
    for (path, text) in files {
        for (i, line) in text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
        {
            let parsed = serde_json::from_str::<L>(line).map_err(|e| Error::Data {
                path: path.into(),
                what: format!(
                    "line {}: {}",
                    i + 1,
                    line_kind(line)
                        .and_then(|k| foreign(&k))
                        .map_or_else(|| format!("not {what} ({e})"), str::to_string)
                ),
            })?;
            out.push(ParsedLine {
                path: path.clone(),
                line: i + 1,
                parsed,
            });
        }
    }
    Ok(out)
}

/// What a per-run line holds, whatever the Monte Carlo: the shared header or one run.
pub enum HeaderOrRun<H, R> {
    Header(H),
    Run(R),
}

/// A record with the file and line it came from.
pub type LocatedRecord<R> = (String, usize, R);

/// The header the `lines` share and their runs. Every header after the first must equal it
/// (else the error names its file and line: shards of two experiments).
pub fn headers_and_runs<L, H: PartialEq, R>(
    lines: Vec<ParsedLine<L>>,
    split: impl Fn(L) -> HeaderOrRun<H, R>,
) -> Result<(Option<H>, Vec<LocatedRecord<R>>)> {
    let mut header: Option<H> = None;
    let mut runs = Vec::new();
    for l in lines {
        match split(l.parsed) {
            HeaderOrRun::Header(h) => match &header {
                None => header = Some(h),
                Some(existing) if *existing == h => {}
                Some(_) => {
                    return Err(Error::Data {
                        path: l.path.into(),
                        what: format!(
                            "line {}: its configuration differs from the first file's: these shards are not of one experiment",
                            l.line
                        ),
                    });
                }
            },
            HeaderOrRun::Run(r) => runs.push((l.path, l.line, r)),
        }
    }
    Ok((header, runs))
}

/// Parses per-run JSONL files; every file's configuration must be the same.
pub fn read_jsonl(files: &[(String, String)]) -> Result<(McConfig, Vec<RunRecord>)> {
    let lines = jsonl_lines::<JsonlLine>(
        files,
        |kind| {
            kind.starts_with("robot_").then_some(
                "a robot Monte Carlo's record: merge it with --robot FILE.toml, the description it was run with",
            )
        },
        "a Monte Carlo record",
    )?;
    let (config, records) = headers_and_runs(lines, |l| match l {
        JsonlLine::Header { config } => HeaderOrRun::Header(*config),
        JsonlLine::Run { record } => HeaderOrRun::Run(record),
    })?;
    let config = config.ok_or_else(|| Error::Data {
        path: files.first().map_or("merge".into(), |(p, _)| p.into()),
        what: "no header line in any file: not written by `idim montecarlo --per-run`".into(),
    })?;
    if records.is_empty() {
        return Err(Error::Data {
            path: files.first().map_or("merge".into(), |(p, _)| p.into()),
            what: "the files hold a header but no run".into(),
        });
    }
    for (path, line, record) in &records {
        if let Some(what) = record_problem(&config, record) {
            return Err(Error::Data {
                path: path.into(),
                what: format!("line {line}: {what}"),
            });
        }
    }
    Ok((config, records.into_iter().map(|(_, _, r)| r).collect()))
}
