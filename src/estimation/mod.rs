//! The estimators of IDIM: least squares, instrumental variables with instruments from a
//! closed-loop simulation, and the automated IV with an AR noise model (docs/method.md §6–10).
//!
//! IV and AIV are one iterative method, [`InstrumentalStepper`], that differs in its
//! [`NoiseSchedule`]: one call of `step()` is one iteration and returns a full
//! [`IterationRecord`], so an interface can step through a run and a batch run is a loop.

mod ar;
pub(crate) mod instruments;
mod lag_window;
mod linear;
mod ls;
mod output_error;
mod stepper;
mod summary;
mod twin;

pub use ar::{ArModel, ar_order_by_aic, fit_ar, prefilter};
pub use instruments::{InstrumentSimulator, aligned_derivatives, aligned_position};
pub use lag_window::{
    CovarianceForm, LAG_WINDOW_LAGS, lag_window_covariance, lag_window_covariance_in_blocks,
    lag_window_scores,
};
pub use linear::{
    IvSolve, LsSolve, VarianceConvention, condition, iv_solve, least_squares, singular_values,
};
pub use ls::ls_result;
pub use output_error::{DidimJacobian, force_sensitivity, simulated_force};
pub(crate) use stepper::rows_with_whole_window;
pub use stepper::{
    InstrumentalStepper, IterationRecord, IterationSettings, NoiseSchedule, Regression, Stage,
    StopReason, cycle_period, relative_change,
};
pub use summary::{EstimateSummary, StopSummary};
pub use twin::{Motion, derivative_bias};
