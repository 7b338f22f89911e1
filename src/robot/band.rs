//! A robot's filters chosen from its record's motion when the user chooses none.
//!
//! Why: a fixed default (the position's Butterworth at 60 Hz, the decimate filter at
//! 40 Hz) suits a bench moving at a few hertz at 1 kHz and no other record. On a measured
//! 7-joint arm moving below 1 Hz it left 84 % of joint 1's torque in the residual; at
//! 10/5 Hz, chosen by hand, LS trained on half the log predicted the other half within
//! 1.1 %. So, unless `fq`, `fp` or `nd` is given, they are set from the motion's band B
//! ([`crate::signal::velocity_band`]: 99 % of the velocity's energy below it, the widest of
//! the joints'), by the usual rule: the Butterworth at [`FQ_PER_BAND`]·B, so that the
//! derivatives pass the motion untouched, and the decimate filter at [`FP_PER_BAND`]·B,
//! keeping the rows' content up to a few times the motion and dropping the noise above.
//! The decimation is capped so that every joint keeps [`MIN_ROWS_PER_JOINT`] rows; the
//! decimate filter is then the factor's, and the Butterworth stays at twice it at least.
//!
//! It is the default of a record without references, where LS alone runs (a measured log):
//! there it is what the filters should be. A closed-loop record keeps the paper's fixed
//! filters, as the axis does: AIV's noise model needs the rows they keep. On the planar
//! arm's 20 s Monte Carlo (`paper` noise, 10 runs) the band's filters improved LS and IV (IV
//! 10 of 10 runs used, against 9) but left AIV 5 runs of 10 (8 with the decimation capped at
//! 400 rows) and its IyyR.shoulder σ at 21–23 % against 16 % (docs/robots.md, "Identify").

use super::RobotDescription;
use super::data::RobotData;
use super::options::RobotOptions;
use crate::error::Result;

/// The position's Butterworth cut-off over the motion's band.
pub const FQ_PER_BAND: f64 = 10.0;

/// The decimate filter's cut-off over the motion's band.
pub const FP_PER_BAND: f64 = 5.0;

/// The fewest decimated rows a joint keeps under a band chosen from the data: LS's σ over a
/// lag window and its whiteness test take 20 lags of the residual's autocorrelation.
pub const MIN_ROWS_PER_JOINT: usize = 200;

/// The band measured and the filters it gives.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MotionBand {
    /// The joint whose band is the widest (the chain's index).
    #[serde(skip)]
    pub joint: usize,
    /// Its name.
    pub joint_name: String,
    /// The band, Hz: 99 % of the joint's velocity energy below it.
    pub band_hz: f64,
    /// The position's Butterworth cut-off, Hz.
    pub fq: f64,
    /// The decimate filter's cut-off, Hz.
    pub fp: f64,
    /// The decimation factor at the record's rate.
    pub nd: usize,
    /// Whether `nd` was capped to keep [`MIN_ROWS_PER_JOINT`] rows.
    pub capped: bool,
}

impl MotionBand {
    /// One line for the user: the band, whose it is, and the filters it gives.
    pub fn describe(&self) -> String {
        use crate::number_format::number_text;
        let sig = |v: f64| number_text(crate::number_format::round_to_significant(v, 3));
        format!(
            "filters from the motion: 99 % of joint `{}`'s velocity energy is below {} Hz (the widest band of the joints'), so fq = {} Hz and fp = {} Hz (decimation by {}{}); --fq, --fp or --nd choose others",
            self.joint_name,
            sig(self.band_hz),
            sig(self.fq),
            sig(self.fp),
            self.nd,
            if self.capped {
                format!(", capped to keep {MIN_ROWS_PER_JOINT} rows a joint")
            } else {
                String::new()
            }
        )
    }
}

/// The filters of the motion `positions` (one series per joint, sampled every `ts`
/// seconds, `border` samples cut at each end), None when no joint moves.
pub fn band_of_motion(
    names: &[String],
    positions: &[Vec<f64>],
    ts: f64,
    border: usize,
) -> Result<Option<MotionBand>> {
    let mut widest: Option<(usize, f64)> = None;
    for (j, q) in positions.iter().enumerate() {
        if let Some(band) = crate::signal::velocity_band(q, ts)?
            && widest.is_none_or(|(_, b)| band > b)
        {
            widest = Some((j, band));
        }
    }
    let Some((joint, band_hz)) = widest else {
        return Ok(None);
    };
    let nyquist = 0.5 / ts;
    let edge = crate::signal::DECIMATE_EDGE * nyquist;
    let wanted = crate::settings::factor_for_cutoff((FP_PER_BAND * band_hz).min(edge), nyquist)?;
    let samples = positions[0].len().saturating_sub(2 * border);
    let most = (samples / MIN_ROWS_PER_JOINT).max(1);
    let nd = wanted.min(most);
    // The decimate filter the factor gives; the position's Butterworth stays above it (at
    // twice it at least), so that the rows' regressor holds all the band their efforts do.
    let fp = edge / nd as f64;
    // Three digits: a cut-off a person reads and types back (the interface's knob shows it).
    let fq = crate::number_format::round_to_significant(
        (FQ_PER_BAND * band_hz).max(2.0 * fp).min(0.9 * nyquist),
        3,
    );
    Ok(Some(MotionBand {
        joint,
        joint_name: names[joint].clone(),
        band_hz,
        fq,
        fp,
        nd,
        capped: wanted > most,
    }))
}

impl RobotOptions {
    /// The options for `data`: on a record without references (LS alone), the filters of
    /// its motion's band where none of fq, fp and nd is given, and that band (the report
    /// says it); a closed-loop record's as they are.
    pub fn for_record(
        &self,
        robot: &RobotDescription,
        data: &RobotData,
    ) -> Result<(RobotOptions, Option<MotionBand>)> {
        let chosen = self.fq_given || self.fp_given || self.nd.is_some();
        if data.qg.is_some() || chosen {
            return Ok((self.clone(), None));
        }
        let names = robot.model.chain.joint_names();
        let Some(band) = band_of_motion(&names, &data.q, data.ts(), self.settings.border)? else {
            return Ok((self.clone(), None));
        };
        let mut options = self.clone();
        options.settings.fq = band.fq;
        options.fp = band.fp;
        options.nd = Some(band.nd);
        Ok((options, Some(band)))
    }
}
