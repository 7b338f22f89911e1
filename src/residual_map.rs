//! The residual against the motion: where the force the model lacks lives.
//!
//! A model error is a function of the state, so the residual of a misspecified model,
//! binned by position or by velocity, shows its shape: a position-periodic force (screw,
//! cogging) as a peak of the spatial periodogram, a friction law the model does not have
//! (Stribeck, asymmetry) in the residual against velocity. These are the diagnostics of
//! `diagnostics` in the JSON and of the `position_periodic` warning, which names the term
//! to try.

use std::f64::consts::TAU;

use serde::Serialize;

/// Bins of the binned residuals.
pub const BINS: usize = 20;
/// Shortest and longest spatial period searched, m; the longest is also at most a tenth of
/// the travel, so that a period repeats at least ten times (a longer one is a smooth
/// function of the position, not a ripple: the EMPS axis travels about 0.2 m).
pub const PERIOD_RANGE: (f64, f64) = (5e-4, 5e-2);
/// Periods the travel must hold at least.
pub const MIN_PERIODS_IN_TRAVEL: f64 = 10.0;
/// Periods of the coarse grid (log-spaced), refined around the best.
const GRID: usize = 240;
/// Share of the top speed under which a row is at rest (its position does not move the
/// residual through a period).
const MOVING_SHARE: f64 = 0.05;

/// One bin: its centre, the mean residual of its rows and how many rows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Bin {
    pub centre: f64,
    pub mean: f64,
    pub count: usize,
}

/// The strongest sinusoid of the residual in the position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpatialPeak {
    /// Its period, m.
    pub period_m: f64,
    /// Its amplitude, N.
    pub amplitude_n: f64,
    /// The share of the residual variance it explains, on the rows it was fitted on.
    pub variance_share: f64,
    /// Those rows.
    pub rows: usize,
    /// Its F statistic, (explained / 2) / (unexplained / (rows − 3)): how far it stands out
    /// of noise, comparable between periods fitted on different rows (what is maximised).
    pub f_statistic: f64,
}

/// The residual against position and velocity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResidualMap {
    pub spatial_peak: Option<SpatialPeak>,
    pub by_position: Vec<Bin>,
    pub by_velocity: Vec<Bin>,
}

/// The map of `residual` over rows at positions `q` and velocities `qd`, decimated with
/// the pass band `passband` Hz.
pub fn residual_map(residual: &[f64], q: &[f64], qd: &[f64], passband: f64) -> ResidualMap {
    let n = residual.len().min(q.len()).min(qd.len());
    let (residual, q, qd) = (&residual[..n], &q[..n], &qd[..n]);
    ResidualMap {
        spatial_peak: spatial_peak(residual, q, qd, passband),
        by_position: binned(residual, q),
        by_velocity: binned(residual, qd),
    }
}

/// Mean of `values` in [`BINS`] equal bins of `key` over its range (empty bins left out).
pub fn binned(values: &[f64], key: &[f64]) -> Vec<Bin> {
    let finite = |x: &f64| x.is_finite();
    let lo = key
        .iter()
        .copied()
        .filter(finite)
        .fold(f64::INFINITY, f64::min);
    let hi = key
        .iter()
        .copied()
        .filter(finite)
        .fold(f64::NEG_INFINITY, f64::max);
    if !(hi > lo) {
        return vec![];
    }
    let width = (hi - lo) / BINS as f64;
    let (mut sum, mut count) = ([0.0; BINS], [0usize; BINS]);
    for (&v, &k) in values.iter().zip(key) {
        if k.is_finite() && v.is_finite() {
            let i = (((k - lo) / width) as usize).min(BINS - 1);
            sum[i] += v;
            count[i] += 1;
        }
    }
    (0..BINS)
        .filter(|&i| count[i] > 0)
        .map(|i| Bin {
            centre: lo + (i as f64 + 0.5) * width,
            mean: sum[i] / count[i] as f64,
            count: count[i],
        })
        .collect()
}

/// The period in [`PERIOD_RANGE`] (and at most a tenth of the travel) whose sinusoid in q
/// stands out most (largest F statistic of the least-squares a·sin + b·cos, the mean
/// removed), refined
/// around the best of a log grid. A ripple of period P at speed v is a frequency v/P in
/// time, and the decimate filter passes only those below `passband` Hz: each period is
/// fitted on the moving rows where it passes (|q̇| < passband·P), so that neither the
/// filtered-out rows dilute it nor their aliases fake one.
pub fn spatial_peak(residual: &[f64], q: &[f64], qd: &[f64], passband: f64) -> Option<SpatialPeak> {
    let top = qd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let moving: Vec<usize> = (0..residual.len())
        .filter(|&i| {
            qd[i].abs() > MOVING_SHARE * top && residual[i].is_finite() && q[i].is_finite()
        })
        .collect();
    if moving.len() < MIN_ROWS {
        return None;
    }
    let (qmin, qmax) = moving
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &i| {
            (lo.min(q[i]), hi.max(q[i]))
        });
    let longest = PERIOD_RANGE.1.min((qmax - qmin) / MIN_PERIODS_IN_TRAVEL);
    if !(longest > PERIOD_RANGE.0) {
        return None;
    }
    let fit = |period: f64| -> Option<SpatialPeak> {
        let rows: Vec<usize> = moving
            .iter()
            .copied()
            .filter(|&i| qd[i].abs() < passband * period)
            .collect();
        if rows.len() < MIN_ROWS {
            return None;
        }
        let mean = rows.iter().map(|&i| residual[i]).sum::<f64>() / rows.len() as f64;
        let e: Vec<f64> = rows.iter().map(|&i| residual[i] - mean).collect();
        let x: Vec<f64> = rows.iter().map(|&i| q[i]).collect();
        let total: f64 = e.iter().map(|v| v * v).sum();
        let (ss, amplitude) = explained(&e, &x, period);
        (total > 0.0).then(|| SpatialPeak {
            period_m: period,
            amplitude_n: amplitude,
            variance_share: ss / total,
            rows: rows.len(),
            f_statistic: (ss / 2.0)
                / ((total - ss).max(f64::MIN_POSITIVE) / (rows.len() - 3) as f64),
        })
    };
    let (lo, hi) = (PERIOD_RANGE.0.ln(), longest.ln());
    let at = |k: f64| (lo + (hi - lo) * k / (GRID - 1) as f64).exp();
    let better = |a: &SpatialPeak, b: &SpatialPeak| a.f_statistic.total_cmp(&b.f_statistic);
    let coarse = (0..GRID)
        .filter_map(|k| fit(at(k as f64)).map(|p| (k, p)))
        .max_by(|a, b| better(&a.1, &b.1))?;
    // Refine between the neighbouring grid points.
    (0..=40)
        .filter_map(|j| fit(at(coarse.0 as f64 - 1.0 + j as f64 / 20.0)))
        .max_by(better)
}

/// Rows a period must be fitted on.
const MIN_ROWS: usize = 20;

/// The sum of squares a sinusoid of `period` in x explains of `e`, and its amplitude.
fn explained(e: &[f64], x: &[f64], period: f64) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut es, mut ec) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&v, &q) in e.iter().zip(x) {
        let (s, c) = (TAU * q / period).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        es += v * s;
        ec += v * c;
    }
    let det = ss * cc - sc * sc;
    if !(det.abs() > 1e-12 * ss * cc) {
        return (0.0, 0.0);
    }
    let a = (es * cc - ec * sc) / det;
    let b = (ec * ss - es * sc) / det;
    (a * es + b * ec, a.hypot(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2.5 mm sinusoid of 0.9 N in white noise over a back-and-forth motion is found.
    #[test]
    fn a_known_ripple_is_found_with_its_amplitude() {
        let n = 4000;
        let q: Vec<f64> = (0..n).map(|k| 0.1 * (k as f64 * 3e-3).sin()).collect();
        let qd: Vec<f64> = (0..n).map(|k| 0.3e-3 * (k as f64 * 3e-3).cos()).collect();
        let mut state = 12345u64;
        let mut noise = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let residual: Vec<f64> = q
            .iter()
            .map(|&x| 0.9 * (TAU * x / 2.5e-3 + 0.4).sin() + noise())
            .collect();
        let peak = spatial_peak(&residual, &q, &qd, 1e9).unwrap();
        assert!((peak.period_m - 2.5e-3).abs() < 2e-6, "{peak:?}");
        assert!((peak.amplitude_n - 0.9).abs() < 0.03, "{peak:?}");
    }

    #[test]
    fn bins_hold_the_means_of_their_rows() {
        let key = [0.0, 0.01, 0.5, 1.0];
        let values = [1.0, 3.0, 5.0, 7.0];
        let bins = binned(&values, &key);
        assert_eq!(bins.len(), 3);
        assert_eq!((bins[0].mean, bins[0].count), (2.0, 2));
        assert_eq!((bins[1].mean, bins[2].mean), (5.0, 7.0));
    }
}
