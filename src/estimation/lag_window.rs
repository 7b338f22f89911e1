//! The covariance of an estimate whose residual is autocorrelated: the lag-window
//! (Newey–West) form, beside the paper's white-residual form.
//!
//! Why: the standard deviations of LS, IV and AIV take the decimated residual for white
//! (σ̂² times the sandwich of the regression). It is not, even when the noise is. The
//! decimate filter passes 0.8 of the new Nyquist band and stops the rest, so white force
//! noise comes out of it band-limited, with the autocorrelation of a sinc (+0.17, −0.15,
//! +0.09 at lags 1–3 on the EMPS trapezoid), and σ̂², its mean over the whole band,
//! understates its level where the regressors are. In a 200-run Monte Carlo with white
//! force noise, IV's σ ratio on M was 0.87 and AIV's 0.87 (AIV's AR model, which has no
//! zeros, cannot invert the cut band). With coloured noise (`real`), IV's was 0.52.
//! Computing the covariance from the residual's own autocorrelation, over a window of
//! lags, takes them to 0.89–1.08 (docs/validation.md, "Standard deviations that hold").
//!
//! The form: with scores u_k = z_k ε_k (z the instrument row, or the regressor row for
//! LS), S = Γ₀ + Σ_{l=1..L} (1 − l/(L+1)) (Γ_l + Γ_lᵀ), Γ_l = Σ_k u_k u_{k+l}ᵀ, and
//! cov = A⁻¹ S A⁻ᵀ · N/(N − b), A = ZᵀW (Newey & West 1987, Econometrica 55(3); the
//! Bartlett weights keep S positive semi-definite). Lags are counted in the rows of the
//! regression, in time order; the rows the low-speed cut leaves out are skipped, so a
//! lag across a cut spans a little more time than it says.

use nalgebra::DMatrix;

crate::choice_enum! {
    /// How the covariance of LS, IV, AIV and DIDIM is computed from the residual.
    pub enum CovarianceForm default White {
        /// σ̂² times the regression's sandwich: the residual taken as white (the paper, eq. S12, S16).
        White = "white",
        /// The residual's own autocorrelation over LAG_WINDOW_LAGS lags, Bartlett-weighted (Newey–West).
        LagWindow = "lag-window" | "lag_window",
    }
}

/// Lags of the window, in decimated rows: the Ljung–Box test's 20. The decimated
/// residual's autocorrelation has died out by then in every regime measured (the
/// band-limited white noise's by lag 6, the `real` noise's AR(1) at 0.6 per row by 10).
pub const LAG_WINDOW_LAGS: usize = 20;

/// S = Γ₀ + Σ_{l=1..lags} (1 − l/(lags+1)) (Γ_l + Γ_lᵀ) of the scores u_k = z_k ε_k, where
/// `z` has a row per residual.
///
/// Computed as one Gram matrix instead of one per lag: with the box sums
/// v_k = Σ_{i=0..L} u_{k−i} (u zero outside its rows, k = 0 … N+L−1), Σ_k v_k v_kᵀ counts
/// each product u_m u_{m+l}ᵀ once for every pair (i, j) in 0..=L with j − i = l, that is
/// L + 1 − |l| times, so S = Σ_k v_k v_kᵀ / (L + 1) exactly (the Bartlett weights are the
/// box's autocorrelation). That is N·b² multiplications against L·N·b²: on a robot of 52
/// base parameters and 20 lags, 0.55 G per solve had been a tenth of AIV's time.
pub fn lag_window_scores(z: &DMatrix<f64>, residual: &[f64], lags: usize) -> DMatrix<f64> {
    let (n, b) = z.shape();
    let box_sums = DMatrix::from_fn(n + lags, b, |k, j| {
        let first = k.saturating_sub(lags);
        (first..=k.min(n.saturating_sub(1)))
            .map(|m| z[(m, j)] * residual[m])
            .sum::<f64>()
    });
    box_sums.tr_mul(&box_sums) / (lags as f64 + 1.0)
}

/// The lag-window covariance A⁻¹ S A⁻ᵀ · N/(N − b), from the inverse `a_inv` of
/// A = ZᵀW (for LS, (WᵀW)⁻¹ and Z = W).
pub fn lag_window_covariance(
    a_inv: &DMatrix<f64>,
    z: &DMatrix<f64>,
    residual: &[f64],
    lags: usize,
) -> DMatrix<f64> {
    lag_window_covariance_in_blocks(a_inv, z, residual, &[z.nrows()], lags)
}

/// [`lag_window_covariance`] of rows stacked in blocks of `blocks` rows each (a robot's
/// joints, in the order they are stacked): S is the sum of each block's own, so no lag
/// reaches from one block into the next.
pub fn lag_window_covariance_in_blocks(
    a_inv: &DMatrix<f64>,
    z: &DMatrix<f64>,
    residual: &[f64],
    blocks: &[usize],
    lags: usize,
) -> DMatrix<f64> {
    let (n, b) = z.shape();
    let mut s = DMatrix::zeros(b, b);
    let mut at = 0;
    for &rows in blocks {
        let block = z.rows(at, rows).into_owned();
        s += lag_window_scores(&block, &residual[at..at + rows], lags);
        at += rows;
    }
    a_inv * s * a_inv.transpose() * (n as f64 / (n - b) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A seeded AR(1) series of unit innovations.
    fn ar1(n: usize, pole: f64, seed: u64) -> Vec<f64> {
        let mut state = seed;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                // Box–Muller, one of the pair.
                let (u1, u2) = (uniform(), uniform());
                let e = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                x = pole * x + e;
                x
            })
            .collect()
    }

    /// The mean of an AR(1) series: its variance is σ²/N · (1 + ρ)/(1 − ρ) for large N,
    /// three times the white form's at ρ = 0.5. The lag window finds it; the white form
    /// does not.
    #[test]
    fn the_mean_of_an_ar1_series_gets_its_long_run_variance() {
        let (n, pole) = (40_000, 0.5);
        let e = ar1(n, pole, 7);
        let mean = e.iter().sum::<f64>() / n as f64;
        let residual: Vec<f64> = e.iter().map(|v| v - mean).collect();
        let z = DMatrix::from_element(n, 1, 1.0);
        let a_inv = DMatrix::from_element(1, 1, 1.0 / n as f64);
        let variance = residual.iter().map(|v| v * v).sum::<f64>() / (n - 1) as f64;
        let truth = variance / n as f64 * (1.0 + pole) / (1.0 - pole);
        let white = variance / n as f64;
        let windowed = lag_window_covariance(&a_inv, &z, &residual, LAG_WINDOW_LAGS)[(0, 0)];
        // The Bartlett window's own bias at 20 lags: Σ (l/21)·2ρ^l ≈ 0.19 of 3.
        assert!(
            (windowed / truth - 1.0).abs() < 0.1,
            "windowed {windowed:.3e} against {truth:.3e}"
        );
        assert!((white / truth - 1.0 / 3.0).abs() < 0.02);
    }

    /// White residuals: the window adds nothing but noise (within a few per cent).
    #[test]
    fn white_residuals_keep_the_white_form() {
        let n = 40_000;
        let e = ar1(n, 0.0, 11);
        let z = DMatrix::from_fn(
            n,
            2,
            |k, j| if j == 0 { 1.0 } else { (k as f64 * 0.01).sin() },
        );
        let a = z.transpose() * &z;
        let a_inv = a.clone().try_inverse().unwrap();
        let variance = e.iter().map(|v| v * v).sum::<f64>() / (n - 2) as f64;
        let white = &a_inv * variance;
        let windowed = lag_window_covariance(&a_inv, &z, &e, LAG_WINDOW_LAGS);
        for j in 0..2 {
            let ratio = windowed[(j, j)] / white[(j, j)];
            assert!((ratio - 1.0).abs() < 0.1, "parameter {j}: ratio {ratio}");
        }
    }

    /// The box sums' Gram is the Bartlett sum of the lagged products, lag by lag, to
    /// rounding (and past the rows' count, where the products are none).
    #[test]
    fn the_box_sums_are_the_bartlett_sum_of_lags() {
        let (n, b) = (300, 3);
        let e = ar1(n, 0.7, 5);
        let noise = ar1(n * b, 0.0, 9);
        let z = DMatrix::from_fn(n, b, |k, j| 1.0 + noise[k * b + j]);
        for lags in [0, 1, 5, 20, 400] {
            let scores = DMatrix::from_fn(n, b, |k, j| z[(k, j)] * e[k]);
            let mut expected = scores.transpose() * &scores;
            for l in 1..=lags.min(n - 1) {
                let weight = 1.0 - l as f64 / (lags as f64 + 1.0);
                let lagged = scores.rows(0, n - l).transpose() * scores.rows(l, n - l);
                expected += (&lagged + lagged.transpose()) * weight;
            }
            let s = lag_window_scores(&z, &e, lags);
            let scale = expected.abs().max();
            assert!(
                (&s - &expected).abs().max() < 1e-12 * scale,
                "{lags} lags: {s} against {expected}"
            );
        }
    }

    /// S is symmetric, and Γ₀ alone with no lags.
    #[test]
    fn no_lags_is_the_heteroskedastic_sandwich() {
        let z = DMatrix::from_row_slice(4, 2, &[1.0, 0.5, 1.0, -1.0, 1.0, 2.0, 1.0, 0.0]);
        let e = [0.3, -0.2, 0.1, 0.4];
        let s = lag_window_scores(&z, &e, 0);
        let mut expected = DMatrix::zeros(2, 2);
        for (k, &ek) in e.iter().enumerate() {
            let u = z.row(k).transpose() * ek;
            expected += &u * u.transpose();
        }
        assert!((s - &expected).abs().max() < 1e-15);
        let s3 = lag_window_scores(&z, &e, 3);
        assert!((&s3 - s3.transpose()).abs().max() < 1e-15);
    }
}
