//! The generated reference trajectory of synthetic experiments: the EMPS-like trapezoid.

/// Sampling period of the EMPS benchmark and of generated experiments, s.
pub const EMPS_TS: f64 = 1e-3;
/// Samples of one lap of [`trapezoid_reference`] at 1 kHz.
pub const LAP_SAMPLES: usize = 6256;
/// Laps of a default experiment (25.024 s at 1 kHz, as DATA_EMPS).
pub const DEFAULT_LAPS: usize = 4;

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

#[cfg(test)]
mod tests {
    use super::*;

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
