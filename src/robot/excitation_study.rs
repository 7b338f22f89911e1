//! One excitation studied for a robot: designed ([`super::excitation_design`]), its σ
//! predicted ([`super::excitation_prediction`]), and its base regressor's condition number
//! set beside the project's default excitation's — what `idim robot excite` reports and the
//! excitation screen shows, computed once for both.

use super::RobotDescription;
use super::base_parameters::BaseParameters;
use super::data::RobotData;
use super::excitation::{Excitation, FourierExcitation};
use super::excitation_design::{Design, DesignSpec, design_excitation_unless};
use super::excitation_prediction::{Prediction, RowNoise, predict_sigma};
use super::identify::{RobotSettings, excitation_condition};
use super::simulate::Stepping;
use crate::error::Result;

/// A designed excitation, its prediction and its conditioning.
#[derive(Debug, Clone, PartialEq)]
pub struct ExcitationStudy {
    pub design: Design,
    pub prediction: Prediction,
    /// The designed reference, one series per joint, at the stepping's rate.
    pub reference: Vec<Vec<f64>>,
    /// The base regressor's condition number on the designed reference and on the default
    /// Fourier excitation (seed 1) of the same length, as `simulate --robot` reports it.
    pub condition: f64,
    pub default_condition: f64,
}

/// What a study is asked for: the design, and the record it predicts for (`samples` at the
/// stepping's rate).
#[derive(Debug, Clone, PartialEq)]
pub struct StudyAsk {
    pub spec: DesignSpec,
    pub samples: usize,
    pub stepping: Stepping,
}

/// The samples at `ts` of a record `duration` long at the fundamental `frequency`,
/// rounded to whole periods (at least one): the motion ends at rest where it started.
pub fn whole_period_samples(duration: f64, frequency: f64, ts: f64) -> usize {
    let periods = (duration * frequency).round().max(1.0);
    (periods / frequency / ts).round() as usize
}

/// Designs the excitation `ask` asks of `robot` (the spec's `noise_sd` taken from `noise`),
/// then predicts the σ of LS with `settings` on its samples; given up as soon as
/// `superseded` says so.
pub fn study_excitation(
    robot: &RobotDescription,
    base: &BaseParameters,
    settings: &RobotSettings,
    noise: &RowNoise,
    ask: &StudyAsk,
    superseded: &(dyn Fn() -> bool + Sync),
) -> Result<ExcitationStudy> {
    let (samples, stepping) = (ask.samples, ask.stepping);
    let spec = DesignSpec {
        noise_sd: noise.sd(),
        ..ask.spec.clone()
    };
    let nominal = base.values(&robot.true_parameters());
    let design = design_excitation_unless(
        &robot.model,
        base,
        &nominal,
        &robot.limits,
        &spec,
        superseded,
    )?;
    let reference = design.trajectory.sampled(stepping.ts, samples)[0].clone();
    let prediction = predict_sigma(robot, base, reference.clone(), stepping, settings, noise)?;
    let default_reference = Excitation::Fourier(FourierExcitation::default()).reference(
        &robot.model.chain,
        stepping.ts,
        samples,
    );
    Ok(ExcitationStudy {
        condition: reference_condition(robot, base, reference.clone(), stepping)?,
        default_condition: reference_condition(robot, base, default_reference, stepping)?,
        design,
        prediction,
        reference,
    })
}

/// The base regressor's condition number on a reference, as `simulate` reports it.
fn reference_condition(
    robot: &RobotDescription,
    base: &BaseParameters,
    reference: Vec<Vec<f64>>,
    stepping: Stepping,
) -> Result<f64> {
    let samples = reference.first().map_or(0, Vec::len);
    let data = RobotData {
        source: "the reference".into(),
        t: (0..samples).map(|k| k as f64 * stepping.ts).collect(),
        q: reference.clone(),
        qg: Some(reference),
        notes: Vec::new(),
        tau: vec![vec![0.0; samples]; robot.model.chain.dof()],
    };
    excitation_condition(&robot.model, base, &data)
}
