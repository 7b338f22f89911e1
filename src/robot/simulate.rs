//! The closed-loop robot simulator: a controller per joint under the same law as the axis
//! ([`crate::simulation::LawState`]), zero-order hold at the sampling rate, fixed-step RK4
//! on the direct dynamic model ([`RobotPlant`]), the encoder's rounding and the force
//! disturbance of [`Noise`] per joint.
//!
//! It makes the data of `idim simulate --robot` and, with the estimated parameters, the
//! instruments of IV on a robot.

use std::sync::atomic::{AtomicBool, Ordering};

use super::control_loop::{ControlLoop, GravityFeedForward};
use super::plant::{PlantScratch, RobotPlant};
use crate::error::{Error, Result};
use crate::simulation::{LawState, LoopController};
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
    /// How often an RK4 step evaluates the inertia matrix.
    pub inertia: InertiaUpdate,
}

/// How often an RK4 step evaluates (and factors) the inertia matrix M(q).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertiaUpdate {
    /// At each of its four stages: RK4 itself (the data `simulate --robot` makes).
    EveryStage,
    /// Once, at the step's start, the later stages solving with that factor (their bias and
    /// friction at their own state): the inertia matrix and its factor, about a third of a
    /// forward-dynamics call, saved at three stages of four, at the cost of an error of
    /// order h·Ṁ in the step's accelerations. The instruments' simulation, where it moves
    /// the estimates by at most 1.5e-3 of their σ (docs/performance.md, 2026-12-25).
    EveryStep,
}

impl Default for Stepping {
    fn default() -> Self {
        Stepping {
            ts: 1e-3,
            substeps: 10,
            inertia: InertiaUpdate::EveryStage,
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
    control: &ControlLoop,
    reference: &[Vec<f64>],
    stepping: Stepping,
    noise: &Noise,
    seed: u64,
) -> Result<RobotRun> {
    let never = AtomicBool::new(false);
    simulate_robot_abandonable(plant, control, reference, (stepping, &never), noise, seed)
}

/// Samples between two looks at the abandon flag (about a millisecond of UR5's loop).
const ABANDON_CHECK_SAMPLES: usize = 64;

/// [`simulate_robot`], given up with [`Error::Abandoned`] soon after `abandon` is set (an
/// interface's run that a newer tuning superseded: a simulation is most of an iteration).
pub(crate) fn simulate_robot_abandonable(
    plant: &RobotPlant,
    control: &ControlLoop,
    reference: &[Vec<f64>],
    (stepping, abandon): (Stepping, &AtomicBool),
    noise: &Noise,
    seed: u64,
) -> Result<RobotRun> {
    let n = plant.dof();
    assert_eq!(control.controllers.len(), n, "a controller per joint");
    assert_eq!(reference.len(), n, "a reference per joint");
    let samples = reference[0].len();
    let sensors = Sensors::new(noise, n, samples, seed);
    let mut q: Vec<f64> = reference.iter().map(|r| r[0]).collect();
    let mut qd = vec![0.0; n];
    let mut laws = laws_at_rest(control, &sensors, &q, stepping.ts);
    let mut run = RobotRun::with_capacity(n, samples);
    let mut applied = vec![0.0; n];
    let (mut measured, mut feed_forward) = (vec![0.0; n], vec![0.0; n]);
    let mut feed_forward_scratch = control.gravity.as_ref().map(GravityFeedForward::scratch);
    let mut integrator = Rk4::new(plant);
    for k in 0..samples {
        if k % ABANDON_CHECK_SAMPLES == 0 && abandon.load(Ordering::Relaxed) {
            return Err(Error::Abandoned);
        }
        for j in 0..n {
            measured[j] = sensors.position(j, k, q[j]);
        }
        if let (Some(gravity), Some(scratch)) = (&control.gravity, feed_forward_scratch.as_mut()) {
            gravity.efforts_into(scratch, &measured, &mut feed_forward);
        }
        for (j, setpoint) in reference.iter().map(|r| r[k]).enumerate() {
            let output = laws[j].output(setpoint, measured[j], qd[j], stepping.ts);
            let mut effort = control.controllers[j].gtau * output;
            if control.gravity.is_some() {
                effort += feed_forward[j];
            }
            applied[j] = effort + sensors.disturbance(j, k);
            run.push_joint(j, [measured[j], q[j], qd[j], output, effort]);
        }
        let floored = integrator
            .period(plant, (&mut q, &mut qd), &applied, stepping)
            .map_err(|e| at_sample(e, k))?;
        run.inertia_floored += usize::from(floored);
        for (series, a) in run.qdd_true.iter_mut().zip(&integrator.start) {
            series.push(*a);
        }
        if q.iter().chain(&qd).any(|x| !x.is_finite()) {
            return Err(Error::NonFinite {
                stage: "robot simulation",
                what: format!(
                    "sample {k}: the state diverged: the parameters or the gains do not give a stable loop"
                ),
            });
        }
    }
    Ok(run)
}

/// What the loop's sensors add to the true state: the encoder's rounding and position
/// noise on what the controller reads, the force disturbance on what the joint receives;
/// each joint's drawn from its own stream of the seed.
struct Sensors {
    encoder_step: Option<f64>,
    disturbance: Vec<Option<Vec<f64>>>,
    position_noise: Vec<Option<Vec<f64>>>,
}

impl Sensors {
    fn new(noise: &Noise, n: usize, samples: usize, seed: u64) -> Self {
        Sensors {
            encoder_step: noise.encoder_step,
            disturbance: (0..n)
                .map(|j| noise.disturbance(samples, joint_seed(seed, j)))
                .collect(),
            position_noise: (0..n)
                .map(|j| noise.position_noise(samples, joint_seed(seed, j)))
                .collect(),
        }
    }

    /// `q` as the encoder rounds it.
    fn quantised(&self, q: f64) -> f64 {
        match self.encoder_step {
            Some(step) => step * (q / step).round(),
            None => q,
        }
    }

    /// What joint `j`'s encoder reads at sample `k` when the joint is at `q`.
    fn position(&self, j: usize, k: usize, q: f64) -> f64 {
        self.quantised(q + self.position_noise[j].as_ref().map_or(0.0, |e| e[k]))
    }

    /// The force disturbance on joint `j` at sample `k`.
    fn disturbance(&self, j: usize, k: usize) -> f64 {
        self.disturbance[j].as_ref().map_or(0.0, |d| d[k])
    }
}

/// Each joint's controller at rest on its starting position `q` (read through the encoder).
fn laws_at_rest(
    control: &ControlLoop,
    sensors: &Sensors,
    q: &[f64],
    ts: f64,
) -> Vec<LoopController> {
    (control.controllers.iter().zip(q))
        .map(|(c, &q0)| {
            LoopController::new(
                LawState::new(c, [sensors.quantised(q0); 2], [q0; 2], 0.0, ts),
                c.delay,
            )
        })
        .collect()
}

/// A plant's failure in a period, with the sample it happened at.
fn at_sample(error: Error, k: usize) -> Error {
    match error {
        Error::NonFinite { stage, what } => Error::NonFinite {
            stage,
            what: format!("sample {k}: {what}"),
        },
        e => e,
    }
}

impl RobotRun {
    /// An empty run of `n` joints with room for `samples` samples.
    fn with_capacity(n: usize, samples: usize) -> Self {
        let series = || {
            (0..n)
                .map(|_| Vec::with_capacity(samples))
                .collect::<Vec<_>>()
        };
        RobotRun {
            q: series(),
            q_true: series(),
            qd_true: series(),
            qdd_true: series(),
            vir: series(),
            tau: series(),
            inertia_floored: 0,
        }
    }

    /// Joint `j`'s sample: read position, true position and velocity, output, effort.
    fn push_joint(&mut self, j: usize, [measured, q, qd, output, effort]: [f64; 5]) {
        self.q[j].push(measured);
        self.q_true[j].push(q);
        self.qd_true[j].push(qd);
        self.vir[j].push(output);
        self.tau[j].push(effort);
    }
}

/// Fixed-step RK4 on a plant, with the buffers of its stages (a period runs
/// `4 × substeps` forward-dynamics calls, and none of them allocates).
struct Rk4 {
    scratch: PlantScratch,
    /// The accelerations at the four stages.
    a: [Vec<f64>; 4],
    /// The positions and velocities of stages two to four.
    q: [Vec<f64>; 3],
    v: [Vec<f64>; 3],
    /// The acceleration at the last period's start.
    start: Vec<f64>,
}

impl Rk4 {
    fn new(plant: &RobotPlant) -> Self {
        let zeros = || vec![0.0; plant.dof()];
        Rk4 {
            scratch: PlantScratch::new(plant),
            a: std::array::from_fn(|_| zeros()),
            q: std::array::from_fn(|_| zeros()),
            v: std::array::from_fn(|_| zeros()),
            start: zeros(),
        }
    }

    /// One sampling period of RK4 steps under constant efforts `tau`: (q, q̇) moved to
    /// the period's end, the acceleration at its start kept in `start`; whether the
    /// inertia matrix was floored in it.
    fn period(
        &mut self,
        plant: &RobotPlant,
        (q, qd): (&mut [f64], &mut [f64]),
        tau: &[f64],
        stepping: Stepping,
    ) -> Result<bool> {
        let h = stepping.ts / stepping.substeps as f64;
        let mut floored = false;
        for step in 0..stepping.substeps {
            let Rk4 {
                scratch,
                a,
                q: qs,
                v: vs,
                ..
            } = self;
            let [a1, a2, a3, a4] = a;
            let floored_here = plant.acceleration_into(scratch, (q, qd, tau), a1)?;
            floored |= floored_here;
            // A floored matrix has no factor to reuse: its step takes M at every stage.
            let frozen = stepping.inertia == InertiaUpdate::EveryStep && !floored_here;
            let mut stage = |state: (&[f64], &[f64]), out: &mut [f64]| -> Result<bool> {
                match frozen {
                    true => plant
                        .acceleration_frozen_into(scratch, (state.0, state.1, tau), out)
                        .map(|()| false),
                    false => plant.acceleration_into(scratch, (state.0, state.1, tau), out),
                }
            };
            along(&mut qs[0], q, qd, h / 2.0);
            along(&mut vs[0], qd, a1, h / 2.0);
            floored |= stage((&qs[0], &vs[0]), a2)?;
            along(&mut qs[1], q, &vs[0], h / 2.0);
            along(&mut vs[1], qd, a2, h / 2.0);
            floored |= stage((&qs[1], &vs[1]), a3)?;
            along(&mut qs[2], q, &vs[1], h);
            along(&mut vs[2], qd, a3, h);
            floored |= stage((&qs[2], &vs[2]), a4)?;
            if step == 0 {
                self.start.copy_from_slice(a1);
            }
            for j in 0..q.len() {
                q[j] += h / 6.0 * (qd[j] + 2.0 * vs[0][j] + 2.0 * vs[1][j] + vs[2][j]);
                qd[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
            }
        }
        if stepping.substeps == 0 {
            self.start.fill(0.0);
        }
        Ok(floored)
    }
}

/// `out = x + s·dx`.
fn along(out: &mut [f64], x: &[f64], dx: &[f64], s: f64) {
    for ((o, a), b) in out.iter_mut().zip(x).zip(dx) {
        *o = a + s * b;
    }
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
        &robot.control_loop()?,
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
        qg: Some(reference),
        notes: Vec::new(),
        tau: run.tau,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A description of the repository and its plant at its true parameters.
    fn robot_and_plant(description: &str) -> (super::super::RobotDescription, RobotPlant) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(description);
        let robot = super::super::RobotDescription::load(&path).unwrap();
        let plant = RobotPlant::new(
            &robot.model,
            &robot.true_parameters(),
            super::super::plant::DEFAULT_SMOOTH_SIGN,
        )
        .unwrap();
        (robot, plant)
    }

    /// A simulation whose abandon flag is set gives up with [`Error::Abandoned`] (never a
    /// result the caller could take for the run's), and one whose flag is clear runs on.
    #[test]
    fn a_set_abandon_flag_gives_the_simulation_up() {
        let (robot, plant) = robot_and_plant("data/robots/planar_2r.toml");
        let control = robot.control_loop().unwrap();
        let reference = vec![vec![0.1; 500]; 2];
        let run = |flag: &AtomicBool| {
            simulate_robot_abandonable(
                &plant,
                &control,
                &reference,
                (Stepping::default(), flag),
                &Noise::default(),
                0,
            )
        };
        assert!(matches!(run(&AtomicBool::new(true)), Err(Error::Abandoned)));
        assert_eq!(run(&AtomicBool::new(false)).unwrap().q[0].len(), 500);
    }

    /// The planar arm and the EMPS axis (one prismatic joint), at their true parameters,
    /// on an excitation of their own; the instruments' stepping (2 RK4 steps a sample).
    fn runs_of(description: &str, (substeps, inertia): (usize, InertiaUpdate)) -> RobotRun {
        let (robot, plant) = robot_and_plant(description);
        let stepping = Stepping {
            substeps,
            inertia,
            ..Stepping::default()
        };
        let n = robot.model.chain.dof();
        let reference: Vec<Vec<f64>> = (0..n)
            .map(|j| {
                (0..4000)
                    .map(|k| {
                        0.3 * (2.0 * std::f64::consts::PI * (0.5 + j as f64) * k as f64 * 1e-3)
                            .sin()
                    })
                    .collect()
            })
            .collect();
        simulate_robot(
            &plant,
            &robot.control_loop().unwrap(),
            &reference,
            stepping,
            &Noise::default(),
            0,
        )
        .unwrap()
    }

    /// The largest gap between two runs' positions, per joint, relative to the motion's range.
    fn largest_gaps(a: &RobotRun, b: &RobotRun) -> Vec<f64> {
        (a.q_true.iter().zip(&b.q_true))
            .map(|(a, b)| {
                let range = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                let gap = (a.iter().zip(b)).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
                gap / range
            })
            .collect()
    }

    /// The inertia matrix once per RK4 step (at the instruments' 2 steps a sample): where it
    /// depends on the posture (the planar arm's elbow) the motion's error against a run at
    /// 20 steps a sample stays below 1e-6 of its range (measured 7.6e-7 and 4.6e-7, where
    /// RK4's own is 4.0e-8 and 1.3e-7: the frozen matrix costs accuracy, which the
    /// estimates do not see), and where it does not (a prismatic axis) the run is RK4's to
    /// the bit: the same factor, the same solve.
    #[test]
    fn the_inertia_once_a_step_is_rk4_where_it_is_constant_and_close_elsewhere() {
        let planar = |stepping| runs_of("data/robots/planar_2r.toml", stepping);
        let fine = planar((20, InertiaUpdate::EveryStage));
        let exact = planar((2, InertiaUpdate::EveryStage));
        let frozen = planar((2, InertiaUpdate::EveryStep));
        assert_ne!(exact.q_true, frozen.q_true, "the elbow's M(q) varies");
        let (rk4, once) = (largest_gaps(&fine, &exact), largest_gaps(&fine, &frozen));
        assert!(rk4.iter().all(|g| *g < 2e-7), "RK4 at 2 steps: {rk4:?}");
        assert!(once.iter().all(|g| *g < 1e-6), "once a step: {once:?}");
        let axis = |stepping| runs_of("data/robots/emps_axis.toml", stepping);
        assert_eq!(
            axis((2, InertiaUpdate::EveryStage)),
            axis((2, InertiaUpdate::EveryStep))
        );
    }
}
