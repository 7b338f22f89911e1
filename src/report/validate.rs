//! `validate`: identification on one data set, errors on another — table and JSON.

use std::collections::BTreeMap;

use serde::Serialize;

use super::identify::{ParameterReport, parameters};
use crate::identify::DataSummary;
use crate::method::Method;
use crate::result::Warning;
use crate::settings::Settings;
use crate::validate::Validation;

/// The table: one line per method with its IDIM and simulation errors.
pub fn table(v: &Validation) -> String {
    let mut out = format!(
        "identified on {}, validated on {}\n\n",
        v.train.path, v.test.path
    );
    out.push_str(&format!(
        "{:<10} {:>12} {:>12} {:>12} {:>12}\n",
        "method", "IDIM err %", "position %", "velocity %", "force %"
    ));
    for r in &v.results {
        out.push_str(&format!(
            "{:<10} {:>12.4} {:>12.4} {:>12.4} {:>12.4}\n",
            r.identified.method.title(),
            r.idim_rel_error_pct,
            r.position_rel_error_pct,
            r.velocity_rel_error_pct,
            r.force_rel_error_pct
        ));
    }
    for f in &v.failures {
        out.push_str(&format!(
            "\n{} gave no result: {}\n",
            f.method.title(),
            f.error
        ));
    }
    out
}

/// The JSON report: `train`, `test`, `settings`, `results`, `failures`.
#[derive(Serialize)]
pub struct ValidateReport<'a> {
    pub train: &'a DataSummary,
    pub test: &'a DataSummary,
    pub settings: &'a Settings,
    pub results: Vec<MethodValidationReport<'a>>,
    pub failures: &'a [crate::identify::MethodFailure],
}

/// One method's parameters and errors on the test data.
#[derive(Serialize)]
pub struct MethodValidationReport<'a> {
    pub method: Method,
    pub parameters: BTreeMap<&'a str, ParameterReport>,
    pub idim_rel_error_pct: f64,
    pub position_rel_error_pct: f64,
    pub velocity_rel_error_pct: f64,
    pub force_rel_error_pct: f64,
    pub warnings: &'a [Warning],
}

/// The cross-validation as pretty JSON.
pub fn json(v: &Validation) -> String {
    super::pretty_json(&ValidateReport {
        train: &v.train,
        test: &v.test,
        settings: &v.settings,
        failures: &v.failures,
        results: v
            .results
            .iter()
            .map(|r| MethodValidationReport {
                method: r.identified.method,
                parameters: parameters(&r.identified),
                idim_rel_error_pct: r.idim_rel_error_pct,
                position_rel_error_pct: r.position_rel_error_pct,
                velocity_rel_error_pct: r.velocity_rel_error_pct,
                force_rel_error_pct: r.force_rel_error_pct,
                warnings: &r.identified.warnings,
            })
            .collect(),
    })
}
