//! What the regression's own derivatives do to an instrumental estimate, measured on the
//! record's noise-free twin.
//!
//! The derivatives of a measured position fall short of the true ones near the decimate
//! band's edge: the second difference's gain sinc²(ωT/2) is 0.53 % low at 40 Hz and 4.6 %
//! at 120 Hz at 1 kHz, and a smoother or a Butterworth filter adds its own roll-off. AIV's
//! noise model is a high-pass where the residual is slow, so it weighs the rows near the
//! band's edge most, and on a record with acceleration steps (a saturated start, force
//! pulses) that biases its mass by several of its σ while the model is right
//! (docs/validation.md, "The warnings' precision"). No σ shows that: it is the estimator's
//! bias on this trajectory, not noise.
//!
//! The twin shows it. The closed loop is simulated at the estimate without noise, its
//! position goes through the same derivatives (the IRW smoother at the NVRs it chose on the
//! data, or the same Butterworth filter), decimation, rows and noise-model prefilter, and is
//! solved with the same instruments (the regressor of that run's true states). On the twin
//! the estimate should come back; what it comes back as, minus the estimate, is the bias the
//! derivatives give. It is one simulation and one solve, against an iteration's each.

use nalgebra::DVector;

use super::instruments::decimated_regressor;
use super::stepper::{Regression, solved_filtered_rows};
use crate::error::Result;

/// A position's derivatives as a regression takes them, at the full rate: the position at
/// their instant, the velocity and the acceleration.
pub type Motion = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The bias, per parameter, that the derivatives `derivatives` (of a measured position)
/// give the instrumental estimate `theta` of `reg` with the noise model `d` (of `order`; 0:
/// none): the estimate on the noise-free twin minus `theta`. None when the twin cannot be
/// simulated or solved (a diverging loop, a singular system).
pub fn derivative_bias(
    reg: &Regression,
    theta: &[f64],
    (d, order): (&[f64], usize),
    derivatives: &dyn Fn(&[f64]) -> Result<Motion>,
) -> Option<Vec<f64>> {
    let sim = &reg.simulator;
    let run = sim.simulate(theta).ok()?;
    let (q, qd, qdd) = derivatives(&run.qm).ok()?;
    let w = decimated_regressor(
        &sim.model,
        (&q, &qd, &qdd),
        sim.border,
        &sim.decimator,
        (sim.coulomb_column, sim.ts),
    )
    .ok()?;
    let y = sim.force_of(&run).ok()?;
    let z = sim.regressor_of(&run).ok()?;
    let (zf, wf, yf, _) = solved_filtered_rows((&w, &y, z), (d, order), reg.kept_mask());
    let zt = zf.transpose();
    let twin: DVector<f64> = (&zt * &wf).lu().solve(&(&zt * &yf))?;
    let bias: Vec<f64> = twin.iter().zip(theta).map(|(t, th)| t - th).collect();
    bias.iter().all(|b| b.is_finite()).then_some(bias)
}
