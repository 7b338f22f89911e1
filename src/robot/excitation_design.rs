//! Designing the excitation a robot should run for its identification: a finite Fourier
//! series per joint (Swevers et al., IEEE T-RA 1997) whose coefficients are optimised for a
//! named criterion of the base regressor along the motion, within each joint's limits.
//!
//! The motion of joint j is q_j(t) = c_j + Σₗ (a_jl/ωₗ) sin ωₗt − (b_jl/ωₗ)(cos ωₗt − 1),
//! ωₗ = l·ω, l = 1…L. The first harmonic's coefficients are not free: a_j1 = −Σₗ₌₂ a_jl and
//! b_j1 = −Σₗ₌₂ l·b_jl make the velocity and the acceleration zero at t = 0, and so at every
//! whole period: the motion starts and ends at rest at its centre. The design variables are
//! each joint's centre (through tanh, inside its range) and its a_jl, b_jl for l ≥ 2.
//!
//! The limits are held by construction rather than by penalty where they can be: a joint's
//! series is scaled to the largest amplitude that keeps its position, speed and acceleration
//! within `margin` of its limits on a fine grid of one period, so the optimiser only shapes
//! the motion. The effort, which is not linear in the amplitude, is held by a penalty, and
//! the design is checked at the controller's rate at the end: a series that reaches past a
//! limit there is shrunk until it does not.
//!
//! The optimiser is argmin's L-BFGS with a backtracking (Armijo) line search on a forward-
//! difference gradient, from several seeded random starts run in parallel; whatever the
//! solver's path, the best point it evaluated is kept.

use std::f64::consts::TAU;
use std::sync::Mutex;

use argmin::core::{CostFunction, Executor, Gradient};
use argmin::solver::linesearch::BacktrackingLineSearch;
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Uniform};
use rayon::prelude::*;

use super::base_parameters::BaseParameters;
use super::dynamics::DynamicsScratch;
use super::excitation::JointSeries;
use super::joint_limits::JointLimits;
use super::model::{ColumnLayout, RobotModel};
use crate::error::{Error, Result};

/// What the design minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignCriterion {
    /// The condition number of the base regressor (unweighted, as FIGAROH reports it).
    Condition,
    /// D-optimal: the information matrix's log-determinant, maximised (rows weighted by the
    /// joints' noise σ).
    DOptimal,
    /// The largest predicted relative σ of a base parameter (at the nominal values).
    WorstSigma,
}

impl DesignCriterion {
    pub fn name(self) -> &'static str {
        match self {
            DesignCriterion::Condition => "condition",
            DesignCriterion::DOptimal => "d-optimal",
            DesignCriterion::WorstSigma => "sigma",
        }
    }
}

/// What to design.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpec {
    /// The fundamental frequency, Hz (the motion's period is its inverse).
    pub frequency: f64,
    /// The number of harmonics L (at least 2: the first one's coefficients are not free).
    pub harmonics: usize,
    pub criterion: DesignCriterion,
    /// Random starts of the optimiser.
    pub starts: usize,
    pub seed: u64,
    /// L-BFGS iterations per start.
    pub iterations: usize,
    /// Each joint's effort noise σ (N·m or N): the rows' weights of the D-optimal and σ
    /// criteria.
    pub noise_sd: Vec<f64>,
    /// The share of each limit the design may use on its grid (the rest is the margin).
    pub margin: f64,
}

impl DesignSpec {
    /// The spec's numbers are usable for a robot of `joints` joints.
    pub fn check(&self, joints: usize) -> Result<()> {
        if !(self.frequency > 0.0 && self.frequency <= 10.0) {
            return Err(Error::setting(
                "frequency",
                format!("expected Hz in (0, 10], found {}", self.frequency),
            ));
        }
        if !(2..=20).contains(&self.harmonics) {
            return Err(Error::setting(
                "harmonics",
                format!("expected 2 to 20 harmonics, found {}", self.harmonics),
            ));
        }
        if !(1..=64).contains(&self.starts) {
            return Err(Error::setting(
                "starts",
                format!("expected 1 to 64 starts, found {}", self.starts),
            ));
        }
        if !(1..=10_000).contains(&self.iterations) {
            return Err(Error::setting(
                "iterations",
                format!("expected 1 to 10000 iterations, found {}", self.iterations),
            ));
        }
        if self.noise_sd.len() != joints || !self.noise_sd.iter().all(|s| *s > 0.0 && s.is_finite())
        {
            return Err(Error::setting(
                "noise_sd",
                format!(
                    "expected a positive σ for each of the {joints} joints, found {:?}",
                    self.noise_sd
                ),
            ));
        }
        if !(self.margin > 0.0 && self.margin <= 1.0) {
            return Err(Error::setting(
                "margin",
                format!("expected a share in (0, 1], found {}", self.margin),
            ));
        }
        Ok(())
    }
}

/// A Fourier excitation: one series per joint on one fundamental.
#[derive(Debug, Clone, PartialEq)]
pub struct FourierTrajectory {
    /// Hz.
    pub frequency: f64,
    pub joints: Vec<JointSeries>,
}

impl FourierTrajectory {
    pub fn omega(&self) -> f64 {
        TAU * self.frequency
    }

    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }

    /// Every joint's position, velocity and acceleration at `t`.
    pub fn motion_at(&self, t: f64) -> [Vec<f64>; 3] {
        let w = self.omega();
        [
            self.joints.iter().map(|s| s.position(w, t)).collect(),
            self.joints.iter().map(|s| s.velocity(w, t)).collect(),
            self.joints.iter().map(|s| s.acceleration(w, t)).collect(),
        ]
    }

    /// Each joint's position, velocity and acceleration series, `samples` samples at `ts`.
    pub fn sampled(&self, ts: f64, samples: usize) -> [Vec<Vec<f64>>; 3] {
        let w = self.omega();
        let series = |f: &dyn Fn(&JointSeries, f64) -> f64| -> Vec<Vec<f64>> {
            self.joints
                .iter()
                .map(|s| (0..samples).map(|k| f(s, k as f64 * ts)).collect())
                .collect()
        };
        [
            series(&|s, t| s.position(w, t)),
            series(&|s, t| s.velocity(w, t)),
            series(&|s, t| s.acceleration(w, t)),
        ]
    }
}

/// How much of each limit a joint's designed motion uses (peak over limit), and how close
/// it comes to its position limits (the least distance, in the joint's unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitUse {
    pub position_margin: f64,
    pub speed: Option<f64>,
    pub acceleration: Option<f64>,
    pub effort: Option<f64>,
}

/// A designed excitation and what it achieved.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub trajectory: FourierTrajectory,
    pub criterion: DesignCriterion,
    /// The criterion's value on the design grid: a condition number; for D-optimal the mean
    /// log singular value of the weighted regressor, log det(WᵀW)/(2p); for σ the largest
    /// relative σ of rows of unit σ.
    pub value: f64,
    /// The base regressor's condition number on the design grid.
    pub condition: f64,
    /// Each start's final criterion value, in start order, and the start kept.
    pub start_values: Vec<f64>,
    pub best_start: usize,
    /// Per joint, the limits' use on the check at the controller's rate.
    pub limit_use: Vec<LimitUse>,
    /// The factor the series were shrunk by at the end to hold the effort limits (1: none).
    pub effort_shrink: f64,
}

/// Points per period of the grid the kinematic limits are held on, and of the grid the
/// regressor is formed on, at least (and at least 80 and 24 a cycle of the highest harmonic).
const LIMIT_POINTS: usize = 400;
const REGRESSOR_POINTS: usize = 120;

/// The weight of the effort limits' penalty against the criterion's logarithm.
const EFFORT_PENALTY: f64 = 100.0;

/// The criterion's value where the regressor is singular or not finite.
const UNUSABLE: f64 = 1e3;

/// Designs the excitation of `model` with base parameters `base` (whose nominal values,
/// `nominal_base`, weigh the σ criterion and give the efforts) within `limits`.
pub fn design_excitation(
    model: &RobotModel,
    base: &BaseParameters,
    nominal_base: &[f64],
    limits: &[JointLimits],
    spec: &DesignSpec,
) -> Result<Design> {
    design_excitation_unless(model, base, nominal_base, limits, spec, &|| false)
}

/// [`design_excitation`], given up as soon as `superseded` says so (an interface whose
/// user has asked for another design): then an error saying so.
pub fn design_excitation_unless(
    model: &RobotModel,
    base: &BaseParameters,
    nominal_base: &[f64],
    limits: &[JointLimits],
    spec: &DesignSpec,
    superseded: &(dyn Fn() -> bool + Sync),
) -> Result<Design> {
    spec.check(model.chain.dof())?;
    let context = DesignContext::new(model, base, nominal_base, limits, spec, superseded);
    let starts: Vec<(f64, Vec<f64>)> = (0..spec.starts)
        .into_par_iter()
        .map(|start| context.optimised_from(start))
        .collect();
    if superseded() {
        return Err(Error::Design("superseded by another design".into()));
    }
    let best_start = (0..starts.len())
        .min_by(|&i, &k| starts[i].0.total_cmp(&starts[k].0))
        .expect("at least one start");
    let x = &starts[best_start].1;
    let trajectory = context.trajectory_of(x);
    let (trajectory, limit_use, effort_shrink) = context.checked_at_rate(trajectory)?;
    let evaluation = context.evaluate(&trajectory);
    Ok(Design {
        value: spec_value(spec.criterion, evaluation.log_value),
        condition: evaluation.condition,
        trajectory,
        criterion: spec.criterion,
        start_values: starts
            .iter()
            .map(|(cost, _)| spec_value(spec.criterion, *cost))
            .collect(),
        best_start,
        limit_use,
        effort_shrink,
    })
}

/// The criterion's reported value from the logarithm the optimiser minimises.
fn spec_value(criterion: DesignCriterion, log_value: f64) -> f64 {
    match criterion {
        DesignCriterion::DOptimal => -log_value,
        _ => log_value.exp(),
    }
}

/// The sines and cosines of every harmonic at a grid's times, made once.
struct Basis {
    times: Vec<f64>,
    /// sin(ωₗ t) and cos(ωₗ t) at row k, column l.
    sin: DMatrix<f64>,
    cos: DMatrix<f64>,
}

impl Basis {
    fn over_period(points: usize, frequency: f64, harmonics: usize) -> Basis {
        let period = 1.0 / frequency;
        let times: Vec<f64> = (0..points)
            .map(|k| period * k as f64 / points as f64)
            .collect();
        let omega = TAU * frequency;
        let sin = DMatrix::from_fn(points, harmonics, |k, l| {
            (omega * (l + 1) as f64 * times[k]).sin()
        });
        let cos = DMatrix::from_fn(points, harmonics, |k, l| {
            (omega * (l + 1) as f64 * times[k]).cos()
        });
        Basis { times, sin, cos }
    }

    /// The series' displacement from its centre, velocity and acceleration at row k.
    fn motion(&self, series: &JointSeries, omega: f64, k: usize) -> (f64, f64, f64) {
        let (mut q, mut v, mut a) = (0.0, 0.0, 0.0);
        for (l, (al, bl)) in series.a.iter().zip(&series.b).enumerate() {
            let w = omega * (l + 1) as f64;
            let (s, c) = (self.sin[(k, l)], self.cos[(k, l)]);
            q += al / w * s - bl / w * (c - 1.0);
            v += al * c + bl * s;
            a += w * (bl * c - al * s);
        }
        (q, v, a)
    }
}

/// What one trajectory scores.
struct Evaluation {
    /// The logarithm of the criterion (its negative for D-optimal), minimised.
    log_value: f64,
    condition: f64,
    /// Per joint, the largest |effort| over its limit (None: no limit).
    effort_use: Vec<Option<f64>>,
}

/// What every evaluation of one design shares.
struct DesignContext<'a> {
    model: &'a RobotModel,
    base: &'a BaseParameters,
    nominal_base: &'a [f64],
    limits: &'a [JointLimits],
    spec: &'a DesignSpec,
    layout: ColumnLayout,
    leading: Vec<usize>,
    limit_grid: Basis,
    regressor_grid: Basis,
    superseded: &'a (dyn Fn() -> bool + Sync),
}

impl<'a> DesignContext<'a> {
    fn new(
        model: &'a RobotModel,
        base: &'a BaseParameters,
        nominal_base: &'a [f64],
        limits: &'a [JointLimits],
        spec: &'a DesignSpec,
        superseded: &'a (dyn Fn() -> bool + Sync),
    ) -> Self {
        DesignContext {
            superseded,
            model,
            base,
            nominal_base,
            limits,
            spec,
            layout: model.layout(),
            leading: base.parameters.iter().map(|p| p.leading).collect(),
            limit_grid: Basis::over_period(
                LIMIT_POINTS.max(80 * spec.harmonics),
                spec.frequency,
                spec.harmonics,
            ),
            regressor_grid: Basis::over_period(
                REGRESSOR_POINTS.max(24 * spec.harmonics),
                spec.frequency,
                spec.harmonics,
            ),
        }
    }

    fn omega(&self) -> f64 {
        TAU * self.spec.frequency
    }

    /// Design variables per joint: the centre's, and a_l, b_l for l ≥ 2.
    fn variables_per_joint(&self) -> usize {
        2 * self.spec.harmonics - 1
    }

    /// One start: seeded random coefficients, the centres mid-range, optimised.
    fn optimised_from(&self, start: usize) -> (f64, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(self.spec.seed.wrapping_add(start as u64));
        let unit = Uniform::new(-1.0, 1.0).expect("a valid interval");
        let per_joint = self.variables_per_joint();
        let x0: Vec<f64> = (0..self.model.chain.dof() * per_joint)
            .map(|i| {
                if i % per_joint == 0 {
                    0.0
                } else {
                    unit.sample(&mut rng)
                }
            })
            .collect();
        let problem = DesignProblem {
            context: self,
            best: Mutex::new((self.cost(&x0), x0.clone())),
        };
        let line_search =
            BacktrackingLineSearch::new(ArmijoCondition::new(1e-4).expect("0 < c < 1"));
        let solver = LBFGS::new(line_search, 7);
        // The solver may stop on a failed line search at a kink of the scaled motion; the
        // best point evaluated is kept either way, so its error says nothing more.
        let _ = Executor::new(ProblemRef(&problem), solver)
            .configure(|state| state.param(x0).max_iters(self.spec.iterations as u64))
            .run();
        problem.best.into_inner().expect("no evaluation panicked")
    }

    /// The cost the optimiser minimises: the criterion's logarithm and the effort penalty.
    fn cost(&self, x: &[f64]) -> f64 {
        let evaluation = self.evaluate(&self.trajectory_of(x));
        let penalty: f64 = evaluation
            .effort_use
            .iter()
            .flatten()
            .map(|u| (u - 1.0).max(0.0).powi(2))
            .sum();
        evaluation.log_value + EFFORT_PENALTY * penalty
    }

    /// The trajectory of the design variables `x`, each joint scaled to its limits.
    fn trajectory_of(&self, x: &[f64]) -> FourierTrajectory {
        let joints = x
            .chunks_exact(self.variables_per_joint())
            .zip(self.limits)
            .map(|(v, limits)| {
                self.fitted(
                    &unit_series(v, self.spec.harmonics, limits, self.spec.margin),
                    limits,
                )
            })
            .collect();
        FourierTrajectory {
            frequency: self.spec.frequency,
            joints,
        }
    }

    /// The series scaled to the largest amplitude its limits allow on the limit grid.
    fn fitted(&self, series: &JointSeries, limits: &JointLimits) -> JointSeries {
        let omega = self.omega();
        let (mut high, mut low, mut speed, mut acceleration) = (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
        for k in 0..self.limit_grid.times.len() {
            let (q, v, a) = self.limit_grid.motion(series, omega, k);
            high = high.max(q);
            low = low.min(q);
            speed = speed.max(v.abs());
            acceleration = acceleration.max(a.abs());
        }
        let (lower, upper) = inner_range(limits, self.spec.margin);
        let margin = self.spec.margin;
        let bounds = [
            (upper - series.centre, high),
            (series.centre - lower, -low),
            (limits.speed.map_or(f64::INFINITY, |s| margin * s), speed),
            (
                limits.acceleration.map_or(f64::INFINITY, |s| margin * s),
                acceleration,
            ),
        ];
        let scale = bounds
            .iter()
            .filter(|(_, peak)| *peak > 0.0)
            .map(|(room, peak)| room.max(0.0) / peak)
            .fold(f64::INFINITY, f64::min);
        series.scaled(if scale.is_finite() { scale } else { 0.0 })
    }

    /// The criterion, condition number and effort use of `trajectory` on the regressor grid.
    fn evaluate(&self, trajectory: &FourierTrajectory) -> Evaluation {
        let (w, efforts) = self.base_regressor_on_grid(trajectory);
        let effort_use = self
            .limits
            .iter()
            .zip(&efforts)
            .map(|(l, peak)| l.effort.map(|e| peak / (self.spec.margin * e)))
            .collect();
        let condition = crate::estimation::condition(&w);
        let log_value = match self.spec.criterion {
            DesignCriterion::Condition => condition.ln(),
            DesignCriterion::DOptimal => {
                negative_log_det_per_parameter(&self.weighted(w, &self.spec.noise_sd))
            }
            DesignCriterion::WorstSigma => {
                worst_relative_sigma(&self.weighted(w, &self.spec.noise_sd), self.nominal_base).ln()
            }
        };
        Evaluation {
            log_value: if log_value.is_finite() {
                log_value
            } else {
                UNUSABLE
            },
            condition,
            effort_use,
        }
    }

    /// The base regressor stacked over the regressor grid (n rows a point), and each joint's
    /// largest |effort| there at the nominal parameters.
    fn base_regressor_on_grid(&self, trajectory: &FourierTrajectory) -> (DMatrix<f64>, Vec<f64>) {
        let n = self.model.chain.dof();
        let p = self.base.rank();
        let points = self.regressor_grid.times.len();
        let omega = self.omega();
        let mut scratch = DynamicsScratch::new(&self.model.chain);
        let mut full = DMatrix::zeros(n, self.layout.count());
        let mut w = DMatrix::zeros(points * n, p);
        let mut peaks = vec![0.0_f64; n];
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..points {
            for (j, series) in trajectory.joints.iter().enumerate() {
                let (dq, v, a) = self.regressor_grid.motion(series, omega, k);
                (q[j], qd[j], qdd[j]) = (series.centre + dq, v, a);
            }
            self.model
                .regressor_into(&self.layout, &mut scratch, (&q, &qd, &qdd), &mut full);
            for j in 0..n {
                for (c, &col) in self.leading.iter().enumerate() {
                    w[(k * n + j, c)] = full[(j, col)];
                }
                let effort = joint_effort(&full, &self.leading, self.nominal_base, j);
                peaks[j] = peaks[j].max(effort.abs());
            }
        }
        (w, peaks)
    }

    /// `w`'s rows divided by their joint's σ.
    fn weighted(&self, mut w: DMatrix<f64>, sd: &[f64]) -> DMatrix<f64> {
        let n = sd.len();
        for (r, mut row) in w.row_iter_mut().enumerate() {
            row /= sd[r % n];
        }
        w
    }

    /// The design checked at the controller's rate over one period: each joint's series
    /// shrunk where it reaches past a kinematic limit, every series shrunk together until
    /// the efforts hold; the limits' use, and the effort shrink.
    fn checked_at_rate(
        &self,
        trajectory: FourierTrajectory,
    ) -> Result<(FourierTrajectory, Vec<LimitUse>, f64)> {
        let check = RateCheck {
            model: self.model,
            layout: &self.layout,
            leading: &self.leading,
            nominal_base: self.nominal_base,
            limits: self.limits,
        };
        let trajectory = check.kinematics_held(trajectory);
        let (trajectory, shrink) = check.efforts_held(trajectory)?;
        let limit_use = check.limit_use(&trajectory);
        Ok((trajectory, limit_use, shrink))
    }
}

/// The range a joint's centre and motion keep to: `margin` of it, about its middle.
fn inner_range(limits: &JointLimits, margin: f64) -> (f64, f64) {
    let (middle, half) = (
        0.5 * (limits.lower + limits.upper),
        0.5 * (limits.upper - limits.lower),
    );
    (middle - margin * half, middle + margin * half)
}

/// A joint's series from its design variables `v` (the centre's, then a_l and b_l for
/// l ≥ 2), unscaled, the first harmonic's coefficients making it start at rest.
fn unit_series(v: &[f64], harmonics: usize, limits: &JointLimits, margin: f64) -> JointSeries {
    let (lower, upper) = inner_range(limits, margin);
    let centre = lower + (upper - lower) * 0.5 * (1.0 + v[0].tanh());
    let free = harmonics - 1;
    let mut a = vec![0.0; harmonics];
    let mut b = vec![0.0; harmonics];
    a[1..].copy_from_slice(&v[1..harmonics]);
    b[1..].copy_from_slice(&v[free + 1..free + harmonics]);
    a[0] = -a[1..].iter().sum::<f64>();
    b[0] = -(1..harmonics).map(|l| (l + 1) as f64 * b[l]).sum::<f64>();
    JointSeries { centre, a, b }
}

/// −(1/p)·Σ ln sᵢ over `w`'s singular values: −log det(WᵀW)/(2p).
fn negative_log_det_per_parameter(w: &DMatrix<f64>) -> f64 {
    match crate::estimation::singular_values(w) {
        Some(s) if s.min() > 0.0 => -s.iter().map(|v| v.ln()).sum::<f64>() / s.len() as f64,
        _ => f64::INFINITY,
    }
}

/// The largest σ_k/|χ_k| of the rows `w` (σ² = 1 per row) at the values `nominal`, over
/// the parameters that have a value ([`has_value`]).
fn worst_relative_sigma(w: &DMatrix<f64>, nominal: &[f64]) -> f64 {
    let Some(svd) = nalgebra::SVD::try_new(w.clone(), false, true, f64::EPSILON, 200) else {
        return f64::INFINITY;
    };
    let Some(v_t) = svd.v_t.as_ref() else {
        return f64::INFINITY;
    };
    if !(svd.singular_values.min() > 0.0) {
        return f64::INFINITY;
    }
    (0..w.ncols())
        .filter(|&k| has_value(nominal, k))
        .map(|k| {
            let variance: f64 = svd
                .singular_values
                .iter()
                .enumerate()
                .map(|(i, s)| (v_t[(i, k)] / s).powi(2))
                .sum();
            variance.sqrt() / nominal[k].abs()
        })
        .fold(0.0, f64::max)
}

/// Whether base parameter `k` has a value a σ can be relative to: the URDF gives many
/// exact zeros (a product of inertia, a centre of mass on an axis), whose relative σ is
/// no measure of anything; below 10⁻⁹ of the largest value counts as zero.
pub fn has_value(nominal: &[f64], k: usize) -> bool {
    let largest = nominal.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    nominal[k].abs() > 1e-9 * largest
}

/// The optimiser's view of a design: the cost, its forward-difference gradient, and the
/// best point evaluated so far.
struct DesignProblem<'c, 'a> {
    context: &'c DesignContext<'a>,
    best: Mutex<(f64, Vec<f64>)>,
}

impl DesignProblem<'_, '_> {
    fn recorded(&self, x: &[f64]) -> f64 {
        let cost = self.context.cost(x);
        let mut best = self.best.lock().expect("no evaluation panicked");
        if cost < best.0 {
            *best = (cost, x.to_vec());
        }
        cost
    }
}

/// The problem as the executor takes it: by reference, so that its record of the best point
/// outlives the run whatever the run returns.
struct ProblemRef<'p, 'c, 'a>(&'p DesignProblem<'c, 'a>);

impl CostFunction for ProblemRef<'_, '_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Vec<f64>) -> std::result::Result<f64, argmin::core::Error> {
        if (self.0.context.superseded)() {
            return Err(argmin::core::Error::msg("superseded"));
        }
        Ok(self.0.recorded(x))
    }
}

impl Gradient for ProblemRef<'_, '_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;

    fn gradient(&self, x: &Vec<f64>) -> std::result::Result<Vec<f64>, argmin::core::Error> {
        let problem = self.0;
        if (problem.context.superseded)() {
            return Err(argmin::core::Error::msg("superseded"));
        }
        let at = problem.recorded(x);
        let mut moved = x.clone();
        Ok((0..x.len())
            .map(|i| {
                let h = 1e-6 * (1.0 + x[i].abs());
                moved[i] = x[i] + h;
                let slope = (problem.recorded(&moved) - at) / h;
                moved[i] = x[i];
                slope
            })
            .collect())
    }
}

/// The check of a design at the controller's rate (1 kHz) over one period.
struct RateCheck<'a> {
    model: &'a RobotModel,
    layout: &'a ColumnLayout,
    /// The standard columns the base parameters lead, and their nominal values.
    leading: &'a [usize],
    nominal_base: &'a [f64],
    limits: &'a [JointLimits],
}

/// The check's sampling period, s.
pub const CHECK_PERIOD: f64 = 1e-3;

impl RateCheck<'_> {
    fn samples(trajectory: &FourierTrajectory) -> usize {
        (trajectory.period() / CHECK_PERIOD).round() as usize
    }

    /// Each joint's series shrunk about its centre by what it reaches past its position,
    /// speed or acceleration limit at the check's rate.
    fn kinematics_held(&self, mut trajectory: FourierTrajectory) -> FourierTrajectory {
        let [q, qd, qdd] = trajectory.sampled(CHECK_PERIOD, Self::samples(&trajectory));
        for (j, limits) in self.limits.iter().enumerate() {
            let centre = trajectory.joints[j].centre;
            let over = |peak: f64, limit: Option<f64>| limit.map_or(0.0, |l| peak / l);
            let reach = q[j]
                .iter()
                .map(|x| {
                    if *x > centre {
                        (x - centre) / (limits.upper - centre)
                    } else {
                        (centre - x) / (centre - limits.lower)
                    }
                })
                .fold(0.0, f64::max)
                .max(over(peak_of(&qd[j]), limits.speed))
                .max(over(peak_of(&qdd[j]), limits.acceleration));
            if reach > 1.0 {
                trajectory.joints[j] = trajectory.joints[j].scaled(1.0 / reach);
            }
        }
        trajectory
    }

    /// Every joint's largest |effort| at the nominal parameters, at the check's rate.
    fn effort_peaks(&self, trajectory: &FourierTrajectory) -> Vec<f64> {
        let [q, qd, qdd] = trajectory.sampled(CHECK_PERIOD, Self::samples(trajectory));
        let n = self.model.chain.dof();
        let mut scratch = DynamicsScratch::new(&self.model.chain);
        let mut full = DMatrix::zeros(n, self.layout.count());
        let mut peaks = vec![0.0_f64; n];
        let at = |s: &[Vec<f64>], k: usize| s.iter().map(|x| x[k]).collect::<Vec<f64>>();
        for k in 0..q[0].len() {
            let motion = (at(&q, k), at(&qd, k), at(&qdd, k));
            self.model.regressor_into(
                self.layout,
                &mut scratch,
                (&motion.0, &motion.1, &motion.2),
                &mut full,
            );
            for (j, peak) in peaks.iter_mut().enumerate() {
                let effort = joint_effort(&full, self.leading, self.nominal_base, j);
                *peak = peak.max(effort.abs());
            }
        }
        peaks
    }

    /// The largest share of its effort limit any joint uses.
    fn effort_reach(&self, trajectory: &FourierTrajectory) -> f64 {
        self.effort_peaks(trajectory)
            .iter()
            .zip(self.limits)
            .filter_map(|(peak, l)| l.effort.map(|e| peak / e))
            .fold(0.0, f64::max)
    }

    /// The design shrunk together (bisection on one factor) until every effort is within
    /// its limit; an error when even the centres at rest exceed one.
    fn efforts_held(&self, trajectory: FourierTrajectory) -> Result<(FourierTrajectory, f64)> {
        if self.effort_reach(&trajectory) <= 1.0 {
            return Ok((trajectory, 1.0));
        }
        let shrunk = |f: f64| FourierTrajectory {
            frequency: trajectory.frequency,
            joints: trajectory.joints.iter().map(|s| s.scaled(f)).collect(),
        };
        if self.effort_reach(&shrunk(0.0)) > 1.0 {
            return Err(Error::Design(
                "the effort the robot needs to hold its centre posture is above a joint's effort limit: narrow the joints' ranges (limits.lower, limits.upper) or check the URDF's effort limits".into(),
            ));
        }
        let (mut held, mut over) = (0.0, 1.0);
        for _ in 0..30 {
            let middle = 0.5 * (held + over);
            if self.effort_reach(&shrunk(middle)) <= 1.0 {
                held = middle;
            } else {
                over = middle;
            }
        }
        Ok((shrunk(held), held))
    }

    /// Per joint, the limits' use by `trajectory` at the check's rate.
    fn limit_use(&self, trajectory: &FourierTrajectory) -> Vec<LimitUse> {
        let [q, qd, qdd] = trajectory.sampled(CHECK_PERIOD, Self::samples(trajectory));
        let efforts = self.effort_peaks(trajectory);
        self.limits
            .iter()
            .enumerate()
            .map(|(j, l)| LimitUse {
                position_margin: q[j]
                    .iter()
                    .map(|x| (x - l.lower).min(l.upper - x))
                    .fold(f64::INFINITY, f64::min),
                speed: l.speed.map(|s| peak_of(&qd[j]) / s),
                acceleration: l.acceleration.map(|s| peak_of(&qdd[j]) / s),
                effort: l.effort.map(|e| efforts[j] / e),
            })
            .collect()
    }
}

/// Joint j's effort at the nominal base values, from the regressor `full` in the standard
/// parameters (the base parameters multiply the columns they lead).
fn joint_effort(full: &DMatrix<f64>, leading: &[usize], nominal: &[f64], j: usize) -> f64 {
    leading
        .iter()
        .zip(nominal)
        .map(|(&col, value)| full[(j, col)] * value)
        .sum()
}

/// The largest |x|.
fn peak_of(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}
