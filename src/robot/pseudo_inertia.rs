//! A rigid body's pseudo-inertia J = [[Σ, h], [hᵀ, m]]: Σ = ½ tr(I)·𝟙 − I, the second
//! moment of its mass about the frame's origin, h its first moment, m its mass.
//!
//! Why: a body is physical exactly when J is positive semidefinite (Wensing, Kim & Slotine,
//! "Linear matrix inequalities for physically consistent inertial parameter
//! identification", IEEE RA-L 2017); that one condition holds mass ≥ 0 and the inertia about
//! the centre of mass with its triangle inequalities. J is linear in the ten standard
//! parameters, so "physical" is a convex set of them, which
//! [`super::nearest_physical`] searches.

use nalgebra::{Matrix3, Matrix4, SymmetricEigen};

/// The standard parameters (m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz; the inertia about
/// the frame's origin) of the pseudo-inertia `j`.
pub fn standard_of_pseudo_inertia(j: &Matrix4<f64>) -> [f64; 10] {
    let sigma = j.fixed_view::<3, 3>(0, 0);
    let inertia = Matrix3::identity() * sigma.trace() - sigma;
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        inertia[(0, 0)],
        inertia[(0, 1)],
        inertia[(1, 1)],
        inertia[(0, 2)],
        inertia[(1, 2)],
        inertia[(2, 2)],
    ]
}

/// The pseudo-inertia of the standard parameters `p`.
pub fn pseudo_inertia(p: &[f64; 10]) -> Matrix4<f64> {
    let inertia = Matrix3::new(p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9]);
    let sigma = Matrix3::identity() * (0.5 * inertia.trace()) - inertia;
    let mut j = Matrix4::zeros();
    j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
    for k in 0..3 {
        j[(k, 3)] = p[1 + k];
        j[(3, k)] = p[1 + k];
    }
    j[(3, 3)] = p[0];
    j
}

/// ∂J/∂pᵢ for each standard parameter pᵢ (J is linear in them).
pub fn unit_pseudo_inertias() -> [Matrix4<f64>; 10] {
    std::array::from_fn(|i| {
        let mut p = [0.0; 10];
        p[i] = 1.0;
        pseudo_inertia(&p)
    })
}

/// The pseudo-inertia nearest `j` (in the Frobenius norm) whose eigenvalues are at least
/// `floor`: a strictly physical body to start a search from.
pub fn floored_pseudo_inertia(j: &Matrix4<f64>, floor: f64) -> Matrix4<f64> {
    let eigen = SymmetricEigen::new(*j);
    let values = eigen.eigenvalues.map(|v| v.max(floor));
    let v = eigen.eigenvectors;
    let floored = v * Matrix4::from_diagonal(&values) * v.transpose();
    (floored + floored.transpose()) * 0.5
}

/// The smallest eigenvalue of the pseudo-inertia of `p`, relative to its largest (1 for a
/// zero body): below zero the body is not physical.
pub fn weakest_pseudo_inertia(p: &[f64; 10]) -> f64 {
    let eigen = SymmetricEigen::new(pseudo_inertia(p)).eigenvalues;
    let largest = eigen.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if largest == 0.0 {
        return 1.0;
    }
    eigen.iter().fold(f64::INFINITY, |a, &v| a.min(v)) / largest
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::BodyInertia;
    use nalgebra::Vector3;

    /// A rod of 2 kg along x, centre at (0.1, 0.2, -0.3), tilted principal axes.
    fn body() -> [f64; 10] {
        let inertia_com = Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.3, 0.002, 0.0, 0.002, 0.31);
        BodyInertia::from_com(2.0, Vector3::new(0.1, 0.2, -0.3), inertia_com).dynamic_parameters()
    }

    #[test]
    fn pseudo_inertia_round_trips_the_standard_parameters() {
        let p = body();
        let back = standard_of_pseudo_inertia(&pseudo_inertia(&p));
        for (a, b) in p.iter().zip(&back) {
            assert!((a - b).abs() < 1e-15, "{a} {b}");
        }
    }

    #[test]
    fn a_body_breaking_the_triangle_inequality_is_not_physical() {
        // Izz > Ixx + Iyy about the centre of mass: positive masses and moments, not physical.
        let p = BodyInertia::from_com(
            1.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.3)),
        )
        .dynamic_parameters();
        assert!(weakest_pseudo_inertia(&p) < 0.0);
        assert!(weakest_pseudo_inertia(&body()) > 0.0);
    }

    #[test]
    fn flooring_a_body_makes_it_physical() {
        let p = BodyInertia::from_com(
            1.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(0.1, 0.1, 0.3)),
        )
        .dynamic_parameters();
        let floored = floored_pseudo_inertia(&pseudo_inertia(&p), 1e-9);
        assert!(floored.cholesky().is_some());
    }
}
