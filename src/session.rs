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
    /// The decimated rows' position, m, and velocity, m/s (empty when the regression has
    /// none): what the residual is plotted against besides time.
    pub q_decimated: Vec<f64>,
    pub qd_decimated: Vec<f64>,
    /// The residual against the motion: binned by position and velocity, and its spatial
    /// periodogram's peak (None without the rows' motion).
    pub residual_map: Option<crate::residual_map::ResidualMap>,
}

/// LS and the iterative methods asked for (IV, AIV, DIDIM) on one data set.
#[derive(Debug, Clone)]
pub struct Session {
    data: Arc<Dataset>,
    problem: Arc<Problem>,
    ls: MethodResult,
    /// The stepper of each iterative method the session runs.
    steppers: PerMethod<Option<InstrumentalStepper>>,
    /// IV on AIV's derivatives, when IV uses others (the cross-check).
    cross: Option<CrossCheck>,
}

impl Session {
    /// Builds the problem and runs LS, IV and AIV (the paper's three) to their stop.
    pub fn new(data: Arc<Dataset>, settings: &Settings) -> Result<Self> {
        Self::with_methods(data, settings, &Method::ALL)
    }

    /// Builds the problem and runs LS and the iterative methods of `methods` to their
    /// stop: AIV (the longest) on one thread, the others on the other; AIV's IV
    /// cross-check is then read off AIV's run.
    pub fn with_methods(
        data: Arc<Dataset>,
        settings: &Settings,
        methods: &[Method],
    ) -> Result<Self> {
        let methods = Self::methods_for(methods);
        let problem = Arc::new(Problem::new(&data, settings, &methods)?);
        let ls = problem.ls()?;
        let lane = |own: bool| {
            PerMethod::from_fn(|m| {
                (m.is_iterative() && methods.contains(&m) && m.info().own_thread == own)
                    .then(|| problem.stepper(m))
            })
        };
        let (mut alone, mut others) = (lane(true), lane(false));
        let (a, b) = rayon::join(|| run_each(&mut alone), || run_each(&mut others));
        a?;
        b?;
        let cross = problem.iv_cross_check_after(&methods, alone[Method::Aiv].as_ref());
        for (m, s) in alone.iter_mut() {
            if s.is_some() {
                others[m] = s.take();
            }
        }
        Ok(Session {
            data,
            problem,
            ls,
            steppers: others,
            cross: cross?,
        })
    }

    /// The methods a session asked for `asked` runs, in table order: LS always (the
    /// table's first column and the start of every comparison), then those asked for.
    pub fn methods_for(asked: &[Method]) -> Vec<Method> {
        Method::EVERY
            .into_iter()
            .filter(|m| !m.is_iterative() || asked.contains(m))
            .collect()
    }

    /// The methods this session runs, in table order (LS always first).
    pub fn methods(&self) -> Vec<Method> {
        std::iter::once(Method::Ls)
            .chain(
                self.steppers
                    .iter()
                    .filter(|(_, s)| s.is_some())
                    .map(|(m, _)| m),
            )
            .collect()
    }

    /// This session with the methods `methods`: those it already runs are kept as they
    /// are (stepped, browsed or at their stop), the new ones run to their stop on the same
    /// problem, the others are dropped. A method whose derivatives the problem did not
    /// build starts the session again.
    pub fn with_methods_of(&self, methods: &[Method]) -> Result<Self> {
        let wanted = Self::methods_for(methods);
        let built = wanted
            .iter()
            .all(|&m| !m.is_iterative() || self.problem.has_regression(m));
        if !built {
            return Session::with_methods(self.data.clone(), self.settings(), &wanted);
        }
        let mut next = self.clone();
        for m in Method::EVERY.into_iter().filter(|m| m.is_iterative()) {
            match (wanted.contains(&m), next.steppers[m].is_some()) {
                (true, false) => {
                    let mut s = self.problem.stepper(m);
                    s.run()?;
                    next.steppers[m] = Some(s);
                }
                (false, true) => next.steppers[m] = None,
                _ => {}
            }
        }
        if wanted.contains(&Method::Aiv) && next.cross.is_none() {
            next.cross = self
                .problem
                .iv_cross_check_after(&wanted, next.steppers[Method::Aiv].as_ref())?;
        }
        Ok(next)
    }

    /// A session for `settings` that differ from this one's only in what affects AIV alone
    /// (the AR order, the noise-model schedule): the regressions, LS, IV and DIDIM are kept
    /// and AIV runs again.
    fn with_aiv_settings(&self, settings: &Settings) -> Result<Self> {
        let problem = Arc::new(self.problem.with_settings(settings.clone()));
        let mut steppers = run_each_to_stop(&self.steppers)?;
        if let Some(old) = &self.steppers[Method::Aiv] {
            let fresh = problem.stepper(Method::Aiv);
            // A change of the AR order cap alone keeps AIV's IV stage, which it does not
            // touch.
            let mut kept = old.settings().clone();
            kept.max_ar = fresh.settings().max_ar;
            let mut aiv = (fresh.schedule() == old.schedule() && kept == *fresh.settings())
                .then(|| old.with_max_ar(kept.max_ar))
                .flatten()
                .unwrap_or(fresh);
            aiv.run()?;
            steppers[Method::Aiv] = Some(aiv);
        }
        Ok(Session {
            data: self.data.clone(),
            problem,
            ls: self.ls.clone(),
            steppers,
            cross: self.cross.clone(),
        })
    }

    /// A session for `settings`, reusing what they leave unchanged: AIV alone reruns after a
    /// change that only AIV reads; LS, IV and DIDIM alone (with the Butterworth regression)
    /// after a change of the Butterworth filter, when AIV and its IV cross-check use the
    /// IRWSM derivatives; everything else is computed from scratch. The results are those
    /// of [`Session::with_methods`] for `settings` in every case.
    pub fn recomputed(&self, settings: &Settings) -> Result<Self> {
        let old = self.settings();
        if old.differs_only_for_aiv(settings) {
            self.with_aiv_settings(settings)
        } else if old.differs_only_for_butterworth(settings)
            && !self.problem.uses_butterworth(Method::Aiv)
        {
            self.with_butterworth_settings(settings)
        } else {
            Session::with_methods(self.data.clone(), settings, &self.methods())
        }
    }

    /// After a change of the Butterworth filter alone: LS, IV and DIDIM run again on a new
    /// Butterworth regression; AIV and the cross-check (on the IRWSM derivatives) are kept.
    fn with_butterworth_settings(&self, settings: &Settings) -> Result<Self> {
        let problem = Arc::new(
            self.problem
                .with_butterworth_settings(&self.data, settings)?,
        );
        let ls = problem.ls()?;
        // AIV kept as it is (run on to its stop), the others new on the new regression.
        let mut steppers = PerMethod::from_fn(|m| {
            self.steppers[m].as_ref().map(|old| match m {
                Method::Aiv => old.clone(),
                _ => problem.stepper(m),
            })
        });
        run_each(&mut steppers)?;
        Ok(Session {
            data: self.data.clone(),
            problem,
            ls,
            steppers,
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

    /// The stepper of an iterative method the session runs (None for LS, and for a method
    /// it does not run).
    pub fn stepper(&self, method: Method) -> Option<&InstrumentalStepper> {
        self.steppers[method].as_ref()
    }

    fn stepper_mut(&mut self, method: Method) -> Option<&mut InstrumentalStepper> {
        self.steppers[method].as_mut()
    }

    /// One more iteration of an iterative method; false if it had already stopped (or for
    /// LS).
    pub fn step(&mut self, method: Method) -> Result<bool> {
        match self.stepper_mut(method) {
            Some(s) => Ok(s.step()?.is_some()),
            None => Ok(false),
        }
    }

    /// Runs an iterative method to its stop.
    pub fn run(&mut self, method: Method) -> Result<()> {
        if let Some(s) = self.stepper_mut(method) {
            s.run()?;
        }
        Ok(())
    }

    /// Puts an iterative method back at θ⁰, before its first iteration.
    pub fn reset(&mut self, method: Method) {
        if self.steppers[method].is_some() {
            self.steppers[method] = Some(self.problem.stepper(method));
        }
    }

    /// The results so far, in table order, with warnings; a method reset before its first
    /// iteration has none.
    pub fn results(&self) -> PerMethod<Option<MethodResult>> {
        let mut present: Vec<MethodResult> = vec![self.ls.clone()];
        for (m, s) in self.steppers.iter() {
            present.extend(s.as_ref().and_then(|s| self.problem.result_of(m, s)));
        }
        warnings::attach(&mut present, self.cross.clone());
        PerMethod::from_fn(|m| present.iter().find(|r| r.method == m).cloned())
    }

    /// The results so far as an identification (what `identify` reports).
    pub fn identification(&self) -> crate::identify::Identification {
        crate::identify::Identification {
            data: self.problem.data_summary(&self.data),
            settings: self.settings().clone(),
            results: self
                .methods()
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
        let residual: Vec<f64> = (&reg.y - &model).iter().copied().collect();
        let (q_decimated, qd_decimated) = reg.motion.clone().unwrap_or_default();
        let residual_map = reg
            .motion
            .as_ref()
            .map(|(q, qd)| crate::residual_map::residual_map(&residual, q, qd, settings.fp()));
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
            residual,
            q_decimated,
            qd_decimated,
            residual_map,
        }))
    }
}

/// Runs each stepper to its stop.
fn run_each(steppers: &mut PerMethod<Option<InstrumentalStepper>>) -> Result<()> {
    steppers
        .iter_mut()
        .filter_map(|(_, s)| s.as_mut())
        .try_for_each(|s| s.run().map(|_| ()))
}

/// Kept steppers, each run on to its stop if it was being stepped (or had been reset): a
/// recompute leaves every method at its stop, whatever the user had browsed.
fn run_each_to_stop(
    steppers: &PerMethod<Option<InstrumentalStepper>>,
) -> Result<PerMethod<Option<InstrumentalStepper>>> {
    let mut kept = steppers.clone();
    run_each(&mut kept)?;
    Ok(kept)
}
