//! `identify`: the paper's table (one column per method) and the JSON report.

use std::collections::BTreeMap;

use serde::Serialize;

use super::format::{significant, value_with_rel_std};
use super::rows::{Row, Width};
use crate::choice::Choice;
use crate::diagnostics::Whiteness;
use crate::estimation::{ArModel, NoiseSchedule, Stage, StopReason};
use crate::identify::{DataSummary, Identification};
use crate::method::Method;
use crate::result::{CrossCheck, IrwInfo, MethodResult, Warning};
use crate::settings::{DerivativeSource, Settings};

/// Width of a method's column.
const COLUMN: usize = 24;
/// Width of the label column.
const LABEL: usize = 12;

/// The paper's table: one column per method.
pub fn table(id: &Identification) -> String {
    let mut out = heading(id);
    out.push_str(&format!("{:<LABEL$}", ""));
    for r in &id.results {
        out.push_str(&format!("{:>COLUMN$}", r.method.title()));
    }
    out.push('\n');
    out.push_str(&parameter_rows(&id.results));
    for row in Row::TABLE {
        out.push_str(&format!("{:<LABEL$}", row.label(Width::Full)));
        for r in &id.results {
            let text = row.text(r, &r.estimate, Width::Full);
            out.push_str(&format!("{text:>w$} ", w = COLUMN - 1));
        }
        out.push('\n');
    }
    out.push_str(&warning_lines(&id.results));
    for f in &id.failures {
        out.push_str(&format!(
            "\n{} gave no result: {}\n",
            f.method.title(),
            f.error
        ));
    }
    if let Some(v) = crate::warnings::verdict(&id.results) {
        out.push_str(&format!("\n{}\n", v.sentence()));
    }
    out
}

/// The line naming the data and the settings.
fn heading(id: &Identification) -> String {
    let s = &id.settings;
    format!(
        "{}: {} samples at {:.1} Hz; fq {} Hz, fp {:.2} Hz, nd {}, max AR {}, {}\n\n",
        id.data.path,
        id.data.samples,
        id.data.sample_rate,
        significant(s.fq(), 4),
        s.fp(),
        s.nd(),
        s.iteration().max_ar,
        model_words(s.model()),
    )
}

/// The model in the heading: `symmetric friction, offset` for the shorthands' models, the
/// terms otherwise.
fn model_words(model: &crate::model::Model) -> String {
    if !model.is_classic() {
        return format!("model {}", model.text());
    }
    let offset = if model.has_offset() { ", offset" } else { "" };
    format!("{} friction{offset}", model.friction().name())
}

/// One line per parameter: `value (rel std %)`, marked `!` where the method has warnings.
fn parameter_rows(results: &[MethodResult]) -> String {
    let names = results.first().map(|r| r.names.clone()).unwrap_or_default();
    let mut out = String::new();
    for (j, name) in names.iter().enumerate() {
        out.push_str(&format!("{name:<LABEL$}"));
        for r in results {
            let mark = if r.warnings.is_empty() { " " } else { "!" };
            let cell = value_with_rel_std(r.estimate.theta[j], r.estimate.rel_std_pct[j]);
            out.push_str(&format!("{:>w$}{mark}", cell, w = COLUMN - 1));
        }
        out.push('\n');
    }
    out
}

/// Every warning, one line each, after a blank line (nothing when there are none).
fn warning_lines(results: &[MethodResult]) -> String {
    let lines: Vec<String> = results
        .iter()
        .flat_map(|r| {
            r.warnings
                .iter()
                .map(move |w| format!("! {} [{}]: {}\n", r.method.title(), w.code, w.message))
        })
        .collect();
    if lines.is_empty() {
        String::new()
    } else {
        format!("\n{}", lines.concat())
    }
}

/// The JSON report: `data`, `settings`, `results`.
#[derive(Serialize)]
pub struct IdentifyReport<'a> {
    pub data: &'a DataSummary,
    pub settings: &'a Settings,
    pub results: Vec<MethodReport<'a>>,
    /// The methods asked for that gave no result, each with its error (the command then
    /// exits non-zero).
    pub failures: &'a [crate::identify::MethodFailure],
    /// Which estimate to report and why (the AIV–IV cross-check), if AIV ran.
    pub verdict: Option<String>,
}

/// One estimate of a parameter.
#[derive(Serialize)]
pub struct ParameterReport {
    pub value: f64,
    pub std: f64,
    pub rel_std_pct: f64,
}

/// Parameters by name.
pub fn parameters(r: &MethodResult) -> BTreeMap<&str, ParameterReport> {
    r.names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let e = &r.estimate;
            let p = ParameterReport {
                value: e.theta[j],
                std: e.std[j],
                rel_std_pct: e.rel_std_pct[j],
            };
            (name.as_str(), p)
        })
        .collect()
}

/// One method's JSON object (stable names; see the README).
#[derive(Serialize)]
pub struct MethodReport<'a> {
    pub method: Method,
    pub derivatives: DerivativeSource,
    pub noise_schedule: Option<NoiseSchedule>,
    pub parameters: BTreeMap<&'a str, ParameterReport>,
    pub rel_std_sym_pct: Option<Vec<f64>>,
    pub covariance: Vec<Vec<f64>>,
    pub iterations: Option<usize>,
    pub stop_reason: &'static str,
    pub stop_detail: &'a StopReason,
    pub ar_order: Option<usize>,
    pub noise_model: &'a Option<ArModel>,
    pub irw: &'a Option<IrwInfo>,
    pub residual_variance: f64,
    pub samples_used: usize,
    pub condition_number: f64,
    pub idim_rel_error_pct: f64,
    pub model_error_share: Option<f64>,
    pub derivative_bias: &'a Option<Vec<f64>>,
    pub regressor_lead_samples: f64,
    pub whiteness: &'a Whiteness,
    pub warnings: &'a [Warning],
    pub history: Vec<IterationReport<'a>>,
    /// AIV: IV recomputed on AIV's derivatives, when the table's IV uses others.
    pub iv_cross_check: &'a Option<CrossCheck>,
    /// The residual against position and velocity.
    pub diagnostics: Option<DiagnosticsReport<'a>>,
}

/// Where the residual lives: the spatial periodogram's peak, the binned residuals.
#[derive(Serialize)]
pub struct DiagnosticsReport<'a> {
    pub spatial_peak_period_m: Option<f64>,
    pub spatial_peak_amplitude_n: Option<f64>,
    pub spatial_peak_variance_share: Option<f64>,
    pub spatial_peak_f_statistic: Option<f64>,
    pub spatial_peak_direction_mismatch: Option<f64>,
    pub residual_by_position: &'a [crate::residual_map::Bin],
    pub residual_by_velocity: &'a [crate::residual_map::Bin],
}

impl<'a> DiagnosticsReport<'a> {
    fn new(m: &'a crate::residual_map::ResidualMap) -> Self {
        DiagnosticsReport {
            spatial_peak_period_m: m.spatial_peak.map(|p| p.period_m),
            spatial_peak_amplitude_n: m.spatial_peak.map(|p| p.amplitude_n),
            spatial_peak_variance_share: m.spatial_peak.map(|p| p.variance_share),
            spatial_peak_f_statistic: m.spatial_peak.map(|p| p.f_statistic),
            spatial_peak_direction_mismatch: m.spatial_peak.and_then(|p| p.direction_mismatch),
            residual_by_position: &m.by_position,
            residual_by_velocity: &m.by_velocity,
        }
    }
}

/// One iteration of IV or AIV.
#[derive(Serialize)]
pub struct IterationReport<'a> {
    pub iteration: usize,
    pub stage: Stage,
    pub theta: &'a [f64],
    pub rel_std_pct: &'a [f64],
    pub change: f64,
    pub residual_change: Option<f64>,
    pub residual_rms: f64,
    pub noise_model_order: usize,
    pub noise_model_from: Option<usize>,
    pub ar_order_chosen: Option<usize>,
    pub ljung_box_q: f64,
}

impl<'a> MethodReport<'a> {
    /// The report of one method's result.
    pub fn new(r: &'a MethodResult) -> Self {
        let e = &r.estimate;
        MethodReport {
            method: r.method,
            derivatives: r.derivatives,
            noise_schedule: r.noise_schedule,
            parameters: parameters(r),
            rel_std_sym_pct: e.rel_std_sym_pct(),
            covariance: e
                .covariance
                .row_iter()
                .map(|row| row.iter().copied().collect())
                .collect(),
            iterations: e.stop.iterations,
            stop_reason: e.stop.stop_reason.name(),
            stop_detail: &e.stop.stop_reason,
            ar_order: r.ar_order(),
            noise_model: &r.noise_model,
            irw: &r.irw,
            residual_variance: e.residual_variance,
            samples_used: e.samples_used,
            condition_number: e.condition_number,
            idim_rel_error_pct: e.idim_rel_error_pct,
            model_error_share: r.model_error_share,
            derivative_bias: &r.derivative_bias,
            regressor_lead_samples: r.regressor_lead_samples,
            whiteness: &e.whiteness,
            warnings: &r.warnings,
            iv_cross_check: &r.iv_cross_check,
            diagnostics: r.residual_map.as_ref().map(DiagnosticsReport::new),
            history: r
                .history
                .iter()
                .map(|h| IterationReport {
                    iteration: h.iteration,
                    stage: h.stage,
                    theta: &h.estimate.theta,
                    rel_std_pct: &h.estimate.rel_std_pct,
                    change: h.change,
                    residual_change: h.residual_change,
                    residual_rms: h.residual_rms,
                    noise_model_order: h.noise_model.order,
                    noise_model_from: h.noise_model_from,
                    ar_order_chosen: h.ar_order_chosen,
                    ljung_box_q: h.estimate.whiteness.ljung_box.q,
                })
                .collect(),
        }
    }
}

/// The whole identification as pretty JSON.
pub fn json(id: &Identification) -> String {
    super::pretty_json(&IdentifyReport {
        data: &id.data,
        settings: &id.settings,
        results: id.results.iter().map(MethodReport::new).collect(),
        failures: &id.failures,
        verdict: crate::warnings::verdict(&id.results).map(|v| v.sentence()),
    })
}
