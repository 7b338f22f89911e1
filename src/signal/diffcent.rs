//! Central differences with one-sided ends (`diffcent`, M. Gautier 1994; docs/method.md §5.4),
//! forward differences, and the fourth-order velocity at the samples from interval means.

/// Derivative of `y` sampled every `ts` seconds: forward difference at the first sample,
/// backward at the last, central inside (eq. S8). Signals shorter than two samples give zeros.
pub fn diffcent(y: &[f64], ts: f64) -> Vec<f64> {
    let n = y.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let mut d = Vec::with_capacity(n);
    d.push((y[1] - y[0]) / ts);
    d.extend(y.windows(3).map(|w| (w[2] - w[0]) / (2.0 * ts)));
    d.push((y[n - 1] - y[n - 2]) / ts);
    d
}

/// Forward difference `(y(k+1) − y(k))/Ts`: the mean slope over [t_k, t_k+1), half a
/// sample ahead of the sample; the last sample repeats the one before.
pub fn diff_forward(y: &[f64], ts: f64) -> Vec<f64> {
    let n = y.len();
    if n < 2 {
        return vec![0.0; n];
    }
    // Room for the last sample from the start: collecting n − 1 and pushing one would
    // reallocate (and copy) the whole series.
    let mut d = Vec::with_capacity(n);
    d.extend(y.windows(2).map(|w| (w[1] - w[0]) / ts));
    d.push(d[n - 2]);
    d
}

/// The slope at the samples from the mean slopes over the intervals, `s(k)` the mean over
/// [t_k, t_k+1): the fourth-order reconstruction (−s(k−2) + 7s(k−1) + 7s(k) − s(k+1))/12.
/// Of the forward differences of a signal it is the five-point difference
/// (y(k−2) − 8y(k−1) + 8y(k+1) − y(k+2))/12Ts, whose gain on a sinusoid of ωTs = 0.25
/// (40 Hz at 1 kHz) is 0.99986, against 0.9895 for the average of the two neighbouring
/// slopes (the central difference). The first sample keeps its slope, the second and the
/// last take the average of their two neighbours.
pub fn sample_slope_fourth_order(s: &[f64]) -> Vec<f64> {
    let n = s.len();
    if n < 4 {
        return average_neighbours(s);
    }
    let mut out = average_neighbours(&s[..2]);
    out.extend(
        s.windows(4)
            .map(|w| (-w[0] + 7.0 * w[1] + 7.0 * w[2] - w[3]) / 12.0),
    );
    out.push(0.5 * (s[n - 2] + s[n - 1]));
    out
}

/// Each slope averaged with the one before (the first kept).
fn average_neighbours(s: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(s.len());
    out.extend(s.first().copied());
    out.extend(s.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gain of a velocity estimate on sin(ωt) at the samples, measured against ω cos(ωt).
    fn gain_on_sinusoid(estimate: impl Fn(&[f64]) -> Vec<f64>, omega_ts: f64) -> f64 {
        let y: Vec<f64> = (0..400).map(|k| (omega_ts * k as f64).sin()).collect();
        let v = estimate(&y);
        let (num, den) = (10..390).fold((0.0, 0.0), |(n, d), k| {
            let truth = omega_ts * (omega_ts * k as f64).cos();
            (n + v[k] * truth, d + truth * truth)
        });
        num / den
    }

    #[test]
    fn the_fourth_order_sample_slope_is_the_five_point_difference() {
        let y: Vec<f64> = (0..12).map(|k| ((k * k) as f64 * 0.37).sin()).collect();
        let v = sample_slope_fourth_order(&diff_forward(&y, 1.0));
        for k in 2..y.len() - 2 {
            let five_point = (y[k - 2] - 8.0 * y[k - 1] + 8.0 * y[k + 1] - y[k + 2]) / 12.0;
            assert!(
                (v[k] - five_point).abs() < 1e-14,
                "sample {k}: {} against {five_point}",
                v[k]
            );
        }
        assert_eq!(v.len(), y.len());
    }

    #[test]
    fn the_fourth_order_sample_slope_keeps_the_band_that_the_central_one_loses() {
        let omega_ts = 2.0 * std::f64::consts::PI * 40.0 / 1000.0;
        let central = gain_on_sinusoid(|y| diffcent(y, 1.0), omega_ts);
        let fourth = gain_on_sinusoid(
            |y| sample_slope_fourth_order(&diff_forward(y, 1.0)),
            omega_ts,
        );
        assert!(
            (central - omega_ts.sin() / omega_ts).abs() < 1e-9,
            "central {central}"
        );
        assert!((fourth - 0.99986).abs() < 2e-5, "fourth order {fourth}");
    }

    #[test]
    fn short_signals_keep_their_length() {
        for n in 0..6 {
            assert_eq!(sample_slope_fourth_order(&vec![1.0; n]).len(), n);
        }
    }
}
