//! Synthetic experiments: the closed loop of [`simulation`](crate::simulation) driven by a
//! reference, with a named noise preset and a seed, written as a data set that
//! [`crate::dataset::Dataset`] reads back. A data set always says how it was made:
//! the CSV header comments carry the command, the seed, the noise and the truth.
//!
//! `reference` generates the trapezoid reference, `noise` the named noise presets.

use std::fmt::Write as _;

use crate::dataset::{Dataset, FileScalars};
use crate::error::Result;
use crate::model::Model;
use crate::simulation::{Controller, Integration, Measurement, SimOutput, simulate_closed_loop};

mod noise;
mod reference;

pub use noise::{Ar1, Noise, NoisePreset, PAPER_AR1, Ripple};
pub use reference::{
    DEFAULT_LAPS, EMPS_TS, LADDER_SPEEDS, LAP_SAMPLES, ReferenceShape, speed_ladder_reference,
    trapezoid_reference,
};

/// A fully specified synthetic experiment.
#[derive(Debug, Clone)]
pub struct Experiment {
    pub reference: Vec<f64>,
    pub ts: f64,
    pub controller: Controller,
    pub model: Model,
    pub theta: Vec<f64>,
    pub noise: Noise,
    pub seed: u64,
    pub integration: Integration,
    pub extra_volts: Option<Vec<f64>>,
    /// Initial position and velocity (None: at rest at the first reference sample).
    pub start: Option<(f64, f64)>,
}

impl Experiment {
    /// Runs the closed loop with the experiment's noise.
    pub fn run(&self) -> Result<SimOutput> {
        let n = self.reference.len();
        let disturbance = self.noise.disturbance(n, self.seed);
        let position_noise = self.noise.position_noise(n, self.seed);
        let measurement = Measurement {
            encoder_step: self.noise.encoder_step,
            disturbance: disturbance.as_deref(),
            position_noise: position_noise.as_deref(),
            ripple: self.noise.ripple.map(|r| (r.amplitude, r.period)),
            extra_volts: self.extra_volts.as_deref(),
            start: self.start,
            states_only: false,
        };
        simulate_closed_loop(
            &self.reference,
            self.ts,
            &self.controller,
            &self.model,
            &self.theta,
            &self.integration,
            &measurement,
        )
    }

    /// The run as a data set (t, qm, qg, vir, and the controller scalars), without a file.
    pub fn dataset(&self, run: &SimOutput, source: &str) -> Dataset {
        let n = self.reference.len();
        Dataset {
            source: source.to_string(),
            t: (0..n).map(|k| k as f64 * self.ts).collect(),
            qm: run.qm.clone(),
            qg: self.reference.clone(),
            vir: run.nu.clone(),
            pulses: self.extra_volts.clone(),
            scalars: FileScalars {
                kp: Some(self.controller.kp),
                kv: Some(self.controller.kv),
                gtau: Some(self.controller.gtau),
            },
            ts: self.ts,
            ts_jitter: 0.0,
        }
    }

    /// CSV text: header comments (how it was made), then `t,qm,qg,vir[,pulses_N][,q,qd,qdd]`.
    pub fn to_csv(&self, run: &SimOutput, command: &str, states: bool) -> String {
        let mut out = String::with_capacity(self.reference.len() * 80);
        let truth: Vec<String> = self
            .model
            .names()
            .iter()
            .zip(&self.theta)
            .map(|(n, v)| format!("{n} = {v}"))
            .collect();
        let _ = writeln!(out, "# idim simulate: synthetic closed-loop experiment");
        let _ = writeln!(out, "# command = {command}");
        let _ = writeln!(out, "# truth = {}", truth.join(", "));
        let _ = writeln!(out, "# friction = {:?}", self.model.friction());
        if !self.model.is_classic() {
            let _ = writeln!(out, "# model = {}", self.model.text());
        }
        let _ = writeln!(out, "# noise = {}: {}", self.noise, self.noise.describe());
        let _ = writeln!(out, "# seed = {}", self.seed);
        let _ = writeln!(out, "# delay = {}", self.controller.delay);
        let _ = writeln!(out, "# plant = {}", plant_description(&self.integration));
        let _ = writeln!(out, "# kp = {}", self.controller.kp);
        let _ = writeln!(out, "# kv = {}", self.controller.kv);
        let _ = writeln!(out, "# gtau = {}", self.controller.gtau);
        // The experiment's extra input (the pulses) is written as the benchmark's file has
        // it, so that an identification subtracts it and simulates it as the bench did.
        let pulses = self.extra_volts.as_deref();
        out.push_str("t,qm,qg,vir");
        if pulses.is_some() {
            out.push_str(",pulses_N");
        }
        out.push_str(if states { ",q,qd,qdd\n" } else { "\n" });
        for k in 0..self.reference.len() {
            let t = k as f64 * self.ts;
            let _ = write!(out, "{t},{},{},{}", run.qm[k], self.reference[k], run.nu[k]);
            if let Some(p) = pulses {
                let _ = write!(out, ",{}", p[k]);
            }
            if states {
                let _ = write!(out, ",{},{},{}", run.q[k], run.qd[k], run.qdd[k]);
            }
            out.push('\n');
        }
        out
    }
}

/// ‖a − b‖/‖a‖ in percent.
pub fn relative_error_pct(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let den: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    100.0 * num / den
}

/// The plant's Coulomb law, for data-set headers and reports.
pub fn plant_description(integration: &Integration) -> String {
    if integration.is_exact() {
        format!(
            "exact Coulomb friction with sticking (static friction {} x Fc), closed form between reversals",
            integration.static_ratio
        )
    } else {
        format!(
            "smooth Coulomb friction tanh(qd/{}), RK4 with {} sub-steps",
            integration.coulomb_eps, integration.substeps
        )
    }
}
