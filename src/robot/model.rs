//! A robot's identification model: the links' rigid-body dynamics plus each joint's own
//! terms (rotor inertia, friction, offset, any term of the axis grammar).
//!
//! τⱼ = Σᵢ Wⱼᵢ(q, q̇, q̈) χᵢ + Σₖ φⱼₖ(qⱼ, q̇ⱼ, q̈ⱼ) θⱼₖ: the parameters are laid out joint by
//! joint, the ten standard parameters of the joint's body first, then its terms' columns,
//! each named `<param>.<joint>` (`Izz.shoulder_pan_joint`, `Fv.shoulder_pan_joint`).
//!
//! A coupled transmission's motor adds its own terms ([`MotorTerms`]): they act on the
//! motor's velocity, u = Σⱼ wⱼ q̇ⱼ, and reach every joint it turns with (wⱼ f on joint j).
//! Their columns follow the terms of the motor's own joint, named with an `m`
//! (`Iam.joint_6`: motor 6's inertia, as FIGAROH's `Iam6`).

use nalgebra::DMatrix;

use super::chain::{Chain, JointKind};
use super::dynamics::{DynamicsScratch, regressor_into};
use super::inertia::{STANDARD_NAMES, STANDARD_UNITS};
use crate::model::{Column, ColumnKind, Motion, Term, sgn};

/// Where each joint's parameters start in the regressor's columns, and the kinds of its
/// terms' columns.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ColumnLayout {
    offsets: Vec<usize>,
    kinds: Vec<Vec<ColumnKind>>,
    /// Per joint, the columns of its motor's terms after its own.
    motors: Vec<Option<PlacedMotor>>,
    count: usize,
}

impl ColumnLayout {
    /// How many columns a regressor in this layout has.
    pub(crate) fn count(&self) -> usize {
        self.count
    }

    /// The joint whose parameter column `index` is, and whether it is of the joint's body
    /// (else of one of its terms).
    pub(crate) fn owner(&self, index: usize) -> (usize, bool) {
        let joint = self.offsets.partition_point(|&o| o <= index) - 1;
        (joint, index - self.offsets[joint] < 10)
    }

    /// Whether joint j's row of the regressor can be non-zero in the column `index` of a
    /// term (its own joint's, or a motor's that turns with joint j).
    pub(crate) fn term_reaches(&self, index: usize, j: usize) -> bool {
        let (owner, _) = self.owner(index);
        match &self.motors[owner] {
            Some(motor) if index >= motor.start => {
                motor.weights.iter().any(|(joint, _)| *joint == j)
            }
            _ => owner == j,
        }
    }
}

/// Where a coupled motor's columns are in the layout.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PlacedMotor {
    /// Its first column.
    start: usize,
    /// Its velocity on the joint side: (joint, weight).
    weights: Vec<(usize, f64)>,
    kinds: Vec<ColumnKind>,
}

/// A motor's own terms (inertia, friction) on its velocity, when the transmission couples it
/// to more than its joint.
#[derive(Debug, Clone, PartialEq)]
pub struct MotorTerms {
    /// The joint the motor drives (its row of the transmission).
    pub joint: usize,
    /// The motor's velocity on the joint side: (joint, weight), u = Σⱼ wⱼ q̇ⱼ.
    pub weights: Vec<(usize, f64)>,
    pub terms: Vec<Term>,
}

/// A motor's motion (u, u̇, ü) at the joints' motion, from its velocity `weights`.
pub(crate) fn motor_motion(
    weights: &[(usize, f64)],
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
) -> (f64, f64, f64) {
    weights
        .iter()
        .fold((0.0, 0.0, 0.0), |(u, ud, udd), &(j, w)| {
            (u + w * q[j], ud + w * qd[j], udd + w * qdd[j])
        })
}

/// The chain and each moving joint's terms.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    pub chain: Chain,
    /// Per moving joint, in the chain's order.
    pub joint_terms: Vec<Vec<Term>>,
    /// The coupled motors' own terms, at most one entry per joint.
    pub motor_terms: Vec<MotorTerms>,
    /// The standard parameters (indices) that lead base parameters where they can (the
    /// description's `[base] leading`; empty: the pivoted decomposition chooses).
    pub preferred_leading: Vec<usize>,
}

impl RobotModel {
    pub fn new(chain: Chain, joint_terms: Vec<Vec<Term>>) -> Self {
        assert_eq!(chain.dof(), joint_terms.len(), "terms for every joint");
        RobotModel {
            chain,
            joint_terms,
            motor_terms: Vec::new(),
            preferred_leading: Vec::new(),
        }
    }

    /// This model with `preferred` (standard parameter indices) leading base parameters
    /// where they can.
    pub fn with_preferred_leading(self, preferred: Vec<usize>) -> Self {
        RobotModel {
            preferred_leading: preferred,
            ..self
        }
    }

    /// This model with the coupled motors' own terms.
    pub fn with_motor_terms(self, motor_terms: Vec<MotorTerms>) -> Self {
        RobotModel {
            motor_terms,
            ..self
        }
    }

    /// The motor terms of joint j's motor, if it has any.
    pub fn motor_of(&self, j: usize) -> Option<&MotorTerms> {
        self.motor_terms.iter().find(|m| m.joint == j)
    }

    /// The columns of joint j's own terms (not its motor's).
    fn own_columns(&self, j: usize) -> Vec<Column> {
        let kind = self.chain.joints[j].kind;
        with_joint_units(self.joint_terms[j].iter().flat_map(|t| t.columns()), kind)
    }

    /// The columns of joint j's motor's own terms, named with an `m` (`Iam`, `Fvm`).
    fn motor_columns(&self, j: usize) -> Vec<Column> {
        let kind = self.chain.joints[j].kind;
        let Some(motor) = self.motor_of(j) else {
            return Vec::new();
        };
        let columns = motor
            .terms
            .iter()
            .flat_map(|t| t.columns())
            .map(|c| Column {
                name: format!("{}m", c.name),
                ..c
            });
        with_joint_units(columns, kind)
    }

    /// The columns of joint j's terms, its motor's after its own, with the units of its
    /// kind of joint.
    pub fn joint_columns(&self, j: usize) -> Vec<Column> {
        let mut columns = self.own_columns(j);
        columns.extend(self.motor_columns(j));
        columns
    }

    /// How many of joint j's term columns are its own (the rest are its motor's).
    pub fn own_column_count(&self, j: usize) -> usize {
        self.own_columns(j).len()
    }

    /// Where each joint's parameters start (its body's ten, then its terms' columns), and
    /// one past the last joint's.
    pub fn parameter_offsets(&self) -> Vec<usize> {
        let mut offsets = Vec::with_capacity(self.chain.dof() + 1);
        let mut at = 0;
        for j in 0..self.chain.dof() {
            offsets.push(at);
            at += 10 + self.joint_columns(j).len();
        }
        offsets.push(at);
        offsets
    }

    pub fn parameter_count(&self) -> usize {
        *self
            .parameter_offsets()
            .last()
            .expect("one offset more than joints")
    }

    /// `<param>.<joint>` for every parameter, in order.
    pub fn parameter_names(&self) -> Vec<String> {
        self.parameters()
            .into_iter()
            .map(|(name, _)| name)
            .collect()
    }

    /// Every parameter's unit, in order.
    pub fn parameter_units(&self) -> Vec<String> {
        self.parameters()
            .into_iter()
            .map(|(_, unit)| unit)
            .collect()
    }

    /// (name, unit) of every parameter, joint by joint.
    fn parameters(&self) -> Vec<(String, String)> {
        let mut out = Vec::with_capacity(self.parameter_count());
        for (j, joint) in self.chain.joints.iter().enumerate() {
            for (name, unit) in STANDARD_NAMES.iter().zip(STANDARD_UNITS) {
                out.push((format!("{name}.{}", joint.name), unit.to_string()));
            }
            for c in self.joint_columns(j) {
                out.push((format!("{}.{}", c.name, joint.name), c.unit));
            }
        }
        out
    }

    /// The regressor at (q, q̇, q̈): n rows, [`RobotModel::parameter_count`] columns.
    pub fn regressor(&self, q: &[f64], qd: &[f64], qdd: &[f64]) -> DMatrix<f64> {
        self.regressor_in(&self.layout(), q, qd, qdd)
    }

    /// Where each joint's parameters start and its terms' column kinds: what
    /// [`RobotModel::regressor_in`] needs at every sample, found once.
    pub(crate) fn layout(&self) -> ColumnLayout {
        let kind_of = |columns: Vec<Column>| columns.iter().map(|c| c.kind).collect::<Vec<_>>();
        let kinds: Vec<Vec<ColumnKind>> = (0..self.chain.dof())
            .map(|j| kind_of(self.own_columns(j)))
            .collect();
        let mut offsets = Vec::with_capacity(kinds.len());
        let mut motors = Vec::with_capacity(kinds.len());
        let mut at = 0;
        for (j, own) in kinds.iter().enumerate() {
            offsets.push(at);
            at += 10 + own.len();
            motors.push(self.motor_of(j).map(|m| {
                let motor_kinds = kind_of(self.motor_columns(j));
                let start = at;
                at += motor_kinds.len();
                PlacedMotor {
                    start,
                    weights: m.weights.clone(),
                    kinds: motor_kinds,
                }
            }));
        }
        ColumnLayout {
            offsets,
            kinds,
            motors,
            count: at,
        }
    }

    /// The regressor at (q, q̇, q̈) laid out as `layout` (this model's).
    pub(crate) fn regressor_in(
        &self,
        layout: &ColumnLayout,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> DMatrix<f64> {
        let mut w = DMatrix::zeros(self.chain.dof(), layout.count);
        self.regressor_into(
            layout,
            &mut DynamicsScratch::new(&self.chain),
            (q, qd, qdd),
            &mut w,
        );
        w
    }

    /// The regressor at the motion `(q, q̇, q̈)` laid out as `layout`, written into `w`
    /// (n × the layout's columns) with the passes' buffers in `scratch`.
    pub(crate) fn regressor_into(
        &self,
        layout: &ColumnLayout,
        scratch: &mut DynamicsScratch,
        (q, qd, qdd): (&[f64], &[f64], &[f64]),
        w: &mut DMatrix<f64>,
    ) {
        w.fill(0.0);
        regressor_into(&self.chain, scratch, (q, qd, qdd), &layout.offsets, w);
        for j in 0..self.chain.dof() {
            let motion = Motion::pointwise(q[j], qd[j], qdd[j], sgn(qd[j]));
            for (k, kind) in layout.kinds[j].iter().enumerate() {
                w[(j, layout.offsets[j] + 10 + k)] = kind.value(&motion);
            }
        }
        for PlacedMotor {
            start,
            weights,
            kinds,
        } in layout.motors.iter().flatten()
        {
            let (u, ud, udd) = motor_motion(weights, (q, qd, qdd));
            let motion = Motion::pointwise(u, ud, udd, sgn(ud));
            for (k, kind) in kinds.iter().enumerate() {
                let value = kind.value(&motion);
                for &(j, weight) in weights {
                    w[(j, start + k)] = weight * value;
                }
            }
        }
    }

    /// The parameters of the URDF's bodies with every joint term zero, in order.
    pub fn urdf_parameters(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.parameter_count());
        for (j, joint) in self.chain.joints.iter().enumerate() {
            out.extend(joint.body.dynamic_parameters());
            out.extend(std::iter::repeat_n(0.0, self.joint_columns(j).len()));
        }
        out
    }
}

/// Axis terms' columns with the units of a joint of `kind`.
fn with_joint_units(columns: impl Iterator<Item = Column>, kind: JointKind) -> Vec<Column> {
    columns
        .map(|c| Column {
            unit: joint_unit(&c.unit, kind),
            ..c
        })
        .collect()
}

/// An axis term's unit on a joint of `kind`: a revolute joint's efforts are torques and its
/// motion angles.
fn joint_unit(axis_unit: &str, kind: JointKind) -> String {
    match kind {
        JointKind::Prismatic => axis_unit.to_string(),
        JointKind::Revolute => match axis_unit {
            "kg" => "kg·m²".into(),
            "N" => "N·m".into(),
            "N/(m/s)" => "N·m/(rad/s)".into(),
            "N/(m/s)^2" => "N·m/(rad/s)^2".into(),
            other => other.replace("N/m", "N·m/rad"),
        },
    }
}
