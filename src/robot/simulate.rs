//! The closed-loop robot simulator: a controller per joint under the same law as the axis
//! ([`crate::simulation::LawState`]), zero-order hold at the sampling rate, fixed-step RK4
//! on the direct dynamic model ([`RobotPlant`]), the encoder's rounding and the force
//! disturbance of [`Noise`] per joint.
//!
//! It makes the data of `idim simulate --robot` and, with the estimated parameters, the
//! instruments of IV on a robot.

use nalgebra::DVector;

use super::plant::RobotPlant;
use crate::error::{Error, Result};
use crate::simulation::{Controller, LawState, LoopController};
use crate::synthetic::Noise;

/// What a closed-loop robot run recorded, one series per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotRun {
    /// The position the controller read (rounded to the encoder), per joint.
    pub q: Vec<Vec<f64>>,
    /// The true position and velocity, per joint.
    pub q_true: Vec<Vec<f64>>,
    pub qd_true: Vec<Vec<f64>>,
    /// The true acceleration at each sample, under that period's effort.
    pub qdd_true: Vec<Vec<f64>>,
    /// The controller output, per joint.
    pub vir: Vec<Vec<f64>>,
    /// The effort the drive applied, gτ·output (the disturbance not included), per joint.
    pub tau: Vec<Vec<f64>>,
    /// Sampling periods in which the plant floored its inertia matrix (0 unless it was
    /// built with [`RobotPlant::with_inertia_floor`]).
    pub inertia_floored: usize,
}

/// How the loop is integrated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stepping {
    /// Sampling period, s.
    pub ts: f64,
    /// RK4 steps per period.
    pub substeps: usize,
}

impl Default for Stepping {
    fn default() -> Self {
        Stepping {
            ts: 1e-3,
            substeps: 10,
        }
    }
}

/// The noise of joint j: the seed's stream for that joint (joint 0 gets the seed itself).
fn joint_seed(seed: u64, j: usize) -> u64 {
    seed.wrapping_add(1_000_003 * j as u64)
}

/// Runs the loop on the references (one series per joint, all of one length), starting at
/// rest on the reference's first sample.
pub fn simulate_robot(
    plant: &RobotPlant,
    controllers: &[Controller],
    reference: &[Vec<f64>],
    stepping: Stepping,
    noise: &Noise,
    seed: u64,
) -> Result<RobotRun> {
    let n = plant.dof();
    assert_eq!(controllers.len(), n, "a controller per joint");
    assert_eq!(reference.len(), n, "a reference per joint");
    let samples = reference[0].len();
    let quantise = |q: f64| match noise.encoder_step {
        Some(step) => step * (q / step).round(),
        None => q,
    };
    let disturbance: Vec<Option<Vec<f64>>> = (0..n)
        .map(|j| noise.disturbance(samples, joint_seed(seed, j)))
        .collect();
    let position_noise: Vec<Option<Vec<f64>>> = (0..n)
        .map(|j| noise.position_noise(samples, joint_seed(seed, j)))
        .collect();
    let mut q: Vec<f64> = reference.iter().map(|r| r[0]).collect();
    let mut qd = vec![0.0; n];
    let mut laws: Vec<LoopController> = controllers
        .iter()
        .zip(&q)
        .map(|(c, &q0)| {
            LoopController::new(
                LawState::new(c, [quantise(q0); 2], [q0; 2], 0.0, stepping.ts),
                c.delay,
            )
        })
        .collect();
    let series = || {
        (0..n)
            .map(|_| Vec::with_capacity(samples))
            .collect::<Vec<_>>()
    };
    let mut run = RobotRun {
        q: series(),
        q_true: series(),
        qd_true: series(),
        qdd_true: series(),
        vir: series(),
        tau: series(),
        inertia_floored: 0,
    };
    let mut applied = vec![0.0; n];
    for k in 0..samples {
        for j in 0..n {
            let measured = quantise(q[j] + position_noise[j].as_ref().map_or(0.0, |e| e[k]));
            let output = laws[j].output(reference[j][k], measured, qd[j], stepping.ts);
            let effort = controllers[j].gtau * output;
            applied[j] = effort + disturbance[j].as_ref().map_or(0.0, |d| d[k]);
            run.q[j].push(measured);
            run.q_true[j].push(q[j]);
            run.qd_true[j].push(qd[j]);
            run.vir[j].push(output);
            run.tau[j].push(effort);
        }
        let (next_q, next_qd, qdd, floored) = rk4_period(plant, &q, &qd, &applied, stepping)?;
        run.inertia_floored += usize::from(floored);
        for (series, a) in run.qdd_true.iter_mut().zip(qdd.iter()) {
            series.push(*a);
        }
        (q, qd) = (next_q, next_qd);
        if q.iter().chain(&qd).any(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                stage: "robot simulation",
                what: format!("the state diverged at sample {k}"),
            });
        }
    }
    Ok(run)
}

/// One sampling period's end: q, q̇, the acceleration at its start, and whether the
/// inertia matrix was floored in it.
type PeriodEnd = (Vec<f64>, Vec<f64>, Vec<f64>, bool);

/// One sampling period of RK4 steps under constant efforts: the state at its end, the
/// acceleration at its start, and whether the inertia matrix was floored in it.
fn rk4_period(
    plant: &RobotPlant,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    stepping: Stepping,
) -> Result<PeriodEnd> {
    let h = stepping.ts / stepping.substeps as f64;
    let mut floored = false;
    let mut acceleration = |q: &[f64], qd: &[f64]| -> Result<DVector<f64>> {
        let (a, f) = plant.acceleration_floored(q, qd, tau)?;
        floored |= f;
        Ok(a)
    };
    let (mut q, mut qd) = (q.to_vec(), qd.to_vec());
    let mut start = None;
    let along = |x: &[f64], dx: &[f64], s: f64| -> Vec<f64> {
        x.iter().zip(dx).map(|(a, b)| a + s * b).collect()
    };
    for _ in 0..stepping.substeps {
        let a1 = acceleration(&q, &qd)?;
        start.get_or_insert_with(|| a1.as_slice().to_vec());
        let (q2, v2) = (along(&q, &qd, h / 2.0), along(&qd, a1.as_slice(), h / 2.0));
        let a2 = acceleration(&q2, &v2)?;
        let (q3, v3) = (along(&q, &v2, h / 2.0), along(&qd, a2.as_slice(), h / 2.0));
        let a3 = acceleration(&q3, &v3)?;
        let (q4, v4) = (along(&q, &v3, h), along(&qd, a3.as_slice(), h));
        let a4 = acceleration(&q4, &v4)?;
        for j in 0..q.len() {
            q[j] += h / 6.0 * (qd[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
            qd[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
        }
    }
    let start = start.unwrap_or_else(|| vec![0.0; q.len()]);
    Ok((q, qd, start, floored))
}

/// A simulated experiment on `robot` at its true parameters: the closed loop on
/// `reference` (integrated as `stepping`), recorded as a data file records it.
pub fn simulate_experiment(
    robot: &super::RobotDescription,
    reference: Vec<Vec<f64>>,
    stepping: Stepping,
    noise: &Noise,
    seed: u64,
    source: String,
) -> Result<super::data::RobotData> {
    let plant = RobotPlant::new(
        &robot.model,
        &robot.true_parameters(),
        super::plant::DEFAULT_SMOOTH_SIGN,
    )?;
    let run = simulate_robot(
        &plant,
        &robot.controllers()?,
        &reference,
        stepping,
        noise,
        seed,
    )?;
    let samples = reference.first().map_or(0, Vec::len);
    Ok(super::data::RobotData {
        source,
        t: (0..samples).map(|k| k as f64 * stepping.ts).collect(),
        q: run.q,
        qg: reference,
        tau: run.tau,
    })
}
