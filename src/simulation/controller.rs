//! The position controller and the drive of the loop (docs/method.md §4; "Read this first"
//! item 1 for the benchmark's velocity estimate): the gains, and the form of the law as
//! data ([`ControlLaw`]), so that the instruments' simulation, `simulate` and the Monte
//! Carlo run the bench's controller, and the controller-fit diagnostic scores the same law
//! on the recorded signals ([`LawState`] is the one implementation of a step of it).
//!
//! The law, for an error e = q_r − q_c:
//! `ν = sat(kv·(kp·e + ki·∫e dt − q̇_c + vi·∫(kp·e − q̇_c) dt) + kvff·q̇_r + kaff·q̈_r)`
//! (`vi`: a PI velocity loop under the P position loop), applied `delay` samples
//! later, with q̇_c the law's velocity estimate and q̇_r, q̈_r backward differences of the
//! reference. The EMPS law is `pd(velocity = two-step)`: ki, kvff and kaff zero. A robot
//! joint's law may add `gravity = urdf`: the drive's effort then adds the URDF links'
//! gravity efforts g(q) at the measured position ([`GravityCompensation`]).

use serde::{Deserialize, Serialize};

/// The position controller and drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Position gain, 1/s.
    pub kp: f64,
    /// Velocity gain, V/(m/s).
    pub kv: f64,
    /// Drive gain, N/V.
    pub gtau: f64,
    /// Controller output delay, samples.
    pub delay: usize,
    /// Output saturation, V.
    pub saturation: f64,
    /// The form of the law (`pd(velocity = two-step)` unless declared).
    #[serde(default)]
    pub law: ControlLaw,
}

/// How the controller estimates the velocity from the measured position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VelocityEstimate {
    /// (q(k) − q(k−1)) / ts.
    OneStep,
    /// (q(k) − q(k−2)) / (2·ts): the EMPS law.
    TwoStep,
    /// The plant's true velocity (a tachometer, or a simulation's ideal law).
    True,
    /// The one-step difference through a first-order low-pass of cut-off `hz`.
    Filtered { hz: f64 },
}

/// The form of the law beyond its gains kp, kv.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlLaw {
    pub velocity: VelocityEstimate,
    /// Integral gain of the position error, 1/s² (0: PD), with conditional integration
    /// (the integral holds while the output saturates in the error's direction).
    pub ki: f64,
    /// Integral gain of the velocity loop's error kp·e − q̇_c, 1/s (0: a P velocity loop),
    /// with conditional integration: the P–PI cascade of UR's and Franka's joint drives.
    pub vi: f64,
    /// Velocity feedforward from the reference, V/(m/s).
    pub kvff: f64,
    /// Acceleration feedforward from the reference, V/(m/s²).
    pub kaff: f64,
    /// The output delay, samples, when the law declares it (else the `delay` setting's).
    pub delay: Option<usize>,
    /// The output saturation, V, when the law declares it (else ±10 V).
    pub saturation: Option<f64>,
    /// Whether the drive's effort adds the gravity efforts of a model at the measured
    /// position (a robot's controller: UR's and Franka's compensate gravity so).
    pub gravity: GravityCompensation,
}

/// The model a law's gravity feed-forward takes its efforts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GravityCompensation {
    /// None: the effort is the drive's alone.
    #[default]
    None,
    /// The URDF's links (the controller's nominal model, as the robot's maker ships it),
    /// g(q) at the measured position added to the joint's effort.
    Urdf,
}

impl ControlLaw {
    /// The EMPS law: PD with the two-step velocity, nothing else declared.
    pub const EMPS: ControlLaw = ControlLaw {
        velocity: VelocityEstimate::TwoStep,
        ki: 0.0,
        vi: 0.0,
        kvff: 0.0,
        kaff: 0.0,
        delay: None,
        saturation: None,
        gravity: GravityCompensation::None,
    };
}

impl Default for ControlLaw {
    fn default() -> Self {
        ControlLaw::EMPS
    }
}

impl VelocityEstimate {
    /// The name used in the law's text and in reports.
    pub fn name(self) -> String {
        match self {
            VelocityEstimate::OneStep => "one-step".into(),
            VelocityEstimate::TwoStep => "two-step".into(),
            VelocityEstimate::True => "true".into(),
            VelocityEstimate::Filtered { hz } => {
                format!("filtered(hz = {})", crate::number_format::number_text(hz))
            }
        }
    }
}

impl Serialize for VelocityEstimate {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}

impl Controller {
    /// EMPS defaults [P §2.2]: kp 160.18, kv 243.45, gτ 35.15, delay 0, ±10 V, the PD law
    /// with the two-step velocity.
    pub const EMPS: Controller = Controller {
        kp: 160.18,
        kv: 243.45,
        gtau: 35.15,
        delay: 0,
        saturation: 10.0,
        law: ControlLaw::EMPS,
    };

    /// The same gains under another law's form (its delay and saturation, if it declares
    /// them, replace the controller's).
    pub fn with_law(&self, law: ControlLaw) -> Controller {
        Controller {
            delay: law.delay.unwrap_or(self.delay),
            saturation: law.saturation.unwrap_or(self.saturation),
            law,
            ..*self
        }
    }
}

/// The state of the law between samples: the measured positions and references it has
/// seen, its filtered velocity and its integral.
#[derive(Debug, Clone)]
pub struct LawState {
    controller: Controller,
    /// q_c(k−1), q_c(k−2).
    positions: [f64; 2],
    /// q_r(k−1), q_r(k−2).
    references: [f64; 2],
    filtered_velocity: f64,
    integral: f64,
    /// The velocity loop's integral of its error (with `vi`).
    velocity_integral: f64,
    /// Filter coefficient exp(−2π f ts) of the filtered velocity.
    alpha: f64,
}

impl LawState {
    /// A law whose past measured positions are `positions` and past references
    /// `references`, moving at `velocity` (the filtered estimate's start).
    pub fn new(
        controller: &Controller,
        positions: [f64; 2],
        references: [f64; 2],
        velocity: f64,
        ts: f64,
    ) -> Self {
        let alpha = match controller.law.velocity {
            VelocityEstimate::Filtered { hz } => (-std::f64::consts::TAU * hz * ts).exp(),
            _ => 0.0,
        };
        LawState {
            controller: *controller,
            positions,
            references,
            filtered_velocity: velocity,
            integral: 0.0,
            velocity_integral: 0.0,
            alpha,
        }
    }

    /// The saturated command of this sample, from the reference, the measured position and
    /// (for the `true` estimate) the true velocity.
    pub fn command(&mut self, reference: f64, qc: f64, true_velocity: f64, ts: f64) -> f64 {
        let c = &self.controller;
        let law = &c.law;
        let velocity = match law.velocity {
            VelocityEstimate::TwoStep => (qc - self.positions[1]) / (2.0 * ts),
            VelocityEstimate::OneStep => (qc - self.positions[0]) / ts,
            VelocityEstimate::True => true_velocity,
            VelocityEstimate::Filtered { .. } => {
                let raw = (qc - self.positions[0]) / ts;
                self.filtered_velocity =
                    self.alpha * self.filtered_velocity + (1.0 - self.alpha) * raw;
                self.filtered_velocity
            }
        };
        let error = reference - qc;
        let mut command = c.kv * (c.kp * error - velocity);
        if law.ki != 0.0 {
            let term = (error, c.kv * law.ki);
            command = with_integral(command, &mut self.integral, term, (ts, c.saturation));
        }
        if law.vi != 0.0 {
            let term = (c.kp * error - velocity, c.kv * law.vi);
            command = with_integral(
                command,
                &mut self.velocity_integral,
                term,
                (ts, c.saturation),
            );
        }
        if law.kvff != 0.0 || law.kaff != 0.0 {
            let [r1, r2] = self.references;
            command += law.kvff * (reference - r1) / ts
                + law.kaff * (reference - 2.0 * r1 + r2) / (ts * ts);
        }
        self.positions = [qc, self.positions[0]];
        self.references = [reference, self.references[0]];
        command.clamp(-c.saturation, c.saturation)
    }
}

/// `command` plus `gain` times the integral of `error`, the integral advanced by one
/// period `ts` unless that would wind it up: conditional integration, the integral holds
/// while the command with it saturates (beyond ±`saturation`) in the error's direction.
fn with_integral(
    command: f64,
    integral: &mut f64,
    (error, gain): (f64, f64),
    (ts, saturation): (f64, f64),
) -> f64 {
    let advanced = *integral + error * ts;
    let with = command + gain * advanced;
    if with.abs() <= saturation || with.signum() != error.signum() {
        *integral = advanced;
    }
    command + gain * *integral
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The EMPS law: kv·(kp·e − (q(k) − q(k−2))/(2 ts)), saturated.
    #[test]
    fn the_default_law_is_the_two_step_pd() {
        let c = Controller::EMPS;
        let ts = 1e-3;
        let mut law = LawState::new(&c, [0.010, 0.009], [0.0, 0.0], 0.0, ts);
        let expected = c.kv * (c.kp * (0.0105 - 0.0102) - (0.0102 - 0.009) / (2.0 * ts));
        assert_eq!(
            law.command(0.0105, 0.0102, 0.0, ts),
            expected.clamp(-10.0, 10.0)
        );
    }

    /// An integral drives a constant error's output up, and holds while saturated.
    #[test]
    fn the_integral_grows_and_does_not_wind_up() {
        let law = ControlLaw {
            ki: 50.0,
            velocity: VelocityEstimate::True,
            ..ControlLaw::default()
        };
        let c = Controller::EMPS.with_law(law);
        let ts = 1e-3;
        let mut state = LawState::new(&c, [0.0, 0.0], [0.0, 0.0], 0.0, ts);
        let first = state.command(1e-5, 0.0, 0.0, ts);
        let second = state.command(1e-5, 0.0, 0.0, ts);
        assert!(second > first, "{first} {second}");
        for _ in 0..10_000 {
            state.command(1.0, 0.0, 0.0, ts);
        }
        let wound = state.integral;
        state.command(1.0, 0.0, 0.0, ts);
        assert_eq!(state.integral, wound, "held while saturated");
    }
}
