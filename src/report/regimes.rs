//! `montecarlo --regimes`: one line per regime, setting and method, with the bias and the
//! σ ratio (predicted over empirical) of every parameter — table and JSON.

use crate::montecarlo::ParameterSummary;
use crate::regimes::RegimeResult;

/// A number or `–`.
fn cell(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "–".into()
    }
}

/// The whole matrix as a table.
pub fn table(results: &[RegimeResult]) -> String {
    let Some(first) = results.first() else {
        return String::new();
    };
    let names = &first.summary.settings.model.names();
    let runs = first.summary.runs;
    let mut out = format!(
        "{runs} runs per regime (seeds {}..{}), truth {}; bias % and σ ratio (predicted / empirical) over converged runs\n\n",
        first.summary.first_seed,
        first.summary.first_seed + runs as u64 - 1,
        names
            .iter()
            .zip(&first.summary.settings.truth)
            .map(|(n, v)| format!("{n} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut header = format!("{:<16} {:<7} {:<9}", "regime", "setting", "method");
    for n in names {
        header.push_str(&format!(" {:>8}", format!("{n} %")));
    }
    for n in names {
        header.push_str(&format!(" {:>7}", format!("{n} σr")));
    }
    header.push_str(&format!(" {:>6}", "failed"));
    out.push_str(&header);
    out.push('\n');
    for r in results {
        for m in &r.summary.results {
            let mut line = format!("{:<16} {:<7} {:<9}", r.name, m.setting, m.method.title());
            let mut cells = |width: usize, stat: fn(&ParameterSummary) -> f64| {
                for n in names {
                    let text = m
                        .parameters
                        .get(n.as_str())
                        .map_or("–".into(), |p| cell(stat(p), 2));
                    line.push_str(&format!(" {text:>width$}"));
                }
            };
            cells(8, |p| p.bias_pct);
            cells(7, |p| p.ratio);
            line.push_str(&format!(" {:>6}", m.failed.count));
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }
    out
}

/// The matrix as pretty JSON.
pub fn json(results: &[RegimeResult]) -> String {
    serde_json::to_string_pretty(results).expect("a regime matrix serialises")
}
