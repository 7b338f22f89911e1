//! Spatial vectors and rigid transforms: the algebra of the rigid-body dynamics.
//!
//! A motion (a twist, or its derivative) is a linear part and an angular part; a force (a
//! wrench) is a force and a moment. Both are expressed in a body's frame, at its origin,
//! with the linear part first, as pinocchio does, so that this module's regressor columns
//! and pinocchio's `computeJointTorqueRegressor` are the same numbers.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// A spatial motion vector: linear velocity of the frame's origin and angular velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    pub linear: Vector3<f64>,
    pub angular: Vector3<f64>,
}

/// A spatial force: the force and its moment about the frame's origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    pub linear: Vector3<f64>,
    pub angular: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        linear: Vector3::new(0.0, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, 0.0),
    };

    pub fn new(linear: Vector3<f64>, angular: Vector3<f64>) -> Self {
        Motion { linear, angular }
    }

    /// `self × m`: the motion cross product (how m changes seen from a frame moving at self).
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
            angular: self.angular.cross(&m.angular),
        }
    }

    /// `self ×* f`: the dual cross product acting on a force.
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            linear: self.angular.cross(&f.linear),
            angular: self.linear.cross(&f.linear) + self.angular.cross(&f.angular),
        }
    }

    pub fn scaled(&self, s: f64) -> Motion {
        Motion::new(self.linear * s, self.angular * s)
    }

    /// The power of a force on this motion (a joint torque when self is the joint's axis).
    pub fn dot(&self, f: &Force) -> f64 {
        self.linear.dot(&f.linear) + self.angular.dot(&f.angular)
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    fn add(self, m: Motion) -> Motion {
        Motion::new(self.linear + m.linear, self.angular + m.angular)
    }
}

impl Force {
    pub const ZERO: Force = Force {
        linear: Vector3::new(0.0, 0.0, 0.0),
        angular: Vector3::new(0.0, 0.0, 0.0),
    };
}

impl std::ops::Add for Force {
    type Output = Force;
    fn add(self, f: Force) -> Force {
        Force {
            linear: self.linear + f.linear,
            angular: self.angular + f.angular,
        }
    }
}

impl std::ops::AddAssign for Force {
    fn add_assign(&mut self, f: Force) {
        self.linear += f.linear;
        self.angular += f.angular;
    }
}

/// The placement of a child frame in its parent: rotation and the child origin's position,
/// both in the parent's coordinates (pinocchio's `SE3`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    pub rotation: Matrix3<f64>,
    pub translation: Vector3<f64>,
}

impl Transform {
    pub fn identity() -> Self {
        Transform {
            rotation: Matrix3::identity(),
            translation: Vector3::zeros(),
        }
    }

    /// URDF's `<origin xyz rpy>`: roll about x, then pitch about y, then yaw about z, all
    /// about the parent's fixed axes.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let rotation = Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
        Transform {
            rotation: *rotation.matrix(),
            translation: Vector3::from(xyz),
        }
    }

    /// The placement of a grandchild: `self` places the child in the parent, `inner` the
    /// grandchild in the child.
    pub fn compose(&self, inner: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * inner.rotation,
            translation: self.translation + self.rotation * inner.translation,
        }
    }

    /// A motion of the child, in the parent's frame.
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let angular = self.rotation * m.angular;
        Motion {
            linear: self.rotation * m.linear + self.translation.cross(&angular),
            angular,
        }
    }

    /// A motion of the parent, in the child's frame.
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        let rt = self.rotation.transpose();
        Motion {
            linear: rt * (m.linear - self.translation.cross(&m.angular)),
            angular: rt * m.angular,
        }
    }

    /// A force on the child, in the parent's frame (moment about the parent's origin).
    pub fn act_force(&self, f: &Force) -> Force {
        let linear = self.rotation * f.linear;
        Force {
            linear,
            angular: self.rotation * f.angular + self.translation.cross(&linear),
        }
    }
}

/// The skew matrix of v: `skew(v) · w = v × w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}
