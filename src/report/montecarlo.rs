//! `montecarlo`: predicted against empirical standard deviations — table and JSON. The
//! interface's Monte Carlo screen prints the same rows.

use super::format::significant;
use crate::montecarlo::{McSummary, MethodSummary, ParameterSummary};

/// Header of the Monte Carlo table (see [`row`]).
pub fn header() -> String {
    format!(
        "{:<8} {:<9} {:<6} {:>8} {:>8} {:>7} {:>8} {:>8} {:>6} {:>12} {:>6}",
        "setting",
        "method",
        "param",
        "truth",
        "mean",
        "bias %",
        "emp σ",
        "pred σ",
        "ratio",
        "95% CI",
        "failed"
    )
}

/// One row of the Monte Carlo table: one setting, method and parameter (96 columns, so
/// that the interface's 100-column screen holds it).
pub fn row(m: &MethodSummary, name: &str, p: &ParameterSummary) -> String {
    format!(
        "{:<8} {:<9} {:<6} {:>8} {:>8} {:>7} {:>8} {:>8} {:>6} {:>12} {:>6}",
        m.setting,
        m.method.title(),
        name,
        significant(p.truth, 6),
        shown(p.mean, |v| significant(v, 6)),
        shown(p.bias_pct, |v| format!("{v:.2}")),
        shown(p.emp_std, |v| significant(v, 4)),
        shown(p.pred_std, |v| significant(v, 4)),
        shown(p.ratio, |v| format!("{v:.2}")),
        if p.ratio_ci.iter().all(|v| v.is_finite()) {
            format!("[{:.2},{:.2}]", p.ratio_ci[0], p.ratio_ci[1])
        } else {
            "–".into()
        },
        m.failed.count
    )
}

/// A statistic as text, `–` where there is none (no converged run, or one run only).
fn shown(v: f64, text: impl Fn(f64) -> String) -> String {
    if v.is_finite() { text(v) } else { "–".into() }
}

/// The whole table: a heading, one row per setting, method and parameter, and the runs
/// that did not converge.
pub fn table(summary: &McSummary) -> String {
    let mut out = format!(
        "{} runs (seeds {}..{}), noise {}, plant: {}; statistics over converged runs\n\n",
        summary.runs,
        summary.first_seed,
        summary.first_seed + summary.runs as u64 - 1,
        summary.settings.noise,
        crate::synthetic::plant_description(&summary.settings.plant)
    );
    out.push_str(&header());
    out.push('\n');
    for m in &summary.results {
        for name in summary.settings.model.names() {
            if let Some(p) = m.parameters.get(&name) {
                out.push_str(&row(m, &name, p));
                out.push('\n');
            }
        }
    }
    let failures: Vec<String> = summary
        .results
        .iter()
        .filter(|m| m.failed.count > 0)
        .map(|m| format!("{} {}: {:?}", m.setting, m.method.title(), m.failed.reasons))
        .collect();
    if !failures.is_empty() {
        out.push_str(&format!("\nnot converged: {}\n", failures.join("; ")));
    }
    out
}

/// The summary as pretty JSON (in the order of its fields).
pub fn json(summary: &McSummary) -> String {
    serde_json::to_string_pretty(summary).expect("a Monte Carlo summary serialises")
}
