//! Zero-phase filtering with MATLAB's edge handling (docs/method.md §5.3).
//!
//! The signal is extended at both ends by odd reflection of length `3·order` (MATLAB's
//! `nfact = 3·(nfilt − 1)`), filtered forward from steady-state initial conditions scaled by
//! the first sample, reversed, filtered again the same way and reversed back. The operator
//! is linear, so applying it to the torque and to every regressor column keeps the
//! filtered regression exact (§5.5).

use super::sos::{LANES, Sos};
use super::tf::TransferFunction;
use crate::error::{Error, Result};

/// A designed filter in one of its two realisations.
#[derive(Debug, Clone, PartialEq)]
pub enum LinearFilter {
    /// Second-order sections (the default: numerically robust).
    Sos(Sos),
    /// Expanded transfer function (MATLAB-script faithfulness).
    Tf(TransferFunction),
}

impl LinearFilter {
    fn order(&self) -> usize {
        match self {
            LinearFilter::Sos(s) => s.order(),
            LinearFilter::Tf(t) => t.order(),
        }
    }

    /// One pass from the steady state of a constant equal to the first sample.
    fn run_from_steady_state(&self, x: &mut [f64]) -> Result<()> {
        let x0 = x[0];
        match self {
            LinearFilter::Sos(s) => {
                let mut state: Vec<[f64; 2]> = s
                    .steady_state()
                    .iter()
                    .map(|z| [z[0] * x0, z[1] * x0])
                    .collect();
                s.filter_in_place(x, &mut state);
            }
            LinearFilter::Tf(t) => {
                let mut state: Vec<f64> = t.steady_state()?.iter().map(|z| z * x0).collect();
                t.filter_in_place(x, &mut state);
            }
        }
        Ok(())
    }
}

/// Zero-phase filtering of several columns of equal length; the same result as
/// [`filtfilt_with`] on each, computed up to `LANES` columns at a time for cascades.
pub fn filtfilt_columns(filter: &LinearFilter, columns: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
    let LinearFilter::Sos(sos) = filter else {
        return columns.iter().map(|c| filtfilt_with(filter, c)).collect();
    };
    let mut out = Vec::with_capacity(columns.len());
    for group in columns.chunks(LANES) {
        match group.len() {
            1 => out.extend(filtfilt_lanes::<1>(sos, group)?),
            2 => out.extend(filtfilt_lanes::<2>(sos, group)?),
            3 => out.extend(filtfilt_lanes::<3>(sos, group)?),
            _ => out.extend(filtfilt_lanes::<LANES>(sos, group)?),
        }
    }
    Ok(out)
}

/// `L` columns in lock-step (see [`Sos::filter_lanes_in_place`]).
fn filtfilt_lanes<const L: usize>(sos: &Sos, group: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
    let nfact = 3 * sos.order();
    let n = group[0].len();
    if n <= nfact {
        return Err(Error::TooShort {
            stage: "zero-phase filtering",
            found: n,
            needed: nfact,
        });
    }
    debug_assert!(
        group.iter().all(|c| c.len() == n),
        "columns of one regression have one length"
    );
    // Extended columns, interleaved: ext[t][lane].
    let mut ext = vec![[0.0; L]; n + 2 * nfact];
    for (l, x) in group.iter().enumerate() {
        let (first, last) = (x[0], x[n - 1]);
        for i in 0..nfact {
            ext[i][l] = 2.0 * first - x[nfact - i];
            ext[nfact + n + i][l] = 2.0 * last - x[n - 2 - i];
        }
        for t in 0..n {
            ext[nfact + t][l] = x[t];
        }
    }
    let unit = sos.steady_state();
    let pass = |ext: &mut [[f64; L]]| {
        let x0 = ext[0];
        let mut state: Vec<[[f64; 2]; L]> = unit
            .iter()
            .map(|z| std::array::from_fn(|l| [z[0] * x0[l], z[1] * x0[l]]))
            .collect();
        sos.filter_lanes_in_place(ext, &mut state);
    };
    pass(&mut ext);
    ext.reverse();
    pass(&mut ext);
    ext.reverse();
    Ok((0..group.len())
        .map(|l| ext[nfact..nfact + n].iter().map(|v| v[l]).collect())
        .collect())
}

/// Zero-phase filtering of `x` by a cascade, MATLAB `filtfilt` conventions.
pub fn filtfilt(filter: &Sos, x: &[f64]) -> Result<Vec<f64>> {
    filtfilt_with(&LinearFilter::Sos(filter.clone()), x)
}

/// Zero-phase filtering of `x` by either realisation of a filter.
pub fn filtfilt_with(filter: &LinearFilter, x: &[f64]) -> Result<Vec<f64>> {
    let nfact = 3 * filter.order();
    let n = x.len();
    if n <= nfact {
        return Err(Error::TooShort {
            stage: "zero-phase filtering",
            found: n,
            needed: nfact,
        });
    }
    let mut ext = Vec::with_capacity(n + 2 * nfact);
    let (first, last) = (x[0], x[n - 1]);
    ext.extend((1..=nfact).rev().map(|i| 2.0 * first - x[i]));
    ext.extend_from_slice(x);
    ext.extend((1..=nfact).map(|i| 2.0 * last - x[n - 1 - i]));
    filter.run_from_steady_state(&mut ext)?;
    ext.reverse();
    filter.run_from_steady_state(&mut ext)?;
    ext.reverse();
    Ok(ext[nfact..nfact + n].to_vec())
}
