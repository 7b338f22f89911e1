//! A body's inertia and its ten standard dynamic parameters.
//!
//! The rigid-body dynamics are linear in `m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz`:
//! the mass, the first moment m·c (c the centre of mass) and the rotational inertia about
//! the frame's origin (not about the centre of mass), all in the body's own frame. That is
//! what identification estimates, and the order is pinocchio's
//! (`Inertia::toDynamicParameters`).

use nalgebra::{Matrix3, Vector3};

use super::spatial::{Force, Motion, Transform, skew};

/// The standard parameters' names, in their order.
pub const STANDARD_NAMES: [&str; 10] = [
    "m", "mx", "my", "mz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
];

/// The standard parameters' units for a body on a revolute or prismatic joint.
pub const STANDARD_UNITS: [&str; 10] = [
    "kg", "kg·m", "kg·m", "kg·m", "kg·m²", "kg·m²", "kg·m²", "kg·m²", "kg·m²", "kg·m²",
];

/// Mass, first moment and rotational inertia about the frame's origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyInertia {
    pub mass: f64,
    /// m·c: the mass times the centre of mass.
    pub first_moment: Vector3<f64>,
    /// The rotational inertia about the frame's origin.
    pub rotational: Matrix3<f64>,
}

impl BodyInertia {
    pub fn zero() -> Self {
        BodyInertia {
            mass: 0.0,
            first_moment: Vector3::zeros(),
            rotational: Matrix3::zeros(),
        }
    }

    /// A body of `mass` whose centre of mass is at `com` with `inertia_com` about it,
    /// expressed in this frame's axes.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        let c = skew(&com);
        BodyInertia {
            mass,
            first_moment: com * mass,
            rotational: inertia_com - c * c * mass,
        }
    }

    /// Its mass, centre of mass and rotational inertia about the centre of mass (the form a
    /// URDF's `<inertial>` takes); a body without mass has its centre at the origin.
    pub fn about_com(&self) -> (f64, Vector3<f64>, Matrix3<f64>) {
        if self.mass.abs() <= f64::EPSILON * self.rotational.norm().max(1.0) {
            return (self.mass, Vector3::zeros(), self.rotational);
        }
        let com = self.first_moment / self.mass;
        let c = skew(&com);
        (self.mass, com, self.rotational + c * c * self.mass)
    }

    /// The same body seen from the parent frame that `placement` places this frame in.
    pub fn in_parent(&self, placement: &Transform) -> BodyInertia {
        let r = placement.rotation;
        let p = placement.translation;
        let h = r * self.first_moment;
        let rotational = r * self.rotational * r.transpose();
        // About the parent's origin: I_O' = R I_O Rᵀ − [p][h] − [h][p] − m [p]², written
        // with [a][b] = b aᵀ − (a·b) 1 (the simulation's inertia matrix calls this for
        // every body at every RK4 stage).
        let outer = h * p.transpose() + p * h.transpose() + p * p.transpose() * self.mass;
        let diagonal = 2.0 * p.dot(&h) + self.mass * p.norm_squared();
        BodyInertia {
            mass: self.mass,
            first_moment: h + p * self.mass,
            rotational: rotational - outer + Matrix3::from_diagonal_element(diagonal),
        }
    }

    pub fn added(&self, other: &BodyInertia) -> BodyInertia {
        BodyInertia {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            rotational: self.rotational + other.rotational,
        }
    }

    /// The ten standard parameters, in [`STANDARD_NAMES`]' order.
    pub fn dynamic_parameters(&self) -> [f64; 10] {
        let (h, i) = (self.first_moment, self.rotational);
        [
            self.mass,
            h.x,
            h.y,
            h.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(0, 2)],
            i[(1, 2)],
            i[(2, 2)],
        ]
    }

    /// The body whose standard parameters are `p` (any ten numbers: the dynamics are
    /// linear in them, physical or not).
    pub fn from_dynamic_parameters(p: &[f64; 10]) -> Self {
        BodyInertia {
            mass: p[0],
            first_moment: Vector3::new(p[1], p[2], p[3]),
            rotational: Matrix3::new(p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9]),
        }
    }

    /// The momentum of the body moving at `v`: `I·v`.
    pub fn momentum(&self, v: &Motion) -> Force {
        Force {
            linear: v.linear * self.mass - self.first_moment.cross(&v.angular),
            angular: self.first_moment.cross(&v.linear) + self.rotational * v.angular,
        }
    }

    /// The force the body needs to move at `v` with acceleration `a`: `I·a + v ×* I·v`.
    pub fn force(&self, v: &Motion, a: &Motion) -> Force {
        self.momentum(a) + v.cross_force(&self.momentum(v))
    }
}

/// The force of each standard parameter at unit value: column k of the body's 6×10
/// regressor, `force(v, a) = Σ_k p_k · columns[k]`. Written out per parameter (the regressor
/// needs it at every sample of every body): with v = (v, ω) and a = (a, α),
/// - m gives (a + ω × v, 0);
/// - the first moment's eᵢ gives (−eᵢ × α − ω × (eᵢ × ω), eᵢ × a − v × (eᵢ × ω) + ω × (eᵢ × v));
/// - a rotational entry E (eₐeₐᵀ, or eₐe_bᵀ + e_beₐᵀ off the diagonal) gives (0, Eα + ω × Eω).
pub fn force_columns(v: &Motion, a: &Motion) -> [Force; 10] {
    let (vl, w) = (v.linear, v.angular);
    let (al, aw) = (a.linear, a.angular);
    let mass = Force {
        linear: al + w.cross(&vl),
        angular: Vector3::zeros(),
    };
    let first_moment = |i: usize| {
        let e = Vector3::ith(i, 1.0);
        let e_w = e.cross(&w);
        Force {
            linear: -e.cross(&aw) - w.cross(&e_w),
            angular: e.cross(&al) - vl.cross(&e_w) + w.cross(&e.cross(&vl)),
        }
    };
    let rotational = |x: usize, y: usize| {
        let entry = |u: &Vector3<f64>| {
            let mut out = Vector3::zeros();
            out[x] += u[y];
            if x != y {
                out[y] += u[x];
            }
            out
        };
        Force {
            linear: Vector3::zeros(),
            angular: entry(&aw) + w.cross(&entry(&w)),
        }
    };
    [
        mass,
        first_moment(0),
        first_moment(1),
        first_moment(2),
        rotational(0, 0),
        rotational(0, 1),
        rotational(1, 1),
        rotational(0, 2),
        rotational(1, 2),
        rotational(2, 2),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The written-out columns are the forces of the unit bodies.
    #[test]
    fn force_columns_are_the_unit_bodies_forces() {
        let v = Motion::new(Vector3::new(0.3, -1.2, 0.7), Vector3::new(-0.4, 0.9, 1.6));
        let a = Motion::new(Vector3::new(2.1, 0.5, -9.8), Vector3::new(0.2, -3.3, 0.8));
        for (k, column) in force_columns(&v, &a).iter().enumerate() {
            let mut unit = [0.0; 10];
            unit[k] = 1.0;
            let expected = BodyInertia::from_dynamic_parameters(&unit).force(&v, &a);
            let gap = (column.linear - expected.linear).norm()
                + (column.angular - expected.angular).norm();
            assert!(gap < 1e-14, "column {k}: {column:?} against {expected:?}");
        }
    }

    /// The body seen from the parent is the skew-matrix formula's.
    #[test]
    fn about_com_undoes_from_com() {
        let inertia = Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.1);
        let com = Vector3::new(0.1, -0.2, 0.3);
        let (m, c, i) = BodyInertia::from_com(2.5, com, inertia).about_com();
        assert!((m - 2.5).abs() < 1e-15 && (c - com).norm() < 1e-15);
        assert!((i - inertia).norm() < 1e-14, "{i}");
    }

    #[test]
    fn in_parent_is_the_parallel_axis_theorem() {
        let body = BodyInertia::from_com(
            2.5,
            Vector3::new(0.1, -0.3, 0.2),
            Matrix3::new(0.4, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.2),
        );
        let placement = Transform::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -1.1, 2.0]);
        let seen = body.in_parent(&placement);
        let (r, p) = (placement.rotation, placement.translation);
        let h = r * body.first_moment;
        let (sp, sh) = (skew(&p), skew(&h));
        let expected =
            r * body.rotational * r.transpose() - sp * sh - sh * sp - sp * sp * body.mass;
        assert!((seen.rotational - expected).norm() < 1e-14);
        assert!((seen.first_moment - (h + p * body.mass)).norm() < 1e-15);
    }
}
