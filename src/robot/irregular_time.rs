//! A record whose time stamps are a logger's, not a sampler's: a PC clock that reads the
//! robot's state every 0.7 to 9 ms, and now and then the same state twice.
//!
//! Identification filters and decimates on a uniform grid, so such a record is taken as it
//! is and brought onto one, each step stated: the rows that repeat the previous row's
//! values (every joint's position, reference and effort) are the same state under a later
//! stamp and are dropped; the rest are interpolated linearly onto a grid from the first
//! stamp at the median interval. Linear interpolation is exact for the slow motions such
//! logs record (a 1 Hz motion at 1 ms moves by 2e-5 of its amplitude per interval) and
//! smooths nothing the identification's filters keep. What was done is returned as notes
//! for the user, never applied silently.

/// The series of a record: time, and per joint its position, reference (if any) and effort.
pub struct Series<'a> {
    pub t: &'a mut Vec<f64>,
    pub columns: Vec<&'a mut Vec<f64>>,
}

/// Drops every row whose values all equal the previous row's; the number dropped.
pub fn drop_repeated_rows(series: &mut Series<'_>) -> usize {
    let n = series.t.len();
    let keep: Vec<bool> = (0..n)
        .map(|k| k == 0 || series.columns.iter().any(|c| c[k] != c[k - 1]))
        .collect();
    let dropped = keep.iter().filter(|k| !**k).count();
    if dropped > 0 {
        retain(series.t, &keep);
        for c in series.columns.iter_mut() {
            retain(c, &keep);
        }
    }
    dropped
}

fn retain(values: &mut Vec<f64>, keep: &[bool]) {
    let mut k = 0;
    values.retain(|_| {
        k += 1;
        keep[k - 1]
    });
}

/// The median of the intervals of `t` (at least two samples).
pub fn median_interval(t: &[f64]) -> f64 {
    let mut intervals: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    intervals.sort_by(f64::total_cmp);
    let m = intervals.len();
    if m % 2 == 1 {
        intervals[m / 2]
    } else {
        0.5 * (intervals[m / 2 - 1] + intervals[m / 2])
    }
}

/// Every series interpolated linearly onto the grid t₀ + k·`ts` within the record (`t`
/// strictly increasing).
pub fn resample_linear(series: &mut Series<'_>, ts: f64) {
    let t = series.t.clone();
    let (t0, end) = (t[0], t[t.len() - 1]);
    let samples = ((end - t0) / ts + 1e-9).floor() as usize + 1;
    let grid: Vec<f64> = (0..samples).map(|k| t0 + k as f64 * ts).collect();
    // The interval of the record each grid point falls in, found once for every series.
    let mut at = 0;
    let brackets: Vec<(usize, f64)> = grid
        .iter()
        .map(|&g| {
            while at + 2 < t.len() && t[at + 1] <= g {
                at += 1;
            }
            let share = ((g - t[at]) / (t[at + 1] - t[at])).clamp(0.0, 1.0);
            (at, share)
        })
        .collect();
    for c in series.columns.iter_mut() {
        let values: Vec<f64> = brackets
            .iter()
            .map(|&(k, s)| c[k] + s * (c[k + 1] - c[k]))
            .collect();
        **c = values;
    }
    *series.t = grid;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_rows_are_dropped_and_the_rest_resampled_linearly() {
        let mut t = vec![0.0, 0.001, 0.0025, 0.003, 0.004];
        let mut q = vec![0.0, 1.0, 1.0, 3.0, 4.0];
        let mut tau = vec![5.0, 6.0, 6.0, 8.0, 9.0];
        let mut series = Series {
            t: &mut t,
            columns: vec![&mut q, &mut tau],
        };
        assert_eq!(drop_repeated_rows(&mut series), 1, "the row at 2.5 ms");
        assert_eq!(*series.t, vec![0.0, 0.001, 0.003, 0.004]);
        assert_eq!(median_interval(series.t), 0.001);
        resample_linear(&mut series, 0.001);
        assert_eq!(*series.t, vec![0.0, 0.001, 0.002, 0.003, 0.004]);
        assert_eq!(q, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(tau, vec![5.0, 6.0, 7.0, 8.0, 9.0]);
    }
}
