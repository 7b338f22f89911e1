//! Decimation = zero-phase anti-alias filter + down-sampling (MATLAB `decimate`, IIR
//! variant; docs/method.md §5.5, eq. S9).
//!
//! IDIM's "parallel filtering" applies the same decimate to the torque and to each column of
//! the observation and instrument matrices, with the same phase for all (pitfall 4).

use super::{
    DECIMATE_EDGE,
    chebyshev::chebyshev1_lowpass,
    filtfilt::{LinearFilter, filtfilt_columns, filtfilt_with},
    sos::Sos,
    tf::TransferFunction,
};
use crate::error::{Error, Result};

/// Order of MATLAB's decimate filter.
pub const DECIMATE_ORDER: usize = 8;
/// Pass-band ripple of MATLAB's decimate filter, dB.
pub const DECIMATE_RIPPLE_DB: f64 = 0.05;

/// A decimate process for one factor, designed once and applied to many columns.
#[derive(Debug, Clone)]
pub struct Decimator {
    factor: usize,
    sos: Sos,
    filter: LinearFilter,
}

/// Which realisation of the anti-alias filter is run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilterForm {
    /// Second-order sections.
    #[default]
    Sos,
    /// MATLAB's expanded transfer function (the benchmark script's exact numbers).
    TransferFunction,
}

/// Largest relative difference allowed between the expanded transfer function and the
/// sections it was expanded from, on a constant signal.
const TF_AGREEMENT: f64 = 1e-3;

/// The expanded transfer function of a narrow filter loses its accuracy, then its
/// stability, to rounding (MATLAB's `decimate` warns of it): a constant must come through
/// it as through the second-order sections.
fn check_transfer_function(tf: &LinearFilter, sos: &Sos, nd: usize) -> Result<()> {
    let n = (400 * nd).clamp(2000, 200_000);
    let ones = vec![1.0; n];
    let by_tf = filtfilt_with(tf, &ones)?[n / 2];
    let by_sos = filtfilt_with(&LinearFilter::Sos(sos.clone()), &ones)?[n / 2];
    let off = ((by_tf - by_sos) / by_sos).abs();
    if off < TF_AGREEMENT {
        Ok(())
    } else {
        Err(Error::FilterDesign(format!(
            "the order-{DECIMATE_ORDER} transfer function for nd = {nd} is numerically unreliable \
             (a constant comes out as {by_tf:.6e} instead of {by_sos:.6e})"
        )))
    }
}

impl Decimator {
    /// Designs the Chebyshev I anti-alias filter for factor `nd` (≥ 2), pass-band edge
    /// 0.8/nd of the input Nyquist. Factor 1 means no decimation at all.
    pub fn new(nd: usize) -> Result<Self> {
        Self::with_edge(nd, DECIMATE_EDGE / nd.max(1) as f64, FilterForm::Sos)
    }

    /// As [`Decimator::new`] with an explicit pass-band edge `wp` (normalised to the input
    /// Nyquist), for a cut-off set independently of the factor.
    pub fn with_edge(nd: usize, wp: f64, form: FilterForm) -> Result<Self> {
        if nd == 0 {
            return Err(Error::setting(
                "nd",
                "the decimation factor must be at least 1",
            ));
        }
        // Factor 1 passes the signal through; the filter is then unused.
        let wp = if nd == 1 { DECIMATE_EDGE } else { wp };
        let sos = chebyshev1_lowpass(DECIMATE_ORDER, DECIMATE_RIPPLE_DB, wp)?;
        let filter = match form {
            FilterForm::Sos => LinearFilter::Sos(sos.clone()),
            FilterForm::TransferFunction => {
                let tf = LinearFilter::Tf(TransferFunction::from_sos(&sos));
                check_transfer_function(&tf, &sos, nd)?;
                tf
            }
        };
        Ok(Decimator {
            factor: nd,
            sos,
            filter,
        })
    }

    /// The decimation factor.
    pub fn factor(&self) -> usize {
        self.factor
    }

    /// The anti-alias filter (as designed, in sections).
    pub fn filter(&self) -> &Sos {
        &self.sos
    }

    /// [`Decimator::apply`] on several columns of one length (filtered side by side). A
    /// column of zeros decimates to zeros without being filtered: a robot joint's row of
    /// the regressor is zero in the columns of the bodies it does not carry, often half of
    /// them.
    pub fn apply_columns(&self, columns: &[&[f64]]) -> Result<Vec<Vec<f64>>> {
        if self.factor == 1 {
            return Ok(columns.iter().map(|c| c.to_vec()).collect());
        }
        let zero: Vec<bool> = columns
            .iter()
            .map(|c| c.iter().all(|&x| x == 0.0))
            .collect();
        let moving: Vec<&[f64]> = columns
            .iter()
            .zip(&zero)
            .filter(|(_, z)| !**z)
            .map(|(c, _)| *c)
            .collect();
        let mut filtered = filtfilt_columns(&self.filter, &moving)?.into_iter();
        Ok(columns
            .iter()
            .zip(zero)
            .map(|(c, zero)| {
                let start = decimation_start(c.len(), self.factor);
                if zero {
                    return vec![0.0; decimated_len(c.len(), self.factor)];
                }
                let f = filtered
                    .next()
                    .expect("a filtered series per moving column");
                f.into_iter().skip(start).step_by(self.factor).collect()
            })
            .collect())
    }

    /// The samples of `x` that [`Decimator::apply`] keeps, unfiltered: the rows' own values
    /// of a smooth signal (the anti-alias filter's passband gain, 1 − 1.1 % for the
    /// Chebyshev filter run twice, would scale a position).
    pub fn subsample(&self, x: &[f64]) -> Vec<f64> {
        let start = decimation_start(x.len(), self.factor);
        x.iter().skip(start).step_by(self.factor).copied().collect()
    }

    /// Filters `x` zero-phase and keeps every `factor`-th sample, ending on the last one.
    pub fn apply(&self, x: &[f64]) -> Result<Vec<f64>> {
        if self.factor == 1 {
            return Ok(x.to_vec());
        }
        let filtered = filtfilt_with(&self.filter, x)?;
        let start = decimation_start(x.len(), self.factor);
        Ok(filtered
            .into_iter()
            .skip(start)
            .step_by(self.factor)
            .collect())
    }
}

/// Number of samples `decimate` keeps of `n`: ceil(n / nd).
pub fn decimated_len(n: usize, nd: usize) -> usize {
    n.div_ceil(nd)
}

/// First kept sample (0-based), MATLAB's phase: the last sample is always kept (eq. S9).
pub fn decimation_start(n: usize, nd: usize) -> usize {
    let n_out = decimated_len(n, nd);
    nd - 1 - (nd * n_out - n)
}
