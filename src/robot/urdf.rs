//! A URDF file read into a [`Chain`]: the moving joints in order from the base, each with
//! the body it moves.
//!
//! The file is parsed by `urdf-rs`; this module walks its tree from the root link. A fixed
//! joint merges its child link into the link it hangs from (its inertia moved into that
//! link's moving joint's frame), as pinocchio's URDF reader does, so a hand or a tool
//! flange is part of the last moving body. What the dynamics here cannot represent is
//! refused with the element named: a floating, planar or spherical joint, a mimic joint, a
//! link with two parents (a closed chain), more than one root, joints cut off from the root.
//! So is what no robot has: a name that is empty, given twice, or not a plain word (joint
//! names become data columns and description keys), a number that is not finite, an
//! inertia that is not positive semi-definite, more than [`MAX_MOVING_JOINTS`] moving joints
//! or more than [`MAX_ELEMENTS`] links and joints.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Matrix3, Vector3};

use super::chain::{Chain, ChainJoint, JointKind, MotionLimits};
use super::inertia::BodyInertia;
use super::spatial::Transform;
use crate::error::{Error, Result};

/// The most moving joints a chain may have: the dynamics and the base-parameter search grow
/// with the square and the cube of it, and no fixed-base arm has more.
pub const MAX_MOVING_JOINTS: usize = 16;

/// The most links plus joints (fixed ones included) a URDF may have.
pub const MAX_ELEMENTS: usize = 2_000;

/// Reads `path` as a URDF robot in the gravity `gravity` (base frame, m/s²).
pub fn read_chain(path: &Path, gravity: Vector3<f64>) -> Result<Chain> {
    let text = crate::input::read_named_text(path)?;
    chain_from_urdf_text(&text, gravity).map_err(|what| Error::Data {
        path: path.to_path_buf(),
        what,
    })
}

/// The chain of a URDF document; the error says what in the document is wrong.
pub fn chain_from_urdf_text(text: &str, gravity: Vector3<f64>) -> Result<Chain, String> {
    check_element_count(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| format!("not a URDF document: {e}"))?;
    check_names(&robot)?;
    check_joints(&robot)?;
    let tree = Tree::of(&robot)?;
    let mut walk = Walk {
        tree: &tree,
        joints: Vec::new(),
    };
    walk.link(tree.root, None, Transform::identity())?;
    check_all_reached(&robot, &walk.joints)?;
    if walk.joints.is_empty() {
        return Err(format!("robot `{}` has no moving joint", robot.name));
    }
    Ok(Chain {
        name: robot.name.clone(),
        joints: walk.joints,
        gravity,
    })
}

/// Refuses, before parsing, a document with more `<link` and `<joint` elements than any
/// robot idim identifies (the parse and the walk would otherwise take minutes).
fn check_element_count(text: &str) -> Result<(), String> {
    let count = text.matches("<link").count() + text.matches("<joint").count();
    if count > MAX_ELEMENTS {
        return Err(format!(
            "{count} links and joints: more than the {MAX_ELEMENTS} idim reads"
        ));
    }
    Ok(())
}

/// Names are non-empty, given once each (links among links, joints among joints), and a
/// joint's name is a plain word: no comma, quote or control character, since it becomes a
/// data column and a description key.
fn check_names(robot: &urdf_rs::Robot) -> Result<(), String> {
    let links = robot.links.iter().map(|l| ("link", l.name.as_str()));
    let joints = robot.joints.iter().map(|j| ("joint", j.name.as_str()));
    let mut seen = std::collections::HashSet::new();
    for (what, name) in links.chain(joints) {
        if name.trim().is_empty() {
            return Err(format!("a {what} has an empty name"));
        }
        if !seen.insert((what, name)) {
            return Err(format!("{what} `{name}` is defined twice"));
        }
        let odd = name
            .chars()
            .find(|c| c.is_control() || matches!(c, ',' | '"' | '\'' | ';'));
        if let (Some(c), "joint") = (odd, what) {
            return Err(format!(
                "joint `{}`: its name holds {c:?}, which a data column cannot (letters, digits, `_`, `-`, `.` and spaces are fine)",
                name.escape_debug()
            ));
        }
    }
    Ok(())
}

/// Every moving joint is reached from the root: one left out hangs from a loop of links
/// cut off from the rest, which a single root cannot hold.
fn check_all_reached(robot: &urdf_rs::Robot, reached: &[ChainJoint]) -> Result<(), String> {
    let moving = robot
        .joints
        .iter()
        .filter(|j| j.joint_type != urdf_rs::JointType::Fixed);
    let left: Vec<&str> = moving
        .map(|j| j.name.as_str())
        .filter(|name| !reached.iter().any(|r| r.name == *name))
        .collect();
    if !left.is_empty() {
        return Err(format!(
            "joints {} are not reached from the root link: their links form a loop cut off from the robot",
            left.join(", ")
        ));
    }
    if reached.len() > MAX_MOVING_JOINTS {
        return Err(format!(
            "{} moving joints: more than the {MAX_MOVING_JOINTS} idim identifies",
            reached.len()
        ));
    }
    Ok(())
}

fn check_joints(robot: &urdf_rs::Robot) -> Result<(), String> {
    use urdf_rs::JointType as T;
    for joint in &robot.joints {
        check_joint_numbers(joint)?;
        match joint.joint_type {
            T::Revolute | T::Continuous | T::Prismatic | T::Fixed => {}
            ref other => {
                return Err(format!(
                    "joint `{}` is {}: idim reads revolute, continuous, prismatic and fixed \
                     joints (a robot on a fixed base)",
                    joint.name,
                    format!("{other:?}").to_lowercase()
                ));
            }
        }
        if let Some(mimic) = &joint.mimic {
            return Err(format!(
                "joint `{}` mimics `{}`: mimic joints are not supported (make it fixed, or \
                 a joint of its own)",
                joint.name, mimic.joint
            ));
        }
    }
    Ok(())
}

/// The links and, for each, the joints that hang from it (in the file's order).
struct Tree<'a> {
    root: &'a str,
    children: HashMap<&'a str, Vec<&'a urdf_rs::Joint>>,
    links: HashMap<&'a str, &'a urdf_rs::Link>,
}

impl<'a> Tree<'a> {
    fn of(robot: &'a urdf_rs::Robot) -> Result<Self, String> {
        let links: HashMap<&str, &urdf_rs::Link> =
            robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        let mut parent_joint: HashMap<&str, &str> = HashMap::new();
        let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
        for joint in &robot.joints {
            for link in [&joint.parent.link, &joint.child.link] {
                if !links.contains_key(link.as_str()) {
                    return Err(format!(
                        "joint `{}` names link `{link}`, which is not defined",
                        joint.name
                    ));
                }
            }
            if let Some(first) = parent_joint.insert(&joint.child.link, &joint.name) {
                return Err(format!(
                    "link `{}` is the child of joints `{first}` and `{}`: a closed chain, which \
                     idim does not support",
                    joint.child.link, joint.name
                ));
            }
            children.entry(&joint.parent.link).or_default().push(joint);
        }
        let roots: Vec<&str> = robot
            .links
            .iter()
            .map(|l| l.name.as_str())
            .filter(|l| !parent_joint.contains_key(l))
            .collect();
        match roots.as_slice() {
            [root] => Ok(Tree {
                root,
                children,
                links,
            }),
            [] => Err("every link has a parent joint: the joints form a loop".to_string()),
            many => Err(format!(
                "{} links have no parent joint ({}): a robot has one root link",
                many.len(),
                many.join(", ")
            )),
        }
    }
}

/// The depth-first walk that numbers the moving joints and merges the fixed links.
struct Walk<'a> {
    tree: &'a Tree<'a>,
    joints: Vec<ChainJoint>,
}

impl Walk<'_> {
    /// Visits `link`, which is fixed to moving joint `owner` (None: the base) at `in_owner`.
    fn link(
        &mut self,
        link: &str,
        owner: Option<usize>,
        in_owner: Transform,
    ) -> Result<(), String> {
        let body = link_inertia(self.tree.links[link])?.in_parent(&in_owner);
        if let Some(o) = owner {
            self.joints[o].body = self.joints[o].body.added(&body);
        }
        let children = self.tree.children.get(link).cloned().unwrap_or_default();
        for joint in children {
            let origin = in_owner.compose(&pose(&joint.origin));
            if joint.joint_type == urdf_rs::JointType::Fixed {
                self.link(&joint.child.link, owner, origin)?;
            } else {
                let index = self.moving_joint(joint, owner, origin)?;
                self.link(&joint.child.link, Some(index), Transform::identity())?;
            }
        }
        Ok(())
    }

    fn moving_joint(
        &mut self,
        joint: &urdf_rs::Joint,
        parent: Option<usize>,
        placement: Transform,
    ) -> Result<usize, String> {
        let axis = Vector3::from(joint.axis.xyz.0);
        let norm = axis.norm();
        if !(norm > 1e-12) || !norm.is_finite() {
            return Err(format!(
                "joint `{}`: axis {:?} has no direction",
                joint.name, joint.axis.xyz.0
            ));
        }
        let kind = match joint.joint_type {
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            _ => JointKind::Revolute,
        };
        let (lower, upper) = (joint.limit.lower, joint.limit.upper);
        let limits = (joint.joint_type != urdf_rs::JointType::Continuous
            && lower < upper
            && lower.is_finite()
            && upper.is_finite())
        .then_some((lower, upper));
        self.joints.push(ChainJoint {
            name: joint.name.clone(),
            kind,
            parent,
            placement,
            axis: axis / norm,
            body: BodyInertia::zero(),
            limits,
            motion_limits: motion_limits_of(&joint.limit),
        });
        Ok(self.joints.len() - 1)
    }
}

/// The speed, acceleration and effort limits a URDF joint gives (urdf-rs reads a missing
/// effort as 0 and a missing acceleration as infinity: neither is a limit).
fn motion_limits_of(limit: &urdf_rs::JointLimit) -> MotionLimits {
    let positive = |v: f64| (v > 0.0 && v.is_finite()).then_some(v);
    MotionLimits {
        speed: positive(limit.velocity),
        acceleration: positive(limit.acceleration),
        effort: positive(limit.effort),
    }
}

/// A joint's origin, axis and limits are finite numbers (a limit of inf is no limit only when
/// both are left out: urdf-rs reads a missing limit as 0).
fn check_joint_numbers(joint: &urdf_rs::Joint) -> Result<(), String> {
    let fields = [
        ("origin xyz", &joint.origin.xyz.0[..]),
        ("origin rpy", &joint.origin.rpy.0[..]),
        ("axis", &joint.axis.xyz.0[..]),
        ("limit", &[joint.limit.lower, joint.limit.upper][..]),
    ];
    for (field, values) in fields {
        if values.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "joint `{}`: its {field} must be finite numbers, found {values:?}",
                joint.name
            ));
        }
    }
    Ok(())
}

fn pose(p: &urdf_rs::Pose) -> Transform {
    Transform::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

/// A link's inertia in the link's frame (URDF gives it about the centre of mass, in the
/// axes of the `<inertial><origin>` frame).
fn link_inertia(link: &urdf_rs::Link) -> Result<BodyInertia, String> {
    let inertial = &link.inertial;
    let i = &inertial.inertia;
    let values = [
        inertial.mass.value,
        i.ixx,
        i.ixy,
        i.ixz,
        i.iyy,
        i.iyz,
        i.izz,
    ];
    let origin = inertial.origin.xyz.0.iter().chain(&inertial.origin.rpy.0);
    if values.iter().chain(origin).any(|v| !v.is_finite()) || inertial.mass.value < 0.0 {
        return Err(format!(
            "link `{}`: the inertial's origin, mass and inertia must be finite and the mass not negative, found mass {}, inertia {:?}, origin {:?} {:?}",
            link.name,
            inertial.mass.value,
            &values[1..],
            inertial.origin.xyz.0,
            inertial.origin.rpy.0
        ));
    }
    let frame = pose(&inertial.origin);
    let about_com = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    check_semi_definite(&link.name, &about_com)?;
    let r = frame.rotation;
    Ok(BodyInertia::from_com(
        inertial.mass.value,
        frame.translation,
        r * about_com * r.transpose(),
    ))
}

/// A rotational inertia about the centre of mass has no negative principal moment (beyond
/// the rounding of a file printed to a few digits).
fn check_semi_definite(link: &str, about_com: &Matrix3<f64>) -> Result<(), String> {
    let moments = about_com.symmetric_eigenvalues();
    let scale = moments.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let least = moments.min();
    if least < -1e-9 * scale {
        return Err(format!(
            "link `{link}`: its inertia has a negative principal moment ({least:e} kg m²): no body has one"
        ));
    }
    Ok(())
}
