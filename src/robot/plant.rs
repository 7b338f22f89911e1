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

use nalgebra::{DMatrix, DVector};

use super::chain::Chain;
use super::dynamics::{inverse_dynamics, mass_matrix};
use super::model::RobotModel;
use crate::error::{Error, Result};
use crate::model::{ColumnKind, Motion};

/// The smooth sign's velocity scale when none is given, in the joint's unit per second.
pub const DEFAULT_SMOOTH_SIGN: f64 = 1e-2;

/// The robot at parameters θ, ready to integrate.
#[derive(Debug, Clone)]
pub struct RobotPlant {
    chain: Chain,
    /// Per joint, its columns and their parameters.
    terms: Vec<Vec<(ColumnKind, f64)>>,
    smooth_sign: f64,
}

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
        let mut at = 0;
        for j in 0..model.chain.dof() {
            bodies.extend_from_slice(&theta[at..at + 10]);
            at += 10;
            let columns = model.joint_columns(j);
            terms.push(
                columns
                    .iter()
                    .zip(&theta[at..at + columns.len()])
                    .map(|(c, &p)| (c.kind, p))
                    .collect(),
            );
            at += columns.len();
        }
        Ok(RobotPlant {
            chain: model.chain.with_standard_parameters(&bodies),
            terms,
            smooth_sign,
        })
    }

    pub fn dof(&self) -> usize {
        self.chain.dof()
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

    /// The joint accelerations under the efforts `tau` at (q, q̇).
    pub fn acceleration(&self, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<DVector<f64>> {
        let n = self.dof();
        let zero = vec![0.0; n];
        let mut m: DMatrix<f64> = mass_matrix(&self.chain, q);
        let mut rhs = DVector::from_column_slice(tau) - inverse_dynamics(&self.chain, q, qd, &zero);
        for j in 0..n {
            let (armature, effort) = self.joint_terms(j, q[j], qd[j]);
            m[(j, j)] += armature;
            rhs[j] -= effort;
        }
        let cholesky = m.cholesky().ok_or_else(|| Error::NonFinite {
            stage: "robot simulation",
            what: format!(
                "the inertia matrix at q = {q:?} is not positive definite: the parameters are not those of a physical robot"
            ),
        })?;
        Ok(cholesky.solve(&rhs))
    }
}
