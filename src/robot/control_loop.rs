//! The described controllers as the simulator runs them: a law per joint and, when a
//! joint's law declares `gravity = urdf`, the gravity feed-forward of the URDF's links.
//!
//! Why: the controllers of UR's and Franka's arms add the gravity efforts of their own
//! model at the measured position to the drive's effort. The instruments' simulation of
//! IV, AIV and DIDIM must run the loop the robot ran: without the feed-forward the
//! simulated arm sags where the real one held its reference, the instruments lose their
//! correlation with the measured regressor, and the estimates move. The controller's
//! model is the maker's, not the estimate: the URDF's links are what the description
//! knows of it.

use super::chain::Chain;
use super::dynamics::{DynamicsScratch, gravity_into};
use super::model::RobotModel;
use crate::simulation::{Controller, GravityCompensation};

/// The loop's controllers: a law per joint, and the gravity feed-forward their laws declare.
#[derive(Debug, Clone)]
pub struct ControlLoop {
    pub controllers: Vec<Controller>,
    /// The URDF's links, when a joint's law adds their gravity efforts.
    pub gravity: Option<GravityFeedForward>,
}

impl ControlLoop {
    /// The loop of `controllers` on `model`'s chain (the URDF's links give the gravity
    /// feed-forward of the joints whose law declares it).
    pub fn new(model: &RobotModel, controllers: Vec<Controller>) -> Self {
        let joints: Vec<bool> = controllers
            .iter()
            .map(|c| c.law.gravity == GravityCompensation::Urdf)
            .collect();
        let gravity = joints.iter().any(|&j| j).then(|| GravityFeedForward {
            chain: model.chain.clone(),
            joints,
        });
        ControlLoop {
            controllers,
            gravity,
        }
    }
}

/// The gravity efforts of the URDF's links at a posture, added to the joints that declare
/// them.
#[derive(Debug, Clone)]
pub struct GravityFeedForward {
    chain: Chain,
    /// Per joint, whether its law adds its gravity effort.
    joints: Vec<bool>,
}

impl GravityFeedForward {
    /// Per joint, the effort its law adds at the measured positions `q` (0 where it adds
    /// none), into `out`, with the buffers of `scratch` (`zeros`: a joint vector of zeros).
    pub(crate) fn efforts_into(
        &self,
        scratch: &mut FeedForwardScratch,
        q: &[f64],
        out: &mut [f64],
    ) {
        gravity_into(&self.chain, &mut scratch.dynamics, (q, &scratch.zeros), out);
        for (effort, &adds) in out.iter_mut().zip(&self.joints) {
            if !adds {
                *effort = 0.0;
            }
        }
    }

    /// Buffers for [`GravityFeedForward::efforts_into`].
    pub(crate) fn scratch(&self) -> FeedForwardScratch {
        FeedForwardScratch {
            dynamics: DynamicsScratch::new(&self.chain),
            zeros: vec![0.0; self.chain.dof()],
        }
    }
}

/// The buffers of the feed-forward's calls.
pub(crate) struct FeedForwardScratch {
    dynamics: DynamicsScratch,
    zeros: Vec<f64>,
}
