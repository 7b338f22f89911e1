//! Instruments of IDIM-IV: the regressor of a noise-free closed-loop simulation of the model
//! at the previous estimate, filtered exactly like the observation matrix [P eq. 9]
//! (docs/method.md §7.1, §5.7).

use nalgebra::{DMatrix, DVector};

use crate::error::Result;
use crate::model::{CoulombColumn, Model};
use crate::signal::{Decimator, diff_forward, trim};
use crate::simulation::{Controller, Integration, Measurement, SimOutput, simulate_closed_loop};
use crate::smoothing::SlopeAlignment;

/// Builds instrument matrices for a given parameter vector.
#[derive(Debug, Clone)]
pub struct InstrumentSimulator {
    /// Reference position at the full rate.
    pub reference: Vec<f64>,
    pub ts: f64,
    pub controller: Controller,
    pub model: Model,
    pub integration: Integration,
    /// Samples dropped at the start and at the end before decimation.
    pub border: (usize, usize),
    pub decimator: Decimator,
    /// Extra voltage of the experiment after the saturation (pulses), if any.
    pub extra_volts: Option<Vec<f64>>,
    /// The Coulomb column, formed as in the observation matrix.
    pub coulomb_column: CoulombColumn,
    /// Which instant or period the instruments' velocity and acceleration stand for, as the
    /// measured derivatives' (`aligned_states`).
    pub alignment: SlopeAlignment,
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
        self.run(theta, start, false)
    }

    /// The closed loop at `theta` from `start`; with `states_only` the output's measured
    /// position and drive voltage are left empty.
    fn run(
        &self,
        theta: &[f64],
        start: Option<(f64, f64)>,
        states_only: bool,
    ) -> Result<SimOutput> {
        let measurement = Measurement {
            extra_volts: self.extra_volts.as_deref(),
            start,
            states_only,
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

    /// Z = decimate_cols(trim(φ(q_s, q̇_s, q̈_s))) at `theta`.
    pub fn instruments(&self, theta: &[f64]) -> Result<Instruments> {
        let run = self.run(theta, None, true)?;
        Ok(Instruments {
            z: self.regressor_of(&run)?,
            mass_floored: run.mass_floored,
        })
    }

    /// The decimated regressor of a run's true states: the instruments of that run.
    pub fn regressor_of(&self, run: &SimOutput) -> Result<DMatrix<f64>> {
        let (qd, qdd) = aligned_states(run, self.ts, self.alignment);
        let q = aligned_position(&run.q, self.alignment);
        decimated_regressor(
            &self.model,
            (&q, &qd, &qdd),
            self.border,
            &self.decimator,
            (self.coulomb_column, self.ts),
        )
    }

    /// The decimated drive force gτ·ν of a run (its `nu`, which a states-only run lacks).
    pub fn force_of(&self, run: &SimOutput) -> Result<DVector<f64>> {
        let torque: Vec<f64> = run.nu.iter().map(|v| self.controller.gtau * v).collect();
        Ok(DVector::from_vec(self.decimator.apply(trim(
            &torque,
            self.border.0,
            self.border.1,
        ))?))
    }
}

/// The simulated velocity and acceleration aligned as the measured derivatives are:
/// `centred`, the state at the sample (and the acceleration right after its command);
/// `zoh` and `zoh4`, the means over [t_k, t_k+1), (q(k+1) − q(k))/Ts and (q̇(k+1) − q̇(k))/Ts;
/// `forward`, the zoh velocity and its forward difference. The last sample keeps its state.
pub fn aligned_states(run: &SimOutput, ts: f64, alignment: SlopeAlignment) -> (Vec<f64>, Vec<f64>) {
    aligned_derivatives(&run.q, &run.qd, &run.qdd, ts, alignment)
}

/// `aligned_states` of any simulated position, velocity and acceleration (one axis, or
/// one joint of a robot).
pub fn aligned_derivatives(
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    ts: f64,
    alignment: SlopeAlignment,
) -> (Vec<f64>, Vec<f64>) {
    if alignment == SlopeAlignment::Centred || q.len() < 2 {
        return (qd.to_vec(), qdd.to_vec());
    }
    let last = q.len() - 1;
    let mut v = diff_forward(q, ts);
    v[last] = qd[last];
    let mut a = if alignment.is_zoh() {
        diff_forward(qd, ts)
    } else {
        diff_forward(&v, ts)
    };
    a[last] = qdd[last];
    (v, a)
}

/// The position at the instant the velocity and acceleration stand for: the sample for
/// `centred`; the mean over [t_k, t_k+1), (q(k) + q(k+1))/2, for the others (the
/// last sample keeps its own). The position columns (ripple, spring, gravity) then see the
/// force's instant, not half a sample before it.
pub fn aligned_position(q: &[f64], alignment: SlopeAlignment) -> Vec<f64> {
    if alignment == SlopeAlignment::Centred || q.len() < 2 {
        return q.to_vec();
    }
    let mut out = Vec::with_capacity(q.len());
    out.extend(q.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    out.push(q[q.len() - 1]);
    out
}

/// The regressor φ(q, q̇, q̈) at the full rate, trimmed and decimated column by column;
/// the Coulomb columns are formed as `coulomb` (column, sampling period) says.
pub fn decimated_regressor(
    model: &Model,
    motion: (&[f64], &[f64], &[f64]),
    border: (usize, usize),
    decimator: &Decimator,
    coulomb: (CoulombColumn, f64),
) -> Result<DMatrix<f64>> {
    let columns = model.regressor_columns(motion, coulomb.0, coulomb.1);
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
