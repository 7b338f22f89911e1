//! The generated reference trajectories of synthetic experiments: the EMPS-like trapezoid,
//! and a ladder of speeds that excites what the trapezoid's three speeds do not (Stribeck
//! friction at low speed, quadratic friction against viscous).

/// Sampling period of the EMPS benchmark and of generated experiments, s.
pub const EMPS_TS: f64 = 1e-3;
/// Samples of one lap of [`trapezoid_reference`] at 1 kHz.
pub const LAP_SAMPLES: usize = 6256;
/// Laps of a default experiment (25.024 s at 1 kHz, as DATA_EMPS).
pub const DEFAULT_LAPS: usize = 4;

/// Which generated reference an experiment follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReferenceShape {
    /// [`trapezoid_reference`].
    #[default]
    Trapezoid,
    /// [`speed_ladder_reference`].
    Speeds,
}

impl ReferenceShape {
    /// The reference of `laps` laps sampled every `ts`.
    pub fn reference(self, ts: f64, laps: usize) -> Vec<f64> {
        match self {
            ReferenceShape::Trapezoid => trapezoid_reference(ts, laps),
            ReferenceShape::Speeds => speed_ladder_reference(ts, laps),
        }
    }

    /// The laps of a default experiment: about 25 s either way (the ladder's lap is 10.5 s).
    pub fn default_laps(self) -> usize {
        match self {
            ReferenceShape::Trapezoid => DEFAULT_LAPS,
            ReferenceShape::Speeds => 2,
        }
    }

    /// True for the trapezoid (the default, left out of written configurations).
    pub fn is_trapezoid(&self) -> bool {
        *self == ReferenceShape::Trapezoid
    }
}

/// The EMPS-like reference of docs/method.md §3.2: four positive moves with plateau speeds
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
    integrate_acceleration(&accel, ts)
}

/// The position of an acceleration profile from rest at 0 (semi-implicit Euler, as the
/// EMPS reference was made).
fn integrate_acceleration(accel: &[f64], ts: f64) -> Vec<f64> {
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

/// Plateau speeds of [`speed_ladder_reference`], m/s: doubling from 2 mm/s to 0.2 m/s.
pub const LADDER_SPEEDS: [f64; 8] = [0.002, 0.004, 0.008, 0.016, 0.032, 0.064, 0.128, 0.2];

/// A ladder of speeds: for each of [`LADDER_SPEEDS`] a move out at that plateau speed and a
/// move back, ramps at ±0.83 m/s² (the trapezoid's), plateaus of 0.5 s, and 0.1 s at rest
/// after each move; `laps` laps, from q = 0 at rest. Every lap ends where it started.
pub fn speed_ladder_reference(ts: f64, laps: usize) -> Vec<f64> {
    const A0: f64 = 0.83;
    let samples = |seconds: f64| (seconds / ts).round() as usize;
    let mut accel = Vec::new();
    for _ in 0..laps {
        for v in LADDER_SPEEDS {
            for direction in [1.0, -1.0] {
                let ramp = samples(v / A0).max(1);
                let a = direction * v / (ramp as f64 * ts);
                accel.extend(std::iter::repeat_n(a, ramp));
                accel.extend(std::iter::repeat_n(0.0, samples(0.5)));
                accel.extend(std::iter::repeat_n(-a, ramp));
                accel.extend(std::iter::repeat_n(0.0, samples(0.1)));
            }
        }
    }
    integrate_acceleration(&accel, ts)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ladder_reaches_each_speed_and_comes_back() {
        let r = speed_ladder_reference(EMPS_TS, 1);
        assert!(r.last().unwrap().abs() < 1e-9, "{}", r.last().unwrap());
        let top = r
            .windows(2)
            .map(|w| (w[1] - w[0]) / EMPS_TS)
            .fold(0.0f64, |a, v| a.max(v.abs()));
        assert!((top - 0.2).abs() < 1e-9, "{top}");
        // The longest move: 0.2 m/s over its 0.5 s plateau and a ramp of 0.24 s.
        assert!(r.iter().all(|q| (-1e-9..0.15).contains(q)));
    }

    #[test]
    fn a_lap_has_the_named_length_and_ends_where_it_started() {
        let lap = trapezoid_reference(EMPS_TS, 1);
        assert_eq!(lap.len(), LAP_SAMPLES);
        assert!(lap.last().unwrap().abs() < 1e-9, "{}", lap.last().unwrap());
        assert_eq!(
            trapezoid_reference(EMPS_TS, DEFAULT_LAPS).len(),
            DEFAULT_LAPS * LAP_SAMPLES
        );
    }
}
