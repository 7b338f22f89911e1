//! Robots of n joints: a URDF chain, its rigid-body dynamics, and its base parameters.
//!
//! The method identifies τ = IDM(q, q̇, q̈)·χ, linear in the dynamic parameters; the axis of
//! the EMPS benchmark is its one-joint case. This module gives the n-joint parts that the
//! estimators need: a [`Chain`] read from a URDF ([`urdf`]), the inverse dynamics and their
//! regressor in the standard parameters ([`dynamics`]), the forward dynamics for
//! simulation, and the base parameters, the identifiable combinations of the standard ones
//! ([`base_parameters`]), found by the numerical QR method. Everything is checked against
//! pinocchio (`tests/robot.rs`, reference vectors made by `tests/reference/robot_dynamics.py`).

pub mod automated;
pub mod band;
mod base_columns;
pub mod base_parameters;
pub mod chain;
pub mod compare;
pub mod consistent;
pub mod control_loop;
pub mod data;
pub mod description;
pub mod dynamics;
pub mod excitation;
pub mod excitation_design;
pub mod excitation_file;
pub mod excitation_prediction;
pub mod excitation_study;
pub mod given_parameters;
pub mod identify;
pub mod inertia;
pub mod instrumental;
pub mod instruments;
pub mod irregular_time;
pub mod joint_limits;
pub mod joint_noise;
pub mod mc_records;
pub mod model;
pub mod montecarlo;
pub mod nearest_physical;
pub mod options;
pub mod physical;
pub mod plant;
pub mod pseudo_inertia;
pub mod record_layout;
pub mod session;
pub mod simulate;
pub mod spatial;
pub mod stepper;
pub mod transmission;
pub mod tuned_description;
pub mod urdf;
pub mod urdf_export;
pub mod validate;
pub mod verdict;
pub mod warnings;

pub use base_parameters::{BaseParameter, BaseParameters};
pub use chain::{Chain, ChainJoint, JointKind, MotionLimits};
pub use description::{JointDescription, RecordTime, RobotDescription};
pub use inertia::{BodyInertia, STANDARD_NAMES};
pub use model::RobotModel;
