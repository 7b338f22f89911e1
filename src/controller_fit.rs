//! How well the declared controller explains the controller output the bench recorded.
//!
//! IV's instruments are simulated under the controller the settings declare; a law that is
//! not the bench's (another velocity estimate, an output delay) biases them without any
//! other sign. The recorded positions, reference and output show it directly: the declared
//! law applied to the recorded qm and qg should give the recorded vir, up to quantisation.
//! Each candidate law (velocity estimate × output delay) is scored by the rms of that
//! misfit, in volts, and the declared one is compared with the best.

use serde::Serialize;

use crate::result::Warning;
use crate::simulation::Controller;

/// How the controller estimates the velocity from the measured position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum VelocityEstimate {
    /// (q(k) − q(k−1)) / ts.
    OneStep,
    /// (q(k) − q(k−2)) / (2·ts): the EMPS law, the one idim simulates.
    TwoStep,
}

impl VelocityEstimate {
    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            VelocityEstimate::OneStep => "one-step",
            VelocityEstimate::TwoStep => "two-step",
        }
    }

    fn velocity(self, q: &[f64], k: usize, ts: f64) -> f64 {
        match self {
            VelocityEstimate::OneStep => (q[k] - q[k - 1]) / ts,
            VelocityEstimate::TwoStep => (q[k] - q[k - 2]) / (2.0 * ts),
        }
    }
}

/// One candidate law and how far its output is from the recorded one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LawFit {
    pub velocity: VelocityEstimate,
    /// Output delay, samples.
    pub delay: usize,
    /// rms of recorded output − the law's output on the recorded positions, V.
    pub rms_misfit: f64,
}

/// The declared law's fit, the best candidate's, and the recorded output's own rms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerFit {
    pub declared: LawFit,
    pub best: LawFit,
    /// rms of the recorded output, V (what a misfit is measured against).
    pub output_rms: f64,
    pub candidates: Vec<LawFit>,
}

/// Output delays tried, samples.
const DELAYS: [usize; 3] = [0, 1, 2];
/// The longest output delay the instrument simulation takes (the `delay` setting).
const MAX_SIMULATED_DELAY: usize = 1;

/// A declared law whose misfit is more than this many times the best's, and more than
/// [`MISFIT_SHARE`] of the output, is said not to be the bench's.
pub const MISFIT_RATIO: f64 = 2.0;
/// Share of the output's rms below which any misfit is quantisation and rounding.
pub const MISFIT_SHARE: f64 = 0.01;

/// The recorded signals a law is fitted to: measured position, reference, controller output
/// and, where the experiment added one to the output (the pulses of DATA_EMPS_PULSES), the
/// extra input the output includes.
#[derive(Debug, Clone, Copy)]
pub struct Recorded<'a> {
    pub qm: &'a [f64],
    pub qg: &'a [f64],
    pub vir: &'a [f64],
    pub extra: Option<&'a [f64]>,
}

/// The rms misfit of one law: the PD law of `controller`'s gains, saturated, with the
/// velocity estimate `velocity`, applied to the recorded `qm` and `qg`, its output `delay`
/// samples late (plus the extra input of that sample), against the recorded `vir`.
pub fn law_misfit(
    recorded: Recorded<'_>,
    ts: f64,
    controller: &Controller,
    velocity: VelocityEstimate,
    delay: usize,
) -> Option<f64> {
    let Recorded { qm, qg, vir, extra } = recorded;
    let n = qm.len().min(qg.len()).min(vir.len());
    let first = 2;
    if n <= first + delay {
        return None;
    }
    let squares: f64 = (first..n - delay)
        .map(|k| {
            let v = velocity.velocity(qm, k, ts);
            let u = (controller.kv * (controller.kp * (qg[k] - qm[k]) - v))
                .clamp(-controller.saturation, controller.saturation);
            let extra = extra.and_then(|e| e.get(k + delay)).copied().unwrap_or(0.0);
            (vir[k + delay] - extra - u).powi(2)
        })
        .sum();
    Some((squares / (n - delay - first) as f64).sqrt())
}

/// Every candidate law scored on the recorded signals; None on records too short.
pub fn controller_fit(
    signals: Recorded<'_>,
    ts: f64,
    controller: &Controller,
) -> Option<ControllerFit> {
    let mut candidates = Vec::new();
    for velocity in [VelocityEstimate::TwoStep, VelocityEstimate::OneStep] {
        for delay in DELAYS {
            let rms_misfit = law_misfit(signals, ts, controller, velocity, delay)?;
            candidates.push(LawFit {
                velocity,
                delay,
                rms_misfit,
            });
        }
    }
    let declared = *candidates
        .iter()
        .find(|c| c.velocity == VelocityEstimate::TwoStep && c.delay == controller.delay)?;
    let best = *candidates
        .iter()
        .min_by(|a, b| a.rms_misfit.total_cmp(&b.rms_misfit))?;
    let vir = signals.vir;
    let output_rms = (vir.iter().map(|v| v * v).sum::<f64>() / vir.len() as f64).sqrt();
    Some(ControllerFit {
        declared,
        best,
        output_rms,
        candidates,
    })
}

/// The warning of a declared law the recorded output contradicts, naming the law that fits.
pub fn controller_warnings(fit: &ControllerFit) -> Vec<Warning> {
    let (declared, best) = (fit.declared, fit.best);
    let misfit = declared.rms_misfit > MISFIT_RATIO * best.rms_misfit
        && declared.rms_misfit > MISFIT_SHARE * fit.output_rms;
    if !misfit {
        return vec![];
    }
    let what = if best.velocity == declared.velocity && best.delay <= MAX_SIMULATED_DELAY {
        format!("set --delay {}", best.delay)
    } else {
        format!(
            "the bench's law ({} velocity, delay {}) is not one idim's instrument \
             simulation offers yet: the IV and AIV instruments are those of another loop",
            best.velocity.name(),
            best.delay
        )
    };
    vec![Warning {
        code: "controller_misfit",
        message: format!(
            "the recorded controller output is {:.3} V rms from the declared PD law \
             ({} velocity, delay {}) on the recorded positions, and {:.3} V from the law \
             with {} velocity and delay {} (output {:.3} V rms): {what}",
            declared.rms_misfit,
            declared.velocity.name(),
            declared.delay,
            best.rms_misfit,
            best.velocity.name(),
            best.delay,
            fit.output_rms
        ),
    }]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn of<'a>(qm: &'a [f64], qg: &'a [f64], vir: &'a [f64]) -> Recorded<'a> {
        Recorded {
            qm,
            qg,
            vir,
            extra: None,
        }
    }

    /// Signals whose output is exactly `velocity`'s law with `delay`.
    fn recorded(velocity: VelocityEstimate, delay: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let c = Controller::EMPS;
        let ts = 1e-3;
        let n = 3000;
        let qg: Vec<f64> = (0..n).map(|k| 0.1 * (k as f64 * 2e-3).sin()).collect();
        let qm: Vec<f64> = (0..n)
            .map(|k| 0.1 * ((k as f64 - 3.0) * 2e-3).sin() + 1e-5 * (k as f64 * 0.37).cos())
            .collect();
        let mut vir = vec![0.0; n];
        for k in 2..n - delay {
            let v = velocity.velocity(&qm, k, ts);
            vir[k + delay] = (c.kv * (c.kp * (qg[k] - qm[k]) - v)).clamp(-10.0, 10.0);
        }
        (qm, qg, vir)
    }

    #[test]
    fn the_law_that_made_the_output_fits_it_exactly_and_another_is_named() {
        let (qm, qg, vir) = recorded(VelocityEstimate::OneStep, 1);
        let fit = controller_fit(of(&qm, &qg, &vir), 1e-3, &Controller::EMPS).unwrap();
        assert_eq!(fit.best.velocity, VelocityEstimate::OneStep);
        assert_eq!(fit.best.delay, 1);
        assert!(fit.best.rms_misfit < 1e-9, "{fit:?}");
        assert_eq!(fit.declared.velocity, VelocityEstimate::TwoStep);
        assert_eq!(fit.declared.delay, 0);
        let w = controller_warnings(&fit);
        assert_eq!(w.len(), 1);
        assert!(w[0].message.contains("one-step"), "{}", w[0].message);
    }

    #[test]
    fn the_declared_law_that_made_the_output_gives_no_warning() {
        let (qm, qg, vir) = recorded(VelocityEstimate::TwoStep, 0);
        let fit = controller_fit(of(&qm, &qg, &vir), 1e-3, &Controller::EMPS).unwrap();
        assert_eq!(fit.best, fit.declared);
        assert!(controller_warnings(&fit).is_empty());
    }

    #[test]
    fn only_a_delay_off_says_which_delay_to_set() {
        let (qm, qg, vir) = recorded(VelocityEstimate::TwoStep, 1);
        let fit = controller_fit(of(&qm, &qg, &vir), 1e-3, &Controller::EMPS).unwrap();
        let w = controller_warnings(&fit);
        assert!(w[0].message.ends_with("set --delay 1"), "{}", w[0].message);
    }
}
