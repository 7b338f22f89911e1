//! A kinematic tree of moving joints: what the dynamics need of a robot, and nothing else.
//!
//! Each moving joint carries the body it moves (its child link with every link fixed to it
//! merged in), expressed in the joint's frame. Joints are ordered so that a parent comes
//! before its children, as a URDF chain reads from base to tip; a serial robot is the
//! case where every joint's parent is the one before it.

use nalgebra::{Matrix3, Vector3};

use super::inertia::BodyInertia;
use super::spatial::{Motion, Transform, skew};

/// How a joint moves its child.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// About its axis, q in radians.
    Revolute,
    /// Along its axis, q in metres.
    Prismatic,
}

impl JointKind {
    /// The unit of the joint's effort.
    pub fn effort_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "N·m",
            JointKind::Prismatic => "N",
        }
    }

    pub fn position_unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
}

/// A moving joint and the body it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    pub name: String,
    pub kind: JointKind,
    /// The index of the moving joint this one hangs from; None for the robot's base.
    pub parent: Option<usize>,
    /// The joint's frame at q = 0 in its parent joint's frame (the fixed links between
    /// them folded in).
    pub placement: Transform,
    /// The unit axis in the joint's own frame.
    pub axis: Vector3<f64>,
    /// The body the joint moves, in the joint's frame.
    pub body: BodyInertia,
    /// The URDF's position limits, if it gives them (lower, upper).
    pub limits: Option<(f64, f64)>,
    /// The URDF's speed, acceleration and effort limits, where it gives them (positive).
    pub motion_limits: MotionLimits,
}

/// A joint's limits on its speed (unit/s), acceleration (unit/s²) and effort (N·m or N):
/// None where none is given.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MotionLimits {
    pub speed: Option<f64>,
    pub acceleration: Option<f64>,
    pub effort: Option<f64>,
}

impl ChainJoint {
    /// The joint's frame at position q in its parent joint's frame (many positions of one
    /// joint: [`JointPlacement`]).
    pub fn placement_at(&self, q: f64) -> Transform {
        JointPlacement::of(self).at(q)
    }

    /// The positions random states and excitations are drawn in: the URDF's limits, within
    /// ±π (a continuous joint, or one without limits, gets ±π).
    pub fn sampling_range(&self) -> (f64, f64) {
        use std::f64::consts::PI;
        let (lo, hi) = self.limits.unwrap_or((-PI, PI));
        (lo.max(-PI), hi.min(PI))
    }

    /// The joint's motion subspace: the body's motion per unit of q̇.
    pub fn subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(Vector3::zeros(), self.axis),
            JointKind::Prismatic => Motion::new(self.axis, Vector3::zeros()),
        }
    }
}

/// A joint's frame in its parent's as a function of q, precomputed: rotation
/// R₀ + sin q·A + (1 − cos q)·B and translation p₀ for a revolute joint (Rodrigues' formula
/// in the parent's frame, A = R₀\[a\], B = R₀\[a\]², a the axis), rotation R₀ and translation
/// p₀ + q·d for a prismatic one (d = R₀a). The dynamics place every joint at every sample
/// and RK4 stage, so the products that do not depend on q are made once.
#[derive(Debug, Clone)]
pub enum JointPlacement {
    Revolute {
        fixed: Transform,
        a: Matrix3<f64>,
        b: Matrix3<f64>,
    },
    Prismatic {
        fixed: Transform,
        direction: Vector3<f64>,
    },
}

impl JointPlacement {
    pub fn of(joint: &ChainJoint) -> Self {
        let fixed = joint.placement;
        match joint.kind {
            JointKind::Revolute => {
                let axis = skew(&joint.axis);
                JointPlacement::Revolute {
                    fixed,
                    a: fixed.rotation * axis,
                    b: fixed.rotation * axis * axis,
                }
            }
            JointKind::Prismatic => JointPlacement::Prismatic {
                fixed,
                direction: fixed.rotation * joint.axis,
            },
        }
    }

    /// The joint's frame at position q in its parent joint's frame.
    pub fn at(&self, q: f64) -> Transform {
        match self {
            JointPlacement::Revolute { fixed, a, b } => {
                let (sin, cos) = q.sin_cos();
                Transform {
                    rotation: fixed.rotation + a * sin + b * (1.0 - cos),
                    translation: fixed.translation,
                }
            }
            JointPlacement::Prismatic { fixed, direction } => Transform {
                rotation: fixed.rotation,
                translation: fixed.translation + direction * q,
            },
        }
    }
}

/// A robot's moving joints, parents first, and the gravity it moves in.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub name: String,
    pub joints: Vec<ChainJoint>,
    /// Gravity in the base frame, m/s².
    pub gravity: Vector3<f64>,
}

impl Chain {
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The standard parameters of every joint's body, joint after joint (10 each).
    pub fn standard_parameters(&self) -> Vec<f64> {
        self.joints
            .iter()
            .flat_map(|j| j.body.dynamic_parameters())
            .collect()
    }

    /// The names `<param>.<joint>` of [`Chain::standard_parameters`].
    pub fn standard_names(&self) -> Vec<String> {
        self.joints
            .iter()
            .flat_map(|j| {
                super::inertia::STANDARD_NAMES
                    .iter()
                    .map(move |p| format!("{p}.{}", j.name))
            })
            .collect()
    }

    /// The same chain with the bodies whose parameters are `p` (10 per joint).
    pub fn with_standard_parameters(&self, p: &[f64]) -> Chain {
        let mut chain = self.clone();
        for (joint, chunk) in chain.joints.iter_mut().zip(p.chunks_exact(10)) {
            let params: [f64; 10] = chunk.try_into().expect("chunks of ten");
            joint.body = BodyInertia::from_dynamic_parameters(&params);
        }
        chain
    }

    /// The moving joints' names, in order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints.iter().map(|j| j.name.clone()).collect()
    }

    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}
