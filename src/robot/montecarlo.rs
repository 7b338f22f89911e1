//! The Monte Carlo of a robot: the same experiment simulated with many noise seeds, each
//! identified by LS, IV, AIV and DIDIM, and per base parameter the bias of each method's mean and
//! the ratio of its mean reported σ to the spread of its estimates.
//!
//! This is how the σ a method reports is judged: a ratio near 1 means the σ of one run
//! says how far that run's estimate is from the truth. LS and IV treat the residual as
//! white; under a coloured torque disturbance their σ are too small (ratio below 1), which
//! AIV's noise model is meant to correct. The excitation is the same in every run (the
//! experiment a user repeats); only the noise's seed changes.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use super::automated::{RobotNoiseSettings, identify_robot_aiv};
use super::base_parameters::BaseParameters;
use super::description::RobotDescription;
use super::identify::{RobotSettings, identify_robot_ls};
use super::instrumental::{
    RobotIteration, identify_robot_didim, identify_robot_iv, identify_robot_iv_didim_asked,
    ls_of_runs,
};
use super::simulate::{Stepping, simulate_experiment};
use crate::error::Result;
use crate::estimation::StopReason;
use crate::method::Method;
use crate::montecarlo::{ParameterSummary, summary_of_runs};
use crate::synthetic::Noise;

/// What every run of a robot Monte Carlo shares.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMcConfig {
    pub runs: usize,
    /// Run i uses the noise seed `first_seed + i`.
    pub first_seed: u64,
    pub noise: Noise,
    /// The reference of every joint, the same in every run.
    pub reference: Vec<Vec<f64>>,
    pub stepping: Stepping,
    /// The methods run on every experiment, in the order reported.
    pub methods: Vec<Method>,
    pub settings: RobotSettings,
    pub iteration: RobotIteration,
    pub noise_model: RobotNoiseSettings,
}

/// One method's estimate in one run, or why it failed.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RobotOutcome {
    Estimate {
        theta: Vec<f64>,
        std: Vec<f64>,
        converged: bool,
    },
    Failed(String),
}

/// One method over the runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMcMethod {
    pub method: Method,
    /// Per base parameter, over the runs that gave an estimate and converged.
    pub parameters: Vec<ParameterSummary>,
    /// Runs used (estimated and converged).
    pub used: usize,
    /// Runs left out, by reason ("not converged" or the error).
    pub failures: BTreeMap<String, usize>,
}

/// The Monte Carlo's result.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotMcSummary {
    pub runs: usize,
    pub first_seed: u64,
    pub names: Vec<String>,
    /// The base parameters' true values (the description's truth, regrouped).
    pub truth: Vec<f64>,
    pub methods: Vec<RobotMcMethod>,
}

/// One run: its noise seed and each method's outcome, in the configuration's order (a
/// line of a `--per-run` file).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotRunRecord {
    pub seed: u64,
    pub outcomes: Vec<RobotOutcome>,
}

/// Runs the Monte Carlo (the runs on every core of the current pool; the result does not
/// depend on how many). `progress` is told the number of runs done after each.
pub fn robot_monte_carlo(
    robot: &RobotDescription,
    base: &BaseParameters,
    config: &RobotMcConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<RobotMcSummary> {
    let records = robot_mc_runs(robot, base, config, progress)?;
    Ok(robot_mc_summary(robot, base, &config.methods, &records))
}

/// Every run of the Monte Carlo, in seed order.
pub fn robot_mc_runs(
    robot: &RobotDescription,
    base: &BaseParameters,
    config: &RobotMcConfig,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<RobotRunRecord>> {
    let done = AtomicUsize::new(0);
    (0..config.runs)
        .into_par_iter()
        .map(|i| {
            let seed = config.first_seed + i as u64;
            let outcomes = one_run(robot, base, config, seed);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            Ok(RobotRunRecord {
                seed,
                outcomes: outcomes?,
            })
        })
        .collect()
}

/// The summary of `records` (runs of `methods`, in seed order, none twice; shards merged
/// give exactly the summary of one run over their seeds).
pub fn robot_mc_summary(
    robot: &RobotDescription,
    base: &BaseParameters,
    methods: &[Method],
    records: &[RobotRunRecord],
) -> RobotMcSummary {
    let truth = base.values(&robot.true_parameters());
    let summaries = methods
        .iter()
        .enumerate()
        .map(|(m, &method)| summarise(method, &truth, records.iter().map(|r| &r.outcomes[m])))
        .collect();
    RobotMcSummary {
        runs: records.len(),
        first_seed: records.first().map_or(0, |r| r.seed),
        names: base.names(),
        truth,
        methods: summaries,
    }
}

/// One experiment and every method's outcome on it (a simulation that fails is an error
/// of the whole Monte Carlo: its truth is not a robot the simulator can run).
fn one_run(
    robot: &RobotDescription,
    base: &BaseParameters,
    config: &RobotMcConfig,
    seed: u64,
) -> Result<Vec<RobotOutcome>> {
    let data = simulate_experiment(
        robot,
        config.reference.clone(),
        config.stepping,
        &config.noise,
        seed,
        format!("Monte Carlo run, seed {seed}"),
    )?;
    let (settings, iteration) = (&config.settings, &config.iteration);
    let asked = |m: Method| config.methods.contains(&m);
    // IV and DIDIM asked together share their LS and first simulation, as `identify` does
    // (each result is its run alone's: tests/robot_methods.rs).
    let (mut iv, mut didim) = identify_robot_iv_didim_asked(
        robot,
        base,
        &data,
        settings,
        iteration,
        (asked(Method::Iv), asked(Method::Didim)),
    );
    // LS is where IV and DIDIM start: taken from their run when one ran (the same solve).
    let mut ls = asked(Method::Ls).then(|| match ls_of_runs(iv.as_ref(), didim.as_ref()) {
        Some(ls) => Ok(ls),
        None => identify_robot_ls(&robot.model, base, &data, settings),
    });
    let mut aiv = asked(Method::Aiv)
        .then(|| identify_robot_aiv(robot, base, &data, settings, iteration, &config.noise_model));
    let mut outcomes = Vec::with_capacity(config.methods.len());
    for method in &config.methods {
        // Each was run above; a method listed twice is run again.
        let outcome = match method {
            Method::Ls => ls
                .take()
                .unwrap_or_else(|| identify_robot_ls(&robot.model, base, &data, settings))
                .map(|e| (StopReason::Direct, e.theta, e.std)),
            Method::Iv => iv
                .take()
                .unwrap_or_else(|| identify_robot_iv(robot, base, &data, settings, iteration))
                .map(|r| (r.stop, r.iv.theta, r.iv.std)),
            Method::Aiv => aiv
                .take()
                .unwrap_or_else(|| {
                    identify_robot_aiv(robot, base, &data, settings, iteration, &config.noise_model)
                })
                .map(|r| (r.stop, r.aiv.theta, r.aiv.std)),
            Method::Didim => didim
                .take()
                .unwrap_or_else(|| identify_robot_didim(robot, base, &data, settings, iteration))
                .map(|r| (r.stop, r.didim.theta, r.didim.std)),
        };
        outcomes.push(match outcome {
            // A run whose iterations diverged failed, as one whose first did.
            Ok((StopReason::Diverged { why, .. }, _, _)) => RobotOutcome::Failed(why),
            Ok((stop, theta, std)) => RobotOutcome::Estimate {
                theta,
                std,
                converged: matches!(stop, StopReason::Direct | StopReason::Converged),
            },
            Err(e) => RobotOutcome::Failed(e.to_string()),
        });
    }
    Ok(outcomes)
}

/// A method's summary over its runs' outcomes.
fn summarise<'a>(
    method: Method,
    truth: &[f64],
    outcomes: impl Iterator<Item = &'a RobotOutcome>,
) -> RobotMcMethod {
    let mut failures = BTreeMap::new();
    let mut used: Vec<(&[f64], &[f64])> = Vec::new();
    for outcome in outcomes {
        match outcome {
            RobotOutcome::Estimate {
                theta,
                std,
                converged: true,
            } => used.push((theta, std)),
            RobotOutcome::Estimate { .. } => {
                *failures.entry("not converged".to_string()).or_insert(0) += 1
            }
            RobotOutcome::Failed(why) => *failures.entry(why.clone()).or_insert(0) += 1,
        }
    }
    let parameters = truth
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            let values: Vec<f64> = used.iter().map(|(theta, _)| theta[k]).collect();
            let stds: Vec<f64> = used.iter().map(|(_, std)| std[k]).collect();
            summary_of_runs(t, &values, &stds)
        })
        .collect();
    RobotMcMethod {
        method,
        parameters,
        used: used.len(),
        failures,
    }
}
