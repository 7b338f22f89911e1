//! Chebyshev type I low-pass design (docs/method.md §5.5), as MATLAB/scipy `cheby1`.
//!
//! This is the anti-alias filter of MATLAB's `decimate`: order 8, 0.05 dB ripple, pass-band
//! edge 0.8/n_d. For even orders the DC gain is −Rp dB (a constant comes out of the
//! zero-phase filter scaled by 0.988553): harmless for IDIM because the torque and every
//! regressor column are filtered alike.

use nalgebra::Complex;

use super::{sos::Sos, zpk::lowpass_from_prototype};
use crate::error::{Error, Result};

/// Chebyshev I low-pass of `order`, pass-band ripple `ripple_db`, pass-band edge `wp`
/// (normalised to Nyquist).
pub fn chebyshev1_lowpass(order: usize, ripple_db: f64, wp: f64) -> Result<Sos> {
    if order == 0 || ripple_db <= 0.0 {
        return Err(Error::FilterDesign(format!(
            "Chebyshev I needs order >= 1 and ripple > 0 (got {order}, {ripple_db} dB)"
        )));
    }
    let n = order as f64;
    let eps = (10f64.powf(0.1 * ripple_db) - 1.0).sqrt();
    let mu = (1.0 / eps).asinh() / n;
    // scipy cheb1ap: m = -N+1, -N+3, ..., N-1; theta = pi m / (2N); p = -sinh(mu + i theta).
    let poles: Vec<Complex<f64>> = (0..order)
        .map(|i| {
            let m = -(n - 1.0) + 2.0 * i as f64;
            let theta = std::f64::consts::PI * m / (2.0 * n);
            -Complex::new(mu, theta).sinh()
        })
        .collect();
    let mut gain = poles
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, p| acc * (-p))
        .re;
    if order.is_multiple_of(2) {
        gain /= (1.0 + eps * eps).sqrt();
    }
    let sos = lowpass_from_prototype(&poles, gain, wp)?;
    // MATLAB's decimate reduces the order when |H(wp)| misses -Rp by more than 1e-6 dB
    // (numerical breakdown). With second-order sections it never does here: keep the check.
    let at_edge = 20.0 * sos.magnitude(wp).log10();
    if (at_edge + ripple_db).abs() > 1e-6 {
        return Err(Error::FilterDesign(format!(
            "Chebyshev I order {order}: |H| at the pass-band edge is {at_edge:.9} dB, expected -{ripple_db} dB"
        )));
    }
    Ok(sos)
}
