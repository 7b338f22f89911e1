//! `compare`: models side by side — table and JSON.

use serde::Serialize;

use crate::compare::ModelComparison;

/// The table: one block of lines per model (its terms are long), the numbers aligned.
pub fn table(data: &str, other: Option<&str>, models: &[ModelComparison]) -> String {
    let mut out = format!("models compared on {data}");
    if let Some(o) = other {
        out.push_str(&format!(", cross-tested on {o}"));
    }
    out.push_str(" (IV's fit; AIC and BIC assume a white residual)\n\n");
    out.push_str(&format!(
        "{:<3} {:>3} {:>6} {:>10} {:>10} {:>10} {:>6} {:>12} {:>10} {:>10}\n",
        "#", "b", "N", "s² (N²)", "AIC", "BIC", "lap", "AIV–IV", "cross IDIM", "cross F"
    ));
    let dash = || "–".to_string();
    for (i, m) in models.iter().enumerate() {
        out.push_str(&format!(
            "{:<3} {:>3} {:>6} {:>10.4} {:>10.1} {:>10.1} {:>6} {:>12} {:>10} {:>10}\n",
            i + 1,
            m.parameters,
            m.rows,
            m.residual_variance,
            m.aic,
            m.bic,
            m.lap_share.map_or_else(dash, |s| format!("{:.3}", s)),
            m.aiv_iv_gap
                .as_ref()
                .map_or_else(dash, |(n, z)| format!("{z:.1} σ {n}")),
            m.cross_test_idim_error_pct
                .map_or_else(dash, |e| format!("{e:.3} %")),
            m.cross_test_force_error_pct
                .map_or_else(dash, |e| format!("{e:.3} %")),
        ));
    }
    out.push('\n');
    for (i, m) in models.iter().enumerate() {
        out.push_str(&format!("{}: {}\n", i + 1, m.model));
    }
    out
}

#[derive(Serialize)]
struct Report<'a> {
    data: &'a str,
    other: Option<&'a str>,
    models: &'a [ModelComparison],
}

/// The JSON report: `data`, `other`, `models` (each [`ModelComparison`]).
pub fn json(data: &str, other: Option<&str>, models: &[ModelComparison]) -> String {
    serde_json::to_string_pretty(&Report {
        data,
        other,
        models,
    })
    .expect("a comparison serialises")
}
