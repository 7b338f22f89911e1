//! A robot's identification model: the links' rigid-body dynamics plus each joint's own
//! terms (rotor inertia, friction, offset, any term of the axis grammar).
//!
//! τⱼ = Σᵢ Wⱼᵢ(q, q̇, q̈) χᵢ + Σₖ φⱼₖ(qⱼ, q̇ⱼ, q̈ⱼ) θⱼₖ: the parameters are laid out joint by
//! joint, the ten standard parameters of the joint's body first, then its terms' columns,
//! each named `<param>.<joint>` (`Izz.shoulder_pan_joint`, `Fv.shoulder_pan_joint`).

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
}

/// The chain and each moving joint's terms.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotModel {
    pub chain: Chain,
    /// Per moving joint, in the chain's order.
    pub joint_terms: Vec<Vec<Term>>,
}

impl RobotModel {
    pub fn new(chain: Chain, joint_terms: Vec<Vec<Term>>) -> Self {
        assert_eq!(chain.dof(), joint_terms.len(), "terms for every joint");
        RobotModel { chain, joint_terms }
    }

    /// The columns of joint j's terms, with the units of its kind of joint.
    pub fn joint_columns(&self, j: usize) -> Vec<Column> {
        let kind = self.chain.joints[j].kind;
        self.joint_terms[j]
            .iter()
            .flat_map(|t| t.columns())
            .map(|c| Column {
                unit: joint_unit(&c.unit, kind),
                ..c
            })
            .collect()
    }

    /// Where joint j's parameters start.
    fn offsets(&self) -> Vec<usize> {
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
        *self.offsets().last().expect("one offset more than joints")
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
        let kinds: Vec<Vec<ColumnKind>> = (0..self.chain.dof())
            .map(|j| self.joint_columns(j).iter().map(|c| c.kind).collect())
            .collect();
        let mut offsets = Vec::with_capacity(kinds.len());
        let mut at = 0;
        for joint in &kinds {
            offsets.push(at);
            at += 10 + joint.len();
        }
        ColumnLayout {
            offsets,
            kinds,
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
