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

/// `identify --consistent --export-urdf` on the independent simulator's planar record: LS's
/// estimate is a physical robot's, so the consistent one is LS's (distance 0, the same base
/// values) with every standard parameter; the URDF written holds its bodies (read back by
/// idim's reader, which pinocchio's agrees with: tests/reference/exported_urdf.py) and each
/// joint's viscous and Coulomb friction as its `<dynamics>`.
#[test]
fn the_consistent_estimate_is_written_as_a_urdf() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let data = repo_file("data/robots/independent/planar_train.mat");
    let json = common::idim_ok_in(
        dir.path(),
        &[
            "identify",
            data.to_str().unwrap(),
            "--robot",
            robot.to_str().unwrap(),
            "--method",
            "ls",
            "--export-urdf",
            "identified.urdf",
            "--format",
            "json",
        ],
    );
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    let consistent = &report["consistent"];
    assert!(
        consistent["distance_sigmas"].as_f64().unwrap() < 1e-3,
        "{consistent}"
    );
    for p in consistent["base_parameters"].as_array().unwrap() {
        let gap = (p["value"].as_f64().unwrap() - p["ls_value"].as_f64().unwrap()).abs();
        assert!(gap < 1e-3 * p["ls_std"].as_f64().unwrap(), "{p}");
    }
    let standard: Vec<f64> = consistent["standard_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    let written = std::fs::read_to_string(dir.path().join("identified.urdf")).unwrap();
    let chain =
        idim::robot::urdf::chain_from_urdf_text(&written, nalgebra::Vector3::new(0.0, 0.0, -9.81))
            .unwrap();
    let description = RobotDescription::load(&robot).unwrap();
    let names = description.model.parameter_names();
    for (j, joint) in chain.joints.iter().enumerate() {
        let first = names
            .iter()
            .position(|n| *n == format!("m.{}", joint.name))
            .unwrap();
        let body = joint.body.dynamic_parameters();
        for (k, (read, expected)) in body.iter().zip(&standard[first..first + 10]).enumerate() {
            assert!(
                (read - expected).abs() <= 1e-12 * expected.abs().max(1e-3),
                "joint {j} parameter {k}: {read} read back against {expected}"
            );
        }
    }
    let fv = consistent["links"][1]["terms"]["Fv"].as_f64().unwrap();
    assert!(
        written.contains(&format!("damping=\"{fv}\"")),
        "the elbow's viscous friction {fv} in its <dynamics>:\n{written}"
    );
}

/// Several records stacked have no one record's rows to cost the consistent estimate on:
/// refused, naming the flags and the count.
#[test]
fn the_consistent_estimate_takes_one_record() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let data = repo_file("data/robots/independent/planar_train.mat");
    let data = data.to_str().unwrap();
    let error = common::idim_fails(
        dir.path(),
        &[
            "identify",
            data,
            data,
            "--robot",
            robot.to_str().unwrap(),
            "--consistent",
        ],
    );
    assert!(
        error.contains("--consistent and --export-urdf take one record, found 2"),
        "{error}"
    );
}

/// `--export-urdf` onto one of the run's inputs (the URDF it read, under another name) is
/// refused and leaves it as it was; every other output of idim already was.
#[test]
fn the_exported_urdf_never_overwrites_an_input() {
    let dir = tempfile::tempdir().unwrap();
    for file in ["planar_2r.toml", "planar_2r.urdf"] {
        std::fs::copy(
            repo_file(&format!("data/robots/{file}")),
            dir.path().join(file),
        )
        .unwrap();
    }
    let urdf = std::fs::read_to_string(dir.path().join("planar_2r.urdf")).unwrap();
    let data = repo_file("data/robots/independent/planar_train.mat");
    let error = common::idim_fails(
        dir.path(),
        &[
            "identify",
            data.to_str().unwrap(),
            "--robot",
            "planar_2r.toml",
            "--method",
            "ls",
            "--export-urdf",
            "./planar_2r.urdf",
        ],
    );
    assert!(error.contains("planar_2r.urdf"), "{error}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("planar_2r.urdf")).unwrap(),
        urdf
    );
}
