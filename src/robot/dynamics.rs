//! The rigid-body dynamics of a chain: inverse dynamics, its regressor in the standard
//! parameters, the joint-space inertia matrix and the forward dynamics.
//!
//! All of them start from the same recursive pass from base to tip (each body's velocity
//! and acceleration in its own frame, gravity entering as an upward acceleration of the
//! base), then go back from tip to base collecting forces (Newton–Euler). The regressor
//! takes each body's 6×10 force columns and, instead of carrying the ten forces down to
//! every joint that supports the body, carries each joint's axis up to the body (one
//! motion transform per pair instead of ten force transforms: the power S·(X*f) is
//! (X⁻¹S)·f), so that `regressor(q, q̇, q̈) · standard_parameters =
//! inverse_dynamics(q, q̇, q̈)` holds identically; both are checked against pinocchio in
//! `tests/robot.rs`.
//!
//! A simulation calls the forward dynamics hundreds of thousands of times and the
//! identification the regressor at every sample, so the passes write into a
//! [`DynamicsScratch`] sized once for the chain: allocating each call's buffers cost more
//! than its arithmetic.

use nalgebra::{DMatrix, DVector};

use super::chain::{Chain, JointPlacement};
use super::inertia::{BodyInertia, force_columns};
use super::spatial::{Force, Motion, Transform};
use crate::error::{Error, Result};

/// The buffers of the recursive passes for one chain: each joint's placement in its
/// parent, each body's velocity, acceleration and force, the composite inertias, and an
/// axis carried up the chain.
#[derive(Debug, Clone)]
pub struct DynamicsScratch {
    placements: Vec<Transform>,
    velocities: Vec<Motion>,
    accelerations: Vec<Motion>,
    forces: Vec<Force>,
    composite: Vec<BodyInertia>,
    carried: Vec<Option<Motion>>,
    /// Per joint, its placement as a function of q, precomputed.
    placement_of_q: Vec<JointPlacement>,
}

impl DynamicsScratch {
    pub fn new(chain: &Chain) -> Self {
        let n = chain.dof();
        DynamicsScratch {
            placements: vec![Transform::identity(); n],
            velocities: vec![Motion::ZERO; n],
            accelerations: vec![Motion::ZERO; n],
            forces: vec![Force::ZERO; n],
            composite: vec![BodyInertia::zero(); n],
            carried: vec![None; n],
            placement_of_q: chain.joints.iter().map(JointPlacement::of).collect(),
        }
    }

    /// Every joint's frame at q in its parent joint's frame.
    fn place(&mut self, chain: &Chain, q: &[f64]) {
        debug_assert_eq!(
            self.placement_of_q.len(),
            chain.dof(),
            "a scratch of this chain"
        );
        for ((placement, of_q), &qi) in self.placements.iter_mut().zip(&self.placement_of_q).zip(q)
        {
            *placement = of_q.at(qi);
        }
    }

    /// The base-to-tip pass at the current placements, gravity entering as the base's
    /// upward acceleration; `qdd` None is the chain at zero joint acceleration.
    fn move_out(&mut self, chain: &Chain, qd: &[f64], qdd: Option<&[f64]>) {
        let base_acceleration = Motion::new(-chain.gravity, nalgebra::Vector3::zeros());
        for (i, joint) in chain.joints.iter().enumerate() {
            let placement = &self.placements[i];
            let (v_parent, a_parent) = match joint.parent {
                Some(p) => (self.velocities[p], self.accelerations[p]),
                None => (Motion::ZERO, base_acceleration),
            };
            let s = joint.subspace();
            let joint_velocity = s.scaled(qd[i]);
            let v = placement.act_inv_motion(&v_parent) + joint_velocity;
            let joint_acceleration = s.scaled(qdd.map_or(0.0, |qdd| qdd[i]));
            let a =
                placement.act_inv_motion(&a_parent) + joint_acceleration + v.cross(&joint_velocity);
            self.velocities[i] = v;
            self.accelerations[i] = a;
        }
    }

    /// The tip-to-base pass: the joint efforts of the current motion.
    fn efforts_into(&mut self, chain: &Chain, tau: &mut [f64]) {
        for (i, joint) in chain.joints.iter().enumerate() {
            self.forces[i] = joint
                .body
                .force(&self.velocities[i], &self.accelerations[i]);
        }
        for i in (0..chain.dof()).rev() {
            tau[i] = chain.joints[i].subspace().dot(&self.forces[i]);
            if let Some(p) = chain.joints[i].parent {
                let f = self.placements[i].act_force(&self.forces[i]);
                self.forces[p] += f;
            }
        }
    }

    /// The composite-rigid-body algorithm at the current placements: each joint carries
    /// the inertia of everything beyond it, Mᵢᵢ is that inertia seen along its own axis,
    /// and the force of a unit q̈ᵢ, carried toward the base, gives Mᵢⱼ for each joint j it
    /// passes.
    fn mass_matrix_into(&mut self, chain: &Chain, m: &mut DMatrix<f64>) {
        let n = chain.dof();
        for (composite, joint) in self.composite.iter_mut().zip(&chain.joints) {
            *composite = joint.body;
        }
        for i in (0..n).rev() {
            if let Some(p) = chain.joints[i].parent {
                let seen_from_parent = self.composite[i].in_parent(&self.placements[i]);
                self.composite[p] = self.composite[p].added(&seen_from_parent);
            }
        }
        m.fill(0.0);
        for i in 0..n {
            let mut force = self.composite[i].momentum(&chain.joints[i].subspace());
            m[(i, i)] = chain.joints[i].subspace().dot(&force);
            let mut j = i;
            while let Some(p) = chain.joints[j].parent {
                force = self.placements[j].act_force(&force);
                j = p;
                let mij = chain.joints[j].subspace().dot(&force);
                m[(i, j)] = mij;
                m[(j, i)] = mij;
            }
        }
    }

    /// The rigid bodies' regressor at the current motion into `w` (n rows), body b's ten
    /// columns starting at `offsets[b]`; the columns of bodies a joint does not support
    /// are left as they were (zero in a zeroed `w`).
    fn regressor_into(&mut self, chain: &Chain, offsets: &[usize], w: &mut DMatrix<f64>) {
        let n = chain.dof();
        let columns: Vec<[Force; 10]> = (0..n)
            .map(|b| force_columns(&self.velocities[b], &self.accelerations[b]))
            .collect();
        for j in 0..n {
            self.carry_axis(chain, j);
            for (b, axis) in self.carried.iter().enumerate().skip(j) {
                let Some(axis) = axis else { continue };
                for (c, f) in columns[b].iter().enumerate() {
                    w[(j, offsets[b] + c)] = axis.dot(f);
                }
            }
        }
    }

    /// Joint j's axis seen from every body it moves (None for the others).
    fn carry_axis(&mut self, chain: &Chain, j: usize) {
        self.carried.fill(None);
        self.carried[j] = Some(chain.joints[j].subspace());
        for b in j + 1..chain.dof() {
            let from_parent = chain.joints[b].parent.and_then(|p| self.carried[p]);
            self.carried[b] = from_parent.map(|axis| self.placements[b].act_inv_motion(&axis));
        }
    }
}

fn check_lengths(chain: &Chain, vectors: &[&[f64]]) {
    for v in vectors {
        assert_eq!(
            v.len(),
            chain.dof(),
            "a joint vector's length is the chain's dof"
        );
    }
}

/// The joint efforts that move the chain at (q, q̇, q̈) under gravity (recursive
/// Newton–Euler).
pub fn inverse_dynamics(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DVector<f64> {
    check_lengths(chain, &[q, qd, qdd]);
    let mut scratch = DynamicsScratch::new(chain);
    scratch.place(chain, q);
    scratch.move_out(chain, qd, Some(qdd));
    let mut tau = DVector::zeros(chain.dof());
    scratch.efforts_into(chain, tau.as_mut_slice());
    tau
}

/// The gravity efforts g(q) of the chain at rest at `q`, into `tau`, with the buffers of
/// `scratch` (`zeros`: a joint vector of zeros): at rest, the bias efforts are gravity's
/// alone (a zero acceleration given or none: the same bits).
pub(crate) fn gravity_into(
    chain: &Chain,
    scratch: &mut DynamicsScratch,
    (q, zeros): (&[f64], &[f64]),
    tau: &mut [f64],
) {
    bias_into(chain, scratch, (q, zeros), tau);
}

/// The regressor of the inverse dynamics in the standard parameters: n rows, 10 columns
/// per joint (the joint's body, in [`super::inertia::STANDARD_NAMES`]' order).
pub fn regressor(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    let n = chain.dof();
    let offsets: Vec<usize> = (0..n).map(|b| 10 * b).collect();
    let mut w = DMatrix::zeros(n, 10 * n);
    regressor_into(
        chain,
        &mut DynamicsScratch::new(chain),
        (q, qd, qdd),
        &offsets,
        &mut w,
    );
    w
}

/// The regressor at the motion `(q, q̇, q̈)` written into the zeroed rows of `w`, body
/// b's ten columns from `offsets[b]`.
pub(crate) fn regressor_into(
    chain: &Chain,
    scratch: &mut DynamicsScratch,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    offsets: &[usize],
    w: &mut DMatrix<f64>,
) {
    check_lengths(chain, &[q, qd, qdd]);
    scratch.place(chain, q);
    scratch.move_out(chain, qd, Some(qdd));
    scratch.regressor_into(chain, offsets, w);
}

/// The joint-space inertia matrix M(q), by the composite-rigid-body algorithm.
pub fn mass_matrix(chain: &Chain, q: &[f64]) -> DMatrix<f64> {
    check_lengths(chain, &[q]);
    let mut scratch = DynamicsScratch::new(chain);
    scratch.place(chain, q);
    let mut m = DMatrix::zeros(chain.dof(), chain.dof());
    scratch.mass_matrix_into(chain, &mut m);
    m
}

/// The inertia matrix M(q) into `m` and the bias efforts c(q, q̇) (gravity, Coriolis and
/// centrifugal: the inverse dynamics at q̈ = 0) into `bias`, the joints' placements found
/// once for both.
pub fn mass_matrix_and_bias_into(
    chain: &Chain,
    scratch: &mut DynamicsScratch,
    (q, qd): (&[f64], &[f64]),
    m: &mut DMatrix<f64>,
    bias: &mut [f64],
) {
    check_lengths(chain, &[q, qd, bias]);
    scratch.place(chain, q);
    scratch.mass_matrix_into(chain, m);
    scratch.move_out(chain, qd, None);
    scratch.efforts_into(chain, bias);
}

/// The bias efforts c(q, q̇) alone (Coriolis, centrifugal and gravity) into `bias`, with
/// the buffers of `scratch`: [`mass_matrix_and_bias_into`] without the inertia matrix.
pub(crate) fn bias_into(
    chain: &Chain,
    scratch: &mut DynamicsScratch,
    (q, qd): (&[f64], &[f64]),
    bias: &mut [f64],
) {
    check_lengths(chain, &[q, qd, bias]);
    scratch.place(chain, q);
    scratch.move_out(chain, qd, None);
    scratch.efforts_into(chain, bias);
}

/// The inertia matrix M(q) and the bias efforts c(q, q̇).
pub fn mass_matrix_and_bias(chain: &Chain, q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    let n = chain.dof();
    let (mut m, mut bias) = (DMatrix::zeros(n, n), DVector::zeros(n));
    let mut scratch = DynamicsScratch::new(chain);
    mass_matrix_and_bias_into(chain, &mut scratch, (q, qd), &mut m, bias.as_mut_slice());
    (m, bias)
}

/// The joint accelerations the efforts `tau` give at (q, q̇): M(q)⁻¹ (τ − c(q, q̇)), c the
/// Coriolis, centrifugal and gravity efforts.
pub fn forward_dynamics(chain: &Chain, q: &[f64], qd: &[f64], tau: &[f64]) -> Result<DVector<f64>> {
    check_lengths(chain, &[q, qd, tau]);
    let (m, bias) = mass_matrix_and_bias(chain, q, qd);
    let rhs = DVector::from_column_slice(tau) - bias;
    let cholesky = m.cholesky().ok_or_else(|| Error::NonFinite {
        stage: "forward dynamics",
        what: format!(
            "the inertia matrix of `{}` is not positive definite",
            chain.name
        ),
    })?;
    Ok(cholesky.solve(&rhs))
}
