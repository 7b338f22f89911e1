//! A robot controller's gravity feed-forward (`gravity = urdf` in a joint's law): the drive's
//! effort adds the URDF links' gravity efforts at the measured position, in the data the
//! simulator makes and in the loop the instruments and DIDIM simulate.

mod common;

use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::dynamics::inverse_dynamics;
use idim::robot::identify::RobotSettings;
use idim::robot::instrumental::{RobotIteration, identify_robot_didim};
use idim::robot::plant::{DEFAULT_SMOOTH_SIGN, RobotPlant};
use idim::robot::simulate::{Stepping, simulate_robot};

/// The planar arm (its joints turn about y, gravity along −z loads both) with soft velocity
/// gains, so that gravity makes it sag unless its controller compensates; `gravity = urdf`
/// in its law when `compensated`.
fn soft_planar(dir: &std::path::Path, compensated: bool) -> RobotDescription {
    let law = if compensated {
        "controller = \"pd(velocity = two-step, gravity = urdf)\""
    } else {
        "controller = \"pd(velocity = two-step)\""
    };
    let name = if compensated { "ff.toml" } else { "plain.toml" };
    let path = common::planar_variant(
        dir,
        name,
        &[
            ("controller = \"pd(velocity = two-step)\"", law),
            ("kv = 8.0", "kv = 1.0"),
            ("kv = 4.0", "kv = 1.0"),
        ],
    );
    RobotDescription::load(&path).unwrap()
}

/// The largest gap of an estimate from the truth, in its σ.
fn largest_gap(theta: &[f64], std: &[f64], truth: &[f64]) -> f64 {
    (0..truth.len())
        .map(|k| (theta[k] - truth[k]).abs() / std[k])
        .fold(0.0_f64, f64::max)
}

/// DIDIM's largest gap from the truth on `data` of the compensated soft arm, described with
/// its feed-forward and without it.
fn didim_gaps(dir: &std::path::Path, data: &idim::robot::data::RobotData) -> (f64, f64) {
    let compensated = soft_planar(dir, true);
    let base = BaseParameters::of_model(&compensated.model, 60, 1);
    let truth = base.values(&compensated.true_parameters());
    let (settings, iteration) = (RobotSettings::default(), RobotIteration::default());
    let gap = |robot: &RobotDescription| {
        let run = identify_robot_didim(robot, &base, data, &settings, &iteration).unwrap();
        largest_gap(&run.didim.theta, &run.didim.std, &truth)
    };
    (gap(&compensated), gap(&soft_planar(dir, false)))
}

/// The effort the simulator records is gτ·ν plus the URDF links' gravity g(q) at the
/// position the controller read (the chain's RNEA at rest, itself checked against
/// pinocchio in tests/robot.rs), and without the law's `gravity` it is gτ·ν alone.
#[test]
fn the_drive_adds_the_urdf_gravity_at_the_measured_position() {
    let dir = tempfile::tempdir().unwrap();
    for compensated in [true, false] {
        let robot = soft_planar(dir.path(), compensated);
        let plant =
            RobotPlant::new(&robot.model, &robot.true_parameters(), DEFAULT_SMOOTH_SIGN).unwrap();
        let control = robot.control_loop().unwrap();
        assert_eq!(control.gravity.is_some(), compensated);
        let noise = "encoder=5e-8".parse().unwrap();
        let reference = common::robot_reference(&robot, 1.0);
        let run =
            simulate_robot(&plant, &control, &reference, Stepping::default(), &noise, 1).unwrap();
        let zeros = [0.0, 0.0];
        let mut largest: f64 = 0.0;
        for k in (0..reference[0].len()).step_by(97) {
            let q = [run.q[0][k], run.q[1][k]];
            let g = inverse_dynamics(&robot.model.chain, &q, &zeros, &zeros);
            for (j, c) in control.controllers.iter().enumerate() {
                let added = run.tau[j][k] - c.gtau * run.vir[j][k];
                let expected = if compensated { g[j] } else { 0.0 };
                assert!(
                    (added - expected).abs() <= 1e-9 * (1.0 + expected.abs()),
                    "joint {j}, sample {k}: the drive added {added}, expected {expected}"
                );
                largest = largest.max(g[j].abs());
            }
        }
        assert!(
            largest > 1.0,
            "gravity loads the arm: {largest} N·m at most"
        );
    }
}

/// DIDIM fits the simulated efforts to the measured: on a record of the compensated arm it
/// needs the feed-forward in the loop it simulates. With the law's `gravity = urdf` every
/// base parameter is within 2.5 σ of the truth (measured 1.84 σ at most, seed 3); described
/// without it, the loop it simulates sags where the arm held its reference and the estimate
/// moves more than 3 σ (measured 4.28 σ).
#[test]
fn didim_simulates_the_loop_with_the_controllers_gravity_feed_forward() {
    let dir = tempfile::tempdir().unwrap();
    let compensated = soft_planar(dir.path(), true);
    let data = common::robot_experiment(&compensated, 8.0, 3);
    let (matched, plain) = didim_gaps(dir.path(), &data);
    assert!(matched < 2.5, "with the feed-forward: {matched:.2} σ");
    assert!(plain > 3.0, "without it: {plain:.2} σ");
}

/// The law's text: `gravity = urdf` read and written back, another value refused by name;
/// the axis, which has no links, refuses it and says what to use.
#[test]
fn the_law_reads_gravity_and_the_axis_refuses_it() {
    let law = idim::simulation::parse_law("pd(gravity = urdf)").unwrap();
    assert_eq!(
        idim::simulation::law_text(&law),
        "pd(velocity = two-step, gravity = urdf)"
    );
    let error = idim::simulation::parse_law("pd(gravity = model)").unwrap_err();
    assert!(
        error.contains("expected urdf or none for `gravity`"),
        "{error}"
    );
    let dir = tempfile::tempdir().unwrap();
    let out = common::idim_fails(
        dir.path(),
        &[
            "simulate",
            "--out",
            "a.csv",
            "--controller",
            "pd(gravity = urdf)",
        ],
    );
    assert!(
        out.contains("`controller`") && out.contains("the axis has no links"),
        "{out}"
    );
    assert!(!dir.path().join("a.csv").exists());
}

/// The same on data of a simulator that is not idim's: pinocchio's dynamics and its
/// `computeGeneralizedGravity` in the controller (tests/reference/independent_robot.py
/// `planar_ff`, 8 s, seed 13). With `gravity = urdf` DIDIM is within 2.5 σ of the truth on
/// every base parameter (measured 1.84 σ at most), IV and AIV too (1.66, 1.99); described
/// without it DIDIM is not (5.30 σ, at its iteration cap).
#[test]
fn on_an_independent_simulators_record_didim_needs_the_feed_forward() {
    let dir = tempfile::tempdir().unwrap();
    let record = common::repo_file("data/robots/independent/planar_ff_train.mat");
    let compensated = soft_planar(dir.path(), true);
    let data = idim::robot::data::RobotData::load(&record, &compensated).unwrap();
    let base = BaseParameters::of_model(&compensated.model, 60, 1);
    let truth = base.values(&compensated.true_parameters());
    let (settings, iteration) = (RobotSettings::default(), RobotIteration::default());
    let iv = idim::robot::instrumental::identify_robot_iv(
        &compensated,
        &base,
        &data,
        &settings,
        &iteration,
    )
    .unwrap();
    assert!(largest_gap(&iv.iv.theta, &iv.iv.std, &truth) < 2.5);
    let (matched, plain) = didim_gaps(dir.path(), &data);
    assert!(matched < 2.5, "with the feed-forward: {matched:.2} σ");
    assert!(plain > 3.0, "without it: {plain:.2} σ");
}

/// The velocity loop's integral (`vi`, the P–PI cascade of UR's and Franka's drives): held
/// at a posture against gravity, the P–P cascade sags by g(q)/(gτ·kv·kp) (the law at rest,
/// ν = kv·kp·e, carries the gravity effort), and with `vi` the integral takes the sag out.
#[test]
fn the_velocity_loops_integral_takes_out_the_sag_under_gravity() {
    let dir = tempfile::tempdir().unwrap();
    let hold = |law: &str| {
        let path = common::planar_variant(
            dir.path(),
            "hold.toml",
            &[
                ("controller = \"pd(velocity = two-step)\"", law),
                ("kv = 8.0", "kv = 1.0"),
                ("kv = 4.0", "kv = 1.0"),
            ],
        );
        let robot = RobotDescription::load(&path).unwrap();
        let plant =
            RobotPlant::new(&robot.model, &robot.true_parameters(), DEFAULT_SMOOTH_SIGN).unwrap();
        let control = robot.control_loop().unwrap();
        let posture = [0.3, -0.4];
        let reference: Vec<Vec<f64>> = posture.iter().map(|&q| vec![q; 4000]).collect();
        let run = simulate_robot(
            &plant,
            &control,
            &reference,
            Stepping::default(),
            &idim::synthetic::Noise::default(),
            0,
        )
        .unwrap();
        let last: Vec<f64> = run.q_true.iter().map(|q| *q.last().unwrap()).collect();
        let g = inverse_dynamics(&robot.model.chain, &last, &[0.0, 0.0], &[0.0, 0.0]);
        let sag: Vec<f64> = (0..2).map(|j| posture[j] - last[j]).collect();
        let expected: Vec<f64> = control
            .controllers
            .iter()
            .enumerate()
            .map(|(j, c)| g[j] / (c.gtau * c.kv * c.kp))
            .collect();
        (sag, expected)
    };
    let (sag, expected) = hold("controller = \"pd(velocity = two-step)\"");
    for j in 0..2 {
        assert!(
            expected[j].abs() > 1e-3,
            "gravity loads joint {j}: {expected:?}"
        );
        assert!(
            (sag[j] - expected[j]).abs() < 1e-3 * expected[j].abs(),
            "joint {j}: sagged {} rad, the law says {}",
            sag[j],
            expected[j]
        );
    }
    let (sag, expected) = hold("controller = \"pd(velocity = two-step, vi = 5)\"");
    for j in 0..2 {
        assert!(
            sag[j].abs() < 0.01 * expected[j].abs(),
            "joint {j}: still {} rad off with vi (P–P sag {})",
            sag[j],
            expected[j]
        );
    }
    let law = idim::simulation::parse_law("pd(vi = 5)").unwrap();
    assert_eq!(
        idim::simulation::law_text(&law),
        "pd(velocity = two-step, vi = 5)"
    );
    let error = idim::simulation::parse_law("pd(vi = -1)").unwrap_err();
    assert!(error.contains("`vi` must be positive"), "{error}");
}
