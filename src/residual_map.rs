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
/// Points of the coarse wavenumber grid per Rayleigh resolution (1 / travel): two, so
/// that a peak lies within a quarter of its width of a grid point.
const GRID_PER_RESOLUTION: f64 = 2.0;
/// Points of the fine grid between the neighbours of the coarse peak.
const REFINE: usize = 41;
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
    /// How far the sinusoid fitted on the rows moving forward is from the one fitted on the
    /// rows moving back, |A₊ − A₋| / (|A₊| + |A₋|) with A = a + ib: 0 when they are the
    /// same, 1 when opposite or when one direction has none. A force that is a function of
    /// the position is the same in both directions; a residual the motion leaves at the
    /// same places each lap (filter transients at the ends of a stroke) is not. None when
    /// a direction has too few rows.
    pub direction_mismatch: Option<f64>,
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
/// stands out most (largest F statistic of the least-squares a·sin + b·cos + mean),
/// searched on a grid of wavenumbers 1/P spaced at half the resolution of the travel and
/// refined around the best. A ripple of period P at speed v is a frequency v/P in time,
/// and the decimate filter passes only those below `passband` Hz: each period is fitted on
/// the moving rows where it passes (|q̇| < passband·P), so that neither the filtered-out
/// rows dilute it nor their aliases fake one.
pub fn spatial_peak(residual: &[f64], q: &[f64], qd: &[f64], passband: f64) -> Option<SpatialPeak> {
    spatial_peak_within(residual, q, qd, passband, PERIOD_RANGE)
}

/// [`spatial_peak`] over the periods `range` (in the position's unit: a revolute joint's
/// ripple periods are radians, not the axis's metres).
pub fn spatial_peak_within(
    residual: &[f64],
    q: &[f64],
    qd: &[f64],
    passband: f64,
    range: (f64, f64),
) -> Option<SpatialPeak> {
    let rows = MovingRows::of(residual, q, qd, passband)?;
    let longest = range.1.min(rows.travel / MIN_PERIODS_IN_TRAVEL);
    if !(longest > range.0) {
        return None;
    }
    let (lowest, highest) = (1.0 / longest, 1.0 / range.0);
    let step = 1.0 / (GRID_PER_RESOLUTION * rows.travel);
    let count = ((highest - lowest) / step).ceil() as usize + 1;
    let coarse = best(&rows.scan(lowest, step, count), range.0)?;
    let from = (coarse.0.saturating_sub(1) as f64 * step + lowest).max(lowest);
    let fine_step = 2.0 * step / (REFINE - 1) as f64;
    let (_, peak) = best(&rows.scan(from, fine_step, REFINE), range.0)?;
    Some(SpatialPeak {
        direction_mismatch: rows.direction_mismatch(peak.period_m),
        ..peak
    })
}

/// The grid point of largest F statistic with a period of at least `shortest`, with its
/// index.
fn best(peaks: &[Option<SpatialPeak>], shortest: f64) -> Option<(usize, SpatialPeak)> {
    peaks
        .iter()
        .enumerate()
        .filter_map(|(k, p)| p.map(|p| (k, p)))
        .filter(|(_, p)| p.period_m >= shortest)
        .max_by(|a, b| a.1.f_statistic.total_cmp(&b.1.f_statistic))
}

/// Rows a period must be fitted on.
const MIN_ROWS: usize = 20;

/// The moving rows, sorted by speed: the rows a period P is fitted on (|q̇| < passband·P)
/// are then a prefix, shorter as the wavenumber grows.
struct MovingRows {
    q: Vec<f64>,
    e: Vec<f64>,
    speed: Vec<f64>,
    forward: Vec<bool>,
    passband: f64,
    travel: f64,
}

impl MovingRows {
    fn of(residual: &[f64], q: &[f64], qd: &[f64], passband: f64) -> Option<Self> {
        let top = qd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut moving: Vec<usize> = (0..residual.len())
            .filter(|&i| {
                qd[i].abs() > MOVING_SHARE * top && residual[i].is_finite() && q[i].is_finite()
            })
            .collect();
        if moving.len() < MIN_ROWS {
            return None;
        }
        moving.sort_by(|&a, &b| qd[a].abs().total_cmp(&qd[b].abs()));
        let pick = |x: &[f64]| moving.iter().map(|&i| x[i]).collect::<Vec<f64>>();
        let q = pick(q);
        let (lo, hi) = q
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            });
        Some(Self {
            e: pick(residual),
            speed: moving.iter().map(|&i| qd[i].abs()).collect(),
            forward: moving.iter().map(|&i| qd[i] > 0.0).collect(),
            q,
            passband,
            travel: hi - lo,
        })
    }

    /// How many rows a wavenumber `f` (1/m) is fitted on.
    fn rows_at(&self, f: f64) -> usize {
        let limit = self.passband / f;
        self.speed.partition_point(|&v| v < limit)
    }

    /// The coefficients a + ib of the sinusoid of `period` fitted on the rows it passes
    /// that move in one direction.
    fn coefficients(&self, period: f64, forward: bool) -> Option<(f64, f64)> {
        let rows: Vec<usize> = (0..self.rows_at(1.0 / period))
            .filter(|&i| self.forward[i] == forward)
            .collect();
        let pick = |x: &[f64]| rows.iter().map(|&i| x[i]).collect::<Vec<f64>>();
        let e = pick(&self.e);
        let (s, c): (Vec<f64>, Vec<f64>) = pick(&self.q)
            .iter()
            .map(|&x| (TAU * x / period).sin_cos())
            .unzip();
        let sums = Sums::over(&e, &s, &c);
        let (sum_e, sum_ee) = e.iter().fold((0.0, 0.0), |(a, b), v| (a + v, b + v * v));
        sums.coefficients(rows.len(), sum_e, sum_ee)
    }

    /// See [`SpatialPeak::direction_mismatch`].
    fn direction_mismatch(&self, period: f64) -> Option<f64> {
        let (a1, b1) = self.coefficients(period, true)?;
        let (a2, b2) = self.coefficients(period, false)?;
        let size = a1.hypot(b1) + a2.hypot(b2);
        (size > 0.0).then(|| (a1 - a2).hypot(b1 - b2) / size)
    }

    /// The fit at each wavenumber `from + k·step`, k < `count`. Each row's sin and cos are
    /// carried from one wavenumber to the next by a rotation (one sin_cos per row, not one
    /// per row and period).
    fn scan(&self, from: f64, step: f64, count: usize) -> Vec<Option<SpatialPeak>> {
        let n = self.rows_at(from);
        let phase = |x: f64, f: f64| (TAU * x * f).sin_cos();
        let (mut s, mut c): (Vec<f64>, Vec<f64>) =
            self.q[..n].iter().map(|&x| phase(x, from)).unzip();
        let (rs, rc): (Vec<f64>, Vec<f64>) = self.q[..n].iter().map(|&x| phase(x, step)).unzip();
        let (mut sum_e, mut sum_ee) = (0.0, 0.0);
        let mut counted = 0;
        let mut out = Vec::with_capacity(count);
        for k in 0..count {
            let f = from + k as f64 * step;
            let rows = self.rows_at(f).min(n);
            // The prefix sums of e and e² for the rows in use.
            while counted < rows {
                sum_e += self.e[counted];
                sum_ee += self.e[counted] * self.e[counted];
                counted += 1;
            }
            while counted > rows {
                counted -= 1;
                sum_e -= self.e[counted];
                sum_ee -= self.e[counted] * self.e[counted];
            }
            let sums = Sums::over(&self.e[..rows], &s[..rows], &c[..rows]);
            out.push(sums.peak(1.0 / f, rows, sum_e, sum_ee));
            rotate(&mut s[..rows], &mut c[..rows], &rs[..rows], &rc[..rows]);
        }
        out
    }
}

/// Advance each (sin, cos) by its row's angle (sin, cos of the step).
fn rotate(s: &mut [f64], c: &mut [f64], rs: &[f64], rc: &[f64]) {
    for (((s, c), &rs), &rc) in s.iter_mut().zip(c.iter_mut()).zip(rs).zip(rc) {
        let next_s = *s * rc + *c * rs;
        *c = *c * rc - *s * rs;
        *s = next_s;
    }
}

/// The sums a sinusoid's least-squares fit needs.
#[derive(Default)]
struct Sums {
    s: f64,
    c: f64,
    ss: f64,
    sc: f64,
    cc: f64,
    es: f64,
    ec: f64,
}

impl Sums {
    /// Accumulated in four lanes, which the compiler vectorises.
    fn over(e: &[f64], s: &[f64], c: &[f64]) -> Self {
        let mut lanes = [[0.0f64; 4]; 7];
        let chunks = e.len() / 4 * 4;
        for ((e, s), c) in e[..chunks]
            .chunks_exact(4)
            .zip(s[..chunks].chunks_exact(4))
            .zip(c[..chunks].chunks_exact(4))
        {
            for j in 0..4 {
                lanes[0][j] += s[j];
                lanes[1][j] += c[j];
                lanes[2][j] += s[j] * s[j];
                lanes[3][j] += s[j] * c[j];
                lanes[4][j] += c[j] * c[j];
                lanes[5][j] += e[j] * s[j];
                lanes[6][j] += e[j] * c[j];
            }
        }
        let mut total = lanes.map(|l| l.iter().sum::<f64>());
        for i in chunks..e.len() {
            let (e, s, c) = (e[i], s[i], c[i]);
            for (t, v) in total
                .iter_mut()
                .zip([s, c, s * s, s * c, c * c, e * s, e * c])
            {
                *t += v;
            }
        }
        let [s, c, ss, sc, cc, es, ec] = total;
        Self {
            s,
            c,
            ss,
            sc,
            cc,
            es,
            ec,
        }
    }

    /// The fit of a·sin + b·cos + mean on `rows` rows whose residuals sum to `sum_e` and
    /// their squares to `sum_ee`: (a, b, explained sum of squares, total sum of squares).
    fn fit(&self, rows: usize, sum_e: f64, sum_ee: f64) -> Option<(f64, f64, f64, f64)> {
        if rows < MIN_ROWS {
            return None;
        }
        let n = rows as f64;
        let centred = |xy: f64, x: f64, y: f64| xy - x * y / n;
        let (ss, sc, cc) = (
            centred(self.ss, self.s, self.s),
            centred(self.sc, self.s, self.c),
            centred(self.cc, self.c, self.c),
        );
        let (es, ec) = (
            centred(self.es, sum_e, self.s),
            centred(self.ec, sum_e, self.c),
        );
        let total = centred(sum_ee, sum_e, sum_e);
        let det = ss * cc - sc * sc;
        if !(det.abs() > 1e-12 * ss * cc) || !(total > 0.0) {
            return None;
        }
        let a = (es * cc - ec * sc) / det;
        let b = (ec * ss - es * sc) / det;
        Some((a, b, (a * es + b * ec).clamp(0.0, total), total))
    }

    /// The sinusoid's coefficients (a, b).
    fn coefficients(&self, rows: usize, sum_e: f64, sum_ee: f64) -> Option<(f64, f64)> {
        self.fit(rows, sum_e, sum_ee).map(|(a, b, _, _)| (a, b))
    }

    /// The fit as a peak of `period` (its direction mismatch left to the caller).
    fn peak(&self, period: f64, rows: usize, sum_e: f64, sum_ee: f64) -> Option<SpatialPeak> {
        let (a, b, explained, total) = self.fit(rows, sum_e, sum_ee)?;
        Some(SpatialPeak {
            period_m: period,
            amplitude_n: a.hypot(b),
            variance_share: explained / total,
            rows,
            f_statistic: (explained / 2.0)
                / ((total - explained).max(f64::MIN_POSITIVE) / (rows as f64 - 3.0)),
            direction_mismatch: None,
        })
    }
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
        assert!(peak.direction_mismatch.unwrap() < 0.05, "{peak:?}");
    }

    /// A sinusoid that changes sign with the direction (a residual the motion leaves, not
    /// a force of the position) is found, and its directions disagree.
    #[test]
    fn a_sinusoid_that_turns_with_the_direction_is_told_apart() {
        let n = 4000;
        let q: Vec<f64> = (0..n).map(|k| 0.1 * (k as f64 * 3e-3).sin()).collect();
        let qd: Vec<f64> = (0..n).map(|k| 0.3e-3 * (k as f64 * 3e-3).cos()).collect();
        let residual: Vec<f64> = q
            .iter()
            .zip(&qd)
            .map(|(&x, &v)| v.signum() * (TAU * x / 4e-3).sin())
            .collect();
        let peak = spatial_peak(&residual, &q, &qd, 1e9).unwrap();
        assert!((peak.period_m / 4e-3 - 1.0).abs() < 0.01, "{peak:?}");
        assert!(peak.direction_mismatch.unwrap() > 0.95, "{peak:?}");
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
