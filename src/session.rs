//! An identification session: one data set, one settings value, the LS result and the IV /
//! AIV steppers, which a caller may step, run to the stop or reset.
//!
//! This is the engine behind the interface (and its scripted runs): it holds no view state
//! and never touches a terminal; the interface sends it commands and formats its results.

use std::sync::Arc;

use nalgebra::DVector;
use serde::Serialize;

use crate::dataset::Dataset;
use crate::error::Result;
use crate::estimation::InstrumentalStepper;
use crate::identify::Problem;
use crate::method::{Method, PerMethod};
use crate::result::{CrossCheck, MethodResult};
use crate::settings::Settings;
use crate::warnings;

/// Time series for plotting one method's fit.
#[derive(Debug, Clone, Serialize)]
pub struct Signals {
    pub method: Method,
    /// Iteration the parameters come from (None for LS).
    pub iteration: Option<usize>,
    pub theta: Vec<f64>,
    /// Full-rate time, s.
    pub t: Vec<f64>,
    /// Measured position, m.
    pub qm: Vec<f64>,
    /// Position of the closed loop simulated with θ, m.
    pub q_sim: Vec<f64>,
    /// Time of the decimated regression, s.
    pub t_decimated: Vec<f64>,
    /// Measured (decimated) force y, N.
    pub force: Vec<f64>,
    /// Model force Wθ, N.
    pub force_model: Vec<f64>,
    /// y − Wθ, N.
    pub residual: Vec<f64>,
}

/// LS, IV and AIV on one data set.
#[derive(Debug, Clone)]
pub struct Session {
    data: Arc<Dataset>,
    problem: Arc<Problem>,
    ls: MethodResult,
    iv: InstrumentalStepper,
    aiv: InstrumentalStepper,
    /// IV on AIV's derivatives, when IV uses others (the cross-check).
    cross: Option<CrossCheck>,
}

impl Session {
    /// Builds the problem and runs every method to its stop.
    pub fn new(data: Arc<Dataset>, settings: &Settings) -> Result<Self> {
        let problem = Arc::new(Problem::new(&data, settings, &Method::ALL)?);
        let ls = problem.ls()?;
        let (mut iv, mut aiv) = (problem.stepper(Method::Iv), problem.stepper(Method::Aiv));
        let ((a, cross), b) = rayon::join(
            || (iv.run().map(|_| ()), problem.iv_cross_check(&Method::ALL)),
            || aiv.run().map(|_| ()),
        );
        a?;
        b?;
        Ok(Session {
            data,
            problem,
            ls,
            iv,
            aiv,
            cross: cross?,
        })
    }

    /// A session for `settings` that differ from this one's only in what affects AIV alone
    /// (the AR order, the noise-model schedule): the regressions, LS and IV are kept and AIV
    /// runs again.
    fn with_aiv_settings(&self, settings: &Settings) -> Result<Self> {
        let problem = Arc::new(self.problem.with_settings(settings.clone()));
        let fresh = problem.stepper(Method::Aiv);
        // A change of the AR order cap alone keeps AIV's IV stage, which it does not touch.
        let mut kept = self.aiv.settings().clone();
        kept.max_ar = fresh.settings().max_ar;
        let mut aiv = (fresh.schedule() == self.aiv.schedule() && kept == *fresh.settings())
            .then(|| self.aiv.with_max_ar(kept.max_ar))
            .flatten()
            .unwrap_or(fresh);
        aiv.run()?;
        Ok(Session {
            data: self.data.clone(),
            problem,
            ls: self.ls.clone(),
            iv: run_to_stop(&self.iv)?,
            aiv,
            cross: self.cross.clone(),
        })
    }

    /// A session for `settings`, reusing what they leave unchanged: AIV alone reruns after a
    /// change that only AIV reads; LS and IV alone (with the Butterworth regression) after a
    /// change of the Butterworth filter, when AIV and its IV cross-check use the IRWSM
    /// derivatives; everything else is computed from scratch. The results are those of
    /// [`Session::new`] for `settings` in every case.
    pub fn recomputed(&self, settings: &Settings) -> Result<Self> {
        let old = self.settings();
        if old.differs_only_for_aiv(settings) {
            self.with_aiv_settings(settings)
        } else if old.differs_only_for_butterworth(settings)
            && !self.problem.uses_butterworth(Method::Aiv)
        {
            self.with_butterworth_settings(settings)
        } else {
            Session::new(self.data.clone(), settings)
        }
    }

    /// After a change of the Butterworth filter alone: LS and IV run again on a new
    /// Butterworth regression; AIV and the cross-check (on the IRWSM derivatives) are kept.
    fn with_butterworth_settings(&self, settings: &Settings) -> Result<Self> {
        let problem = Arc::new(
            self.problem
                .with_butterworth_settings(&self.data, settings)?,
        );
        let ls = problem.ls()?;
        let mut iv = problem.stepper(Method::Iv);
        iv.run()?;
        Ok(Session {
            data: self.data.clone(),
            problem,
            ls,
            iv,
            aiv: run_to_stop(&self.aiv)?,
            cross: self.cross.clone(),
        })
    }

    /// The settings of this session.
    pub fn settings(&self) -> &Settings {
        self.problem.settings()
    }

    /// The data set.
    pub fn data(&self) -> &Arc<Dataset> {
        &self.data
    }

    /// The stepper of IV or AIV (None for LS, and for DIDIM, which the interface does not
    /// run yet).
    pub fn stepper(&self, method: Method) -> Option<&InstrumentalStepper> {
        match method {
            Method::Ls | Method::Didim => None,
            Method::Iv => Some(&self.iv),
            Method::Aiv => Some(&self.aiv),
        }
    }

    fn stepper_mut(&mut self, method: Method) -> Option<&mut InstrumentalStepper> {
        match method {
            Method::Ls | Method::Didim => None,
            Method::Iv => Some(&mut self.iv),
            Method::Aiv => Some(&mut self.aiv),
        }
    }

    /// One more iteration of IV or AIV; false if it had already stopped (or for LS).
    pub fn step(&mut self, method: Method) -> Result<bool> {
        match self.stepper_mut(method) {
            Some(s) => Ok(s.step()?.is_some()),
            None => Ok(false),
        }
    }

    /// Runs IV or AIV to its stop.
    pub fn run(&mut self, method: Method) -> Result<()> {
        if let Some(s) = self.stepper_mut(method) {
            s.run()?;
        }
        Ok(())
    }

    /// Puts IV or AIV back at θ⁰, before its first iteration.
    pub fn reset(&mut self, method: Method) {
        if method != Method::Ls {
            let fresh = self.problem.stepper(method);
            if let Some(s) = self.stepper_mut(method) {
                *s = fresh;
            }
        }
    }

    /// The results so far, in table order, with warnings; a method reset before its first
    /// iteration has none.
    pub fn results(&self) -> PerMethod<Option<MethodResult>> {
        let mut present: Vec<MethodResult> = vec![self.ls.clone()];
        present.extend(self.problem.result_of(Method::Iv, &self.iv));
        present.extend(self.problem.result_of(Method::Aiv, &self.aiv));
        warnings::attach(&mut present, self.cross.clone());
        PerMethod::from_fn(|m| present.iter().find(|r| r.method == m).cloned())
    }

    /// The results so far as an identification (what `identify` reports).
    pub fn identification(&self) -> crate::identify::Identification {
        crate::identify::Identification {
            data: self.problem.data_summary(&self.data),
            settings: self.settings().clone(),
            results: Method::ALL
                .iter()
                .filter_map(|m| self.results()[*m].clone())
                .collect(),
            failures: vec![],
        }
    }

    /// Signals of `method` with the parameters of `iteration` (1-based; None = the latest).
    pub fn signals(&self, method: Method, iteration: Option<usize>) -> Result<Option<Signals>> {
        let (theta, iteration) = match self.stepper(method) {
            None => (self.ls.estimate.theta.clone(), None),
            Some(s) => {
                let records = s.records();
                let Some(record) = iteration
                    .and_then(|i| records.get(i.wrapping_sub(1)))
                    .or(records.last())
                else {
                    return Ok(None);
                };
                (record.estimate.theta.clone(), Some(record.iteration))
            }
        };
        let reg = self.problem.regression_of(method);
        let run = reg.simulator.simulate(&theta)?;
        let model = &reg.w * DVector::from_column_slice(&theta);
        let settings = self.settings();
        let n_dec = reg.y.len();
        let (b0, b1) = settings.border();
        let kept = self.data.len() - b0 - b1;
        let start = b0 + crate::signal::decimation_start(kept, settings.nd());
        let t_decimated: Vec<f64> = (0..n_dec)
            .map(|i| self.data.t[start + i * settings.nd()])
            .collect();
        Ok(Some(Signals {
            method,
            iteration,
            theta,
            t: self.data.t.clone(),
            qm: self.data.qm.clone(),
            q_sim: run.q,
            t_decimated,
            force: reg.y.iter().copied().collect(),
            force_model: model.iter().copied().collect(),
            residual: (&reg.y - &model).iter().copied().collect(),
        }))
    }
}

/// A kept stepper, run on to its stop if it was being stepped (or had been reset): a
/// recompute leaves every method at its stop, whatever the user had browsed.
fn run_to_stop(stepper: &InstrumentalStepper) -> Result<InstrumentalStepper> {
    let mut s = stepper.clone();
    s.run()?;
    Ok(s)
}
