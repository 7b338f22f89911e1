//! Number formats shared by the tables and the interface.

use std::fmt::Write as _;

use crate::result::MethodResult;

/// `value (rel std %)` as in the paper's tables.
pub fn value_with_rel_std(value: f64, rel_std_pct: f64) -> String {
    cell(value, rel_std_pct, 6)
}

/// Cell text of one estimate: value to `digits` significant digits and relative σ (to two
/// decimals as the paper's tables; below 0.005 % to one significant digit, never `0.00%`).
pub fn cell(value: f64, rel_std_pct: f64, digits: usize) -> String {
    format!(
        "{} ({}%)",
        significant(value, digits),
        relative_std_text(rel_std_pct)
    )
}

/// A relative σ in %, two decimals; a σ too small for them to one significant digit.
pub fn relative_std_text(rel_std_pct: f64) -> String {
    match rel_std_pct {
        r if r > 0.0 && r < 0.005 => significant(r, 1),
        r => format!("{r:.2}"),
    }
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

/// `v` with at most `digits` significant digits, as many as fit in `width` characters (at
/// least one digit: a number is never cut by its column).
pub fn significant_within(v: f64, digits: usize, width: usize) -> String {
    (1..=digits.max(1))
        .rev()
        .map(|d| significant(v, d))
        .find(|t| t.chars().count() <= width)
        .unwrap_or_else(|| significant(v, 1))
}

/// Iterations and stop reason, e.g. `5 converged`.
pub fn iterations_text(r: &MethodResult) -> String {
    match r.estimate.stop.iterations {
        None => "–".into(),
        Some(n) => format!("{n} {}", r.estimate.stop.stop_reason.name()),
    }
}

/// A stop reason in a narrow column.
pub fn short_reason(name: &str) -> &str {
    match name {
        "converged" => "conv.",
        "cap_reached" => "cap",
        "cycling" => "cycle",
        "diverged" => "div.",
        "in_progress" => "running",
        other => other,
    }
}

/// `rows` as columns aligned on each column's widest cell, two spaces apart, every line
/// after `indent` and without trailing spaces.
pub(crate) fn write_aligned(out: &mut String, rows: &[Vec<String>], indent: &str) {
    let columns = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..columns)
        .map(|c| {
            rows.iter()
                .filter_map(|r| r.get(c))
                .map(|cell| cell.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    for row in rows {
        let cells: Vec<String> = row
            .iter()
            .zip(&widths)
            .map(|(cell, w)| format!("{cell:<w$}"))
            .collect();
        let _ = writeln!(out, "{indent}{}", cells.join("  ").trim_end());
    }
}

#[cfg(test)]
mod tests {
    use super::cell;

    /// A σ is never shown as zero: below 0.005 % it keeps one significant digit.
    #[test]
    fn a_small_sigma_is_not_zero() {
        assert_eq!(cell(95.1, 0.2134, 6), "95.1000 (0.21%)");
        assert_eq!(cell(95.1, 0.0042, 6), "95.1000 (0.004%)");
        assert_eq!(cell(95.1, 0.0, 6), "95.1000 (0.00%)");
    }
}
