//! The σ an excitation will give, before it is recorded.
//!
//! The designed reference is run through the closed-loop simulator without noise and
//! through the identification's own filters and decimation, so the rows are those LS will
//! solve on (the loop's tracking error, the border, the low-speed cut included). Weighted
//! per joint as LS weighs them, the base parameters' covariance is then the sandwich
//! A⁻¹·S·A⁻¹, A = Σⱼ WⱼᵀWⱼ/σⱼ² and S = Σⱼ WⱼᵀRⱼWⱼ/σⱼ⁴, where Rⱼ holds the autocovariance
//! of joint j's residual on its rows at their lags. The decimate filter passes only 0.8 of
//! the decimated band, so even a white disturbance reaches the rows correlated: taken as
//! white (R = σ²I) the σ of a robot are about half the Monte Carlo's
//! ([`super::identify::ROBOT_COVARIANCE`]).
//!
//! The residual's autocovariance comes from one of three statements of the noise: the
//! simulator's force disturbance (`--noise`, passed through each joint's decimator), a
//! previous record's LS residual, or a σ per joint taken as white on the rows.

use nalgebra::DMatrix;

use super::RobotDescription;
use super::base_parameters::BaseParameters;
use super::identify::{JointRows, RobotSettings, regression_blocks};
use super::simulate::{Stepping, simulate_experiment};
use crate::error::{Error, Result};
use crate::signal::Decimator;
use crate::synthetic::Noise;

/// The lags of a residual's autocovariance kept (decimated rows).
pub const PREDICTION_LAGS: usize = 50;

/// Samples of the stated disturbance the rows' autocovariance is measured on.
const NOISE_SAMPLES: usize = 2_000_000;

/// Each joint's residual autocovariance on its rows, lags 0 to [`PREDICTION_LAGS`].
#[derive(Debug, Clone, PartialEq)]
pub struct RowNoise {
    pub autocovariance: Vec<Vec<f64>>,
    /// What it was taken from, for the report.
    pub source: String,
}

impl RowNoise {
    /// White rows of σ `sd` per joint.
    pub fn white(sd: &[f64]) -> RowNoise {
        RowNoise {
            autocovariance: sd
                .iter()
                .map(|s| {
                    let mut r = vec![0.0; PREDICTION_LAGS + 1];
                    r[0] = s * s;
                    r
                })
                .collect(),
            source: "a σ per joint, white on the rows".into(),
        }
    }

    /// The rows of the simulator's force disturbance `noise` on each joint, through the
    /// joint's decimator (the same series on every joint, seeded).
    pub fn of_disturbance(noise: &Noise, decimators: &[Decimator]) -> Result<RowNoise> {
        let Some(d) = noise.disturbance(NOISE_SAMPLES, 1) else {
            return Err(Error::setting(
                "noise",
                format!(
                    "the noise ({}) has no force disturbance: the rows' noise cannot be predicted from it (give white=N or ar1=N@POLE, --noise-sd or --noise-of)",
                    noise.describe()
                ),
            ));
        };
        let autocovariance = decimators
            .iter()
            .map(|decimator| {
                let rows = decimator.apply_columns(&[&d])?.remove(0);
                Ok(autocovariance_of(&rows))
            })
            .collect::<Result<_>>()?;
        Ok(RowNoise {
            autocovariance,
            source: format!("the force disturbance of the noise {}", noise.describe()),
        })
    }

    /// The rows of LS's residual on a record `data` of the robot: the shape of each joint's
    /// autocovariance from its every decimated row (in time order), its level from the rows
    /// LS solves on (the slow rows the low-speed cut leaves out carry more misfit).
    pub fn of_record(
        model: &super::RobotModel,
        base: &BaseParameters,
        data: &super::data::RobotData,
        settings: &RobotSettings,
    ) -> Result<RowNoise> {
        let blocks = regression_blocks(model, base, data, settings)?;
        let (estimate, _) = super::identify::ls_of_blocks(model, &blocks, base, data, settings)?;
        let autocovariance = blocks
            .iter()
            .map(|b| {
                let all = autocovariance_of(&b.residual_of_all(&estimate.theta));
                let kept = b.residual(&estimate.theta);
                let level = kept.iter().map(|e| e * e).sum::<f64>() / kept.len().max(1) as f64;
                all.iter().map(|r| r / all[0] * level).collect()
            })
            .collect();
        Ok(RowNoise {
            autocovariance,
            source: format!("LS's residual on {}", data.source),
        })
    }

    /// Each joint's σ on its rows.
    pub fn sd(&self) -> Vec<f64> {
        self.autocovariance.iter().map(|r| r[0].sqrt()).collect()
    }
}

/// The autocovariance of `x` at lags 0 to [`PREDICTION_LAGS`] (mean removed, divided by N).
fn autocovariance_of(x: &[f64]) -> Vec<f64> {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    (0..=PREDICTION_LAGS)
        .map(|h| {
            x.iter()
                .zip(x.iter().skip(h))
                .map(|(a, b)| (a - mean) * (b - mean))
                .sum::<f64>()
                / n
        })
        .collect()
}

/// The σ every base parameter is predicted to get.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub names: Vec<String>,
    /// The description's values of the base parameters (the URDF's and the terms').
    pub nominal: Vec<f64>,
    pub std: Vec<f64>,
    /// The record's length the prediction is for, s.
    pub duration: f64,
    /// Each joint's rows solved on.
    pub rows: Vec<usize>,
    /// Each joint's residual σ on its rows.
    pub joint_sd: Vec<f64>,
}

impl Prediction {
    /// σ/|value| of each base parameter, None for one whose value is zero
    /// ([`super::excitation_design::has_value`]).
    pub fn relative(&self) -> Vec<Option<f64>> {
        (0..self.std.len())
            .map(|k| {
                super::excitation_design::has_value(&self.nominal, k)
                    .then(|| self.std[k] / self.nominal[k].abs())
            })
            .collect()
    }

    /// The record's length at which every base parameter with a value would reach a
    /// relative σ of `target`, s (σ falls as the square root of the length, whole periods
    /// repeated).
    pub fn duration_for(&self, target: f64) -> f64 {
        let worst = self.relative().into_iter().flatten().fold(0.0, f64::max);
        self.duration * (worst / target).powi(2)
    }
}

/// The σ of the base parameters `base` of `robot` identified by LS with `settings` on a
/// record of `reference` (one series per joint at `stepping`), the residual's rows
/// `noise`.
pub fn predict_sigma(
    robot: &RobotDescription,
    base: &BaseParameters,
    reference: Vec<Vec<f64>>,
    stepping: Stepping,
    settings: &RobotSettings,
    noise: &RowNoise,
) -> Result<Prediction> {
    let samples = reference.first().map_or(0, Vec::len);
    let data = closed_loop_or_followed(robot, reference, stepping)?;
    let blocks = regression_blocks(&robot.model, base, &data, settings)?;
    let covariance = sandwich(&blocks, &noise.autocovariance, base.rank())?;
    Ok(Prediction {
        names: base.names(),
        nominal: base.values(&robot.true_parameters()),
        std: (0..base.rank())
            .map(|i| covariance[(i, i)].max(0.0).sqrt())
            .collect(),
        duration: samples as f64 * stepping.ts,
        rows: blocks.iter().map(|b| b.y.len()).collect(),
        joint_sd: noise.sd(),
    })
}

/// The record the reference makes: the closed loop's, without noise; a description
/// without controllers (a measured robot's) is taken to follow its reference exactly.
fn closed_loop_or_followed(
    robot: &RobotDescription,
    reference: Vec<Vec<f64>>,
    stepping: Stepping,
) -> Result<super::data::RobotData> {
    let samples = reference.first().map_or(0, Vec::len);
    if robot.controllers().is_ok() {
        return simulate_experiment(
            robot,
            reference,
            stepping,
            &Noise::default(),
            0,
            "the designed excitation".into(),
        );
    }
    Ok(super::data::RobotData {
        source: "the designed excitation, followed exactly (no controller described)".into(),
        t: (0..samples).map(|k| k as f64 * stepping.ts).collect(),
        q: reference.clone(),
        qg: Some(reference),
        notes: Vec::new(),
        tau: vec![vec![0.0; samples]; robot.model.chain.dof()],
    })
}

/// A⁻¹·S·A⁻¹ over the joints' rows (module docs).
fn sandwich(
    blocks: &[JointRows],
    autocovariance: &[Vec<f64>],
    parameters: usize,
) -> Result<DMatrix<f64>> {
    let mut a = DMatrix::zeros(parameters, parameters);
    let mut s = DMatrix::zeros(parameters, parameters);
    for (block, r) in blocks.iter().zip(autocovariance) {
        let w = DMatrix::from_fn(block.y.len(), parameters, |k, c| block.w[c][k]);
        let variance = r[0];
        a += w.transpose() * &w / variance;
        s += w.transpose() * correlated(&w, &block.keep, r) / (variance * variance);
    }
    let a_inverse = a.try_inverse().ok_or(Error::Singular {
        method: "excitation prediction",
        iteration: 0,
        rcond: 0.0,
    })?;
    Ok(&a_inverse * s * &a_inverse)
}

/// R·W: each row the sum of the rows within [`PREDICTION_LAGS`] of it (by their decimated
/// index `keep`), each times the autocovariance at their lag.
fn correlated(w: &DMatrix<f64>, keep: &[usize], r: &[f64]) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(w.nrows(), w.ncols());
    for a in 0..keep.len() {
        let mut row = w.row(a) * r[0];
        for (b, &kb) in keep.iter().enumerate().skip(a + 1) {
            let lag = kb - keep[a];
            if lag > PREDICTION_LAGS {
                break;
            }
            row += w.row(b) * r[lag];
        }
        for (b, &kb) in keep.iter().enumerate().take(a).rev() {
            let lag = keep[a] - kb;
            if lag > PREDICTION_LAGS {
                break;
            }
            row += w.row(b) * r[lag];
        }
        out.set_row(a, &row);
    }
    out
}
