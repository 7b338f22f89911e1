//! AR noise model with order chosen by AIC, and its inverse as an FIR prefilter
//! [P §4.2–4.3] (docs/method.md §9, eqs. S24–S25).
//!
//! `D(z⁻¹) ε(t) = e(t)` with `D = 1 + d₁z⁻¹ + … + d_p z⁻ᵖ`. All orders 1..p_max are fitted by
//! least squares on the same sample t = p_max..N−1 (statsmodels' `hold_back`), so their AIC
//! values compare like with like; the chosen order is then refitted on t = p..N−1.
//! Filtering y, W and Z by D whitens the equation error, which is what makes the IV
//! covariance formula valid.

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use crate::error::{Error, Result};

/// A fitted AR model of a residual.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ArModel {
    /// Order p.
    pub order: usize,
    /// D = [1, d₁, …, d_p].
    pub d: Vec<f64>,
    /// Standard errors of d₁..d_p.
    pub std_errors: Vec<f64>,
    /// Innovation variance of the refit.
    pub innovation_variance: f64,
    /// AIC(p) for p = 1..p_max on the common sample (eq. S24).
    pub aic: Vec<f64>,
    /// Roots of D that were outside the unit circle and were reflected inside.
    pub reflected_roots: usize,
    /// |D(e^{iω})| at 0, 0.8 and 1.0 × Nyquist.
    pub gain_dc: f64,
    pub gain_08: f64,
    pub gain_nyquist: f64,
}

impl ArModel {
    /// The identity model D = 1 (no filtering).
    pub fn identity() -> Self {
        ArModel {
            order: 0,
            d: vec![1.0],
            std_errors: vec![],
            innovation_variance: f64::NAN,
            aic: vec![],
            reflected_roots: 0,
            gain_dc: 1.0,
            gain_08: 1.0,
            gain_nyquist: 1.0,
        }
    }

    /// |D(e^{iπw})| with w normalised to Nyquist.
    pub fn gain(&self, w: f64) -> f64 {
        polynomial_gain(&self.d, w)
    }
}

fn polynomial_gain(d: &[f64], w: f64) -> f64 {
    let z_inv = Complex::from_polar(1.0, -std::f64::consts::PI * w);
    let mut acc = Complex::new(0.0, 0.0);
    let mut power = Complex::new(1.0, 0.0);
    for &c in d {
        acc += power * c;
        power *= z_inv;
    }
    acc.norm()
}

/// Lag matrix rows t = start..N−1, columns ε(t−1)..ε(t−p), and the target ε(t).
fn lag_regression(e: &[f64], start: usize, p: usize) -> (DMatrix<f64>, DVector<f64>) {
    let rows = e.len() - start;
    let x = DMatrix::from_fn(rows, p, |i, j| e[start + i - j - 1]);
    let y = DVector::from_fn(rows, |i, _| e[start + i]);
    (x, y)
}

/// Chooses the AR order in `1..=max_order` by AIC and fits it by least squares.
///
/// `e` should have zero mean (remove it first: a mean would be modelled by a root near 1).
pub fn ar_order_by_aic(e: &[f64], max_order: usize) -> Result<ArModel> {
    if max_order == 0 {
        return Err(Error::setting(
            "max_ar",
            "the maximum AR order must be at least 1",
        ));
    }
    let n = e.len();
    if n <= 3 * max_order + 10 {
        return Err(Error::TooShort {
            stage: "AR noise model",
            found: n,
            needed: 3 * max_order + 10,
        });
    }
    // One QR of the common-sample lag matrix gives every nested fit: RSS_p = ‖y‖² − Σ_{i<p} (Qᵀy)_i².
    let (x, y) = lag_regression(e, max_order, max_order);
    let nc = y.len() as f64;
    let qty = x.clone().qr().q().transpose() * &y;
    let mut rss = y.norm_squared();
    let mut aic = Vec::with_capacity(max_order);
    for p in 1..=max_order {
        rss -= qty[p - 1] * qty[p - 1];
        let sigma2 = (rss / nc).max(f64::MIN_POSITIVE);
        aic.push(nc * sigma2.ln() + 2.0 * p as f64);
    }
    let order = 1 + aic
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(i, _)| i);
    let mut model = fit_ar(e, order)?;
    model.aic = aic;
    Ok(model)
}

/// Least-squares AR(p) fit on t = p..N−1, made minimum-phase by reflecting roots.
pub fn fit_ar(e: &[f64], order: usize) -> Result<ArModel> {
    let (x, y) = lag_regression(e, order, order);
    let qr = x.clone().qr();
    let r = qr.r();
    let r_inv = r.try_inverse().ok_or(Error::Singular {
        method: "AR noise model",
        iteration: 0,
        rcond: 0.0,
    })?;
    let a = &r_inv * (qr.q().transpose() * &y);
    let resid = &y - &x * &a;
    let dof = (y.len() - order) as f64;
    let innovation_variance = resid.norm_squared() / dof;
    let cov = (&r_inv * r_inv.transpose()) * innovation_variance;
    let std_errors = (0..order).map(|i| cov[(i, i)].sqrt()).collect();
    // ε(t) = a₁ε(t−1) + … ⇒ D = [1, −a₁, …].
    let mut d: Vec<f64> = std::iter::once(1.0).chain(a.iter().map(|v| -v)).collect();
    let reflected_roots = reflect_outside_roots(&mut d);
    Ok(ArModel {
        order,
        gain_dc: polynomial_gain(&d, 0.0),
        gain_08: polynomial_gain(&d, 0.8),
        gain_nyquist: polynomial_gain(&d, 1.0),
        d,
        std_errors,
        innovation_variance,
        aic: vec![],
        reflected_roots,
    })
}

/// Roots of D(z⁻¹) in z (the eigenvalues of the companion matrix); those with |z| ≥ 1 are
/// replaced by 1/z̄ and D rebuilt. Returns how many were reflected.
fn reflect_outside_roots(d: &mut [f64]) -> usize {
    let p = d.len() - 1;
    if p == 0 {
        return 0;
    }
    let companion = DMatrix::from_fn(p, p, |i, j| {
        if i == 0 {
            -d[j + 1]
        } else if i == j + 1 {
            1.0
        } else {
            0.0
        }
    });
    let roots = companion.complex_eigenvalues();
    let outside = roots.iter().filter(|z| z.norm() >= 1.0).count();
    if outside == 0 {
        return 0;
    }
    let mut poly = vec![Complex::new(1.0, 0.0)];
    for z in roots.iter() {
        let z = if z.norm() >= 1.0 {
            Complex::new(1.0, 0.0) / z.conj()
        } else {
            *z
        };
        // Multiply by (1 − z·q), q = z⁻¹.
        let mut next = vec![Complex::new(0.0, 0.0); poly.len() + 1];
        for (i, c) in poly.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * z;
        }
        poly = next;
    }
    for (di, c) in d.iter_mut().zip(poly) {
        *di = c.re;
    }
    outside
}

/// FIR prefilter x_f(t) = Σ d_i x(t−i), t = p..N−1 (first p samples dropped; eq. S25).
pub fn prefilter(d: &[f64], x: &[f64]) -> Vec<f64> {
    let p = d.len() - 1;
    if x.len() <= p {
        return vec![];
    }
    (p..x.len())
        .map(|t| d.iter().enumerate().map(|(i, di)| di * x[t - i]).sum())
        .collect()
}
