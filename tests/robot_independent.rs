//! Robot data that idim did not make: closed-loop experiments from an independent simulator
//! (pinocchio's inertia matrix and bias forces, its own excitation, controller, integrator
//! and noise: `tests/reference/independent_robot.py`, data in `data/robots/independent/`).
//! idim's simulator and estimators share the rigid-body code, so only such data can show a
//! blind spot the two share.
//!
//! What is checked: for LS, IV, AIV and DIDIM, every base parameter determined to better than
//! 5 % is within 3 of its σ of the truth (a robot's default σ, the lag window's; with the
//! white form LS, IV and DIDIM are 3.3–5.2 σ off on UR5, docs/robot-evidence.md); for AIV (the
//! method whose σ the verdict reports) also that the efforts it predicts on a validation
//! experiment (another excitation) are as close to the measured ones as the truth's own
//! prediction, which leaves only the disturbance.

mod common;

use common::repo_file;
use idim::robot::RobotDescription;
use idim::robot::automated::identify_robot_aiv;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::identify::{RobotEstimate, RobotSettings};
use idim::robot::instrumental::{RobotIteration, identify_robot_iv_and_didim};
use idim::robot::joint_noise::RobotNoiseSettings;
use idim::robot::validate::validate_robot;

/// The largest gap to the truth, in σ, over the base parameters of relative σ below 5 %,
/// with their count; panics naming the method and the first one beyond 3 σ.
fn checked_against_truth(method: &str, estimate: &RobotEstimate, truth: &[f64]) -> (f64, usize) {
    let (mut largest, mut checked) = (0.0_f64, 0);
    for (k, name) in estimate.names.iter().enumerate() {
        let (value, std) = (estimate.theta[k], estimate.std[k]);
        if std / value.abs() >= 0.05 {
            continue;
        }
        let gap = (value - truth[k]).abs() / std;
        assert!(
            gap < 3.0,
            "{method} {name}: {value} ± {std} against the truth {} ({gap:.2} σ)",
            truth[k]
        );
        largest = largest.max(gap);
        checked += 1;
    }
    (largest, checked)
}

/// AIV on the training experiment, checked against the truth, then validated on the
/// validation experiment against the truth's own prediction: the disturbance is in both,
/// so the model's part of AIV's effort error is √(AIV's² − the truth's²), which must stay
/// below 1 % of the efforts' norm over all joints (10 % on any one). Returns the largest
/// gap in σ, the number of base parameters checked, and the model's part.
fn independent_check(robot: &RobotDescription, name: &str) -> (f64, usize, f64) {
    let dir = repo_file("data/robots/independent");
    let train = RobotData::load(&dir.join(format!("{name}_train.mat")), robot).unwrap();
    let test = RobotData::load(&dir.join(format!("{name}_validation.mat")), robot).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let settings = RobotSettings::default();
    let run = identify_robot_aiv(
        robot,
        &base,
        &train,
        &settings,
        &RobotIteration::default(),
        &RobotNoiseSettings::default(),
    )
    .unwrap();
    assert!(run.converged(), "AIV did not converge on {name}");
    let truth = base.values(&robot.true_parameters());
    let (iv, didim) =
        identify_robot_iv_and_didim(robot, &base, &train, &settings, &RobotIteration::default());
    let (iv, didim) = (iv.unwrap(), didim.unwrap());
    for (method, estimate) in [("LS", &iv.ls), ("IV", &iv.iv), ("DIDIM", &didim.didim)] {
        let (largest, checked) = checked_against_truth(method, estimate, &truth);
        eprintln!("{name} {method}: {checked} checked, largest gap {largest:.2} σ");
    }
    let (largest, checked) = checked_against_truth("AIV", &run.aiv, &truth);
    let aiv = validate_robot(robot, &base, &run.aiv, &test, &settings).unwrap();
    let true_estimate = idim::robot::identify::RobotEstimate {
        theta: truth.clone(),
        ..run.aiv.clone()
    };
    let true_model = validate_robot(robot, &base, &true_estimate, &test, &settings).unwrap();
    let model_part = |estimate: f64, truth: f64| (estimate.powi(2) - truth.powi(2)).max(0.0).sqrt();
    for (j, (a, t)) in aiv.joints.iter().zip(&true_model.joints).enumerate() {
        let part = model_part(a.torque_rel_error_pct, t.torque_rel_error_pct);
        eprintln!(
            "{name} {}: AIV {:.3} %, truth {:.3} %, the model's part {part:.2} %",
            robot.model.chain.joint_names()[j],
            a.torque_rel_error_pct,
            t.torque_rel_error_pct
        );
        assert!(
            part < 10.0,
            "{name} joint {j}: the model's part of the effort error is {part:.2} %"
        );
    }
    let overall = model_part(aiv.torque_rel_error_pct, true_model.torque_rel_error_pct);
    eprintln!(
        "{name}, all joints: AIV {:.3} %, truth {:.3} %",
        aiv.torque_rel_error_pct, true_model.torque_rel_error_pct
    );
    assert!(
        overall < 1.0,
        "{name}: the model's part of the effort error is {overall:.2} % (AIV {:.3} %, the truth {:.3} %)",
        aiv.torque_rel_error_pct,
        true_model.torque_rel_error_pct
    );
    (largest, checked, overall)
}

/// The planar arm (measured 2026-12-22 with the lag-window σ: 8 of 11 base parameters below
/// 5 %, largest gaps LS 2.18, IV 2.09, AIV 1.71, DIDIM 1.97 σ; effort error on the
/// validation experiment equal to the truth's).
#[test]
fn every_method_recovers_the_planar_arm_from_an_independent_simulator() {
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let (largest, checked, model) = independent_check(&robot, "planar");
    assert!(checked >= 8, "only {checked} base parameters below 5 %");
    eprintln!(
        "planar: {checked} checked, largest gap {largest:.2} σ; the model's part {model:.2} %"
    );
}

/// UR5 with the arm's gains of tests/robot_identify.rs (the wrists' loops slower).
#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn every_method_recovers_ur5_from_an_independent_simulator() {
    let dir = tempfile::tempdir().unwrap();
    let robot = RobotDescription::load(&common::ur5_description_file(dir.path())).unwrap();
    let (largest, checked, model) = independent_check(&robot, "ur5");
    assert!(checked >= 10, "only {checked} base parameters below 5 %");
    eprintln!("ur5: {checked} checked, largest gap {largest:.2} σ; the model's part {model:.2} %");
}
