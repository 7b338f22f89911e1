//! The closed-loop robot simulator and IDIM-LS on robots, end to end.

mod common;

use common::repo_file;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::identify::{RobotSettings, identify_robot_ls};
use idim::robot::plant::{DEFAULT_SMOOTH_SIGN, RobotPlant};
use idim::robot::simulate::{Stepping, simulate_robot};
use idim::synthetic::Noise;

fn simulated(robot: &RobotDescription, noise: &Noise, seconds: f64, seed: u64) -> RobotData {
    let stepping = Stepping::default();
    let samples = (seconds / stepping.ts) as usize;
    let reference = fourier_reference(
        &robot.model.chain,
        &FourierExcitation::default(),
        stepping.ts,
        samples,
    );
    let plant =
        RobotPlant::new(&robot.model, &robot.true_parameters(), DEFAULT_SMOOTH_SIGN).unwrap();
    let run = simulate_robot(
        &plant,
        &robot.controllers().unwrap(),
        &reference,
        stepping,
        noise,
        seed,
    )
    .unwrap();
    RobotData {
        source: "simulated".into(),
        t: (0..samples).map(|k| k as f64 * stepping.ts).collect(),
        q: run.q,
        qg: reference,
        tau: run.tau,
    }
}

/// Noise-free data of the planar arm (20 s of the default Fourier excitation, exact
/// encoder): every base parameter within 1.5 % of the truth. What remains is the
/// regression's own error (the derivatives' filtering, the effort held over each period
/// while the derivatives are centred on its start): up to 0.9 % on Fv.shoulder, measured
/// 2026-12-19, many of LS's σ, which assume a white residual.
#[test]
fn ls_recovers_the_planar_arms_base_parameters() {
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let data = simulated(&robot, &Noise::default(), 20.0, 1);
    let estimate =
        identify_robot_ls(&robot.model, &base, &data, &RobotSettings::default()).unwrap();
    let truth = base.values(&robot.true_parameters());
    assert_eq!(estimate.names, base.names());
    for ((name, value), truth) in estimate.names.iter().zip(&estimate.theta).zip(&truth) {
        let error = 100.0 * (value - truth) / truth;
        assert!(
            error.abs() < 1.5,
            "{name}: {value} against {truth} ({error:.3} %)"
        );
    }
    assert!(estimate.condition < 1e3, "condition {}", estimate.condition);
}

/// The simulated run written as CSV reads back to the same series.
#[test]
fn robot_csv_round_trips() {
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let data = simulated(&robot, &Noise::default(), 0.5, 1);
    let joints: Vec<String> = robot
        .model
        .chain
        .joints
        .iter()
        .map(|j| j.name.clone())
        .collect();
    let text = data.to_csv(&joints, &["made by a test".to_string()]);
    assert!(text.starts_with("# made by a test\nt,q_shoulder,qg_shoulder,tau_shoulder,q_elbow,"));
    let back = RobotData::from_csv_text(&text, &robot, "simulated").unwrap();
    assert_eq!(back, data);
    let broken = text.replacen("tau_elbow", "torque_elbow", 1);
    let error = RobotData::from_csv_text(&broken, &robot, "x").unwrap_err();
    assert!(
        error.contains("no column `tau_elbow` or `vir_elbow`"),
        "{error}"
    );
    let lines: Vec<&str> = text.lines().collect();
    let mut cells: Vec<&str> = lines[3].split(',').collect();
    cells[2] = "nan";
    let bad = format!(
        "{}\n{}\n{}\n{}\n",
        lines[0],
        lines[1],
        lines[2],
        cells.join(",")
    );
    let error = RobotData::from_csv_text(&bad, &robot, "x").unwrap_err();
    assert!(
        error.contains("line 4, column `qg_shoulder`: expected a finite number, found `nan`"),
        "{error}"
    );
}
