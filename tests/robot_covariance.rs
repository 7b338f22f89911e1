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
