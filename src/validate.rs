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
    let (fs_train, fs_test) = (train.sample_rate(), test.sample_rate());
    if ((fs_test - fs_train) / fs_train).abs() > MAX_RATE_MISMATCH {
        return Err(crate::error::Error::Data {
            path: test.source.clone().into(),
            what: format!(
                "sampled at {fs_test:.6} Hz, the identification data {} at {fs_train:.6} Hz: \
                 validate on data of the same sampling rate",
                train.source
            ),
        });
    }
    let id = identify(train, settings, methods)?;
    let problem = Problem::new(test, settings, methods)?;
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
    let results = id
        .results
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
        train: id.data,
        test: DataSummary::of(test),
        settings: settings.clone(),
        results,
    })
}
