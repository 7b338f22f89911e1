//! Cross-validation: parameters identified on one data set, judged on another, as the EMPS
//! benchmark reports it — the IDIM relative error 100·‖y − Wθ‖/‖y‖ on the other set's
//! regression (same filters), and the relative errors of a closed-loop simulation of the
//! other experiment (its reference and, for the pulse experiment, its extra force input),
//! started where the record starts, against its measured position, velocity and force.

use serde::Serialize;

use crate::dataset::Dataset;
use crate::error::Result;
use crate::identify::{DataSummary, Problem, identify};
use crate::result::{Method, MethodResult};
use crate::settings::Settings;
use crate::signal::{butterworth_lowpass, diffcent, filtfilt};
use crate::simulation::measured_start;
use crate::synthetic::relative_error_pct;

/// One method's cross-validation.
#[derive(Debug, Clone, Serialize)]
pub struct MethodValidation {
    /// The identification on the training data.
    pub identified: MethodResult,
    pub idim_rel_error_pct: f64,
    pub position_rel_error_pct: f64,
    /// Against the measured velocity estimated as in LS (Butterworth fq, central differences).
    pub velocity_rel_error_pct: f64,
    pub force_rel_error_pct: f64,
}

/// The whole cross-validation.
#[derive(Debug, Clone, Serialize)]
pub struct Validation {
    pub train: DataSummary,
    pub test: DataSummary,
    pub settings: Settings,
    pub results: Vec<MethodValidation>,
    /// The methods asked for that gave no result on the identification data, each with
    /// its error (the others are validated; the command then exits non-zero).
    pub failures: Vec<crate::identify::MethodFailure>,
}

/// Largest relative difference of the two data sets' sampling rates: the settings (cut-offs,
/// decimation) are those of the identification data and must hold for the test data too.
pub const MAX_RATE_MISMATCH: f64 = 0.01;

/// Identifies on `train`, validates on `test` (sampled at the same rate).
pub fn cross_validate(
    train: &Dataset,
    test: &Dataset,
    settings: &Settings,
    methods: &[Method],
) -> Result<Validation> {
    check_rate(&train.source, train.sample_rate(), test)?;
    let id = identify(train, settings, methods)?;
    let mut v = validate_results(id.data, test, settings, id.results)?;
    v.failures = id.failures;
    Ok(v)
}

/// Validates on `test` the results of an identification on the data `train` summarises
/// (those of `identify`, or the interface's, a method stepped part-way included).
pub fn validate_results(
    train: DataSummary,
    test: &Dataset,
    settings: &Settings,
    identified: Vec<MethodResult>,
) -> Result<Validation> {
    check_rate(&train.path, train.sample_rate, test)?;
    let methods: Vec<Method> = identified.iter().map(|r| r.method).collect();
    let problem = Problem::new(test, settings, &methods)?;
    let ts = test.ts;
    let filter = butterworth_lowpass(
        settings.butterworth_order(),
        settings.fq() / (test.sample_rate() / 2.0),
    )?;
    let velocity = diffcent(&filtfilt(&filter, &test.qm)?, ts);
    let force: Vec<f64> = test
        .vir
        .iter()
        .map(|v| settings.controller().gtau * v)
        .collect();
    let results = identified
        .into_iter()
        .map(|r| {
            let reg = problem.regression_of(r.method);
            let residual = reg.residual(&r.estimate.theta);
            let idim = 100.0 * residual.iter().map(|e| e * e).sum::<f64>().sqrt() / reg.y.norm();
            let run = reg
                .simulator
                .simulate_from(&r.estimate.theta, measured_start(&test.qm, ts))?;
            let sim_force: Vec<f64> = run
                .nu
                .iter()
                .map(|v| settings.controller().gtau * v)
                .collect();
            Ok(MethodValidation {
                idim_rel_error_pct: idim,
                position_rel_error_pct: relative_error_pct(&test.qm, &run.q),
                velocity_rel_error_pct: relative_error_pct(&velocity, &run.qd),
                force_rel_error_pct: relative_error_pct(&force, &sim_force),
                identified: r,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Validation {
        train,
        test: DataSummary::of(test),
        settings: settings.clone(),
        results,
        failures: vec![],
    })
}

/// The test data are sampled within [`MAX_RATE_MISMATCH`] of the identification data's
/// rate `fs_train` (the settings, cut-offs and decimation, are the identification data's).
fn check_rate(train: &str, fs_train: f64, test: &Dataset) -> Result<()> {
    let fs_test = test.sample_rate();
    if ((fs_test - fs_train) / fs_train).abs() <= MAX_RATE_MISMATCH {
        return Ok(());
    }
    Err(crate::error::Error::Data {
        path: test.source.clone().into(),
        what: format!(
            "sampled at {fs_test:.6} Hz, the identification data {train} at {fs_train:.6} Hz: \
             validate on data of the same sampling rate"
        ),
    })
}
