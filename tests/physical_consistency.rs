//! The physical robot nearest an estimate: its distance in σ, and the links that hold it.

mod common;

use common::repo_file;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::identify::{RobotEstimate, RobotSettings, identify_robot_ls};
use idim::robot::nearest_physical::physical_distance;
use idim::robot::pseudo_inertia::weakest_pseudo_inertia;
use idim::robot::simulate::{Stepping, simulate_experiment};
use idim::robot::warnings::inconsistent_warning;
use idim::synthetic::Noise;

fn planar_ls() -> (RobotDescription, BaseParameters, RobotEstimate) {
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let stepping = Stepping::default();
    let samples = (20.0 / stepping.ts) as usize;
    let reference = fourier_reference(
        &robot.model.chain,
        &FourierExcitation::default(),
        stepping.ts,
        samples,
    );
    let noise = Noise {
        force_white: 0.5,
        encoder_step: Some(1e-4),
        ..Noise::default()
    };
    let data: RobotData =
        simulate_experiment(&robot, reference, stepping, &noise, 3, "simulated".into()).unwrap();
    let estimate =
        identify_robot_ls(&robot.model, &base, &data, &RobotSettings::default()).unwrap();
    (robot, base, estimate)
}

/// Data of a physical robot: LS's estimate is one's (distance 0; the truth is physical).
#[test]
fn the_estimate_of_a_physical_robot_s_data_is_near_a_physical_robot() {
    let (robot, base, estimate) = planar_ls();
    let distance = physical_distance(&robot.model, &base, &estimate);
    assert!(distance.nearest.sigmas < 1e-3, "{distance:?}");
    assert!(distance.without_joint.is_empty(), "{distance:?}");
    assert!(inconsistent_warning(&robot, idim::method::Method::Ls, &distance).is_none());
}

/// The elbow link's inertia about its axis (y) pushed 10 σ below zero: no physical body has
/// that, so the nearest physical robot is at least 10 σ away (30.16 σ; Clarabel's conic
/// solver finds an infimum of 30.153 σ, with a 4·10⁵ kg first link), and the elbow's link
/// holds the distance (unconstrained, it vanishes; the shoulder's leaves 11.5 σ).
#[test]
fn a_negative_inertia_is_far_from_every_physical_robot_and_named() {
    let (robot, base, mut estimate) = planar_ls();
    let k = estimate
        .names
        .iter()
        .position(|n| n == "Iyy.elbow")
        .expect("the elbow's Iyy (its axis is y)");
    estimate.theta[k] = -10.0 * estimate.std[k];
    let distance = physical_distance(&robot.model, &base, &estimate);
    let d = &distance;
    assert!((30.15..30.2).contains(&d.nearest.sigmas), "{d:?}");
    assert!(d.without_joint[1] < 1e-3, "{d:?}");
    assert!(d.without_joint[0] > 10.0, "{d:?}");
    let warning = inconsistent_warning(&robot, idim::method::Method::Ls, d).expect("a warning");
    assert_eq!(warning.joint, "elbow", "{warning:?}");
    // The nearest robot is physical: every link's pseudo-inertia positive semidefinite.
    for j in 0..2 {
        let body: [f64; 10] = d.nearest.standard[13 * j..13 * j + 10].try_into().unwrap();
        assert!(
            weakest_pseudo_inertia(&body) >= -1e-12,
            "link {j}: {body:?}"
        );
    }
}
