//! The linear-algebra core of LS and IV on column-scaled matrices (docs/method.md §6, §7.4).
//!
//! Columns of the observation matrix are scaled to unit norm before factorising (S), which
//! protects the offset column and poorly excited tests; results are unscaled afterwards.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::lag_window::{CovarianceForm, LAG_WINDOW_LAGS, lag_window_covariance};
use crate::error::{Error, Result};

/// How the residual variance σ̂² is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum VarianceConvention {
    /// ‖ε‖² / (N − b) (eq. S11, Gautier & Poignet 2001).
    #[default]
    Unbiased,
    /// MATLAB `std(ε)²`: mean removed, N − 1 (the EMPS benchmark script).
    SampleStd,
}

impl VarianceConvention {
    /// σ̂² of residual `e` for `b` parameters.
    pub fn variance(self, e: &[f64], b: usize) -> f64 {
        let n = e.len() as f64;
        match self {
            VarianceConvention::Unbiased => e.iter().map(|v| v * v).sum::<f64>() / (n - b as f64),
            VarianceConvention::SampleStd => {
                let mean = e.iter().sum::<f64>() / n;
                e.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
            }
        }
    }
}

/// A least-squares fit.
#[derive(Debug, Clone)]
pub struct LsSolve {
    pub theta: Vec<f64>,
    pub covariance: DMatrix<f64>,
    pub residual: Vec<f64>,
    pub sigma2: f64,
    /// cond(W) of the unscaled matrix (what the benchmark script prints).
    pub cond: f64,
    /// cond(W S⁻¹) after column scaling.
    pub cond_scaled: f64,
}

/// An instrumental-variable solve.
#[derive(Debug, Clone)]
pub struct IvSolve {
    pub theta: Vec<f64>,
    /// Sandwich covariance σ̂² (ZᵀW)⁻¹ ZᵀZ (WᵀZ)⁻¹ (eq. S16).
    pub covariance: DMatrix<f64>,
    /// Refined-IV covariance σ̂² (ZᵀZ)⁻¹ (eq. S17), a diagnostic.
    pub covariance_sym: DMatrix<f64>,
    pub residual: Vec<f64>,
    pub sigma2: f64,
    /// Reciprocal condition of the scaled ZᵀW.
    pub rcond: f64,
}

fn column_scales(w: &DMatrix<f64>) -> DVector<f64> {
    DVector::from_iterator(
        w.ncols(),
        w.column_iter().map(|c| {
            let n = c.norm();
            if n > 0.0 { n } else { 1.0 }
        }),
    )
}

/// Iterations the SVD may take (nalgebra's own default is unbounded).
const SVD_MAX_ITERATIONS: usize = 10_000;

/// The singular values of `m`; None for a matrix with a non-finite entry or an SVD that does
/// not converge within its iteration cap (nalgebra's own `singular_values` loops for ever on
/// a NaN).
pub fn singular_values(m: &DMatrix<f64>) -> Option<DVector<f64>> {
    if !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    nalgebra::SVD::try_new(m.clone(), false, false, f64::EPSILON, SVD_MAX_ITERATIONS)
        .map(|svd| svd.singular_values)
}

/// The 2-norm condition number σ_max/σ_min; infinite for a matrix with a non-finite entry,
/// a zero singular value, or an SVD that does not converge within its iteration cap.
pub fn condition(m: &DMatrix<f64>) -> f64 {
    match singular_values(m) {
        Some(values) if values.min() > 0.0 => values.max() / values.min(),
        _ => f64::INFINITY,
    }
}

/// Least squares min ‖y − Wθ‖² by Householder QR of the column-scaled W (eq. S10–S12).
pub fn least_squares(
    w: &DMatrix<f64>,
    y: &DVector<f64>,
    variance: VarianceConvention,
    form: CovarianceForm,
) -> Result<LsSolve> {
    let (n, b) = w.shape();
    if n <= b {
        return Err(Error::TooShort {
            stage: "least squares",
            found: n,
            needed: b,
        });
    }
    let s = column_scales(w);
    let mut ws = w.clone();
    for (j, mut col) in ws.column_iter_mut().enumerate() {
        col /= s[j];
    }
    let qr = ws.qr();
    let r = qr.r();
    let cond_scaled = condition(&r);
    if !cond_scaled.is_finite() || cond_scaled > 1e12 {
        return Err(Error::Singular {
            method: "IDIM-LS",
            iteration: 0,
            rcond: 1.0 / cond_scaled,
        });
    }
    let qty = qr.q().transpose() * y;
    let r_inv = r.clone().try_inverse().ok_or(Error::Singular {
        method: "IDIM-LS",
        iteration: 0,
        rcond: 0.0,
    })?;
    let theta_s = &r_inv * qty;
    let theta: Vec<f64> = theta_s.iter().zip(s.iter()).map(|(t, si)| t / si).collect();
    let theta_v = DVector::from_column_slice(&theta);
    let residual: Vec<f64> = (y - w * &theta_v).iter().copied().collect();
    let sigma2 = variance.variance(&residual, b);
    let inv_wtw_s = &r_inv * r_inv.transpose();
    let covariance = match form {
        CovarianceForm::White => unscale(&inv_wtw_s, &s) * sigma2,
        CovarianceForm::LagWindow => {
            // `ws` went into the QR: scaled again for the scores.
            let ws = DMatrix::from_fn(n, b, |i, j| w[(i, j)] / s[j]);
            unscale(
                &lag_window_covariance(&inv_wtw_s, &ws, &residual, LAG_WINDOW_LAGS),
                &s,
            )
        }
    };
    let cond = condition(&w.clone().qr().r());
    Ok(LsSolve {
        theta,
        covariance,
        residual,
        sigma2,
        cond,
        cond_scaled,
    })
}

/// S⁻¹ M S⁻¹.
fn unscale(m: &DMatrix<f64>, s: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)] / (s[i] * s[j]))
}

/// IV estimate θ = (ZᵀW)⁻¹ Zᵀy with its covariances (eq. S13, S16, S17).
pub fn iv_solve(
    z: &DMatrix<f64>,
    w: &DMatrix<f64>,
    y: &DVector<f64>,
    variance: VarianceConvention,
    form: CovarianceForm,
    method: &'static str,
    iteration: usize,
) -> Result<IvSolve> {
    let (n, b) = w.shape();
    if n <= b {
        return Err(Error::TooShort {
            stage: method,
            found: n,
            needed: b,
        });
    }
    let s = column_scales(w);
    let scale_cols = |m: &DMatrix<f64>| {
        let mut out = m.clone();
        for (j, mut col) in out.column_iter_mut().enumerate() {
            col /= s[j];
        }
        out
    };
    let (zs, ws) = (scale_cols(z), scale_cols(w));
    let a = zs.transpose() * &ws;
    let rcond = 1.0 / condition(&a);
    if !(rcond > 1e-12) {
        return Err(Error::Singular {
            method,
            iteration,
            rcond,
        });
    }
    let lu = a.clone().lu();
    let g = zs.transpose() * y;
    let theta_s = lu.solve(&g).ok_or(Error::Singular {
        method,
        iteration,
        rcond,
    })?;
    let theta: Vec<f64> = theta_s.iter().zip(s.iter()).map(|(t, si)| t / si).collect();
    if theta.iter().any(|t| !t.is_finite()) {
        return Err(Error::NonFinite {
            stage: method,
            what: format!("estimate at iteration {iteration}"),
        });
    }
    let residual: Vec<f64> = (y - w * DVector::from_column_slice(&theta))
        .iter()
        .copied()
        .collect();
    let sigma2 = variance.variance(&residual, b);
    let a_inv = lu.try_inverse().ok_or(Error::Singular {
        method,
        iteration,
        rcond,
    })?;
    let ztz = zs.transpose() * &zs;
    let covariance = match form {
        CovarianceForm::White => unscale(&(&a_inv * &ztz * a_inv.transpose()), &s) * sigma2,
        CovarianceForm::LagWindow => unscale(
            &lag_window_covariance(&a_inv, &zs, &residual, LAG_WINDOW_LAGS),
            &s,
        ),
    };
    let covariance_sym = ztz
        .try_inverse()
        .map(|m| unscale(&m, &s) * sigma2)
        .unwrap_or_else(|| DMatrix::from_element(b, b, f64::NAN));
    Ok(IvSolve {
        theta,
        covariance,
        covariance_sym,
        residual,
        sigma2,
        rcond,
    })
}
