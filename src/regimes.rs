//! The Monte Carlo over regimes: one identification settings pair (good, poor) tried on
//! every kind of data a bench produces, so that a default is chosen on all of them and
//! not on the one the simulator makes by default.
//!
//! A regime is an encoder step (the benchmark's 5e-8 m or a coarse 5e-6 m) × a force
//! disturbance (none, or the paper's AR(1), 2 N std with pole 0.95) × the plant's Coulomb
//! friction (the smooth tanh idim's instruments use, or the exact sign with sticking). Each
//! regime is an ordinary [`McConfig`] run with the same seeds, so its cells are the
//! statistics `idim montecarlo` gives for that noise and plant.

use serde::Serialize;

use crate::error::Result;
use crate::montecarlo::{McConfig, McSummary, summarise};
use crate::simulation::Integration;
use crate::synthetic::{Noise, PAPER_AR1, plant_description};

/// The encoder steps of the matrix, m.
pub const ENCODER_STEPS: [f64; 2] = [5e-8, 5e-6];

/// One kind of data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Regime {
    /// Encoder step, m.
    pub encoder_step: f64,
    /// True with the AR(1) force disturbance.
    pub disturbance: bool,
    /// True with the exact, sticking Coulomb friction.
    pub exact_friction: bool,
}

impl Regime {
    /// The noise of this regime.
    pub fn noise(&self) -> Noise {
        Noise {
            encoder_step: Some(self.encoder_step),
            force_ar1: self.disturbance.then_some(PAPER_AR1),
            ..Noise::default()
        }
    }

    /// The plant of this regime.
    pub fn plant(&self) -> Integration {
        if self.exact_friction {
            Integration::exact(1.0)
        } else {
            Integration::default()
        }
    }

    /// A short name: `5e-8 ar1 exact`.
    pub fn name(&self) -> String {
        format!(
            "{:e} {} {}",
            self.encoder_step,
            if self.disturbance { "ar1" } else { "none" },
            if self.exact_friction {
                "exact"
            } else {
                "smooth"
            }
        )
    }
}

/// The eight regimes, fine encoder first.
pub fn regime_matrix() -> Vec<Regime> {
    let mut out = Vec::new();
    for encoder_step in ENCODER_STEPS {
        for disturbance in [false, true] {
            for exact_friction in [false, true] {
                out.push(Regime {
                    encoder_step,
                    disturbance,
                    exact_friction,
                });
            }
        }
    }
    out
}

/// The Monte Carlo of one regime.
#[derive(Debug, Clone, Serialize)]
pub struct RegimeResult {
    pub regime: Regime,
    pub name: String,
    pub noise: Noise,
    pub plant: String,
    pub summary: McSummary,
}

/// Runs `base` (its model, truth, controller and settings) in every regime of `regimes`
/// with seeds `first..first + runs`; `progress` is told (regime index, runs done).
pub fn run_regimes(
    base: &McConfig,
    regimes: &[Regime],
    first: u64,
    runs: usize,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<RegimeResult>> {
    regimes
        .iter()
        .enumerate()
        .map(|(i, regime)| {
            let config = McConfig {
                noise: regime.noise(),
                plant: regime.plant(),
                ..base.clone()
            };
            let records = config.run(first, runs, threads, &|done| progress(i, done))?;
            Ok(RegimeResult {
                regime: *regime,
                name: regime.name(),
                noise: config.noise,
                plant: plant_description(&config.plant),
                summary: summarise(&config, &records)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_matrix_has_every_combination_once() {
        let m = regime_matrix();
        assert_eq!(m.len(), 8);
        for (i, a) in m.iter().enumerate() {
            for b in &m[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert_eq!(m[3].name(), "5e-8 ar1 exact");
        assert_eq!(m[3].noise().to_string(), "real");
        assert_eq!(m[6].noise().to_string(), "paper");
    }
}
