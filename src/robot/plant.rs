//! The robot as a plant: the direct dynamic model at given parameters, the links' rigid
//! bodies plus each joint's terms.
//!
//! The model is linear in its parameters, τ = W(q, q̇, q̈)·θ, and linear in q̈; so the joint
//! accelerations under efforts τ solve (M(q) + diag Ia) q̈ = τ − c(q, q̇) − f(q, q̇), M and c
//! the links' inertia matrix and bias efforts (gravity, Coriolis and centrifugal), Ia the
//! joints' acceleration columns (armature) and f their other terms. Coulomb-like columns
//! take a smooth sign, tanh(q̇/ε), so that the fixed-step integration stays stable; the
//! identification's regressor keeps sgn q̇, and the low-speed cut keeps the rows where the
//! two differ out of the estimates.
//!
//! A coupled motor's own terms act on its velocity u = wᵀq̇: its inertia adds Iₘ w wᵀ to the
//! inertia matrix, its other terms' force f adds w f to the efforts.

use nalgebra::{DMatrix, DVector};

use super::chain::Chain;
use super::dynamics::{DynamicsScratch, bias_into, mass_matrix_and_bias_into};
use super::model::RobotModel;
use crate::error::{Error, Result};
use crate::model::{ColumnKind, Motion};

/// The smooth sign's velocity scale when none is given, in the joint's unit per second.
pub const DEFAULT_SMOOTH_SIGN: f64 = 1e-2;

/// A coupled motor's velocity weights (joint, w) and its columns with their parameters.
#[derive(Debug, Clone)]
struct MotorColumns {
    weights: Vec<(usize, f64)>,
    columns: Vec<(ColumnKind, f64)>,
}

/// The robot at parameters θ, ready to integrate.
#[derive(Debug, Clone)]
pub struct RobotPlant {
    chain: Chain,
    /// Per joint, its columns and their parameters.
    terms: Vec<Vec<(ColumnKind, f64)>>,
    /// The coupled motors' terms.
    motors: Vec<MotorColumns>,
    smooth_sign: f64,
    /// When set, an inertia matrix that is not positive definite has its eigenvalues raised
    /// to this share of its largest instead of failing (the instruments' plant: an
    /// estimate on noisy data need not be a physical robot's).
    inertia_floor: Option<f64>,
}

/// The share of the largest eigenvalue the instruments' plant floors the inertia matrix's
/// eigenvalues at.
pub const INSTRUMENT_INERTIA_FLOOR: f64 = 1e-3;

impl RobotPlant {
    /// The plant of `model` at `theta` (in [`RobotModel::parameter_names`]' order).
    pub fn new(model: &RobotModel, theta: &[f64], smooth_sign: f64) -> Result<Self> {
        if theta.len() != model.parameter_count() {
            return Err(Error::setting(
                "params",
                format!(
                    "expected {} parameters ({}), found {}",
                    model.parameter_count(),
                    model.parameter_names().join(", "),
                    theta.len()
                ),
            ));
        }
        let mut bodies = Vec::with_capacity(10 * model.chain.dof());
        let mut terms = Vec::with_capacity(model.chain.dof());
        let mut motors = Vec::new();
        let mut at = 0;
        for j in 0..model.chain.dof() {
            bodies.extend_from_slice(&theta[at..at + 10]);
            at += 10;
            let columns = model.joint_columns(j);
            let mut valued: Vec<(ColumnKind, f64)> = columns
                .iter()
                .zip(&theta[at..at + columns.len()])
                .map(|(c, &p)| (c.kind, p))
                .collect();
            let motor_columns = valued.split_off(model.own_column_count(j));
            if let Some(motor) = model.motor_of(j) {
                motors.push(MotorColumns {
                    weights: motor.weights.clone(),
                    columns: motor_columns,
                });
            }
            terms.push(valued);
            at += columns.len();
        }
        Ok(RobotPlant {
            chain: model.chain.with_standard_parameters(&bodies),
            terms,
            motors,
            smooth_sign,
            inertia_floor: None,
        })
    }

    /// This plant, flooring a non-positive-definite inertia matrix's eigenvalues at `share`
    /// of its largest rather than failing.
    pub fn with_inertia_floor(self, share: f64) -> Self {
        RobotPlant {
            inertia_floor: Some(share),
            ..self
        }
    }

    pub fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// Where the inertia matrix with the armatures is not positive definite: for each of
    /// the `postures` at which it is not, the joint that leads the eigenvector of its
    /// smallest eigenvalue (the joint whose inertia the parameters make negative).
    pub fn non_physical_postures(&self, postures: &[Vec<f64>]) -> Vec<usize> {
        let n = self.dof();
        let mut scratch = PlantScratch::new(self);
        let (rest, mut bias) = (vec![0.0; n], vec![0.0; n]);
        postures
            .iter()
            .filter_map(|q| {
                let mass = &mut scratch.mass;
                mass_matrix_and_bias_into(
                    &self.chain,
                    &mut scratch.dynamics,
                    (q, &rest),
                    mass,
                    &mut bias,
                );
                for j in 0..n {
                    mass[(j, j)] += self.joint_terms(j, q[j], 0.0).0;
                }
                self.add_motor_terms(mass, &mut bias, (q, &rest));
                let eigen = mass.clone().symmetric_eigen();
                let smallest = eigen.eigenvalues.imin();
                (eigen.eigenvalues[smallest] <= 0.0)
                    .then(|| eigen.eigenvectors.column(smallest).iamax())
            })
            .collect()
    }

    /// Joint j's armature (the sum of its acceleration columns' parameters) and the effort
    /// of its other terms at (q, q̇).
    fn joint_terms(&self, j: usize, q: f64, qd: f64) -> (f64, f64) {
        let motion = Motion::pointwise(q, qd, 0.0, (qd / self.smooth_sign).tanh());
        self.terms[j]
            .iter()
            .fold((0.0, 0.0), |(ia, f), (kind, p)| match kind {
                ColumnKind::Acceleration => (ia + p, f),
                kind => (ia, f + p * kind.value(&motion)),
            })
    }

    /// The coupled motors' terms at (q, q̇): their inertias added to `mass`, their other
    /// terms' efforts subtracted from `free` (the efforts left to accelerate the joints).
    fn add_motor_terms(
        &self,
        mass: &mut DMatrix<f64>,
        free: &mut [f64],
        (q, qd): (&[f64], &[f64]),
    ) {
        self.add_motor_inertias(mass);
        self.subtract_motor_efforts(free, (q, qd));
    }

    /// The coupled motors' inertias Iₘ w wᵀ added to `mass` (they depend on no state).
    fn add_motor_inertias(&self, mass: &mut DMatrix<f64>) {
        for MotorColumns { weights, columns } in &self.motors {
            let inertia = (columns.iter())
                .filter(|(kind, _)| *kind == ColumnKind::Acceleration)
                .fold(0.0, |ia, (_, p)| ia + p);
            for &(i, wi) in weights {
                for &(j, wj) in weights {
                    mass[(i, j)] += inertia * wi * wj;
                }
            }
        }
    }

    /// The coupled motors' other terms' efforts at (q, q̇) subtracted from `free`.
    fn subtract_motor_efforts(&self, free: &mut [f64], (q, qd): (&[f64], &[f64])) {
        for MotorColumns { weights, columns } in &self.motors {
            let (u, ud, _) = super::model::motor_motion(weights, (q, qd, qd));
            let motion = Motion::pointwise(u, ud, 0.0, (ud / self.smooth_sign).tanh());
            let force: f64 = (columns.iter())
                .filter(|(kind, _)| *kind != ColumnKind::Acceleration)
                .fold(0.0, |f, (kind, p)| f + p * kind.value(&motion));
            for &(i, wi) in weights {
                free[i] -= wi * force;
            }
        }
    }

    /// The joint accelerations under the efforts `tau` at (q, q̇).
    pub fn acceleration(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<DVector<f64>> {
        let mut out = DVector::zeros(self.dof());
        let mut scratch = PlantScratch::new(self);
        self.acceleration_into(&mut scratch, (q, qd, tau), out.as_mut_slice())?;
        Ok(out)
    }

    /// The joint accelerations under the efforts `tau` at (q, q̇) into `out`, with the
    /// buffers of `scratch`; whether the inertia matrix had to be floored.
    pub(crate) fn acceleration_into(
        &self,
        scratch: &mut PlantScratch,
        (q, qd, tau): (&[f64], &[f64], &[f64]),
        out: &mut [f64],
    ) -> Result<bool> {
        finite_state((q, qd, tau))?;
        let PlantScratch {
            dynamics,
            mass,
            factor,
        } = scratch;
        mass_matrix_and_bias_into(&self.chain, dynamics, (q, qd), mass, out);
        for j in 0..self.dof() {
            let (armature, effort) = self.joint_terms(j, q[j], qd[j]);
            mass[(j, j)] += armature;
            out[j] = tau[j] - out[j] - effort;
        }
        self.add_motor_terms(mass, out, (q, qd));
        // nalgebra factors the matrix it is given in place: lend it the buffer, and take
        // the factor back as the next call's buffer.
        let mut buffer = std::mem::replace(factor, DMatrix::zeros(0, 0));
        buffer.copy_from(mass);
        if let Some(cholesky) = nalgebra::Cholesky::new(buffer) {
            let n = out.len();
            cholesky.solve_mut(&mut nalgebra::DVectorViewMut::from_slice(out, n));
            *factor = cholesky.unpack_dirty();
            return Ok(false);
        }
        *factor = DMatrix::zeros(mass.nrows(), mass.ncols());
        let not_physical = || Error::NonFinite {
            stage: "robot simulation",
            what: format!(
                "the inertia matrix at q = {} is not positive definite: the parameters are not those of a physical robot",
                short(q)
            ),
        };
        let share = self.inertia_floor.ok_or_else(not_physical)?;
        let floored = floor_eigenvalues(mass.clone(), share).ok_or_else(not_physical)?;
        let rhs = DVector::from_column_slice(out);
        out.copy_from_slice(floored.solve(&rhs).as_slice());
        Ok(true)
    }

    /// [`RobotPlant::acceleration_into`] with the inertia matrix factored by the last call
    /// of it on `scratch` (which must have succeeded without flooring), the bias and the
    /// joints' other terms evaluated at (q, q̇): the forward dynamics of an RK4 step's later
    /// stages when the inertia matrix is taken once per step.
    pub(crate) fn acceleration_frozen_into(
        &self,
        scratch: &mut PlantScratch,
        (q, qd, tau): (&[f64], &[f64], &[f64]),
        out: &mut [f64],
    ) -> Result<()> {
        finite_state((q, qd, tau))?;
        bias_into(&self.chain, &mut scratch.dynamics, (q, qd), out);
        for j in 0..self.dof() {
            let (_, effort) = self.joint_terms(j, q[j], qd[j]);
            out[j] = tau[j] - out[j] - effort;
        }
        self.subtract_motor_efforts(out, (q, qd));
        let n = out.len();
        let mut rhs = nalgebra::DVectorViewMut::from_slice(out, n);
        scratch
            .factor
            .solve_lower_triangular_unchecked_mut(&mut rhs);
        scratch
            .factor
            .ad_solve_lower_triangular_unchecked_mut(&mut rhs);
        Ok(())
    }
}

/// An error unless the state (q, q̇) and the efforts are finite: a loop that diverged.
fn finite_state((q, qd, tau): (&[f64], &[f64], &[f64])) -> Result<()> {
    if q.iter().chain(qd).chain(tau).any(|x| !x.is_finite()) {
        return Err(Error::NonFinite {
            stage: "robot simulation",
            what: "the state diverged: the parameters or the gains do not give a stable loop"
                .to_string(),
        });
    }
    Ok(())
}

/// A state for a message: four decimals each, or four digits and an exponent when large
/// (a diverged state reaches 1e260).
fn short(values: &[f64]) -> String {
    let each: Vec<String> = values
        .iter()
        .map(|v| {
            if v.abs() < 1e4 {
                format!("{v:.4}")
            } else {
                format!("{v:.3e}")
            }
        })
        .collect();
    format!("[{}]", each.join(", "))
}

/// The buffers of a plant's forward-dynamics calls: the passes', the inertia matrix and
/// its factor.
#[derive(Debug, Clone)]
pub(crate) struct PlantScratch {
    dynamics: DynamicsScratch,
    mass: DMatrix<f64>,
    factor: DMatrix<f64>,
}

impl PlantScratch {
    pub(crate) fn new(plant: &RobotPlant) -> Self {
        let n = plant.dof();
        PlantScratch {
            dynamics: DynamicsScratch::new(&plant.chain),
            mass: DMatrix::zeros(n, n),
            factor: DMatrix::zeros(n, n),
        }
    }
}

/// `m` with its eigenvalues raised to at least `share` of the largest, factored; None when
/// no eigenvalue is positive.
fn floor_eigenvalues(
    m: DMatrix<f64>,
    share: f64,
) -> Option<nalgebra::Cholesky<f64, nalgebra::Dyn>> {
    let eigen = m.symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    if !(largest > 0.0) {
        return None;
    }
    let floor = share * largest;
    let values = eigen.eigenvalues.map(|l| l.max(floor));
    let rebuilt =
        &eigen.eigenvectors * DMatrix::from_diagonal(&values) * eigen.eigenvectors.transpose();
    rebuilt.cholesky()
}
