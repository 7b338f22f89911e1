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

/// The cell of a value and its relative σ that fits a column `col` wide beside its change
/// mark: the paper's `value (σ%)` to `digits` digits, else, with 5 and then 4 digits (at
/// 4, LS's 94.9071 and IV's 94.9145 both showed 94.91), without the space and with the σ
/// to two decimals, two significant digits or one (never rounded to zero). None where not
/// even 4 digits fit with a σ.
pub fn fitted_cell(value: f64, rel_std_pct: f64, digits: usize, col: usize) -> Option<String> {
    let sigmas: Vec<String> = [
        format!("{rel_std_pct:.2}"),
        significant(rel_std_pct, 2),
        significant(rel_std_pct, 1),
    ]
    .into_iter()
    .filter(|r| !r.trim_start_matches(['0', '.']).is_empty())
    .collect();
    let tight = |d: usize| {
        let v = significant(value, d);
        sigmas.iter().map(move |r| format!("{v}({r}%)"))
    };
    std::iter::once(cell(value, rel_std_pct, digits))
        .chain(tight(digits.max(5)).take(1))
        .chain(tight(5))
        .chain(tight(4))
        .find(|t| t.chars().count() < col)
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

#[cfg(test)]
mod fitted_cell_tests {
    use super::fitted_cell;

    /// The value's digits come before the σ's: in a 13-wide column LS's 94.9071 and IV's
    /// 94.9145 are told apart (both were 94.91), and a σ is shortened, never made zero.
    #[test]
    fn digits_first_then_the_sigma_shortened() {
        let cell = |v, r, col| fitted_cell(v, r, 6, col).unwrap_or_default();
        assert_eq!(cell(94.9071, 0.2134, 19), "94.9071 (0.21%)");
        assert_eq!(cell(94.9071, 0.2134, 15), "94.9071(0.21%)");
        assert_eq!(cell(94.9071, 0.2134, 14), "94.907(0.21%)");
        assert_eq!(cell(94.9071, 0.2134, 13), "94.907(0.2%)");
        assert_eq!(cell(94.9145, 0.2134, 13), "94.915(0.2%)");
        assert_eq!(cell(0.8176, 16.2, 13), "0.81760(16%)");
        assert_eq!(cell(20.32, 0.045, 14), "20.320(0.04%)");
        assert_eq!(cell(20.32, 0.045, 13), "20.32(0.04%)");
        assert_eq!(cell(20.32, 0.003, 15), "20.320(0.003%)");
        assert_eq!(fitted_cell(-0.1444, 123.4, 6, 12), None);
    }
}
