//! How numbers are written in messages, settings and tables where they must read back or be
//! compared: the shortest digits that give the same double, a p-value, a rounding to
//! significant digits. Every layer writes numbers (the grammars, the settings, the
//! diagnostics' warnings, the reports), so this sits below them all and imports nothing.

/// A number as a person reads it and as it reads back: the shortest digits that give the
/// same double, in exponent form outside 1e-4 ≤ |x| < 1e7 (1e300 is `1e300`, not 301 digits).
pub fn number_text(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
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

/// `x` rounded to `digits` significant digits.
pub fn round_to_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}
