//! Result types shared by every rendering (table, JSON, the interface): one struct, several
//! views of it.

use nalgebra::DMatrix;
use serde::{Serialize, Serializer};

use crate::diagnostics::Whiteness;
use crate::estimation::{ArModel, IterationRecord, NoiseSchedule, StopReason};
pub use crate::method::Method;
use crate::settings::DerivativeSource;
use crate::smoothing::{IrwPassSummary, SlopeAlignment};
use crate::warnings::Warning;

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

/// Derivative information of IRWSM runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct IrwInfo {
    pub alignment: SlopeAlignment,
    pub pass1: IrwPassSummary,
    pub pass2: IrwPassSummary,
    /// Lead of the velocity in the regressor, samples, estimated from the data (≈ 0.5
    /// forward, ≈ 0 centred).
    pub velocity_lead_samples: f64,
    /// Lead of the acceleration in the regressor, samples (≈ 1 forward, ≈ 0 centred).
    pub acceleration_lead_samples: f64,
}

/// One method's full result.
#[derive(Debug, Clone, Serialize)]
pub struct MethodResult {
    pub method: Method,
    pub derivatives: DerivativeSource,
    /// AIV only: when the noise model was identified.
    pub noise_schedule: Option<NoiseSchedule>,
    pub names: Vec<&'static str>,
    pub estimate: EstimateSummary,
    /// AIV: the noise model used in the final solve.
    pub noise_model: Option<ArModel>,
    pub irw: Option<IrwInfo>,
    /// IV/AIV: every iteration.
    pub history: Vec<IterationRecord>,
    pub warnings: Vec<Warning>,
    /// For a periodic reference: share of the residual variance that repeats from lap to lap.
    pub model_error_share: Option<f64>,
    /// Lead of the model force Wθ over the measured force, in samples at the full rate,
    /// estimated from the data: y(k) ≈ (Wθ)(k − lead). ≈ 0 when the regressor is aligned.
    pub regressor_lead_samples: f64,
}

impl MethodResult {
    /// AR order of the final noise model (AIV), None otherwise.
    pub fn ar_order(&self) -> Option<usize> {
        self.noise_model.as_ref().map(|m| m.order)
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
