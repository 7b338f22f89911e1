//! What an estimator returns: the estimate, its covariance and standard deviations, the
//! diagnostics of its residual, and how it stopped. The result types of
//! [`result`](crate::result) wrap it with what the pipeline around the estimator knows.

use nalgebra::DMatrix;
use serde::{Serialize, Serializer};

use super::StopReason;
use super::lag_window::CovarianceForm;
use crate::diagnostics::Whiteness;

/// How a method stopped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StopSummary {
    /// Iterations (None for LS).
    pub iterations: Option<usize>,
    pub stop_reason: StopReason,
}

impl StopSummary {
    /// A closed-form estimate.
    pub fn direct() -> Self {
        StopSummary {
            iterations: None,
            stop_reason: StopReason::Direct,
        }
    }
}

/// An estimate with its uncertainty and the diagnostics of its residual.
#[derive(Debug, Clone, Serialize)]
pub struct EstimateSummary {
    pub theta: Vec<f64>,
    pub std: Vec<f64>,
    /// 100·σ_j/|θ_j|.
    pub rel_std_pct: Vec<f64>,
    /// The covariance the standard deviations come from (LS: S12; IV/AIV: S16).
    #[serde(serialize_with = "matrix_rows")]
    pub covariance: DMatrix<f64>,
    /// IV/AIV: the refined-IV covariance σ̂²(ZᵀZ)⁻¹ (S17), as a diagnostic.
    #[serde(serialize_with = "optional_matrix_rows")]
    pub covariance_sym: Option<DMatrix<f64>>,
    pub residual_variance: f64,
    /// Rows of the regression the covariance was computed from.
    pub samples_used: usize,
    /// cond(W) of the decimated observation matrix.
    pub condition_number: f64,
    /// IDIM relative error 100·‖y − Wθ‖/‖y‖ on the unfiltered regression.
    pub idim_rel_error_pct: f64,
    /// Whiteness of the residual the covariance was computed from.
    pub whiteness: Whiteness,
    pub stop: StopSummary,
    /// How `covariance` was computed from the residual (left out of the JSON when white,
    /// the default).
    #[serde(skip_serializing_if = "crate::choice::is_default")]
    pub covariance_form: CovarianceForm,
}

impl EstimateSummary {
    #[allow(clippy::too_many_arguments)]
    /// Builds a summary; standard deviations come from the diagonal of `covariance`.
    pub fn new(
        theta: Vec<f64>,
        covariance: DMatrix<f64>,
        covariance_sym: Option<DMatrix<f64>>,
        residual_variance: f64,
        samples_used: usize,
        condition_number: f64,
        idim_rel_error_pct: f64,
        whiteness: Whiteness,
        stop: StopSummary,
    ) -> Self {
        let std: Vec<f64> = (0..theta.len())
            .map(|j| covariance[(j, j)].max(0.0).sqrt())
            .collect();
        let rel_std_pct = std
            .iter()
            .zip(&theta)
            .map(|(s, t)| 100.0 * s / t.abs())
            .collect();
        EstimateSummary {
            theta,
            std,
            rel_std_pct,
            covariance,
            covariance_sym,
            residual_variance,
            samples_used,
            condition_number,
            idim_rel_error_pct,
            whiteness,
            stop,
            covariance_form: CovarianceForm::default(),
        }
    }

    /// The summary, saying how its covariance was computed.
    pub fn with_covariance_form(self, covariance_form: CovarianceForm) -> Self {
        Self {
            covariance_form,
            ..self
        }
    }

    /// Relative standard deviations from the symmetric (S17) covariance, if present.
    pub fn rel_std_sym_pct(&self) -> Option<Vec<f64>> {
        self.covariance_sym.as_ref().map(|c| {
            (0..self.theta.len())
                .map(|j| 100.0 * c[(j, j)].max(0.0).sqrt() / self.theta[j].abs())
                .collect()
        })
    }
}

fn matrix_rows<S: Serializer>(m: &DMatrix<f64>, s: S) -> Result<S::Ok, S::Error> {
    let rows: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    rows.serialize(s)
}

fn optional_matrix_rows<S: Serializer>(m: &Option<DMatrix<f64>>, s: S) -> Result<S::Ok, S::Error> {
    match m {
        Some(m) => matrix_rows(m, s),
        None => s.serialize_none(),
    }
}
