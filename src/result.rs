//! Result types shared by every rendering (table, JSON, the interface): one struct, several
//! views of it.

use serde::Serialize;

use crate::estimation::{ArModel, IterationRecord, NoiseSchedule};
pub use crate::estimation::{EstimateSummary, StopSummary};
pub use crate::method::Method;
use crate::settings::DerivativeSource;
use crate::smoothing::{IrwPassSummary, SlopeAlignment};

/// IV run on AIV's derivatives, when the IV of the table uses others: the estimate AIV is
/// compared with (the cross-check of [`warnings`](crate::warnings), which always runs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossCheck {
    pub derivatives: DerivativeSource,
    pub theta: Vec<f64>,
    pub std: Vec<f64>,
    pub iterations: Option<usize>,
    pub stop_reason: &'static str,
    /// Rms of its unfiltered residual y − Wθ, N (the regression AIV solves).
    pub residual_rms: f64,
}

/// One warning attached to a result (computed by [`warnings`](crate::warnings)).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Warning {
    /// Stable identifier, e.g. `ar_dc_gain`.
    pub code: &'static str,
    /// What it means, in one sentence.
    pub message: String,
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
    pub names: Vec<String>,
    pub estimate: EstimateSummary,
    /// AIV: the noise model used in the final solve.
    pub noise_model: Option<ArModel>,
    pub irw: Option<IrwInfo>,
    /// IV/AIV: every iteration.
    pub history: Vec<IterationRecord>,
    pub warnings: Vec<Warning>,
    /// What the data can identify (see [`identifiability`](crate::identifiability)), put
    /// among the warnings by [`warnings::attach`](crate::warnings::attach).
    #[serde(skip)]
    pub identifiability: Vec<Warning>,
    /// AIV: IV on AIV's derivatives, when the IV of the table uses others.
    pub iv_cross_check: Option<CrossCheck>,
    /// For a periodic reference: share of the residual variance that repeats from lap to lap.
    pub model_error_share: Option<f64>,
    /// IV and AIV, once stopped: the bias their own derivatives give the estimate, per
    /// parameter (the estimate on the record's noise-free twin minus the estimate).
    pub derivative_bias: Option<Vec<f64>>,
    /// Lead of the model force Wθ over the measured force, in samples at the full rate,
    /// estimated from the data: y(k) ≈ (Wθ)(k − lead). ≈ 0 when the regressor is aligned.
    pub regressor_lead_samples: f64,
    /// The residual y − Wθ against position and velocity.
    pub residual_map: Option<crate::residual_map::ResidualMap>,
}

impl MethodResult {
    /// AR order of the final noise model (AIV), None otherwise.
    pub fn ar_order(&self) -> Option<usize> {
        self.noise_model.as_ref().map(|m| m.order)
    }
}
