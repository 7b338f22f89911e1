//! Instruments of IDIM-IV: the regressor of a noise-free closed-loop simulation of the model
//! at the previous estimate, filtered exactly like the observation matrix [P eq. 9]
//! (ALGORITHMS.md §7.1, §5.7).

use nalgebra::DMatrix;

use crate::error::Result;
use crate::model::ModelSpec;
use crate::signal::{Decimator, trim};
use crate::simulation::{Controller, Integration, Measurement, SimOutput, simulate_closed_loop};

/// Builds instrument matrices for a given parameter vector.
#[derive(Debug, Clone)]
pub struct InstrumentSimulator {
    /// Reference position at the full rate.
    pub reference: Vec<f64>,
    pub ts: f64,
    pub controller: Controller,
    pub model: ModelSpec,
    pub integration: Integration,
    /// Samples dropped at the start and at the end before decimation.
    pub border: (usize, usize),
    pub decimator: Decimator,
    /// Extra voltage of the experiment after the saturation (pulses), if any.
    pub extra_volts: Option<Vec<f64>>,
}

/// A simulated instrument matrix and the run it came from.
#[derive(Debug, Clone)]
pub struct Instruments {
    pub z: DMatrix<f64>,
    pub mass_floored: bool,
}

impl InstrumentSimulator {
    /// Simulates the closed loop at `theta` (noise-free, exact position), from rest at the
    /// first reference sample: the instruments depend on the reference only.
    pub fn simulate(&self, theta: &[f64]) -> Result<SimOutput> {
        self.simulate_from(theta, None)
    }

    /// As [`InstrumentSimulator::simulate`] from a given initial position and velocity.
    pub fn simulate_from(&self, theta: &[f64], start: Option<(f64, f64)>) -> Result<SimOutput> {
        let measurement = Measurement {
            extra_volts: self.extra_volts.as_deref(),
            start,
            ..Measurement::default()
        };
        simulate_closed_loop(
            &self.reference,
            self.ts,
            &self.controller,
            &self.model,
            theta,
            &self.integration,
            &measurement,
        )
    }

    /// Z = decimate_cols(trim(φ(q̈_s, q̇_s))) at `theta`.
    pub fn instruments(&self, theta: &[f64]) -> Result<Instruments> {
        let run = self.simulate(theta)?;
        let z = decimated_regressor(&self.model, &run.qdd, &run.qd, self.border, &self.decimator)?;
        Ok(Instruments {
            z,
            mass_floored: run.mass_floored,
        })
    }
}

/// The regressor φ(q̈, q̇) at the full rate, trimmed and decimated column by column.
pub fn decimated_regressor(
    model: &ModelSpec,
    qdd: &[f64],
    qd: &[f64],
    border: (usize, usize),
    decimator: &Decimator,
) -> Result<DMatrix<f64>> {
    let columns = model.regressor_columns(qdd, qd);
    let trimmed: Vec<&[f64]> = columns
        .iter()
        .map(|c| trim(c, border.0, border.1))
        .collect();
    let decimated = decimator.apply_columns(&trimmed)?;
    let rows = decimated[0].len();
    Ok(DMatrix::from_fn(rows, decimated.len(), |i, j| {
        decimated[j][i]
    }))
}
