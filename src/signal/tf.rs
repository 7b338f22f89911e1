//! Transfer-function (b, a) filters in transposed direct form II, as MATLAB's `filter`.
//!
//! Only for faithfulness to MATLAB scripts: the benchmark's `decimate` designs its order-8
//! Chebyshev filter in this form, whose rounded coefficients move the filter slightly; the
//! `benchmark` preset reproduces that. Everything else uses [`Sos`](super::Sos).

use nalgebra::{DMatrix, DVector};

use super::sos::Sos;
use crate::error::{Error, Result};

/// A filter `B(z⁻¹)/A(z⁻¹)` with `a[0] = 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    pub b: Vec<f64>,
    pub a: Vec<f64>,
}

impl TransferFunction {
    /// The expanded polynomials of a cascade.
    pub fn from_sos(sos: &Sos) -> Self {
        let (b, a) = sos.to_transfer_function();
        TransferFunction { b, a }
    }

    /// Filter order.
    pub fn order(&self) -> usize {
        self.a.len().max(self.b.len()) - 1
    }

    /// Steady-state state for a unit step (scipy `lfilter_zi`, MATLAB filtfilt's `zi`):
    /// solves (I − Cᵀ) zi = b\[1:\] − a\[1:\]·b₀ with C the companion matrix of a.
    pub fn steady_state(&self) -> Result<Vec<f64>> {
        let n = self.order();
        let coef = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        let m = DMatrix::from_fn(n, n, |i, j| {
            let identity = if i == j { 1.0 } else { 0.0 };
            let companion_t = if j == 0 {
                -coef(&self.a, i + 1)
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            };
            identity - companion_t
        });
        let rhs = DVector::from_fn(n, |i, _| {
            coef(&self.b, i + 1) - coef(&self.a, i + 1) * coef(&self.b, 0)
        });
        m.lu()
            .solve(&rhs)
            .map(|v| v.iter().copied().collect())
            .ok_or_else(|| {
                Error::FilterDesign("singular steady-state system of a transfer function".into())
            })
    }

    /// Runs the filter over `x` in place from state `z` (updated).
    pub fn filter_in_place(&self, x: &mut [f64], z: &mut [f64]) {
        let n = self.order();
        let coef = |v: &[f64], i: usize| v.get(i).copied().unwrap_or(0.0);
        let b: Vec<f64> = (0..=n).map(|i| coef(&self.b, i)).collect();
        let a: Vec<f64> = (0..=n).map(|i| coef(&self.a, i)).collect();
        for v in x.iter_mut() {
            let input = *v;
            let y = b[0] * input + z[0];
            for i in 1..n {
                z[i - 1] = b[i] * input - a[i] * y + z[i];
            }
            z[n - 1] = b[n] * input - a[n] * y;
            *v = y;
        }
    }
}
