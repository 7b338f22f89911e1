//! The rigid-body dynamics of a chain: inverse dynamics, its regressor in the standard
//! parameters, the joint-space inertia matrix and the forward dynamics.
//!
//! All of them start from the same recursive pass from base to tip (each body's velocity
//! and acceleration in its own frame, gravity entering as an upward acceleration of the
//! base), then go back from tip to base collecting forces (Newton–Euler). The regressor
//! goes back with each body's 6×10 force columns instead of its force, so that
//! `regressor(q, q̇, q̈) · standard_parameters = inverse_dynamics(q, q̇, q̈)` holds
//! identically; both are checked against pinocchio in `tests/robot.rs`.

use nalgebra::{DMatrix, DVector};

use super::chain::Chain;
use super::inertia::force_columns;
use super::spatial::{Force, Motion, Transform};
use crate::error::{Error, Result};

/// Each body's placement in its parent, velocity and acceleration, in its own frame.
struct Kinematics {
    placements: Vec<Transform>,
    velocities: Vec<Motion>,
    accelerations: Vec<Motion>,
}

/// Every joint's frame at q in its parent joint's frame.
fn placements(chain: &Chain, q: &[f64]) -> Vec<Transform> {
    chain
        .joints
        .iter()
        .zip(q)
        .map(|(j, &qi)| j.placement_at(qi))
        .collect()
}

/// The base-to-tip pass. `with_gravity` false gives the accelerations of the motion alone.
fn kinematics(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64], with_gravity: bool) -> Kinematics {
    kinematics_at(chain, placements(chain, q), qd, qdd, with_gravity)
}

/// The base-to-tip pass at the joints' `placements`.
fn kinematics_at(
    chain: &Chain,
    placements: Vec<Transform>,
    qd: &[f64],
    qdd: &[f64],
    with_gravity: bool,
) -> Kinematics {
    let n = chain.dof();
    let base_acceleration = if with_gravity {
        Motion::new(-chain.gravity, nalgebra::Vector3::zeros())
    } else {
        Motion::ZERO
    };
    let mut velocities: Vec<Motion> = Vec::with_capacity(n);
    let mut accelerations: Vec<Motion> = Vec::with_capacity(n);
    for (i, joint) in chain.joints.iter().enumerate() {
        let placement = &placements[i];
        let (v_parent, a_parent) = match joint.parent {
            Some(p) => (velocities[p], accelerations[p]),
            None => (Motion::ZERO, base_acceleration),
        };
        let s = joint.subspace();
        let joint_velocity = s.scaled(qd[i]);
        let v = placement.act_inv_motion(&v_parent) + joint_velocity;
        let a = placement.act_inv_motion(&a_parent) + s.scaled(qdd[i]) + v.cross(&joint_velocity);
        velocities.push(v);
        accelerations.push(a);
    }
    Kinematics {
        placements,
        velocities,
        accelerations,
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
    efforts(chain, &kinematics(chain, q, qd, qdd, true))
}

fn efforts(chain: &Chain, k: &Kinematics) -> DVector<f64> {
    let n = chain.dof();
    let mut forces: Vec<Force> = (0..n)
        .map(|i| {
            chain.joints[i]
                .body
                .force(&k.velocities[i], &k.accelerations[i])
        })
        .collect();
    let mut tau = DVector::zeros(n);
    for i in (0..n).rev() {
        tau[i] = chain.joints[i].subspace().dot(&forces[i]);
        if let Some(p) = chain.joints[i].parent {
            let f = k.placements[i].act_force(&forces[i]);
            forces[p] += f;
        }
    }
    tau
}

/// The regressor of the inverse dynamics in the standard parameters: n rows, 10 columns
/// per joint (the joint's body, in [`super::inertia::STANDARD_NAMES`]' order).
pub fn regressor(chain: &Chain, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
    check_lengths(chain, &[q, qd, qdd]);
    let n = chain.dof();
    let k = kinematics(chain, q, qd, qdd, true);
    let mut w = DMatrix::zeros(n, 10 * n);
    for body in 0..n {
        // The body's force columns, carried down to each joint that supports it.
        let mut columns = force_columns(&k.velocities[body], &k.accelerations[body]);
        let mut joint = Some(body);
        while let Some(j) = joint {
            let s = chain.joints[j].subspace();
            for (c, f) in columns.iter().enumerate() {
                w[(j, 10 * body + c)] = s.dot(f);
            }
            joint = chain.joints[j].parent;
            if joint.is_some() {
                for f in columns.iter_mut() {
                    *f = k.placements[j].act_force(f);
                }
            }
        }
    }
    w
}

/// The joint-space inertia matrix M(q), by the composite-rigid-body algorithm: each joint
/// carries the inertia of everything beyond it, Mᵢᵢ is that inertia seen along its own
/// axis, and the force of a unit q̈ᵢ, carried toward the base, gives Mᵢⱼ for each joint j
/// it passes.
pub fn mass_matrix(chain: &Chain, q: &[f64]) -> DMatrix<f64> {
    assert_eq!(
        q.len(),
        chain.dof(),
        "a joint vector's length is the chain's dof"
    );
    mass_matrix_at(chain, &placements(chain, q))
}

/// The inertia matrix at the joints' `placements`.
fn mass_matrix_at(chain: &Chain, placements: &[Transform]) -> DMatrix<f64> {
    let n = chain.dof();
    let mut composite: Vec<_> = chain.joints.iter().map(|j| j.body).collect();
    for i in (0..n).rev() {
        if let Some(p) = chain.joints[i].parent {
            let seen_from_parent = composite[i].in_parent(&placements[i]);
            composite[p] = composite[p].added(&seen_from_parent);
        }
    }
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        let mut force = composite[i].momentum(&chain.joints[i].subspace());
        m[(i, i)] = chain.joints[i].subspace().dot(&force);
        let mut j = i;
        while let Some(p) = chain.joints[j].parent {
            force = placements[j].act_force(&force);
            j = p;
            let mij = chain.joints[j].subspace().dot(&force);
            m[(i, j)] = mij;
            m[(j, i)] = mij;
        }
    }
    m
}

/// The inertia matrix M(q) and the bias efforts c(q, q̇) (gravity, Coriolis and
/// centrifugal: the inverse dynamics at q̈ = 0), the joints' placements found once for both.
pub fn mass_matrix_and_bias(chain: &Chain, q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DVector<f64>) {
    check_lengths(chain, &[q, qd]);
    let placements = placements(chain, q);
    let m = mass_matrix_at(chain, &placements);
    let zero = vec![0.0; chain.dof()];
    let bias = efforts(chain, &kinematics_at(chain, placements, qd, &zero, true));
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
