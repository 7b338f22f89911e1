//! DIDIM's output-error step: the measured force fitted on the force of the closed loop
//! simulated at the current estimate (Gautier, Janot & Vandanjon, IEEE TCST 2013).
//!
//! The simulated force is τ_s(θ) = Z(θ)·θ, Z(θ) the regressor of the simulated motion.
//! Each iteration is a Gauss–Newton step on ‖y − τ_s(θ)‖², and the two Jacobians of
//! [`DidimJacobian`] are the two ways of taking it:
//! - `regressor`, the paper's: ∂τ_s/∂θ ≈ Z(θ), since a stiff loop keeps the simulated
//!   motion close to the reference whatever θ is. The step is then the least-squares fit
//!   of y on Z(θ).
//! - `sensitivity`: ∂τ_s/∂θ by forward differences of the simulation, one more run per
//!   parameter. Z(θ) leaves out how the simulated motion moves with θ. That part matters
//!   when a column changes fast with the position, as a short-period ripple's does. There
//!   the regressor step can leave the truth as an unstable fixed point (docs/model.md).

use std::thread;

use nalgebra::{DMatrix, DVector};

use super::instruments::InstrumentSimulator;
use super::lag_window::CovarianceForm;
use super::linear::{IvSolve, VarianceConvention, least_squares};
use crate::error::{Error, Result};

crate::choice_enum! {
    /// The Jacobian of DIDIM's Gauss–Newton step.
    pub enum DidimJacobian default Regressor {
        /// The simulated regressor Z(θ) (the paper's step: one simulation an iteration).
        Regressor = "regressor",
        /// The simulated force's finite-difference derivative in θ (the full Gauss–Newton step: one more simulation per parameter).
        Sensitivity = "sensitivity",
    }
}

/// Relative size of a parameter's forward-difference step; parameters below 1 in size
/// step by this much in absolute terms. Not smaller: the simulated force is smooth in θ
/// only down to about 1e-10 of it (the sign columns of the simulated velocity, the
/// integrator's switch between its closed form and RK4), and on a two-harmonic ripple
/// with the `paper` noise steps of 1e-6 and 1e-8 left the iterates jittering by 1e-5 and
/// 1e-3 of θ at the fixed point, so that the method never met its 1e-6 stop; 1e-4 and
/// 1e-3 converged in 5 iterations to the same θ within 1e-5 of it (docs/model.md).
const SENSITIVITY_STEP: f64 = 1e-4;

/// DIDIM's solve with the regressor as the Jacobian: least squares of `y` on the simulated
/// regressor `z`, its σ from that fit (σ̂² (ZᵀZ)⁻¹, which is also the symmetric
/// covariance).
pub fn output_error_solve(
    z: &DMatrix<f64>,
    y: &DVector<f64>,
    (variance, form): (VarianceConvention, CovarianceForm),
    iteration: usize,
) -> Result<IvSolve> {
    let fit = least_squares(z, y, variance, form).map_err(|e| match e {
        Error::Singular { rcond, .. } => Error::Singular {
            method: "DIDIM",
            iteration,
            rcond,
        },
        other => other,
    })?;
    if fit.theta.iter().any(|t| !t.is_finite()) {
        return Err(Error::NonFinite {
            stage: "DIDIM",
            what: format!("estimate at iteration {iteration}"),
        });
    }
    Ok(IvSolve {
        covariance_sym: fit.covariance.clone(),
        covariance: fit.covariance,
        theta: fit.theta,
        residual: fit.residual,
        sigma2: fit.sigma2,
        rcond: 1.0 / fit.cond_scaled,
    })
}

/// The simulated force τ_s(θ) = Z(θ)·θ on every decimated row.
pub fn simulated_force(z: &DMatrix<f64>, theta: &[f64]) -> DVector<f64> {
    z * DVector::from_column_slice(theta)
}

/// ∂τ_s/∂θ at `theta` by forward differences, `force` being τ_s(θ): column k is
/// (τ_s(θ + h_k e_k) − τ_s(θ)) / h_k, h_k = `SENSITIVITY_STEP`·max(|θ_k|, 1). The runs
/// are independent and share the cores; the result does not depend on how.
pub fn force_sensitivity(
    simulator: &InstrumentSimulator,
    theta: &[f64],
    force: &DVector<f64>,
) -> Result<DMatrix<f64>> {
    let column = |k: usize| -> Result<DVector<f64>> {
        let h = SENSITIVITY_STEP * theta[k].abs().max(1.0);
        let mut moved = theta.to_vec();
        moved[k] += h;
        let z = simulator.instruments(&moved)?.z;
        Ok((simulated_force(&z, &moved) - force) / h)
    };
    let columns: Vec<Result<DVector<f64>>> = thread::scope(|scope| {
        let handles: Vec<_> = (0..theta.len())
            .map(|k| scope.spawn(move || column(k)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a sensitivity run does not panic"))
            .collect()
    });
    let columns = columns.into_iter().collect::<Result<Vec<_>>>()?;
    Ok(DMatrix::from_columns(&columns))
}

/// The full Gauss–Newton step from `theta` on the rows given: Δθ fitted on the force
/// residual `y − τ_s(θ)` with the sensitivity `jacobian` as regressor; returns the solve of
/// θ + Δθ, its σ from that fit (σ̂² (JᵀJ)⁻¹, the output-error covariance).
pub fn sensitivity_solve(
    jacobian: &DMatrix<f64>,
    force_residual: &DVector<f64>,
    theta: &[f64],
    uncertainty: (VarianceConvention, CovarianceForm),
    iteration: usize,
) -> Result<IvSolve> {
    let mut fit = output_error_solve(jacobian, force_residual, uncertainty, iteration)?;
    for (t, previous) in fit.theta.iter_mut().zip(theta) {
        *t += previous;
    }
    Ok(fit)
}
