//! The position's derivatives a regression takes: the Butterworth filter with differences
//! (LS and IV by default), or the IRW smoother (AIV's), and the encoder grid the position is
//! put on first. Issue 32 asks for them out of the pipeline file: here the pipeline
//! (`identify`) and a record's noise-free twin take the same derivatives of any position,
//! and the robot path differentiates with the same [`differentiate`].

use crate::error::{Error, Result};
use crate::estimation::{Motion, aligned_position};
use crate::identifiability;
use crate::method::Derivatives;
use crate::result::{IrwInfo, Method, Warning};
use crate::settings::{DerivativeSource, Settings};
use crate::signal::{
    FilterForm, LinearFilter, TransferFunction, butterworth_lowpass, diff_forward, diffcent,
    filtfilt_with, sample_slope_fourth_order,
};
use crate::smoothing::{SlopeAlignment, irw_derivatives_at};

/// The derivative source of `method`'s regression under `settings`.
pub(crate) fn source_of(settings: &Settings, method: Method) -> DerivativeSource {
    match method.info().derivatives {
        Derivatives::LsIv => settings.derivatives_ls_iv(),
        Derivatives::Aiv => settings.derivatives_aiv(),
    }
}

/// The measured position on the coarser encoder grid the settings ask for (None: as
/// recorded). A step that leaves the position constant is refused, naming the setting.
pub(crate) fn requantised_position(qm: &[f64], settings: &Settings) -> Result<Option<Vec<f64>>> {
    let Some(step) = settings.encoder_step() else {
        return Ok(None);
    };
    let q = requantise(qm, step);
    let (lo, hi) = q
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    if !(hi > lo) {
        let (lo, hi) = qm
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
        return Err(Error::setting(
            "encoder_step",
            format!(
                "requantised to a {step:e} m grid the position never changes (it spans \
                 {:e} m): give --requantise a step far below the motion, e.g. 5e-6",
                hi - lo
            ),
        ));
    }
    Ok(Some(q))
}

/// A position on a coarser encoder grid: step·round(q/step).
pub fn requantise(q: &[f64], step: f64) -> Vec<f64> {
    q.iter().map(|v| step * (v / step).round()).collect()
}

/// The Butterworth-filtered position, its velocity and acceleration by differences, with
/// the warning of a cut-off below the motion.
pub(crate) fn butterworth_derivatives(
    qm: &[f64],
    settings: &Settings,
) -> Result<(Motion, Vec<Warning>)> {
    let ts = settings.ts();
    let filter = butterworth_lowpass(
        settings.butterworth_order(),
        settings.fq() / (settings.fs() / 2.0),
    )
    .map_err(|e| {
        Error::setting(
            "fq",
            format!(
                "no Butterworth filter for fq = {} Hz: {e}",
                crate::number_format::number_text(settings.fq())
            ),
        )
    })?;
    let filter = match settings.filter_form() {
        FilterForm::Sos => LinearFilter::Sos(filter),
        FilterForm::TransferFunction => LinearFilter::Tf(TransferFunction::from_sos(&filter)),
    };
    let qf = filtfilt_with(&filter, qm)?;
    let warnings = identifiability::filter_warnings(qm, &qf, settings.fq());
    let (qd, qdd) = differentiate(&qf, ts, settings.pipeline_alignment());
    if !qdd.iter().all(|v| v.is_finite()) {
        return Err(Error::setting(
            "fq",
            format!(
                "the Butterworth filter at {} Hz gives non-finite derivatives of qm: raise fq",
                crate::number_format::number_text(settings.fq())
            ),
        ));
    }
    Ok(((qf, qd, qdd), warnings))
}

/// Velocity and acceleration of a filtered position by differences, aligned in time as
/// the IRW slopes are: `centred`, central differences twice (the benchmark script);
/// `zoh`, the forward difference (the mean velocity over [t_k, t_k+1)) and the forward
/// difference of the centred velocity (the mean acceleration over the same period); `zoh4`,
/// the same with the five-point velocity at the samples; `forward`, forward differences
/// twice.
pub fn differentiate(q: &[f64], ts: f64, alignment: SlopeAlignment) -> (Vec<f64>, Vec<f64>) {
    match alignment {
        SlopeAlignment::Centred => {
            let qd = diffcent(q, ts);
            let qdd = diffcent(&qd, ts);
            (qd, qdd)
        }
        SlopeAlignment::Zoh => (diff_forward(q, ts), diff_forward(&diffcent(q, ts), ts)),
        SlopeAlignment::Zoh4 => {
            let qd = diff_forward(q, ts);
            let qdd = diff_forward(&sample_slope_fourth_order(&qd), ts);
            (qd, qdd)
        }
        SlopeAlignment::Forward => {
            let qd = diff_forward(q, ts);
            let qdd = diff_forward(&qd, ts);
            (qd, qdd)
        }
    }
}

/// The derivatives of another position (a record's noise-free twin) by the same source and
/// settings: the IRW smoother at the NVRs `irw` found on the data, or (None) the same
/// Butterworth filter; the settings' encoder grid first, the position aligned to their
/// instant.
pub fn same_derivatives_of(
    qm: &[f64],
    settings: &Settings,
    irw: Option<&IrwInfo>,
) -> Result<Motion> {
    let requantised = settings.encoder_step().map(|step| requantise(qm, step));
    let qm = requantised.as_deref().unwrap_or(qm);
    match irw {
        Some(info) => {
            let nvr = [info.pass1.nvr_sample, info.pass2.nvr_sample];
            let alignment = settings.alignment();
            let (q, qd, qdd) = irw_derivatives_at(qm, settings.ts(), nvr, alignment)?;
            Ok((aligned_position(&q, alignment), qd, qdd))
        }
        None => {
            let ((qf, qd, qdd), _) = butterworth_derivatives(qm, settings)?;
            Ok((
                aligned_position(&qf, settings.pipeline_alignment()),
                qd,
                qdd,
            ))
        }
    }
}
