//! The robot's URDF with identified links (`identify --export-urdf`): each moving joint's
//! child link takes the physically consistent estimate's body, its viscous and Coulomb
//! friction go to the joint's `<dynamics damping friction>`, the rest of the file as read.
//!
//! Why: an identified model is for use: pinocchio, a simulator or a controller's
//! feed-forward read a URDF. Only a physical body can be written (a URDF reader refuses a
//! negative mass or an inertia that breaks the triangle inequalities, and a simulation of
//! one diverges), so the bodies are the consistent estimate's, never LS's base values.
//!
//! What a URDF cannot hold: a link fixed to a moving one is merged with it in the chain,
//! and the data see the sum alone, so the moving link takes the whole body and the fixed
//! ones are written without mass; the armature, offsets and other terms have no URDF
//! element and are in the report beside it.

use super::inertia::BodyInertia;
use super::model::RobotModel;

/// The URDF `text` (of `model`'s chain) with the bodies and friction of the standard
/// parameters `standard` (in the model's order).
pub fn urdf_with_standard(
    text: &str,
    model: &RobotModel,
    standard: &[f64],
) -> Result<String, String> {
    let mut robot = urdf_rs::read_from_string(text).map_err(|e| e.to_string())?;
    let offsets = model.parameter_offsets();
    for (j, joint) in model.chain.joints.iter().enumerate() {
        let at = offsets[j];
        let body: [f64; 10] = standard[at..at + 10]
            .try_into()
            .expect("a body has ten parameters");
        let columns = model.joint_columns(j);
        let term = |name: &str| {
            columns
                .iter()
                .position(|c| c.name == name)
                .map(|k| standard[at + 10 + k])
        };
        let (damping, friction) = (term("Fv"), term("Fc"));
        let urdf_joint = robot
            .joints
            .iter_mut()
            .find(|u| u.name == joint.name)
            .ok_or_else(|| format!("joint `{}` is not in the URDF", joint.name))?;
        if damping.is_some() || friction.is_some() {
            urdf_joint.dynamics = Some(urdf_rs::Dynamics {
                damping: damping.unwrap_or(0.0),
                friction: friction.unwrap_or(0.0),
            });
        }
        let child = urdf_joint.child.link.clone();
        for link in fixed_to(&robot, &child) {
            set_inertial(&mut robot, &link, &BodyInertia::zero());
        }
        set_inertial(
            &mut robot,
            &child,
            &BodyInertia::from_dynamic_parameters(&body),
        );
    }
    urdf_rs::write_to_string(&robot).map_err(|e| e.to_string())
}

/// The links fixed (through fixed joints only) to `link`, not `link` itself.
fn fixed_to(robot: &urdf_rs::Robot, link: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![link.to_string()];
    while let Some(parent) = stack.pop() {
        for j in &robot.joints {
            if j.parent.link == parent && j.joint_type == urdf_rs::JointType::Fixed {
                out.push(j.child.link.clone());
                stack.push(j.child.link.clone());
            }
        }
    }
    out
}

/// `link`'s `<inertial>` set to `body` (given in the link's frame): the centre of mass as
/// its origin, unrotated, and the inertia about it.
fn set_inertial(robot: &mut urdf_rs::Robot, link: &str, body: &BodyInertia) {
    let Some(link) = robot.links.iter_mut().find(|l| l.name == link) else {
        return;
    };
    let (mass, com, i) = body.about_com();
    link.inertial = urdf_rs::Inertial {
        origin: urdf_rs::Pose {
            xyz: urdf_rs::Vec3([com.x, com.y, com.z]),
            rpy: urdf_rs::Vec3([0.0; 3]),
        },
        mass: urdf_rs::Mass { value: mass },
        inertia: urdf_rs::Inertia {
            ixx: i[(0, 0)],
            ixy: i[(0, 1)],
            ixz: i[(0, 2)],
            iyy: i[(1, 1)],
            iyz: i[(1, 2)],
            izz: i[(2, 2)],
        },
    };
}
