//! Closed-loop simulation of the EMPS axis: a discrete PD controller at the sampling rate,
//! zero-order hold, drive gain, ±10 V saturation, and the rigid plant
//! `M q̈ = τ + d − friction(q̇) − OF` integrated with RK4 sub-steps (ALGORITHMS.md §4).
//!
//! The same function makes synthetic "measured" data (quantised encoder, force disturbance)
//! and the noise-free instruments of IDIM-IV/AIV; only the [`Measurement`] differs.
//!
//! Controller (benchmark form, "Read this first" item 1): the velocity estimate is the
//! 2-tap position average followed by a backward difference,
//! `q̇_c(k) = (q_c(k) − q_c(k−2)) / (2 Ts)`, and
//! `ν(k) = sat(kv·(kp·(q_r(k) − q_c(k)) − q̇_c(k)))`, applied `delay` samples later.
//! DATA_EMPS is recorded with delay 0; the benchmark's Simulink model has delay 1.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::model::{Friction, ModelSpec, sgn};

/// Mass used by the simulator when an iterate has M ≤ this floor (the estimate itself is
/// never clamped).
pub const MASS_FLOOR: f64 = 1.0;
/// Bound on |q̈| inside the integrator, m/s² (keeps a wild iterate from overflowing).
pub const ACCELERATION_LIMIT: f64 = 1.0e4;

/// The PD position controller and drive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Position gain, 1/s.
    pub kp: f64,
    /// Velocity gain, V/(m/s).
    pub kv: f64,
    /// Drive gain, N/V.
    pub gtau: f64,
    /// Controller output delay, samples (0 or 1).
    pub delay: usize,
    /// Output saturation, V.
    pub saturation: f64,
}

impl Controller {
    /// EMPS defaults [P §2.2]: kp 160.18, kv 243.45, gτ 35.15, delay 0, ±10 V.
    pub const EMPS: Controller = Controller {
        kp: 160.18,
        kv: 243.45,
        gtau: 35.15,
        delay: 0,
        saturation: 10.0,
    };

    /// The unsaturated PD law for one sample.
    pub fn pd_law(&self, reference: f64, q: f64, q_prev2: f64, ts: f64) -> f64 {
        let velocity = (q - q_prev2) / (2.0 * ts);
        self.kv * (self.kp * (reference - q) - velocity)
    }
}

/// Numerical settings of the plant integration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Integration {
    /// RK4 sub-steps per sampling period.
    pub substeps: usize,
    /// Coulomb regularisation: sign(q̇) ≈ tanh(q̇/ε), m/s; 0 means the exact sign.
    pub coulomb_eps: f64,
}

impl Default for Integration {
    fn default() -> Self {
        Integration {
            substeps: 10,
            coulomb_eps: 1e-4,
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
    /// Extra voltage added after the saturation (the EMPS pulse experiment), V.
    pub extra_volts: Option<&'a [f64]>,
    /// Initial position and velocity (None: at rest at the first reference sample). A
    /// replay of a recorded run starts where the record does ([`measured_start`]).
    pub start: Option<(f64, f64)>,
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
    /// Measured (quantised) position, m.
    pub qm: Vec<f64>,
    /// Voltage applied to the drive, V.
    pub nu: Vec<f64>,
    /// True if the iterate's mass was below [`MASS_FLOOR`] and was floored for the run.
    pub mass_floored: bool,
}

/// Simulates the closed loop driven by `reference` (sampled every `ts`) for the plant
/// `model` with parameters `theta`.
pub fn simulate_closed_loop(
    reference: &[f64],
    ts: f64,
    controller: &Controller,
    model: &ModelSpec,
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
    let mass_floored = theta[0] < MASS_FLOOR;
    let plant = Plant::new(model, theta, integration.coulomb_eps);
    let h = ts / integration.substeps as f64;
    // Closed-form periods while the sign is saturated (see `SaturatedMap`).
    let saturated = (integration.substeps > 0).then(|| {
        let (lp, _) = plant.linear_form(1.0, 0.0);
        let (ln, _) = plant.linear_form(-1.0, 0.0);
        [
            SaturatedMap::new(lp, h, integration.substeps),
            SaturatedMap::new(ln, h, integration.substeps),
        ]
    });
    let quantise = |q: f64| match measurement.encoder_step {
        Some(step) => step * (q / step).round(),
        None => q,
    };
    let mut out = SimOutput {
        q: Vec::with_capacity(n),
        qd: Vec::with_capacity(n),
        qdd: Vec::with_capacity(n),
        qm: Vec::with_capacity(n),
        nu: Vec::with_capacity(n),
        mass_floored,
    };
    let (mut q, mut v) = measurement.start.unwrap_or((reference[0], 0.0));
    // The controller's past positions, consistent with the initial velocity.
    let mut history = [quantise(q - v * ts), quantise(q - 2.0 * v * ts)]; // q_c(k−1), q_c(k−2)
    let mut pending = vec![0.0; controller.delay]; // outputs computed but not yet applied
    for k in 0..n {
        let qc = quantise(q);
        let command = controller
            .pd_law(reference[k], qc, history[1], ts)
            .clamp(-controller.saturation, controller.saturation);
        let mut nu = if controller.delay == 0 {
            command
        } else {
            pending.push(command);
            pending.remove(0)
        };
        if let Some(extra) = measurement.extra_volts {
            nu += extra[k];
        }
        let force = controller.gtau * nu + measurement.disturbance.map_or(0.0, |d| d[k]);
        out.q.push(q);
        out.qd.push(v);
        out.qdd.push(plant.acceleration(v, force));
        out.qm.push(qc);
        out.nu.push(nu);
        (q, v) = match saturated
            .as_ref()
            .and_then(|maps| plant.saturated_period(maps, q, v, force, h))
        {
            Some(next) => next,
            None => {
                for _ in 0..integration.substeps {
                    (q, v) = plant.rk4_step(q, v, force, h);
                }
                (q, v)
            }
        };
        if !(q.is_finite() && v.is_finite()) {
            return Err(Error::NonFinite {
                stage: "closed-loop simulation",
                what: format!("state diverged at sample {k} with parameters {theta:?}"),
            });
        }
        history = [qc, history[0]];
    }
    Ok(out)
}

/// The plant's right-hand side with its coefficients unpacked once per run (the
/// integrator calls it 40 times per sample).
struct Plant {
    inv_mass: f64,
    /// 1/ε of the smooth sign; 0 for the exact sign.
    inv_eps: f64,
    friction: FrictionCoefficients,
}

/// Ten (`substeps`) RK4 steps of the plant while the sign is saturated at ±1, where the
/// ODE is linear, `v' = λ v + c`: one affine map `x ← A x + B c` on x = (q, v), composed
/// once per run. It is the same RK4 arithmetic in closed form (equal to rounding).
#[derive(Debug, Clone, Copy)]
struct SaturatedMap {
    lambda: f64,
    a: [[f64; 2]; 2],
    b: [f64; 2],
}

impl SaturatedMap {
    fn new(lambda: f64, h: f64, substeps: usize) -> Self {
        let z = h * lambda;
        let r = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
        let s = 1.0 + z / 2.0 + z * z / 6.0 + z * z * z / 24.0;
        let w = h * h / 6.0 * (3.0 + z + z * z / 4.0);
        // One step: q' = q + (h + w λ) v + w c;  v' = r v + h s c.
        let step_a = [[1.0, h + w * lambda], [0.0, r]];
        let step_b = [w, h * s];
        let (mut a, mut b) = ([[1.0, 0.0], [0.0, 1.0]], [0.0, 0.0]);
        for _ in 0..substeps {
            let na = [
                [
                    step_a[0][0] * a[0][0] + step_a[0][1] * a[1][0],
                    step_a[0][0] * a[0][1] + step_a[0][1] * a[1][1],
                ],
                [
                    step_a[1][0] * a[0][0] + step_a[1][1] * a[1][0],
                    step_a[1][0] * a[0][1] + step_a[1][1] * a[1][1],
                ],
            ];
            let nb = [
                step_a[0][0] * b[0] + step_a[0][1] * b[1] + step_b[0],
                step_a[1][0] * b[0] + step_a[1][1] * b[1] + step_b[1],
            ];
            (a, b) = (na, nb);
        }
        SaturatedMap { lambda, a, b }
    }

    fn apply(&self, q: f64, v: f64, c: f64) -> (f64, f64) {
        (
            self.a[0][0] * q + self.a[0][1] * v + self.b[0] * c,
            self.a[1][0] * q + self.a[1][1] * v + self.b[1] * c,
        )
    }
}

enum FrictionCoefficients {
    Symmetric {
        fv: f64,
        fc: f64,
        offset: f64,
    },
    Asymmetric {
        fv_pos: f64,
        fc_pos: f64,
        fv_neg: f64,
        fc_neg: f64,
    },
}

impl Plant {
    fn new(model: &ModelSpec, theta: &[f64], eps: f64) -> Self {
        let friction = match model.friction {
            Friction::Symmetric => FrictionCoefficients::Symmetric {
                fv: theta[1],
                fc: theta[2],
                offset: if model.offset { theta[3] } else { 0.0 },
            },
            Friction::Asymmetric => FrictionCoefficients::Asymmetric {
                fv_pos: theta[1],
                fc_pos: theta[2],
                fv_neg: theta[3],
                fc_neg: theta[4],
            },
        };
        Plant {
            inv_mass: 1.0 / theta[0].max(MASS_FLOOR),
            inv_eps: if eps > 0.0 { 1.0 / eps } else { 0.0 },
            friction,
        }
    }

    /// Friction force (the same columns as [`ModelSpec::friction_force`]).
    fn friction(&self, v: f64) -> f64 {
        let s = if self.inv_eps > 0.0 {
            smooth_sign(v * self.inv_eps)
        } else {
            sgn(v)
        };
        match self.friction {
            FrictionCoefficients::Symmetric { fv, fc, offset } => fv * v + fc * s + offset,
            FrictionCoefficients::Asymmetric {
                fv_pos,
                fc_pos,
                fv_neg,
                fc_neg,
            } => {
                let (pos, neg) = ((1.0 + s) / 2.0, (1.0 - s) / 2.0);
                pos * (fv_pos * v + fc_pos * s) + neg * (fv_neg * v + fc_neg * s)
            }
        }
    }

    /// The linear form v' = λ v + c of the right-hand side with the sign fixed at `sign`.
    fn linear_form(&self, sign: f64, force: f64) -> (f64, f64) {
        match self.friction {
            FrictionCoefficients::Symmetric { fv, fc, offset } => (
                -fv * self.inv_mass,
                (force - fc * sign - offset) * self.inv_mass,
            ),
            FrictionCoefficients::Asymmetric {
                fv_pos,
                fc_pos,
                fv_neg,
                fc_neg,
            } => {
                if sign > 0.0 {
                    (-fv_pos * self.inv_mass, (force - fc_pos) * self.inv_mass)
                } else {
                    (-fv_neg * self.inv_mass, (force + fc_neg) * self.inv_mass)
                }
            }
        }
    }

    /// Smallest |q̇| at which the sign is exactly ±1.
    fn saturation_speed(&self) -> f64 {
        if self.inv_eps > 0.0 {
            19.1 / self.inv_eps
        } else {
            0.0
        }
    }

    #[inline]
    fn acceleration(&self, v: f64, force: f64) -> f64 {
        ((force - self.friction(v)) * self.inv_mass).clamp(-ACCELERATION_LIMIT, ACCELERATION_LIMIT)
    }

    /// One sampling period in closed form, if the sign stays saturated over all its RK4
    /// stages: same sign at both ends, and both speeds above the saturation speed by more
    /// than two sub-steps of the largest acceleration (the solution is monotone in between).
    fn saturated_period(
        &self,
        maps: &[SaturatedMap; 2],
        q: f64,
        v: f64,
        force: f64,
        h: f64,
    ) -> Option<(f64, f64)> {
        let sign = sgn(v);
        if sign == 0.0 {
            return None;
        }
        let map = if sign > 0.0 { &maps[0] } else { &maps[1] };
        let (lambda, c) = self.linear_form(sign, force);
        debug_assert_eq!(lambda, map.lambda);
        let (q1, v1) = map.apply(q, v, c);
        let a_max = (lambda * v + c).abs().max((lambda * v1 + c).abs());
        let margin = self.saturation_speed() + 2.0 * h * a_max;
        let ok =
            sgn(v1) == sign && v.abs() > margin && v1.abs() > margin && a_max < ACCELERATION_LIMIT;
        ok.then_some((q1, v1))
    }

    fn rk4_step(&self, q: f64, v: f64, force: f64, h: f64) -> (f64, f64) {
        let a1 = self.acceleration(v, force);
        let (q2, v2) = (v + 0.5 * h * a1, self.acceleration(v + 0.5 * h * a1, force));
        let (q3, v3) = (v + 0.5 * h * v2, self.acceleration(v + 0.5 * h * v2, force));
        let (q4, v4) = (v + h * v3, self.acceleration(v + h * v3, force));
        (
            q + h / 6.0 * (v + 2.0 * q2 + 2.0 * q3 + q4),
            v + h / 6.0 * (a1 + 2.0 * v2 + 2.0 * v3 + v4),
        )
    }
}

/// tanh(x), skipping the call where it is exactly ±1 in double precision
/// (1 − tanh x < 2e−17 below half an ulp of 1 for |x| ≥ 19.1).
fn smooth_sign(x: f64) -> f64 {
    if x >= 19.1 {
        1.0
    } else if x <= -19.1 {
        -1.0
    } else {
        x.tanh()
    }
}

/// The EMPS-like reference of ALGORITHMS.md §3.2: four positive moves with plateau speeds
/// v₁, 2v₁, 3v₁, v₁ (v₁ = 0.0415 m/s, acceleration ±0.83 m/s²), then the four mirrored
/// negative moves, one zero-acceleration sample between moves; `laps` laps, from q = 0 at
/// rest. 6256 samples per lap at 1 kHz.
pub fn trapezoid_reference(ts: f64, laps: usize) -> Vec<f64> {
    const A0: f64 = 0.83;
    const MOVES: [(usize, f64); 4] = [(1, 0.351), (2, 0.687), (3, 1.035), (1, 0.351)];
    let samples = |seconds: f64| (seconds / ts).round() as usize;
    let mut accel = Vec::new();
    for _ in 0..laps {
        for direction in [1.0, -1.0] {
            for (level, plateau) in MOVES {
                let ramp = samples(0.050 * level as f64);
                accel.extend(std::iter::repeat_n(direction * A0, ramp));
                accel.extend(std::iter::repeat_n(0.0, samples(plateau)));
                accel.extend(std::iter::repeat_n(-direction * A0, ramp));
                accel.push(0.0);
            }
        }
    }
    let (mut q, mut v) = (0.0, 0.0);
    accel
        .iter()
        .map(|a| {
            v += a * ts;
            q += v * ts;
            q
        })
        .collect()
}

crate::choice_enum! {
    /// Named synthetic noise settings (ALGORITHMS.md §3.2 and "Read this first", item 4).
    pub enum NoisePreset {
        /// Exact position, no disturbance.
        None = "none",
        /// The benchmark file's encoder step, 5e-8 m; no force disturbance.
        Emps = "emps",
        /// The paper's effects: 5e-6 m encoder step, AR(1) force disturbance, 2 N std, pole 0.95.
        Paper = "paper",
        /// 5e-6 m encoder step, white force disturbance of 10 N std per sample.
        White = "white",
    }
}

impl NoisePreset {
    /// Encoder step, m.
    pub fn encoder_step(self) -> Option<f64> {
        match self {
            NoisePreset::None => None,
            NoisePreset::Emps => Some(5e-8),
            NoisePreset::Paper | NoisePreset::White => Some(5e-6),
        }
    }

    /// One-line description, for help texts and data-set headers.
    pub fn describe(self) -> &'static str {
        match self {
            NoisePreset::None => "exact position, no force disturbance",
            NoisePreset::Emps => "encoder step 5e-8 m (the benchmark file's), no force disturbance",
            NoisePreset::Paper => {
                "encoder step 5e-6 m, AR(1) force disturbance 2 N std with pole 0.95"
            }
            NoisePreset::White => "encoder step 5e-6 m, white force disturbance 10 N std",
        }
    }

    /// The force disturbance series for `n` samples, seeded.
    pub fn disturbance(self, n: usize, seed: u64) -> Option<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut normal = move || -> f64 { StandardNormal.sample(&mut rng) };
        match self {
            NoisePreset::None | NoisePreset::Emps => None,
            NoisePreset::White => Some((0..n).map(|_| 10.0 * normal()).collect()),
            NoisePreset::Paper => {
                let (sd, pole) = (2.0, 0.95_f64);
                let innovation = sd * (1.0 - pole * pole).sqrt();
                let mut d = sd * normal();
                Some(
                    (0..n)
                        .map(|_| {
                            let now = d;
                            d = pole * d + innovation * normal();
                            now
                        })
                        .collect(),
                )
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The closed-form saturated periods agree with plain RK4 sub-steps.
    #[test]
    fn saturated_map_equals_rk4_substeps() {
        let model = ModelSpec::new(Friction::Symmetric, true).unwrap();
        let plant = Plant::new(&model, &[95.1, 203.5, 20.4, -3.2], 1e-4);
        let h = 1e-4;
        let (lambda, _) = plant.linear_form(1.0, 0.0);
        let map = SaturatedMap::new(lambda, h, 10);
        let (q0, v0, force) = (0.1, 0.05, 35.0);
        let (_, c) = plant.linear_form(1.0, force);
        let (qm, vm) = map.apply(q0, v0, c);
        let (mut q, mut v) = (q0, v0);
        for _ in 0..10 {
            (q, v) = plant.rk4_step(q, v, force, h);
        }
        assert!(
            (qm - q).abs() < 1e-15 && (vm - v).abs() < 1e-15,
            "{qm} {q} {vm} {v}"
        );
    }

    #[test]
    fn smooth_sign_equals_tanh_everywhere() {
        for i in -4000..=4000 {
            let x = i as f64 * 0.01;
            assert_eq!(smooth_sign(x), x.tanh(), "x = {x}");
        }
    }
}
