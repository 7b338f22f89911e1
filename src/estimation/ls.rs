//! IDIM-LS on a prepared regression (docs/method.md §6).

use nalgebra::{DMatrix, DVector};

use super::lag_window::CovarianceForm;
use super::linear::{VarianceConvention, least_squares};
use super::{EstimateSummary, StopSummary};
use crate::diagnostics::{WhitenessSettings, whiteness};
use crate::error::Result;

/// Least-squares estimate with its covariance (eq. S12) and whiteness of the residual.
pub fn ls_result(
    w: &DMatrix<f64>,
    y: &DVector<f64>,
    (variance, form): (VarianceConvention, CovarianceForm),
    whiteness_settings: &WhitenessSettings,
) -> Result<(EstimateSummary, Vec<f64>)> {
    let fit = least_squares(w, y, variance, form)?;
    let white = whiteness(&fit.residual, whiteness_settings, 0);
    let summary = EstimateSummary::new(
        fit.theta,
        fit.covariance,
        None,
        fit.sigma2,
        fit.residual.len(),
        fit.cond,
        relative_error_pct(&fit.residual, y),
        white,
        StopSummary::direct(),
    )
    .with_covariance_form(form);
    Ok((summary, fit.residual))
}

/// IDIM relative error 100·‖ε‖/‖y‖.
pub fn relative_error_pct(residual: &[f64], y: &DVector<f64>) -> f64 {
    let e: f64 = residual.iter().map(|v| v * v).sum::<f64>().sqrt();
    100.0 * e / y.norm()
}
