//! Central differences with one-sided ends (`diffcent`, M. Gautier 1994; docs/method.md §5.4).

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
    let mut d: Vec<f64> = y.windows(2).map(|w| (w[1] - w[0]) / ts).collect();
    d.push(d[n - 2]);
    d
}
