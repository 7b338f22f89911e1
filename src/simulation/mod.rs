//! Closed-loop simulation of the EMPS axis: the declared controller law at the sampling rate,
//! zero-order hold, drive gain, ±10 V saturation, and the rigid plant
//! `M q̈ = τ + d − friction(q̇) − OF` integrated with RK4 sub-steps (docs/method.md §4).
//!
//! The same function makes synthetic "measured" data (quantised encoder, force disturbance)
//! and the noise-free instruments of IDIM-IV/AIV; only the [`Measurement`] differs.
//!
//! Controller (benchmark form, "Read this first" item 1): the velocity estimate is the
//! 2-tap position average followed by a backward difference,
//! `q̇_c(k) = (q_c(k) − q_c(k−2)) / (2 Ts)`, and
//! `ν(k) = sat(kv·(kp·(q_r(k) − q_c(k)) − q̇_c(k)))`, applied `delay` samples later.
//! DATA_EMPS is recorded with delay 0; the benchmark's Simulink model has delay 1.

//!
//! `controller` is the PD law and drive; `plant` the rigid axis and its integrator.

mod controller;
mod exact;
mod law_text;
mod plant;

use serde::{Deserialize, Serialize};

pub use controller::{ControlLaw, Controller, GravityCompensation, LawState, VelocityEstimate};
pub use law_text::{MAX_DELAY, check_law_at, law_text, parse_law};
use plant::{Plant, SaturatedMap};

use crate::error::{Error, Result};
use crate::model::Model;

/// Mass used by the simulator when an iterate has M ≤ this floor (the estimate itself is
/// never clamped).
pub const MASS_FLOOR: f64 = 1.0;
/// Bound on |q̈| inside the integrator, m/s² (keeps a wild iterate from overflowing).
pub const ACCELERATION_LIMIT: f64 = 1.0e4;

/// Numerical settings of the plant integration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Integration {
    /// RK4 sub-steps per sampling period.
    pub substeps: usize,
    /// Coulomb regularisation: sign(q̇) ≈ tanh(q̇/ε), m/s, integrated by RK4. 0 means the
    /// exact sign with sticking, solved in closed form between reversals (`exact`; the
    /// sub-steps are then unused).
    pub coulomb_eps: f64,
    /// Static over Coulomb friction (≥ 1) of the exact plant: at rest the axis holds while
    /// the net force is within static_ratio × Fc. 1 = no static friction; unused by tanh.
    #[serde(default = "no_static_friction")]
    pub static_ratio: f64,
}

fn no_static_friction() -> f64 {
    1.0
}

impl Integration {
    /// The exact, sticking Coulomb plant with static friction `static_ratio` × Fc.
    pub fn exact(static_ratio: f64) -> Self {
        Integration {
            coulomb_eps: 0.0,
            static_ratio,
            ..Integration::default()
        }
    }

    /// True for the exact, sticking Coulomb plant.
    pub fn is_exact(&self) -> bool {
        self.coulomb_eps == 0.0
    }
}

impl Default for Integration {
    fn default() -> Self {
        Integration {
            substeps: 10,
            coulomb_eps: 1e-4,
            static_ratio: 1.0,
        }
    }
}

/// What the sensors and the environment add in a synthetic experiment.
#[derive(Debug, Clone, Default)]
pub struct Measurement<'a> {
    /// Encoder step, m (None: exact position).
    pub encoder_step: Option<f64>,
    /// Force disturbance on the plant per sample, N (held over the period).
    pub disturbance: Option<&'a [f64]>,
    /// Noise added to the position before the encoder's rounding, per sample, m (the
    /// controller reads the noisy position too).
    pub position_noise: Option<&'a [f64]>,
    /// Position-periodic force (amplitude N, period m): `a·sin(2π q/period)`, held over the
    /// period at its start position.
    pub ripple: Option<(f64, f64)>,
    /// Extra voltage added after the saturation (the EMPS pulse experiment), V.
    pub extra_volts: Option<&'a [f64]>,
    /// Initial position and velocity (None: at rest at the first reference sample). A
    /// replay of a recorded run starts where the record does ([`measured_start`]).
    pub start: Option<(f64, f64)>,
    /// Keep only the true states: `qm` and `nu` of the output are left empty (the
    /// instruments read q, q̇ and q̈ alone, seven times per AIV run).
    pub states_only: bool,
}

/// The initial state of a recorded run: the first measured position and the first
/// difference as velocity (DATA_EMPS starts in motion, 6.9 mm/s, 0.1 mm from its reference).
pub fn measured_start(qm: &[f64], ts: f64) -> Option<(f64, f64)> {
    (qm.len() >= 2).then(|| (qm[0], (qm[1] - qm[0]) / ts))
}

/// Sampled outputs of a closed-loop run; every series has the reference's length.
#[derive(Debug, Clone)]
pub struct SimOutput {
    /// True position at the sampling instants, m.
    pub q: Vec<f64>,
    /// True velocity, m/s.
    pub qd: Vec<f64>,
    /// Acceleration right after the command of the period is applied, m/s².
    pub qdd: Vec<f64>,
    /// Measured (quantised) position, m (empty with [`Measurement::states_only`]).
    pub qm: Vec<f64>,
    /// Voltage applied to the drive, V (empty with [`Measurement::states_only`]).
    pub nu: Vec<f64>,
    /// True if the iterate's mass was below [`MASS_FLOOR`] and was floored for the run.
    pub mass_floored: bool,
}

/// Simulates the closed loop driven by `reference` (sampled every `ts`) for the plant
/// `model` with parameters `theta`: each period the controller reads the measured position
/// (`LoopController`), its output and the measurement's extra inputs make the force
/// (`applied_force`), and the plant integrates one period under it (`PlantIntegrator`).
pub fn simulate_closed_loop(
    reference: &[f64],
    ts: f64,
    controller: &Controller,
    model: &Model,
    theta: &[f64],
    integration: &Integration,
    measurement: &Measurement<'_>,
) -> Result<SimOutput> {
    let n = reference.len();
    if n == 0 {
        return Err(Error::TooShort {
            stage: "simulation",
            found: 0,
            needed: 0,
        });
    }
    let plant = PlantIntegrator::new(model, theta, integration, ts);
    let quantise = |q: f64| match measurement.encoder_step {
        Some(step) => step * (q / step).round(),
        None => q,
    };
    let measured = if measurement.states_only { 0 } else { n };
    let mut out = SimOutput {
        q: Vec::with_capacity(n),
        qd: Vec::with_capacity(n),
        qdd: Vec::with_capacity(n),
        qm: Vec::with_capacity(measured),
        nu: Vec::with_capacity(measured),
        mass_floored: theta[0] < MASS_FLOOR,
    };
    let (mut q, mut v) = measurement.start.unwrap_or((reference[0], 0.0));
    let mut law = LoopController::new(
        LawState::new(
            controller,
            [quantise(q - v * ts), quantise(q - 2.0 * v * ts)],
            [reference[0], reference[0]],
            v,
            ts,
        ),
        controller.delay,
    );
    for k in 0..n {
        let qc = quantise(q + measurement.position_noise.map_or(0.0, |e| e[k]));
        let nu =
            law.output(reference[k], qc, v, ts) + measurement.extra_volts.map_or(0.0, |e| e[k]);
        let force = applied_force(controller, measurement, nu, k, q);
        out.q.push(q);
        out.qd.push(v);
        if !measurement.states_only {
            out.qm.push(qc);
            out.nu.push(nu);
        }
        let (qdd, next) = plant.period(q, v, force);
        out.qdd.push(qdd);
        (q, v) = next;
        if !(q.is_finite() && v.is_finite()) {
            return Err(Error::NonFinite {
                stage: "closed-loop simulation",
                what: format!("state diverged at sample {k} with parameters {theta:?}"),
            });
        }
    }
    Ok(out)
}

/// The controller in the loop: the law's state and the outputs computed but not yet
/// applied (an output delay).
pub(crate) struct LoopController {
    law: LawState,
    pending: std::collections::VecDeque<f64>,
}

impl LoopController {
    /// A law with `delay` samples of zero output pending.
    pub(crate) fn new(law: LawState, delay: usize) -> Self {
        LoopController {
            law,
            pending: std::iter::repeat_n(0.0, delay).collect(),
        }
    }

    /// The output applied this period, from the reference, the measured position and the
    /// true velocity (which only the `true` velocity estimate reads).
    pub(crate) fn output(&mut self, reference: f64, qc: f64, v: f64, ts: f64) -> f64 {
        let command = self.law.command(reference, qc, v, ts);
        if self.pending.is_empty() {
            command
        } else {
            self.pending.push_back(command);
            self.pending.pop_front().unwrap_or(command)
        }
    }
}

/// The force on the plant in period `k`: the drive's, the disturbance's and a
/// position-periodic ripple's.
fn applied_force(
    controller: &Controller,
    measurement: &Measurement<'_>,
    nu: f64,
    k: usize,
    q: f64,
) -> f64 {
    let ripple = measurement.ripple.map_or(0.0, |(amplitude, period)| {
        amplitude * (std::f64::consts::TAU * q / period).sin()
    });
    controller.gtau * nu + measurement.disturbance.map_or(0.0, |d| d[k]) + ripple
}

/// The plant and how one period of it is integrated: exactly (the sticking plant), or the
/// smooth plant by RK4 sub-steps, in closed form while the sign is saturated.
struct PlantIntegrator {
    plant: Plant,
    saturated: Option<[SaturatedMap; 2]>,
    exact: bool,
    h: f64,
    substeps: usize,
    ts: f64,
}

impl PlantIntegrator {
    fn new(model: &Model, theta: &[f64], integration: &Integration, ts: f64) -> Self {
        let plant = Plant::new(
            model,
            theta,
            integration.coulomb_eps,
            integration.static_ratio,
        );
        let h = ts / integration.substeps as f64;
        // Closed-form periods while the sign is saturated (see `SaturatedMap`).
        let closed_form = !(integration.is_exact() || plant.has_extra_forces());
        let saturated = (integration.substeps > 0 && closed_form).then(|| {
            let (lp, _) = plant.linear_form(1.0, 0.0);
            let (ln, _) = plant.linear_form(-1.0, 0.0);
            [
                SaturatedMap::new(lp, h, integration.substeps),
                SaturatedMap::new(ln, h, integration.substeps),
            ]
        });
        PlantIntegrator {
            plant,
            saturated,
            exact: integration.is_exact(),
            h,
            substeps: integration.substeps,
            ts,
        }
    }

    /// The acceleration at the start of the period and the state at its end, under a
    /// constant `force`.
    fn period(&self, q: f64, v: f64, force: f64) -> (f64, (f64, f64)) {
        if self.exact {
            let period = exact::exact_period(&self.plant, q, v, force, self.ts);
            return (period.qdd_start, (period.q, period.v));
        }
        let qdd = self.plant.acceleration(q, v, force);
        let next = smooth_period(
            &self.plant,
            self.saturated.as_ref(),
            q,
            v,
            force,
            self.h,
            self.substeps,
        );
        (qdd, next)
    }
}

/// One period of the smooth (tanh) plant: in closed form while the sign is saturated, else
/// by RK4 sub-steps.
fn smooth_period(
    plant: &Plant,
    saturated: Option<&[SaturatedMap; 2]>,
    q: f64,
    v: f64,
    force: f64,
    h: f64,
    substeps: usize,
) -> (f64, f64) {
    if let Some(next) = saturated.and_then(|maps| plant.saturated_period(maps, q, v, force, h)) {
        return next;
    }
    let (mut q, mut v) = (q, v);
    for _ in 0..substeps {
        (q, v) = plant.rk4_step(q, v, force, h);
    }
    (q, v)
}
