//! Excitation trajectories for robot identification: a finite Fourier series per joint
//! (Swevers, Ganseman, Tükel, De Schutter & Van Brussel, IEEE T-RA 1997), or per-joint
//! trapezoid moves with dwell between them ([`TrapezoidExcitation`]).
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

/// One joint's series: centre, and the sine and cosine coefficients per harmonic (a_l and
/// b_l in the joint's unit per second: the velocity is Σₗ a_l cos(ω l t) + b_l sin(ω l t)).
#[derive(Debug, Clone, PartialEq)]
pub struct JointSeries {
    pub centre: f64,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

impl JointSeries {
    /// The position at `t` of the series of fundamental `omega` (rad/s).
    pub fn position(&self, omega: f64, t: f64) -> f64 {
        let mut q = self.centre;
        for (l, (a, b)) in self.a.iter().zip(&self.b).enumerate() {
            let w = omega * (l + 1) as f64;
            q += a / w * (w * t).sin() - b / w * ((w * t).cos() - 1.0);
        }
        q
    }

    pub fn velocity(&self, omega: f64, t: f64) -> f64 {
        let mut v = 0.0;
        for (l, (a, b)) in self.a.iter().zip(&self.b).enumerate() {
            let w = omega * (l + 1) as f64;
            v += a * (w * t).cos() + b * (w * t).sin();
        }
        v
    }

    pub fn acceleration(&self, omega: f64, t: f64) -> f64 {
        let mut v = 0.0;
        for (l, (a, b)) in self.a.iter().zip(&self.b).enumerate() {
            let w = omega * (l + 1) as f64;
            v += w * (b * (w * t).cos() - a * (w * t).sin());
        }
        v
    }

    /// The series with every coefficient times `s` (the centre kept).
    pub fn scaled(&self, s: f64) -> JointSeries {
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

/// The numbers of a trapezoid excitation: each joint moves, on its own, from rest to rest
/// between targets drawn from a seed inside the middle 80 % of its range, each move at its
/// own cruise speed (a uniform share 0.3–1 of the top speed, so that friction is seen at
/// many speeds) with a trapezoidal velocity profile, and dwells between moves (the regime
/// of a bench with pauses, where Coulomb friction and sticking show).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrapezoidExcitation {
    /// The top cruise speed, in the joint's unit per second (at most half the joint's
    /// range per second).
    pub max_speed: f64,
    /// The acceleration of every move, in the joint's unit per second².
    pub acceleration: f64,
    /// The rest between moves, s.
    pub dwell: f64,
    pub seed: u64,
}

impl Default for TrapezoidExcitation {
    fn default() -> Self {
        TrapezoidExcitation {
            max_speed: 1.5,
            acceleration: 6.0,
            dwell: 0.25,
            seed: 1,
        }
    }
}

/// One rest-to-rest move: where it starts, how far it goes, its cruise speed and
/// acceleration, and when it starts.
#[derive(Debug, Clone, Copy)]
struct Move {
    from: f64,
    distance: f64,
    speed: f64,
    acceleration: f64,
    start: f64,
}

impl Move {
    /// The move's length in time (a triangle when the distance is too short to cruise).
    fn duration(&self) -> f64 {
        let d = self.distance.abs();
        let v = self.speed.min((d * self.acceleration).sqrt());
        if v > 0.0 {
            v / self.acceleration + d / v
        } else {
            0.0
        }
    }

    /// The position `t` seconds after the move's start (clamped to its ends).
    fn position(&self, t: f64) -> f64 {
        let (d, a) = (self.distance.abs(), self.acceleration);
        let v = self.speed.min((d * a).sqrt());
        let t_acc = v / a;
        let total = self.duration();
        let t = t.clamp(0.0, total);
        let travelled = if t < t_acc {
            0.5 * a * t * t
        } else if t < total - t_acc {
            0.5 * a * t_acc * t_acc + v * (t - t_acc)
        } else {
            let left = total - t;
            d - 0.5 * a * left * left
        };
        self.from + self.distance.signum() * travelled
    }
}

/// The reference of every moving joint under trapezoid moves, `samples` samples at `ts`.
pub fn trapezoid_reference(
    chain: &Chain,
    excitation: &TrapezoidExcitation,
    ts: f64,
    samples: usize,
) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(excitation.seed);
    let duration = ts * samples as f64;
    chain
        .joints
        .iter()
        .map(|joint| {
            let (lo, hi) = joint.sampling_range();
            let moves = joint_moves(excitation, (lo, hi), duration, &mut rng);
            let mut at = 0;
            (0..samples)
                .map(|k| {
                    let t = k as f64 * ts;
                    while at + 1 < moves.len() && moves[at + 1].start <= t {
                        at += 1;
                    }
                    moves[at].position(t - moves[at].start)
                })
                .collect()
        })
        .collect()
}

/// A joint's moves over `duration`, from the centre of its range.
fn joint_moves(
    excitation: &TrapezoidExcitation,
    (lo, hi): (f64, f64),
    duration: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Move> {
    let (centre, half) = ((lo + hi) / 2.0, 0.4 * (hi - lo));
    let top = excitation.max_speed.min(0.5 * (hi - lo));
    let share = Uniform::new(0.3, 1.0).expect("a valid interval");
    let unit = Uniform::new(-1.0, 1.0).expect("a valid interval");
    let mut moves = Vec::new();
    let (mut position, mut start) = (centre, excitation.dwell);
    while start < duration {
        // A target at least a fifth of the range away, so that every move reaches speed.
        let target = loop {
            let candidate = centre + half * unit.sample(rng);
            if (candidate - position).abs() >= 0.2 * (hi - lo) {
                break candidate;
            }
        };
        let m = Move {
            from: position,
            distance: target - position,
            speed: top * share.sample(rng),
            acceleration: excitation.acceleration,
            start,
        };
        start += m.duration() + excitation.dwell;
        position = target;
        moves.push(m);
    }
    if moves.is_empty() {
        moves.push(Move {
            from: centre,
            distance: 0.0,
            speed: 0.0,
            acceleration: excitation.acceleration,
            start: 0.0,
        });
    }
    moves
}

/// An excitation of every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Excitation {
    Fourier(FourierExcitation),
    Trapezoid(TrapezoidExcitation),
}

impl Excitation {
    /// The reference of every moving joint, `samples` samples at `ts`.
    pub fn reference(&self, chain: &Chain, ts: f64, samples: usize) -> Vec<Vec<f64>> {
        match self {
            Excitation::Fourier(f) => fourier_reference(chain, f, ts, samples),
            Excitation::Trapezoid(t) => trapezoid_reference(chain, t, ts, samples),
        }
    }

    /// What it is, for a file's header and a report.
    pub fn describe(&self) -> String {
        match self {
            Excitation::Fourier(f) => format!(
                "Fourier excitation {} Hz, {} harmonics, top speed {}, seed {}",
                f.frequency, f.harmonics, f.max_speed, f.seed
            ),
            Excitation::Trapezoid(t) => format!(
                "trapezoid excitation, top speed {}, acceleration {}, dwell {} s, seed {}",
                t.max_speed, t.acceleration, t.dwell, t.seed
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::urdf::chain_from_urdf_text;

    /// Trapezoid moves stay inside the middle 80 % of each joint's range, under the top
    /// speed, rest between moves, and every joint moves over at least half its range.
    #[test]
    fn trapezoid_moves_stay_inside_and_rest_between_moves() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/robots/planar_2r.urdf"
        ))
        .unwrap();
        let chain = chain_from_urdf_text(&text, nalgebra::Vector3::new(0.0, 0.0, -9.81)).unwrap();
        let excitation = TrapezoidExcitation::default();
        let ts = 1e-3;
        let reference = trapezoid_reference(&chain, &excitation, ts, 20_000);
        for (joint, q) in chain.joints.iter().zip(&reference) {
            let (lo, hi) = joint.sampling_range();
            let (centre, half) = ((lo + hi) / 2.0, 0.4 * (hi - lo));
            assert!(q.iter().all(|x| (x - centre).abs() <= half + 1e-12));
            let speeds: Vec<f64> = q.windows(2).map(|w| (w[1] - w[0]) / ts).collect();
            let top = speeds.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(top <= excitation.max_speed + 1e-9, "{top}");
            let resting = speeds.iter().filter(|v| v.abs() < 1e-12).count();
            assert!(
                resting >= 1_000,
                "{resting} samples at rest: fewer than four dwells"
            );
            let span = q.iter().cloned().fold(f64::MIN, f64::max)
                - q.iter().cloned().fold(f64::MAX, f64::min);
            assert!(span > half, "{span}");
        }
    }
}
