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
pub use crate::simulation::VelocityEstimate;
use crate::simulation::{ControlLaw, Controller, LawState, MAX_DELAY, law_text};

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
    /// The declared law's text (`pd(velocity = two-step)`).
    pub law: String,
    pub declared: LawFit,
    pub best: LawFit,
    /// rms of the recorded output, V (what a misfit is measured against).
    pub output_rms: f64,
    /// The recorded output's largest magnitude, V, and the declared saturation.
    pub output_peak: f64,
    pub saturation: f64,
    pub candidates: Vec<LawFit>,
}

/// Output delays tried, samples.
const DELAYS: [usize; 3] = [0, 1, 2];
/// The longest output delay the instrument simulation takes.
const MAX_SIMULATED_DELAY: usize = MAX_DELAY;
/// Cut-offs of the filtered velocity estimates tried, Hz.
const FILTER_CUTOFFS: [f64; 5] = [25.0, 50.0, 100.0, 200.0, 400.0];

/// A declared law whose misfit is more than this many times the best's, and more than
/// [`MISFIT_SHARE`] of the output, is said not to be the bench's.
pub const MISFIT_RATIO: f64 = 2.0;
/// Share of the output's rms below which any misfit is quantisation and rounding.
pub const MISFIT_SHARE: f64 = 0.01;
/// Share of the output's rms above which even the best law tried does not explain the
/// recorded output (DATA_EMPS: 0.24 %, its pulses file 3.1 %).
pub const NO_FIT_SHARE: f64 = 0.05;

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

/// The rms misfit of one law: `controller`'s gains and law with the velocity estimate
/// `velocity`, applied to the recorded `qm` and `qg`, its output `delay` samples late (plus
/// the extra input of that sample), against the recorded `vir`. The `true` velocity is not
/// recorded: the central difference of qm stands for it.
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
    if n <= first + delay + 1 {
        return None;
    }
    let law = Controller {
        law: ControlLaw {
            velocity,
            ..controller.law
        },
        ..*controller
    };
    let mut state = LawState::new(
        &law,
        [qm[1], qm[0]],
        [qg[1], qg[0]],
        (qm[1] - qm[0]) / ts,
        ts,
    );
    let squares: f64 = (first..n - delay)
        .map(|k| {
            let central = qm
                .get(k + 1)
                .map_or(0.0, |next| (next - qm[k - 1]) / (2.0 * ts));
            let u = state.command(qg[k], qm[k], central, ts);
            let extra = extra.and_then(|e| e.get(k + delay)).copied().unwrap_or(0.0);
            (vir[k + delay] - extra - u).powi(2)
        })
        .sum();
    Some((squares / (n - delay - first) as f64).sqrt())
}

/// The velocity estimates tried: the two differences, the filtered one at the cut-offs
/// below the Nyquist frequency of data sampled every `ts` seconds (400 Hz is none at
/// 500 Hz), and the declared one.
fn estimates_tried(declared: VelocityEstimate, ts: f64) -> Vec<VelocityEstimate> {
    let mut out = vec![VelocityEstimate::TwoStep, VelocityEstimate::OneStep];
    out.extend(
        FILTER_CUTOFFS
            .into_iter()
            .filter(|&hz| hz < 0.5 / ts)
            .map(|hz| VelocityEstimate::Filtered { hz }),
    );
    if !out.contains(&declared) {
        out.push(declared);
    }
    out
}

/// Every candidate law scored on the recorded signals; None on records too short.
pub fn controller_fit(
    signals: Recorded<'_>,
    ts: f64,
    controller: &Controller,
) -> Option<ControllerFit> {
    let mut candidates = Vec::new();
    let mut delays = DELAYS.to_vec();
    if !delays.contains(&controller.delay) {
        delays.push(controller.delay);
    }
    for velocity in estimates_tried(controller.law.velocity, ts) {
        for &delay in &delays {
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
        .find(|c| c.velocity == controller.law.velocity && c.delay == controller.delay)?;
    let best = *candidates
        .iter()
        .min_by(|a, b| a.rms_misfit.total_cmp(&b.rms_misfit))?;
    let vir = signals.vir;
    let output_rms = (vir.iter().map(|v| v * v).sum::<f64>() / vir.len() as f64).sqrt();
    let output_peak = vir.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Some(ControllerFit {
        declared,
        best,
        output_rms,
        output_peak,
        saturation: controller.saturation,
        candidates,
        law: law_text(&controller.law),
    })
}

/// The warning of a declared law the recorded output contradicts, naming the law that fits.
pub fn controller_warnings(fit: &ControllerFit) -> Vec<Warning> {
    let (declared, best) = (fit.declared, fit.best);
    if best.rms_misfit > NO_FIT_SHARE * fit.output_rms {
        let peak = if fit.output_peak < 0.99 * fit.saturation {
            format!(
                "; the recorded output peaks at {:.3} V against the declared saturation of {} V: \
                 a lower saturation (saturation = …)?",
                fit.output_peak,
                crate::number_format::number_text(fit.saturation)
            )
        } else {
            String::new()
        };
        return vec![Warning {
            code: "controller_misfit",
            message: format!(
                "no law tried fits the recorded controller output: the best ({} velocity, delay {}) \
                 is {:.3} V rms from it, {:.0} % of the output's {:.3} V; the bench's controller has \
                 parts the declared law `{}` lacks (an integral, feedforward) or other gains: \
                 declare them with --controller (pid(ki = …), kvff = …, kaff = …) or check kp and kv{peak}",
                best.velocity.name(),
                best.delay,
                best.rms_misfit,
                100.0 * best.rms_misfit / fit.output_rms,
                fit.output_rms,
                fit.law
            ),
        }];
    }
    let misfit = declared.rms_misfit > MISFIT_RATIO * best.rms_misfit
        && declared.rms_misfit > MISFIT_SHARE * fit.output_rms;
    if !misfit {
        return vec![];
    }
    let what = if best.velocity == declared.velocity && best.delay <= MAX_SIMULATED_DELAY {
        format!("set --delay {}", best.delay)
    } else {
        let law = ControlLaw {
            velocity: best.velocity,
            delay: None,
            ..ControlLaw::default()
        };
        let delay = if best.delay == declared.delay {
            String::new()
        } else {
            format!(" --delay {}", best.delay)
        };
        format!("set --controller \"{}\"{delay}", law_text(&law))
    };
    vec![Warning {
        code: "controller_misfit",
        message: format!(
            "the recorded controller output is {:.3} V rms from the declared law \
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
            let v = match velocity {
                VelocityEstimate::OneStep => (qm[k] - qm[k - 1]) / ts,
                _ => (qm[k] - qm[k - 2]) / (2.0 * ts),
            };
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
    fn filter_cut_offs_tried_lie_below_nyquist() {
        let at = |ts: f64| -> Vec<f64> {
            estimates_tried(VelocityEstimate::TwoStep, ts)
                .into_iter()
                .filter_map(|v| match v {
                    VelocityEstimate::Filtered { hz } => Some(hz),
                    _ => None,
                })
                .collect()
        };
        assert_eq!(at(1e-3), FILTER_CUTOFFS.to_vec());
        assert_eq!(at(2e-3), [25.0, 50.0, 100.0, 200.0]);
        assert_eq!(at(1e-2), [25.0]);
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
