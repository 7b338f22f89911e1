//! Named synthetic noise settings: the encoder step and the force disturbance of a
//! synthetic experiment.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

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
