//! Zero-pole-gain digital design shared by the Butterworth and Chebyshev low-pass filters:
//! low-pass frequency scaling with pre-warping and the bilinear transform, as MATLAB's and
//! scipy's `butter`/`cheby1` do (docs/method.md §5.2, §5.5).

use nalgebra::Complex;

use super::sos::Sos;
use crate::error::{Error, Result};

/// Digital low-pass from analog prototype poles (no finite zeros) and gain.
///
/// `wn` is the cut-off normalised to Nyquist (0 < wn < 1).
pub(super) fn lowpass_from_prototype(poles: &[Complex<f64>], gain: f64, wn: f64) -> Result<Sos> {
    if !(wn > 0.0 && wn < 1.0) {
        return Err(Error::FilterDesign(format!(
            "normalised cut-off {wn} outside (0, 1)"
        )));
    }
    // Internal sampling rate fs = 2, as scipy: warped = 2 fs tan(pi wn / fs).
    let fs2 = 4.0;
    let warped = fs2 * (std::f64::consts::PI * wn / 2.0).tan();
    let n = poles.len();
    let analog: Vec<Complex<f64>> = poles.iter().map(|p| p * warped).collect();
    let mut k = gain * warped.powi(n as i32);
    let mut den = Complex::new(1.0, 0.0);
    for p in &analog {
        den *= Complex::new(fs2, 0.0) - p;
    }
    k /= den.re;
    let digital: Vec<Complex<f64>> = analog
        .iter()
        .map(|p| (Complex::new(fs2, 0.0) + p) / (Complex::new(fs2, 0.0) - p))
        .collect();
    Ok(Sos::from_poles_with_zeros_at_nyquist(&digital, k))
}
