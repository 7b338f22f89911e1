//! The lag-window covariance on robots (`--covariance lag-window` with `--robot`): each
//! joint's block of rows gets the window, the estimates do not move, and under the AR(1)
//! torque disturbance of the independent planar experiment the σ grow to what the
//! residual's autocorrelation says (in the planar Monte Carlo, LS's and IV's σ ratios go
//! from 0.42–0.50 to 0.79–0.95: docs/robot-evidence.md).

mod common;

use common::repo_file;
use idim::estimation::CovarianceForm;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::identify::{RobotEstimate, RobotSettings};
use idim::robot::instrumental::{RobotIteration, identify_robot_iv};

fn iv(
    robot: &RobotDescription,
    data: &RobotData,
    covariance: CovarianceForm,
) -> (RobotEstimate, RobotEstimate) {
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let settings = RobotSettings {
        covariance,
        ..RobotSettings::default()
    };
    let run = identify_robot_iv(robot, &base, data, &settings, &RobotIteration::default()).unwrap();
    assert!(run.converged());
    (run.ls, run.iv)
}

#[test]
fn the_window_widens_the_planar_arms_sigma_and_leaves_its_estimates() {
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let data = RobotData::load(
        &repo_file("data/robots/independent/planar_train.mat"),
        &robot,
    )
    .unwrap();
    let (ls_white, iv_white) = iv(&robot, &data, CovarianceForm::White);
    let (ls_window, iv_window) = iv(&robot, &data, CovarianceForm::LagWindow);
    for (method, white, window) in [("LS", &ls_white, &ls_window), ("IV", &iv_white, &iv_window)] {
        assert_eq!(
            white.theta, window.theta,
            "{method}: the form moved the estimate"
        );
        for (k, name) in white.names.iter().enumerate() {
            let ratio = window.std[k] / white.std[k];
            assert!(
                (1.3..4.0).contains(&ratio),
                "{method} {name}: σ {:.3e} with the window against {:.3e} white (×{ratio:.2})",
                window.std[k],
                white.std[k]
            );
        }
    }
}

/// Every method's JSON carries the base parameters' covariance (issue 33, item 8): its
/// diagonal is the σ², it is symmetric and positive semi-definite, in both forms; so the σ
/// of a combination of parameters (or of the same model in another basis) can be computed
/// from the report.
#[test]
fn every_methods_json_carries_the_covariance_of_its_base_parameters() {
    let data = repo_file("data/robots/independent/planar_train.mat");
    let robot = repo_file("data/robots/planar_2r.toml");
    for form in ["lag-window", "white"] {
        let report = common::idim_json(&[
            "identify",
            data.to_str().unwrap(),
            "--robot",
            robot.to_str().unwrap(),
            "--method",
            "every",
            "--covariance",
            form,
            "--format",
            "json",
        ]);
        for result in report["results"].as_array().unwrap() {
            let method = result["method"].as_str().unwrap();
            let std: Vec<f64> = result["base_parameters"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p["std"].as_f64().unwrap())
                .collect();
            let rows = result["covariance_matrix"].as_array().unwrap();
            let n = std.len();
            let c = nalgebra::DMatrix::from_fn(n, n, |i, j| rows[i][j].as_f64().unwrap());
            for i in 0..n {
                let relative = (c[(i, i)].sqrt() / std[i] - 1.0).abs();
                assert!(relative < 1e-9, "{method} {form}: σ {i} {relative}");
                for j in 0..n {
                    let scale = (c[(i, i)] * c[(j, j)]).sqrt();
                    assert!(
                        (c[(i, j)] - c[(j, i)]).abs() <= 1e-9 * scale,
                        "{method} {form}"
                    );
                }
            }
            let smallest = c.symmetric_eigenvalues().min();
            let largest = c.symmetric_eigenvalues().max();
            assert!(
                smallest >= -1e-9 * largest,
                "{method} {form}: {smallest} of {largest}"
            );
        }
    }
}
