//! AIV, the Monte Carlo, validation and MAT data on robots.

mod common;

use common::repo_file;
use idim::method::Method;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::montecarlo::{RobotMcConfig, robot_monte_carlo};
use idim::robot::plant::{DEFAULT_SMOOTH_SIGN, RobotPlant};
use idim::robot::simulate::{Stepping, simulate_experiment};
use idim::synthetic::Noise;

fn planar() -> RobotDescription {
    RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap()
}

fn reference(robot: &RobotDescription, seconds: f64) -> Vec<Vec<f64>> {
    let ts = Stepping::default().ts;
    fourier_reference(
        &robot.model.chain,
        &FourierExcitation::default(),
        ts,
        (seconds / ts) as usize,
    )
}

/// The planar arm, its base parameters and `seconds` of its closed loop under the issue's
/// noise (seed `seed`).
fn planar_experiment(seconds: f64, seed: u64) -> (RobotDescription, BaseParameters, RobotData) {
    let robot = planar();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let noise: Noise = "encoder=5e-8,ar1=0.2@0.95".parse().unwrap();
    let data = simulate_experiment(
        &robot,
        reference(&robot, seconds),
        Stepping::default(),
        &noise,
        seed,
        format!("planar arm, seed {seed}"),
    )
    .unwrap();
    (robot, base, data)
}

/// The Monte Carlo on the planar arm: 100 runs of 20 s, an AR(1) torque disturbance
/// per joint (0.2 N·m std, pole 0.95: 3–8 % of the joints' efforts' std) and the fine
/// encoder. Every base parameter whose relative σ is below 5 % has AIV's bias within 1 %
/// and AIV's σ ratio in [0.75, 1.33], and so have LS's and IV's ratios with the robot's
/// default lag-window σ (measured 2026-12-22: AIV 0.79–0.99, LS 0.80–0.95, IV 0.79–0.95;
/// with the white form LS 0.44–0.50, IV 0.42–0.50, AIV 0.76–0.92; docs/robot-evidence.md has the
/// tables).
#[test]
#[ignore = "a 100-run robot Monte Carlo (8 min on 2 cores): run with --include-ignored, as CI does"]
fn aiv_on_the_planar_arm_has_honest_sigmas() {
    let robot = planar();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let config = RobotMcConfig {
        runs: 100,
        first_seed: 1,
        noise: "encoder=5e-8,ar1=0.2@0.95".parse().unwrap(),
        reference: reference(&robot, 20.0),
        stepping: Stepping::default(),
        methods: vec![Method::Ls, Method::Iv, Method::Aiv],
        settings: Default::default(),
        iteration: Default::default(),
        noise_model: Default::default(),
    };
    let summary = robot_monte_carlo(&robot, &base, &config, &|_| {}).unwrap();
    let [ls, iv, aiv] = &summary.methods[..] else {
        panic!("three methods")
    };
    assert_eq!((ls.used, iv.used, aiv.used), (100, 100, 100));
    let mut checked = 0;
    for (k, name) in summary.names.iter().enumerate() {
        let a = &aiv.parameters[k];
        if 100.0 * a.emp_std / a.truth.abs() >= 5.0 {
            continue;
        }
        checked += 1;
        assert!(
            a.bias_pct.abs() <= 1.0,
            "AIV {name}: bias {:.2} %",
            a.bias_pct
        );
        assert!(
            (0.75..=1.33).contains(&a.ratio),
            "AIV {name}: σ ratio {:.2}",
            a.ratio
        );
        for (method, m) in [("LS", ls), ("IV", iv)] {
            let ratio = m.parameters[k].ratio;
            assert!(
                (0.75..=1.33).contains(&ratio),
                "{method} {name}: σ ratio {ratio:.2}"
            );
        }
    }
    assert!(checked >= 7, "only {checked} base parameters below 5 %");
}

/// A MAT file with the CSV's names reads to the same data.
#[test]
fn robot_mat_data_read_as_the_csv() {
    let robot = planar();
    let data = simulate_experiment(
        &robot,
        reference(&robot, 0.5),
        Stepping::default(),
        &Noise::default(),
        1,
        "simulated".into(),
    )
    .unwrap();
    let joints = robot.model.chain.joint_names();
    let mut variables: Vec<(String, Vec<f64>)> = vec![("t".into(), data.t.clone())];
    for (j, name) in joints.iter().enumerate() {
        variables.push((format!("q_{name}"), data.q[j].clone()));
        variables.push((format!("qg_{name}"), data.qg.as_ref().unwrap()[j].clone()));
        variables.push((format!("tau_{name}"), data.tau[j].clone()));
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("arm.mat");
    std::fs::write(&path, mat_v5(&variables)).unwrap();
    let back = RobotData::load(&path, &robot).unwrap();
    assert_eq!(back.q, data.q);
    assert_eq!(back.qg, data.qg);
    assert_eq!(back.tau, data.tau);
    assert_eq!(back.t, data.t);
    variables[3].1.pop();
    std::fs::write(&path, mat_v5(&variables)).unwrap();
    let error = RobotData::load(&path, &robot).unwrap_err().to_string();
    assert!(
        error.contains("column `tau_shoulder` has 499 samples, `t` has 500"),
        "{error}"
    );
}

/// Time sampled irregularly is refused, naming the sample.
#[test]
fn robot_data_with_irregular_time_is_refused() {
    let robot = planar();
    let mut text =
        String::from("t,q_shoulder,qg_shoulder,tau_shoulder,q_elbow,qg_elbow,tau_elbow\n");
    for k in 0..10 {
        let t = if k == 6 { 0.0065 } else { k as f64 * 1e-3 };
        text.push_str(&format!("{t},0,0,0,0,0,0\n"));
    }
    let error = RobotData::from_csv_text(&text, &robot, "x").unwrap_err();
    assert!(
        error.contains("the sampling is not regular: the interval before sample 7"),
        "{error}"
    );
}

/// An estimate whose inertia matrix is not positive definite (a negative armature, as LS
/// gives on noisy data) fails the plant unless it floors it; floored, it runs and counts
/// the periods.
#[test]
fn the_instruments_plant_floors_a_non_physical_inertia() {
    use idim::robot::simulate::simulate_robot;
    let robot = planar();
    let mut theta = robot.true_parameters();
    let names = robot.model.parameter_names();
    let ia = names.iter().position(|n| n == "Ia.elbow").unwrap();
    theta[ia] = -1.0;
    let plant = RobotPlant::new(&robot.model, &theta, DEFAULT_SMOOTH_SIGN).unwrap();
    let controllers = robot.control_loop().unwrap();
    let reference = reference(&robot, 0.2);
    let stepping = Stepping::default();
    let error = simulate_robot(
        &plant,
        &controllers,
        &reference,
        stepping,
        &Noise::default(),
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("not positive definite"), "{error}");
    let floored = plant.with_inertia_floor(1e-3);
    let run = simulate_robot(
        &floored,
        &controllers,
        &reference,
        stepping,
        &Noise::default(),
        0,
    )
    .unwrap();
    assert_eq!(run.inertia_floored, reference[0].len());
}

/// A MAT v5 file (uncompressed, little-endian) of row vectors of doubles.
fn mat_v5(variables: &[(String, Vec<f64>)]) -> Vec<u8> {
    let mut out = b"MATLAB 5.0 MAT-file, written by a test".to_vec();
    out.resize(116, b' ');
    out.extend_from_slice(&[0; 8]);
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    for (name, values) in variables {
        let mut body = Vec::new();
        element(
            &mut body,
            6,
            &[6u32.to_le_bytes(), 0u32.to_le_bytes()].concat(),
        );
        let dims = [1i32.to_le_bytes(), (values.len() as i32).to_le_bytes()].concat();
        element(&mut body, 5, &dims);
        element(&mut body, 1, name.as_bytes());
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        element(&mut body, 9, &data);
        element(&mut out, 14, &body);
    }
    out
}

/// A tagged data element, padded to 8 bytes.
fn element(out: &mut Vec<u8>, kind: u32, data: &[u8]) {
    out.extend_from_slice(&kind.to_le_bytes());
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out.resize(out.len().div_ceil(8) * 8, 0);
}

/// An elbow that moves one way nearly all the time cannot tell its Coulomb friction from
/// its offset (sgn q̇ is 1 in nearly every row): LS still solves, but the data's warnings
/// name the tangle (`ill_conditioned`), as the axis's do; the default excitation gives a
/// scaled condition number of 28 with the offset (2026-12-20) and no warning.
#[test]
fn an_elbow_that_moves_one_way_is_ill_conditioned() {
    use idim::identifiability::MAX_SCALED_CONDITION;
    use idim::report::robot::{RobotResult, estimate_json};
    use idim::robot::identify::{RobotSettings, identify_robot_ls};
    let dir = tempfile::tempdir().unwrap();
    let path = common::planar_variant(
        dir.path(),
        "offset.toml",
        &[(
            "terms = \"armature + viscous + coulomb\"",
            "terms = \"armature + viscous + coulomb + offset\"",
        )],
    );
    let robot = RobotDescription::load(&path).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let noise: Noise = "encoder=5e-8,ar1=0.1@0.95".parse().unwrap();
    let run = |reference: Vec<Vec<f64>>| {
        let data = simulate_experiment(
            &robot,
            reference,
            Stepping::default(),
            &noise,
            1,
            "x".into(),
        )
        .unwrap();
        identify_robot_ls(&robot.model, &base, &data, &RobotSettings::default()).unwrap()
    };
    let healthy = run(reference(&robot, 10.0));
    assert!(
        healthy.scaled_condition < 100.0,
        "{}",
        healthy.scaled_condition
    );
    let mut one_way = reference(&robot, 10.0);
    let ts = Stepping::default().ts;
    for (k, q) in one_way[1].iter_mut().enumerate() {
        let t = k as f64 * ts;
        *q = -1.5 + 0.3 * t + 0.0465 * (6.5 * t).sin();
    }
    let estimate = run(one_way);
    assert!(
        estimate.scaled_condition > MAX_SCALED_CONDITION,
        "{}",
        estimate.scaled_condition
    );
    assert!(
        estimate.tangled.contains(&"Fc.elbow".to_string())
            && estimate.tangled.contains(&"offset.elbow".to_string()),
        "{:?}",
        estimate.tangled
    );
    let result = RobotResult {
        method: "ls",
        estimate: &estimate,
        iterations: None,
        noise_models: None,
    };
    let json: serde_json::Value =
        serde_json::from_str(&estimate_json("x", None, &robot, &base, &[result], None)).unwrap();
    assert_eq!(json["warnings"][0]["code"], "ill_conditioned", "{json}");
}

/// Issue 17, item 8: the EMPS axis as a one-joint robot (`data/robots/emps_axis.toml`) on
/// DATA_EMPS.mat, read through the one-joint names t, qm, qg, vir. Its LS is the axis's
/// default LS to 1e-9 (the same filters, rows and weights: measured 1e-14, 2026-12-20). IV,
/// AIV and DIDIM run the robot's code and come within one σ of the axis's (measured: IV 5e-6
/// relative, AIV 0.33 % on Fv (0.25 σ), DIDIM 0.56 % on Fv (0.5 σ)); with the axis's plant
/// integration (smooth sign 1e-4, 10 RK4 steps a sample) within 1e-3 σ.
#[test]
#[ignore = "needs the EMPS files of ../shared/emps (set IDIM_EMPS_DIR)"]
fn the_emps_axis_is_the_one_joint_robot() {
    use idim::identify::identify;
    use idim::robot::automated::identify_robot_aiv;
    use idim::robot::identify::{RobotSettings, identify_robot_ls};
    use idim::robot::instrumental::{RobotIteration, identify_robot_didim, identify_robot_iv};
    use idim::settings::RawSettings;
    let path = common::emps_file("DATA_EMPS.mat");
    let robot = RobotDescription::load(&repo_file("data/robots/emps_axis.toml")).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    assert_eq!(base.names(), ["m.axis", "Fv.axis", "Fc.axis"]);
    let data = RobotData::load(&path, &robot).unwrap();
    let axis_data = idim::dataset::Dataset::load(&path).unwrap();
    let settings = RawSettings::default()
        .validate(axis_data.sample_rate(), &axis_data.scalars)
        .unwrap();
    let axis = identify(&axis_data, &settings, &Method::EVERY).unwrap();
    let axis_of = |m: Method| {
        let r = axis.results.iter().find(|r| r.method == m).unwrap();
        (r.estimate.theta.clone(), r.estimate.std.clone())
    };
    // The axis's σ are the white form's (its default, the paper's); a robot's default is
    // the lag window.
    let rs = RobotSettings {
        covariance: idim::estimation::CovarianceForm::White,
        ..RobotSettings::default()
    };
    let ri = RobotIteration::default();
    let ls = identify_robot_ls(&robot.model, &base, &data, &rs).unwrap();
    let (theta, std) = axis_of(Method::Ls);
    for k in 0..3 {
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(ls.theta[k], theta[k]) < 1e-9,
            "LS {k}: {} against {}",
            ls.theta[k],
            theta[k]
        );
        assert!(
            rel(ls.std[k], std[k]) < 1e-9,
            "LS σ {k}: {} against {}",
            ls.std[k],
            std[k]
        );
    }
    // With the robot's plant (tanh(q̇/0.01), 2 RK4 steps a sample) within one σ; with the
    // axis's (tanh(q̇/1e-4), 10 steps) within 1e-3 σ (measured 2026-12-25: IV 1.5e-7,
    // AIV 5.3e-6, DIDIM 5.4e-5 σ, the rest the robot's σ stop ending a few iterations
    // sooner): the plant's sign is all that separates the two halves here.
    let axis_plant = RobotIteration {
        smooth_sign: 1e-4,
        substeps: 10,
        ..ri
    };
    for (iteration, limit) in [(ri, 1.0), (axis_plant, 1e-3)] {
        let iv = identify_robot_iv(&robot, &base, &data, &rs, &iteration)
            .unwrap()
            .iv;
        let aiv = identify_robot_aiv(&robot, &base, &data, &rs, &iteration, &Default::default())
            .unwrap()
            .aiv;
        let didim = identify_robot_didim(&robot, &base, &data, &rs, &iteration)
            .unwrap()
            .didim;
        for (method, estimate) in [(Method::Iv, iv), (Method::Aiv, aiv), (Method::Didim, didim)] {
            let (theta, std) = axis_of(method);
            for k in 0..3 {
                let gap = (estimate.theta[k] - theta[k]).abs() / std[k];
                assert!(
                    gap < limit,
                    "{method:?} {} (smooth sign {}): {} against the axis's {} ± {} ({gap:.2e} σ)",
                    base.names()[k],
                    iteration.smooth_sign,
                    estimate.theta[k],
                    theta[k],
                    std[k]
                );
            }
        }
    }
}

/// Stepping AIV one iteration at a time (as the interface does) takes its IV stage to its
/// stop, fits the noise models, and ends on exactly the batch run's estimate; every step
/// adds one iterate, and a step once stopped does nothing.
#[test]
fn a_stepped_aiv_is_the_batch_aiv() {
    use idim::robot::automated::identify_robot_aiv;
    use idim::robot::identify::RobotSettings;
    use idim::robot::instrumental::RobotIteration;
    use idim::robot::stepper::{RobotProblem, RobotStepper, StepperState};
    let (robot, base, data) = planar_experiment(8.0, 3);
    let (settings, iteration) = (RobotSettings::default(), RobotIteration::default());
    let noise_settings = Default::default();
    let problem = RobotProblem {
        robot: &robot,
        base: &base,
        data: &data,
        settings: &settings,
        iteration: &iteration,
        noise: &noise_settings,
        abandon: None,
    };
    let batch =
        identify_robot_aiv(&robot, &base, &data, &settings, &iteration, &noise_settings).unwrap();
    let mut stepper = RobotStepper::start(Method::Aiv, problem).unwrap();
    assert_eq!(
        stepper.estimate(),
        batch.ls,
        "before a step the estimate is LS's"
    );
    let mut states = Vec::new();
    while !stepper.stopped() {
        let before = stepper.iterations();
        stepper.step(problem).unwrap();
        assert_eq!(stepper.iterations(), before + 1);
        states.push(stepper.state().clone());
    }
    assert_eq!(
        stepper.iv_stage_iterations(),
        Some(batch.iv_stage_iterations)
    );
    assert!(states.contains(&StepperState::Running { whitened: true }));
    assert_eq!(stepper.history(), &batch.history[..]);
    assert_eq!(stepper.estimate(), batch.aiv);
    assert_eq!(stepper.converged(), batch.converged());
    let done = stepper.iterations();
    stepper.step(problem).unwrap();
    assert_eq!(
        stepper.iterations(),
        done,
        "a stopped stepper stays stopped"
    );
    assert_eq!(stepper.joint_residuals().len(), 2);
}

/// A joint's own position cut-off (`[joints.NAME] fq`): equal to the shared one it changes
/// nothing, to the bit; lower, it changes that joint's rows and so the estimates; under
/// `[defaults]` it is refused, naming the flag that sets the shared one.
#[test]
fn a_joints_own_cut_off_filters_its_rows() {
    use idim::robot::identify::identify_robot_ls;
    use idim::robot::options::RobotOptions;
    let dir = tempfile::tempdir().unwrap();
    let robot = planar();
    let data = simulate_experiment(
        &robot,
        reference(&robot, 6.0),
        Stepping::default(),
        &"encoder=5e-8,ar1=0.2@0.95".parse().unwrap(),
        2,
        "cut-off".into(),
    )
    .unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let ls_with = |path: &std::path::Path| {
        let robot = RobotDescription::load(path).unwrap();
        let settings = RobotOptions::default()
            .settings_for(&robot, data.ts())
            .unwrap();
        identify_robot_ls(&robot.model, &base, &data, &settings).unwrap()
    };
    let shared = ls_with(&repo_file("data/robots/planar_2r.toml"));
    let same = common::planar_variant(
        dir.path(),
        "same.toml",
        &[("kp = 50.0", "kp = 50.0\nfq = 60.0")],
    );
    assert_eq!(ls_with(&same), shared);
    let lower = common::planar_variant(
        dir.path(),
        "lower.toml",
        &[("kp = 50.0", "kp = 50.0\nfq = 20.0")],
    );
    let lowered = ls_with(&lower);
    assert_ne!(lowered.theta, shared.theta);
    assert_eq!(
        lowered.joint_rows[0], shared.joint_rows[0],
        "the shoulder's rows are its own filter's"
    );
    a_shared_cut_off_is_refused_under_defaults(dir.path(), "fq");
}

/// A joint's own decimate cut-off (`[joints.NAME] fp`): equal to the shared one it changes
/// nothing, to the bit; lower, that joint's rows are decimated by its own factor (20 at
/// 20 Hz, half the rows) while the other's stay as they were, and IV and AIV, whose
/// instruments are decimated joint by joint as the rows, move by less than half a σ (AIV
/// within 3 of its σ of the truth: measured at most 2.2 σ, IyyR.shoulder); out of range
/// it is refused naming the joint, and under `[defaults]` naming the shared flag.
#[test]
fn a_joints_own_decimate_cut_off_decimates_its_rows() {
    use idim::robot::automated::identify_robot_aiv;
    use idim::robot::identify::identify_robot_ls;
    use idim::robot::instrumental::{RobotIteration, identify_robot_iv};
    use idim::robot::options::RobotOptions;
    let dir = tempfile::tempdir().unwrap();
    let (robot, base, data) = planar_experiment(20.0, 4);
    let settings_of = |robot: &RobotDescription| {
        RobotOptions::default()
            .settings_for(robot, data.ts())
            .unwrap()
    };
    let load = |edits: &[(&str, &str)], name: &str| {
        RobotDescription::load(&common::planar_variant(dir.path(), name, edits)).unwrap()
    };
    let shared = identify_robot_ls(&robot.model, &base, &data, &settings_of(&robot)).unwrap();
    let same = load(&[("kp = 50.0", "kp = 50.0\nfp = 40.0")], "same.toml");
    assert_eq!(
        identify_robot_ls(&same.model, &base, &data, &settings_of(&same)).unwrap(),
        shared
    );
    let lower = load(&[("kp = 50.0", "kp = 50.0\nfp = 20.0")], "lower.toml");
    let settings = settings_of(&lower);
    assert_eq!((settings.nd_of(0), settings.nd_of(1)), (10, 20));
    let ls = identify_robot_ls(&lower.model, &base, &data, &settings).unwrap();
    assert_eq!(
        ls.joint_rows[0], shared.joint_rows[0],
        "the shoulder's own rows"
    );
    let (elbow, before) = (ls.joint_rows[1] as f64, shared.joint_rows[1] as f64);
    assert!(
        (elbow / before - 0.5).abs() < 0.02,
        "the elbow's rows: {elbow} against {before}"
    );
    let iteration = RobotIteration::default();
    let run = |robot: &RobotDescription, method: &str| {
        let settings = settings_of(robot);
        let noise = Default::default();
        match method {
            "IV" => identify_robot_iv(robot, &base, &data, &settings, &iteration).map(|r| r.iv),
            _ => identify_robot_aiv(robot, &base, &data, &settings, &iteration, &noise)
                .map(|r| r.aiv),
        }
        .unwrap()
    };
    let (iv, aiv) = (run(&lower, "IV"), run(&lower, "AIV"));
    let truth = base.values(&robot.true_parameters());
    for (method, own) in [("IV", &iv), ("AIV", &aiv)] {
        let shared = run(&robot, method);
        for (k, name) in base.names().iter().enumerate() {
            let moved = (own.theta[k] - shared.theta[k]).abs() / own.std[k];
            assert!(
                moved < 0.5,
                "{method} {name}: {} with the elbow's own fp, {} with the shared ({moved:.2} σ)",
                own.theta[k],
                shared.theta[k]
            );
        }
    }
    for (k, name) in base.names().iter().enumerate() {
        let gap = (aiv.theta[k] - truth[k]).abs() / aiv.std[k];
        assert!(
            gap < 3.0,
            "AIV {name}: {} ± {} against the truth {} ({gap:.2} σ)",
            aiv.theta[k],
            aiv.std[k],
            truth[k]
        );
    }
    let too_high = load(&[("kp = 50.0", "kp = 50.0\nfp = 600.0")], "high.toml");
    let message = RobotOptions::default()
        .settings_for(&too_high, data.ts())
        .unwrap_err()
        .to_string();
    assert!(
        message.contains("[joints.elbow] fp in") && message.contains("high.toml"),
        "{message}"
    );
    a_shared_cut_off_is_refused_under_defaults(dir.path(), "fp");
}

/// A cut-off every joint shares (`fq`, `fp`) given under `[defaults]` is refused, naming the
/// flag that sets it.
fn a_shared_cut_off_is_refused_under_defaults(dir: &std::path::Path, key: &str) {
    let defaults = common::planar_variant(
        dir,
        "defaults.toml",
        &[("umax = 10.0", &format!("umax = 10.0\n{key} = 30.0"))],
    );
    let message = RobotDescription::load(&defaults).unwrap_err().to_string();
    assert!(
        message.contains(&format!("[defaults] {key} = 30"))
            && message.contains(&format!("--{key}")),
        "{message}"
    );
}

/// IV and DIDIM run together share their LS and their first simulation (both at LS's
/// estimate): each is exactly what it is alone, history and σ included.
#[test]
fn iv_and_didim_together_are_each_alone() {
    use idim::robot::identify::RobotSettings;
    use idim::robot::instrumental::{
        RobotIteration, identify_robot_didim, identify_robot_iv, identify_robot_iv_and_didim,
    };
    let (robot, base, data) = planar_experiment(8.0, 5);
    let (settings, iteration) = (RobotSettings::default(), RobotIteration::default());
    let (iv, didim) = identify_robot_iv_and_didim(&robot, &base, &data, &settings, &iteration);
    let (iv, didim) = (iv.unwrap(), didim.unwrap());
    assert_eq!(
        iv,
        identify_robot_iv(&robot, &base, &data, &settings, &iteration).unwrap()
    );
    assert_eq!(
        didim,
        identify_robot_didim(&robot, &base, &data, &settings, &iteration).unwrap()
    );
    assert!(iv.history.len() > 2 && didim.history.len() > 2);
    assert_eq!(iv.history[0], didim.history[0], "both start from LS");

    // A failure of the shared part (no iteration allowed) is each method's own error.
    let none = RobotIteration {
        max_iter: 0,
        ..iteration
    };
    let (iv, didim) = identify_robot_iv_and_didim(&robot, &base, &data, &settings, &none);
    for error in [iv.unwrap_err().to_string(), didim.unwrap_err().to_string()] {
        assert!(error.contains("max_iter"), "{error}");
    }
}

/// DIDIM's efforts (the interface's efforts pane) are its simulated motion's, the output
/// its residual is the error of; IV's are the inverse model's on the measured motion.
#[test]
fn didims_model_efforts_are_the_simulated_ones() {
    use idim::robot::identify::RobotSettings;
    use idim::robot::instrumental::RobotIteration;
    use idim::robot::stepper::{RobotProblem, RobotStepper};
    let (robot, base, data) = planar_experiment(8.0, 7);
    // Every row kept, so that the residual is on the efforts' rows.
    let settings = RobotSettings {
        low_speed: 0.0,
        ..RobotSettings::default()
    };
    let (iteration, noise_settings) = (RobotIteration::default(), Default::default());
    let problem = RobotProblem {
        robot: &robot,
        base: &base,
        data: &data,
        settings: &settings,
        iteration: &iteration,
        noise: &noise_settings,
        abandon: None,
    };
    let misfit = |method: Method| {
        let stepper = RobotStepper::start(method, problem)
            .unwrap()
            .run(problem)
            .unwrap();
        let (efforts, residuals) = (stepper.joint_efforts(), stepper.joint_residuals());
        let mut worst: f64 = 0.0;
        for ((measured, model), residual) in efforts.iter().zip(&residuals) {
            assert_eq!(residual.len(), measured.len());
            let scale = measured.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            for k in 0..residual.len() {
                worst = worst.max((measured[k] - model[k] - residual[k]).abs() / scale);
            }
        }
        worst
    };
    assert!(
        misfit(Method::Didim) < 1e-9,
        "DIDIM: {}",
        misfit(Method::Didim)
    );
    assert!(misfit(Method::Iv) < 1e-9, "IV: {}", misfit(Method::Iv));
}

/// A robot Monte Carlo split into shards (`--seed S --runs N --per-run FILE`) merges, in any
/// order, into exactly the report of one run over the same seeds; shards that overlap,
/// differ, are of another robot or are the axis's are refused, naming the file and line.
#[test]
fn robot_shards_merge_into_the_report_of_one_run() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let planar = repo_file("data/robots/planar_2r.toml");
    let planar = planar.to_str().unwrap();
    let mc = |extra: &[&str]| {
        let mut args = vec![
            "montecarlo",
            "--robot",
            planar,
            "--duration",
            "8",
            "--noise",
            "encoder=5e-8,ar1=0.2@0.95",
            "--method",
            "ls,iv,aiv",
            "--format",
            "json",
        ];
        args.extend_from_slice(extra);
        common::idim_ok(&args)
    };
    let one = mc(&["--runs", "4"]);
    let (a, b, c) = (at("a.jsonl"), at("b.jsonl"), at("c.jsonl"));
    mc(&["--runs", "2", "--per-run", &a]);
    mc(&["--runs", "2", "--seed", "3", "--per-run", &b]);
    let merged = common::idim_ok(&[
        "montecarlo",
        "merge",
        "--robot",
        planar,
        &b,
        &a,
        "--format",
        "json",
    ]);
    assert_eq!(merged, one, "the merged shards differ from one run");

    let refused = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
            .args(args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} was accepted");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let twice = refused(&["montecarlo", "merge", "--robot", planar, &a, &a]);
    assert!(twice.contains("appears twice"), "{twice}");
    mc(&[
        "--runs",
        "2",
        "--seed",
        "3",
        "--max-ar",
        "5",
        "--per-run",
        &c,
    ]);
    let other = refused(&["montecarlo", "merge", "--robot", planar, &a, &c]);
    assert!(other.contains("differs from the first file's"), "{other}");
    let stiffer = common::planar_variant(dir.path(), "stiffer.toml", &[("kp = 40.0", "kp = 45.0")]);
    let robot = refused(&[
        "montecarlo",
        "merge",
        "--robot",
        stiffer.to_str().unwrap(),
        &a,
    ]);
    assert!(robot.contains("another robot"), "{robot}");
    let axis_merge = refused(&["montecarlo", "merge", &a]);
    assert!(axis_merge.contains("--robot FILE.toml"), "{axis_merge}");
    let later = at("later.jsonl");
    mc(&["--runs", "2", "--seed", "6", "--per-run", &later]);
    let gap = refused(&["montecarlo", "merge", "--robot", planar, &a, &later]);
    assert!(gap.contains("leave out seeds 3..5"), "{gap}");
    // A record whose σ is negative: no run gives one.
    let text = std::fs::read_to_string(&a).unwrap();
    let first_std = text.find("\"std\":[").unwrap() + "\"std\":[".len();
    let bad = at("bad.jsonl");
    std::fs::write(
        &bad,
        format!("{}-{}", &text[..first_std], &text[first_std..]),
    )
    .unwrap();
    let negative = refused(&["montecarlo", "merge", "--robot", planar, &bad]);
    assert!(
        negative.contains("line 2") && negative.contains("expected ≥ 0"),
        "{negative}"
    );
}
