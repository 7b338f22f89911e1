//! The IRW smoother against its closed-form frequency response and a quantised cubic
//! (docs/method.md §8.7, §12.4).

use idim::smoothing::{NvrSearch, SlopeAlignment, irw_gain, irw_smooth_with_nvr, irw_smoother};

#[test]
fn irw_gain_formula_reference_value() {
    assert!(
        (irw_gain(1e-2, 0.05) - 0.5107).abs() < 1e-4,
        "{}",
        irw_gain(1e-2, 0.05)
    );
}

#[test]
fn irw_smoother_attenuates_a_long_sinusoid_as_s23_predicts() {
    let ts = 1e-3;
    for (nvr, f_ts) in [(1e-2, 0.05), (1e-4, 0.01), (0.5, 0.1)] {
        let x: Vec<f64> = (0..20_000)
            .map(|k| (2.0 * std::f64::consts::PI * f_ts * k as f64).sin())
            .collect();
        let (level, _) = irw_smooth_with_nvr(&x, ts, nvr, SlopeAlignment::Forward).unwrap();
        // Amplitude in the middle, by projection on the sinusoid over whole periods.
        let period = (1.0 / f_ts).round() as usize;
        let (start, len) = (8_000, 40 * period);
        let (mut num, mut den) = (0.0, 0.0);
        for (k, l) in level.iter().enumerate().skip(start).take(len) {
            let s = (2.0 * std::f64::consts::PI * f_ts * k as f64).sin();
            num += l * s;
            den += s * s;
        }
        let gain = num / den;
        let expected = irw_gain(nvr, f_ts);
        assert!(
            (gain - expected).abs() < 1e-3,
            "NVR {nvr}, f·Ts {f_ts}: gain {gain}, S23 {expected}"
        );
    }
}

#[test]
fn irw_velocity_of_a_quantised_cubic_is_within_a_fraction_of_an_lsb_per_sample() {
    let (ts, lsb) = (1e-3, 5e-6);
    let n = 5000;
    let q = |t: f64| 0.01 * t.powi(3) - 0.02 * t.powi(2) + 0.05 * t;
    let qd = |t: f64| 0.03 * t.powi(2) - 0.04 * t + 0.05;
    let qm: Vec<f64> = (0..n)
        .map(|k| lsb * (q(k as f64 * ts) / lsb).round())
        .collect();
    let fit = irw_smoother(&qm, ts, &NvrSearch::default(), SlopeAlignment::Centred).unwrap();
    assert!(
        fit.nvr.is_finite() && !fit.on_bound,
        "NVR {} on a bound",
        fit.nvr
    );
    let errors: Vec<f64> = (50..n - 50)
        .map(|k| fit.slope[k] - qd(k as f64 * ts))
        .collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    let max = errors.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    let unit = lsb / ts;
    // docs/method.md §12.4 (reference implementation: NVR 0.071, rms 0.034, max 0.12 LSB/Ts).
    assert!(
        rms < 0.05 * unit,
        "rms velocity error {} LSB/Ts (NVR {})",
        rms / unit,
        fit.nvr
    );
    assert!(max < 0.2 * unit, "max velocity error {} LSB/Ts", max / unit);
}

#[test]
fn centred_slope_lags_the_forward_slope_by_half_a_sample() {
    let ts = 1e-3;
    let x: Vec<f64> = (0..3000).map(|k| (k as f64 * ts).powi(2)).collect();
    let (_, forward) = irw_smooth_with_nvr(&x, ts, 10.0, SlopeAlignment::Forward).unwrap();
    let (_, centred) = irw_smooth_with_nvr(&x, ts, 10.0, SlopeAlignment::Centred).unwrap();
    // d/dt t² = 2t: the forward slope estimates it at t + Ts/2, the centred one at t.
    for k in 100..2900 {
        let t = k as f64 * ts;
        assert!(
            (forward[k] - 2.0 * (t + ts / 2.0)).abs() < 1e-6,
            "forward at {k}"
        );
        assert!((centred[k] - 2.0 * t).abs() < 1e-6, "centred at {k}");
    }
}
