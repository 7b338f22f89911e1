//! Excitation trajectories for robot identification: a finite Fourier series per joint
//! (Swevers, Ganseman, Tükel, De Schutter & Van Brussel, IEEE T-RA 1997).
//!
//! q_j(t) = q0_j + Σₗ (a_jl/(ω l)) sin(ω l t) − (b_jl/(ω l)) (cos(ω l t) − 1), l = 1…L: a
//! periodic motion whose harmonics excite the inertial, Coriolis and friction terms at once.
//! The coefficients are drawn from a seed, the velocity made zero at the start (Σₗ a_jl = 0)
//! and the series scaled so that each joint stays inside the middle 80 % of its limits and
//! under the speed asked.

use std::f64::consts::TAU;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};

use super::chain::Chain;

/// The numbers of a Fourier excitation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourierExcitation {
    /// The fundamental frequency, Hz (the motion's period is its inverse).
    pub frequency: f64,
    /// The number of harmonics L.
    pub harmonics: usize,
    /// The largest joint speed, in the joint's unit per second.
    pub max_speed: f64,
    pub seed: u64,
}

impl Default for FourierExcitation {
    fn default() -> Self {
        FourierExcitation {
            frequency: 0.1,
            harmonics: 5,
            max_speed: 1.5,
            seed: 1,
        }
    }
}

/// One joint's series: centre, and the sine and cosine coefficients per harmonic.
#[derive(Debug, Clone, PartialEq)]
struct JointSeries {
    centre: f64,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl JointSeries {
    fn position(&self, omega: f64, t: f64) -> f64 {
        let mut q = self.centre;
        for (l, (a, b)) in self.a.iter().zip(&self.b).enumerate() {
            let w = omega * (l + 1) as f64;
            q += a / w * (w * t).sin() - b / w * ((w * t).cos() - 1.0);
        }
        q
    }

    fn velocity(&self, omega: f64, t: f64) -> f64 {
        let mut v = 0.0;
        for (l, (a, b)) in self.a.iter().zip(&self.b).enumerate() {
            let w = omega * (l + 1) as f64;
            v += a * (w * t).cos() + b * (w * t).sin();
        }
        v
    }

    fn scaled(&self, s: f64) -> JointSeries {
        JointSeries {
            centre: self.centre,
            a: self.a.iter().map(|a| a * s).collect(),
            b: self.b.iter().map(|b| b * s).collect(),
        }
    }
}

/// The reference of every moving joint, `samples` samples at `ts` (one series per joint).
pub fn fourier_reference(
    chain: &Chain,
    excitation: &FourierExcitation,
    ts: f64,
    samples: usize,
) -> Vec<Vec<f64>> {
    let omega = TAU * excitation.frequency;
    let mut rng = ChaCha8Rng::seed_from_u64(excitation.seed);
    let unit = Uniform::new(-1.0, 1.0).expect("a valid interval");
    chain
        .joints
        .iter()
        .map(|joint| {
            let (lo, hi) = joint.sampling_range();
            let mut a: Vec<f64> = (0..excitation.harmonics)
                .map(|_| unit.sample(&mut rng))
                .collect();
            let mean = a.iter().sum::<f64>() / a.len().max(1) as f64;
            a.iter_mut().for_each(|x| *x -= mean);
            let b = (0..excitation.harmonics)
                .map(|_| unit.sample(&mut rng))
                .collect();
            let series = JointSeries {
                centre: (lo + hi) / 2.0,
                a,
                b,
            };
            let series = fit_inside(
                &series,
                omega,
                0.4 * (hi - lo),
                excitation.max_speed,
                excitation.frequency,
            );
            (0..samples)
                .map(|k| series.position(omega, k as f64 * ts))
                .collect()
        })
        .collect()
}

/// The series scaled so that over one period it stays within `half_range` of its centre
/// and under `max_speed`.
fn fit_inside(
    series: &JointSeries,
    omega: f64,
    half_range: f64,
    max_speed: f64,
    frequency: f64,
) -> JointSeries {
    let points = 2000;
    let period = 1.0 / frequency;
    let (mut deviation, mut speed) = (0.0_f64, 0.0_f64);
    for k in 0..points {
        let t = period * k as f64 / points as f64;
        deviation = deviation.max((series.position(omega, t) - series.centre).abs());
        speed = speed.max(series.velocity(omega, t).abs());
    }
    let scale = (half_range / deviation.max(1e-300)).min(max_speed / speed.max(1e-300));
    series.scaled(scale)
}
