//! Renderings of an [`Identification`]: the paper's table layout and a JSON report with
//! stable names. The interface formats the same structs, so every view shows the same
//! numbers.

use serde_json::{Map, Value, json};

use crate::identify::Identification;
use crate::result::MethodResult;

/// `value (rel std %)` as in the paper's tables.
pub fn value_with_rel_std(value: f64, rel_std_pct: f64) -> String {
    format!("{} ({:.2}%)", significant(value, 6), rel_std_pct)
}

/// A number to `digits` significant digits, without exponent for ordinary magnitudes.
pub fn significant(v: f64, digits: usize) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor() as i32;
    if !(-4..=7).contains(&magnitude) {
        return format!("{:.*e}", digits.saturating_sub(1), v);
    }
    let decimals = (digits as i32 - 1 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A p-value for display: `<1e-300` below what a double holds, else 3 significant digits.
pub fn p_value_text(p: Option<f64>) -> String {
    match p {
        None => "–".into(),
        Some(p) if p < 1e-300 => "<1e-300".into(),
        Some(p) if p < 1e-3 => format!("{p:.1e}"),
        Some(p) => format!("{p:.3}"),
    }
}

/// Iterations and stop reason, e.g. `5 converged`.
pub fn iterations_text(r: &MethodResult) -> String {
    match r.estimate.stop.iterations {
        None => "–".into(),
        Some(n) => format!("{n} {}", r.estimate.stop.stop_reason.name()),
    }
}

/// How one summary row of the table reads a result.
type RowText = fn(&MethodResult) -> String;

/// The paper's table: one column per method.
pub fn table(id: &Identification) -> String {
    let mut out = String::new();
    let s = &id.settings;
    out.push_str(&format!(
        "{}: {} samples at {:.1} Hz; fq {} Hz, fp {:.2} Hz, nd {}, max AR {}, {} friction{}\n\n",
        id.data.path,
        id.data.samples,
        id.data.sample_rate,
        significant(s.fq(), 4),
        s.fp(),
        s.nd(),
        s.iteration().max_ar,
        match s.model().friction {
            crate::model::Friction::Symmetric => "symmetric",
            crate::model::Friction::Asymmetric => "asymmetric",
        },
        if s.model().offset { ", offset" } else { "" },
    ));
    let col = 24;
    out.push_str(&format!("{:<12}", ""));
    for r in &id.results {
        out.push_str(&format!("{:>col$}", r.method.title()));
    }
    out.push('\n');
    let names = id
        .results
        .first()
        .map(|r| r.names.clone())
        .unwrap_or_default();
    for (j, name) in names.iter().enumerate() {
        out.push_str(&format!("{name:<12}"));
        for r in &id.results {
            let mark = if r.warnings.is_empty() { " " } else { "!" };
            let cell = value_with_rel_std(r.estimate.theta[j], r.estimate.rel_std_pct[j]);
            out.push_str(&format!("{:>w$}{mark}", cell, w = col - 1));
        }
        out.push('\n');
    }
    let rows: [(&str, RowText); 7] = [
        ("derivatives", |r| {
            format!("{:?}", r.derivatives).to_lowercase()
        }),
        ("iterations", iterations_text),
        ("AR order", |r| {
            r.ar_order().map_or("–".into(), |p| p.to_string())
        }),
        ("LB Q(20)", |r| {
            format!("{:.1}", r.estimate.whiteness.ljung_box.q)
        }),
        ("LB p-value", |r| {
            p_value_text(r.estimate.whiteness.ljung_box.p_value)
        }),
        ("rel. error %", |r| {
            format!("{:.4}", r.estimate.idim_rel_error_pct)
        }),
        ("lead (samp.)", |r| {
            format!("{:+.3}", r.regressor_lead_samples)
        }),
    ];
    for (label, f) in rows {
        out.push_str(&format!("{label:<12}"));
        for r in &id.results {
            out.push_str(&format!("{:>w$} ", f(r), w = col - 1));
        }
        out.push('\n');
    }
    let warnings: Vec<String> = id
        .results
        .iter()
        .flat_map(|r| {
            r.warnings
                .iter()
                .map(move |w| format!("! {} [{}]: {}", r.method.title(), w.code, w.message))
        })
        .collect();
    if !warnings.is_empty() {
        out.push('\n');
        for w in warnings {
            out.push_str(&w);
            out.push('\n');
        }
    }
    out
}

/// Parameters as `{"M": {"value", "std", "rel_std_pct"}, …}`.
pub fn parameters_json(r: &MethodResult) -> Value {
    let mut m = Map::new();
    for (j, name) in r.names.iter().enumerate() {
        m.insert(
            name.to_string(),
            json!({
                "value": r.estimate.theta[j],
                "std": r.estimate.std[j],
                "rel_std_pct": r.estimate.rel_std_pct[j],
            }),
        );
    }
    Value::Object(m)
}

/// One method's JSON object (stable names; see the README).
pub fn method_json(r: &MethodResult) -> Value {
    let e = &r.estimate;
    let history: Vec<Value> = r
        .history
        .iter()
        .map(|h| {
            json!({
                "iteration": h.iteration,
                "stage": h.stage,
                "theta": h.estimate.theta,
                "rel_std_pct": h.estimate.rel_std_pct,
                "change": h.change,
                "residual_change": h.residual_change,
                "residual_rms": h.residual_rms,
                "noise_model_order": h.noise_model.order,
                "noise_model_from": h.noise_model_from,
                "ar_order_chosen": h.ar_order_chosen,
                "ljung_box_q": h.estimate.whiteness.ljung_box.q,
            })
        })
        .collect();
    json!({
        "method": r.method.key(),
        "derivatives": r.derivatives,
        "noise_schedule": r.noise_schedule,
        "parameters": parameters_json(r),
        "rel_std_sym_pct": e.rel_std_sym_pct(),
        "covariance": e.covariance.row_iter().map(|row| row.iter().copied().collect::<Vec<f64>>()).collect::<Vec<_>>(),
        "iterations": e.stop.iterations,
        "stop_reason": e.stop.stop_reason.name(),
        "stop_detail": e.stop.stop_reason,
        "ar_order": r.ar_order(),
        "noise_model": r.noise_model,
        "irw": r.irw,
        "residual_variance": e.residual_variance,
        "samples_used": e.samples_used,
        "condition_number": e.condition_number,
        "idim_rel_error_pct": e.idim_rel_error_pct,
        "model_error_share": r.model_error_share,
        "regressor_lead_samples": r.regressor_lead_samples,
        "whiteness": {
            "bound": e.whiteness.bound,
            "acf": e.whiteness.acf,
            "outside": e.whiteness.outside,
            "samples": e.whiteness.samples,
            "ljung_box": e.whiteness.ljung_box,
        },
        "warnings": r.warnings,
        "history": history,
    })
}

/// The whole identification as one JSON object: `data`, `settings`, `results`.
pub fn json(id: &Identification) -> Value {
    json!({
        "data": id.data,
        "settings": id.settings,
        "results": id.results.iter().map(method_json).collect::<Vec<_>>(),
    })
}

/// Header of the Monte Carlo table (see [`mc_row`]).
pub fn mc_header() -> String {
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
pub fn mc_row(
    m: &crate::montecarlo::MethodSummary,
    name: &str,
    p: &crate::montecarlo::ParameterSummary,
) -> String {
    format!(
        "{:<8} {:<9} {:<6} {:>8} {:>8} {:>7.2} {:>8} {:>8} {:>6.2} {:>12} {:>6}",
        m.setting,
        m.method.title(),
        name,
        significant(p.truth, 6),
        significant(p.mean, 6),
        p.bias_pct,
        significant(p.emp_std, 4),
        significant(p.pred_std, 4),
        p.ratio,
        format!("[{:.2},{:.2}]", p.ratio_ci[0], p.ratio_ci[1]),
        m.failed.count
    )
}
