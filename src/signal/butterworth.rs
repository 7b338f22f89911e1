//! Butterworth low-pass design (docs/method.md §5.2), as MATLAB/scipy `butter`.

use nalgebra::Complex;

use super::{sos::Sos, zpk::lowpass_from_prototype};
use crate::error::{Error, Result};

/// Butterworth low-pass of `order` with cut-off `wn` normalised to Nyquist.
pub fn butterworth_lowpass(order: usize, wn: f64) -> Result<Sos> {
    if order == 0 {
        return Err(Error::FilterDesign(
            "Butterworth order must be at least 1".into(),
        ));
    }
    let n = order as f64;
    // Analog prototype poles exp(i pi (2k + n - 1) / (2n)), k = 1..n (left half plane).
    let poles: Vec<Complex<f64>> = (1..=order)
        .map(|k| {
            let angle = std::f64::consts::PI * (2.0 * k as f64 + n - 1.0) / (2.0 * n);
            Complex::new(angle.cos(), angle.sin())
        })
        .collect();
    lowpass_from_prototype(&poles, 1.0, wn)
}
