//! The band a motion occupies: the frequency below which most of its velocity's energy lies.
//!
//! Why: the filters of the IDIM pipeline are set against the motion. The position's
//! Butterworth must pass the motion's band untouched, so that the derivatives formed from
//! it are the motion's, and the decimate filter keeps the rows' content up to a few times
//! that band and drops the rest, which is noise. A fixed default (60/40 Hz) suits a
//! 1 kHz bench moving at a few hertz and no other: on an arm moving below 1 Hz it leaves the
//! noise of 40 Hz of band in every row. So the band is measured on the record itself.
//!
//! The velocity is the central difference of the position, first low-passed at
//! [`MOTION_CEILING_HZ`] (nothing a robot's excitation moves at lies above it; what does is
//! the encoder's quantisation, which differentiation lifts) and subsampled to four times
//! that. Its periodogram (a Hann window: a record rarely ends where it began, and the
//! window keeps that edge from leaking over every bin) is summed bin by bin up to the
//! ceiling; the band is the first bin at which [`MOTION_ENERGY_SHARE`] of the sum is reached.

use super::{butterworth_lowpass, diffcent, filtfilt};
use crate::error::{Error, Result};

/// The share of the velocity's energy the band holds.
pub const MOTION_ENERGY_SHARE: f64 = 0.99;

/// The highest frequency a motion is looked for at, Hz.
pub const MOTION_CEILING_HZ: f64 = 100.0;

/// The fewest samples a band is measured on.
const MIN_SAMPLES: usize = 64;

/// The frequency below which [`MOTION_ENERGY_SHARE`] of the velocity's energy lies, Hz, of
/// the position `q` sampled every `ts` seconds; None when it does not move.
pub fn velocity_band(q: &[f64], ts: f64) -> Result<Option<f64>> {
    if q.len() < MIN_SAMPLES {
        return Err(Error::TooShort {
            stage: "motion band (samples)",
            found: q.len(),
            needed: MIN_SAMPLES,
        });
    }
    let nyquist = 0.5 / ts;
    let ceiling = MOTION_CEILING_HZ.min(0.4 * nyquist);
    let smooth = filtfilt(&butterworth_lowpass(4, ceiling / nyquist)?, q)?;
    let step = ((1.0 / ts) / (4.0 * ceiling)).floor().max(1.0) as usize;
    let sub: Vec<f64> = smooth.iter().step_by(step).copied().collect();
    let velocity = windowed(diffcent(&sub, ts * step as f64));
    let duration = velocity.len() as f64 * ts * step as f64;
    let bins = ((ceiling * duration).floor() as usize).max(1);
    let power: Vec<f64> = (0..=bins)
        .map(|k| bin_power(&velocity, k as f64 / velocity.len() as f64))
        .collect();
    let total: f64 = power.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return Ok(None);
    }
    let mut sum = 0.0;
    for (k, p) in power.iter().enumerate() {
        sum += p;
        if sum >= MOTION_ENERGY_SHARE * total {
            return Ok(Some((k as f64).max(1.0) / duration));
        }
    }
    Ok(Some(ceiling))
}

/// `x` less its mean, under a Hann window.
fn windowed(mut x: Vec<f64>) -> Vec<f64> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    for (i, v) in x.iter_mut().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / (n - 1).max(1) as f64).cos();
        *v = (*v - mean) * w;
    }
    x
}

/// |Σ xₙ e^{−i2πνn}|² at `cycles` per sample ν (Goertzel's recurrence).
fn bin_power(x: &[f64], cycles: f64) -> f64 {
    let w = 2.0 * std::f64::consts::PI * cycles;
    let coefficient = 2.0 * w.cos();
    let (mut s1, mut s2) = (0.0, 0.0);
    for v in x {
        let s0 = v + coefficient * s1 - s2;
        s2 = s1;
        s1 = s0;
    }
    s1 * s1 + s2 * s2 - coefficient * s1 * s2
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sum of sines: the band is where the cumulative velocity energy (amplitude times
    /// frequency, squared) passes 99 %, up to the Butterworth's gentle skirt.
    #[test]
    fn the_band_of_a_sum_of_sines_is_its_top_harmonic() {
        let ts = 1e-3;
        let q: Vec<f64> = (0..20_000)
            .map(|k| {
                let t = k as f64 * ts;
                let w = 2.0 * std::f64::consts::PI;
                (w * 0.5 * t).sin() + 0.1 * (w * 2.0 * t).sin()
            })
            .collect();
        // Velocity amplitudes π and 0.4π: energies 1 and 0.16; 99 % lies past the 0.5 Hz
        // line, so the band is close to the 2 Hz line.
        let band = velocity_band(&q, ts).unwrap().unwrap();
        assert!((1.6..2.4).contains(&band), "{band}");
        let slow: Vec<f64> = q
            .iter()
            .enumerate()
            .map(|(k, _)| (k as f64 * ts * 0.5 * std::f64::consts::TAU).sin())
            .collect();
        let band = velocity_band(&slow, ts).unwrap().unwrap();
        assert!((0.45..0.7).contains(&band), "{band}");
    }

    #[test]
    fn a_still_position_has_no_band() {
        assert_eq!(velocity_band(&[1.0; 100], 1e-3).unwrap(), None);
    }
}
