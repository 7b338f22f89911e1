//! Signal-processing building blocks of the IDIM pipeline (docs/method.md §5).
//!
//! Filters are designed once as cascades of second-order sections ([`Sos`]) and applied
//! zero-phase with MATLAB's edge handling ([`filtfilt`]). The observation matrix is built
//! from central differences ([`diffcent`]) of a Butterworth-filtered position, trimmed at
//! the borders ([`trim`]) and decimated column by column ([`Decimator`]).

mod butterworth;
mod chebyshev;
mod decimate;
mod diffcent;
mod filtfilt;
mod motion_band;
mod sos;
mod tf;
mod zpk;

pub use butterworth::butterworth_lowpass;
pub use chebyshev::chebyshev1_lowpass;
pub use decimate::{Decimator, FilterForm, decimated_len, decimation_start};

/// Pass-band edge of MATLAB's `decimate` filter as a share of the decimated Nyquist
/// frequency: fp = 0.8·(fs/2)/n_d.
pub const DECIMATE_EDGE: f64 = 0.8;
pub use diffcent::{diff_forward, diffcent, sample_slope_fourth_order};
pub use filtfilt::{LinearFilter, filtfilt, filtfilt_columns, filtfilt_with};
pub use motion_band::{MOTION_CEILING_HZ, MOTION_ENERGY_SHARE, velocity_band};
pub use sos::{Biquad, Sos};
pub use tf::TransferFunction;

/// Drops `start` samples at the beginning and `end` samples at the end.
///
/// Returns an empty slice when the borders cover the whole signal.
pub fn trim(x: &[f64], start: usize, end: usize) -> &[f64] {
    if start + end >= x.len() {
        return &x[0..0];
    }
    &x[start..x.len() - end]
}
