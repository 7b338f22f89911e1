//! Whiteness of a residual: sample autocorrelation with its ±2/√N bound and the Ljung–Box
//! portmanteau test (docs/method.md §11, eqs. S27–S28) [P Figs. 4–5].
//!
//! The covariance formulas of every estimator assume a white residual; these statistics say
//! whether that holds for the residual the covariance was computed from.

use serde::Serialize;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Settings of the whiteness diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct WhitenessSettings {
    /// Autocorrelation lags reported (1..=acf_lags).
    pub acf_lags: usize,
    /// Lags summed in the Ljung–Box statistic.
    pub ljung_box_lags: usize,
}

impl Default for WhitenessSettings {
    fn default() -> Self {
        WhitenessSettings {
            acf_lags: 50,
            ljung_box_lags: 20,
        }
    }
}

/// Ljung–Box test result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LjungBox {
    /// Lags h in the statistic.
    pub lags: usize,
    /// Degrees of freedom h − m (m = AR order of a prefilter, 0 otherwise).
    pub dof: usize,
    pub q: f64,
    /// χ² survival probability; None when the degrees of freedom are zero.
    pub p_value: Option<f64>,
}

/// Whiteness diagnostics of one residual series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Whiteness {
    /// ±bound = 2/√N.
    pub bound: f64,
    /// r(1..=K).
    pub acf: Vec<f64>,
    /// Lags 1..=K with |r(k)| > bound.
    pub outside: usize,
    pub ljung_box: LjungBox,
    /// Length N of the series.
    pub samples: usize,
}

/// Sample autocorrelation r(0..=max_lag) of `e` (eq. S27; mean removed, biased normalisation).
pub fn autocorrelation(e: &[f64], max_lag: usize) -> Vec<f64> {
    let n = e.len();
    if n == 0 {
        return vec![0.0; max_lag + 1];
    }
    let mean = e.iter().sum::<f64>() / n as f64;
    let c: Vec<f64> = e.iter().map(|v| v - mean).collect();
    let c0: f64 = c.iter().map(|v| v * v).sum();
    (0..=max_lag)
        .map(|k| {
            if k >= n || c0 == 0.0 {
                return if k == 0 { 1.0 } else { 0.0 };
            }
            c[k..]
                .iter()
                .zip(&c[..n - k])
                .map(|(a, b)| a * b)
                .sum::<f64>()
                / c0
        })
        .collect()
}

/// Ljung–Box Q(h) = N(N+2) Σ r(k)²/(N−k) from autocorrelations `r` (r\[0\] = 1), with `model_df`
/// subtracted from the degrees of freedom (eq. S28).
pub fn ljung_box(r: &[f64], n: usize, lags: usize, model_df: usize) -> LjungBox {
    let nf = n as f64;
    let q = nf
        * (nf + 2.0)
        * (1..=lags.min(r.len().saturating_sub(1)))
            .map(|k| r[k] * r[k] / (nf - k as f64))
            .sum::<f64>();
    let dof = lags.saturating_sub(model_df);
    let p_value = (dof > 0).then(|| chi_squared_sf(q, dof as f64));
    LjungBox {
        lags,
        dof,
        q,
        p_value,
    }
}

/// χ² survival function P(X > q) for `dof` degrees of freedom.
pub fn chi_squared_sf(q: f64, dof: f64) -> f64 {
    match ChiSquared::new(dof) {
        Ok(dist) if q.is_finite() => dist.sf(q.max(0.0)),
        _ => f64::NAN,
    }
}

/// All whiteness diagnostics of `e`; `model_df` is the AR order of a prefilter (0 if none).
pub fn whiteness(e: &[f64], settings: &WhitenessSettings, model_df: usize) -> Whiteness {
    let n = e.len();
    let max_lag = settings.acf_lags.max(settings.ljung_box_lags);
    let r = autocorrelation(e, max_lag);
    let bound = 2.0 / (n.max(1) as f64).sqrt();
    let acf = r[1..=settings.acf_lags].to_vec();
    let outside = acf.iter().filter(|v| v.abs() > bound).count();
    Whiteness {
        bound,
        outside,
        acf,
        ljung_box: ljung_box(&r, n, settings.ljung_box_lags, model_df),
        samples: n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ljung_box_matches_a_hand_computation() {
        // e = [1, -1, 2, 0, -2]: mean 0, c0 = 10; r1 = (-1 - 2 + 0 + 0)/10 = -0.3,
        // r2 = (2 + 0 - 4)/10 = -0.2. Q(2) = 5·7·(0.09/4 + 0.04/3) = 1.254166…
        let e = [1.0, -1.0, 2.0, 0.0, -2.0];
        let r = autocorrelation(&e, 2);
        assert!(
            (r[1] + 0.3).abs() < 1e-15 && (r[2] + 0.2).abs() < 1e-15,
            "{r:?}"
        );
        let lb = ljung_box(&r, 5, 2, 0);
        assert!((lb.q - 35.0 * (0.09 / 4.0 + 0.04 / 3.0)).abs() < 1e-12);
        // χ²(2) survival is exp(−q/2).
        assert!((lb.p_value.unwrap() - (-lb.q / 2.0).exp()).abs() < 1e-12);
        assert_eq!(ljung_box(&r, 5, 2, 2).p_value, None);
    }
}
