//! The closed-loop robot simulator and IDIM-LS on robots, end to end.

mod common;

use common::repo_file;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::data::RobotData;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::identify::{RobotSettings, identify_robot_ls};
use idim::robot::simulate::{Stepping, simulate_experiment};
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
    simulate_experiment(robot, reference, stepping, noise, seed, "simulated".into()).unwrap()
}

/// The default settings with the white σ. With the fine encoder alone the residual is not
/// noise but the same deterministic misfit in every run (a Monte Carlo's 40 runs are
/// identical), so no σ is a probability there; the recovery tests below hold the estimates
/// to the white form's σ as a yardstick, the scale they were written with. The lag window
/// gives half of them there (the encoder's differenced rounding is blue: its
/// autocorrelation at lag 1 is negative), and the 0.05 % misfit of Fv.shoulder_pan_joint
/// is 3.1 of those.
fn white_sigmas() -> RobotSettings {
    RobotSettings {
        covariance: idim::estimation::CovarianceForm::White,
        ..RobotSettings::default()
    }
}

/// Noise-free data of the planar arm (20 s of the default Fourier excitation, exact
/// encoder): every base parameter within 0.5 % of the truth (at most 0.25 %, Ia.elbow,
/// measured 2026-12-19). With centred derivatives against the effort held over each period
/// it had been 0.9 % (Fv.shoulder); the zoh alignment, the axis's default, removed that.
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
    assert!(
        estimate.non_physical_postures.is_empty(),
        "the arm's own parameters are a physical robot's along the record"
    );
}

/// The simulated run written as CSV reads back to the same series.
#[test]
fn robot_csv_round_trips() {
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let data = simulated(&robot, &Noise::default(), 0.5, 1);
    let joints = robot.model.chain.joint_names();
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

/// UR5 (../shared/robots), noise-free but for a 5e-8 rad encoder, 20 s of the Fourier
/// excitation under per-joint PD loops: every base parameter LS determines to better than
/// 5 % relative σ is within 0.5 % of the truth, and every one within 3 of its σ (measured
/// 2026-12-19: at most 0.05 %, 1.4σ). With centred derivatives two small ones had been 4–6 %
/// off (IyzR.elbow_joint, IxxR.wrist_3_joint). The wrists' gains are lower than the arm's:
/// with the arm's (kv 10, gτ 20) on a wrist of 0.05 kg·m² the loop's fast pole is above
/// the Nyquist frequency and the sampled loop rings, and LS was 20 % off (found 2026-12-19).
#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn ls_recovers_ur5s_base_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let path = common::ur5_description_file(dir.path());
    let robot = RobotDescription::load(&path).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    assert_eq!(
        base.rank(),
        36 + 16,
        "36 inertial (pinocchio's rank), 6 Fv, 6 Fc, 4 Ia (two regroup)"
    );
    let noise: Noise = "emps".parse().unwrap();
    let data = simulated(&robot, &noise, 20.0, 1);
    let estimate = identify_robot_ls(&robot.model, &base, &data, &white_sigmas()).unwrap();
    let truth = base.values(&robot.true_parameters());
    let mut checked = 0;
    for (k, name) in estimate.names.iter().enumerate() {
        let (value, std, truth) = (estimate.theta[k], estimate.std[k], truth[k]);
        let gap = (value - truth).abs() / std;
        assert!(
            gap < 3.0,
            "{name}: {value} ± {std} against {truth} ({gap:.1} σ)"
        );
        if std / value.abs() < 0.05 {
            let error = 100.0 * (value - truth) / truth;
            assert!(
                error.abs() < 0.5,
                "{name}: {value} ± {std} against {truth} ({error:.2} %)"
            );
            checked += 1;
        }
    }
    assert!(
        checked >= 30,
        "only {checked} base parameters determined to 5 %"
    );
}

/// The closed loop's bias of LS, and IV's answer to it: the planar arm under the `paper`
/// noise (an AR(1) torque disturbance of 2 N·m, pole 0.95, on each joint; 5e-6 rad
/// encoder), seed 3. The disturbance moves the arm, so the measured motion is correlated
/// with it and LS is biased by many of its σ (Iyy.elbow −53 %, 9.5σ; Ia.elbow +574 %, 10σ).
/// IV's instruments come from a noise-free simulation and are not: it converges, and every
/// base parameter is within 3 of its σ of the truth (measured 2026-12-19: at most 2.5σ,
/// Ia.elbow; 5 iterations, 8 s).
#[test]
fn iv_removes_the_closed_loop_bias_of_ls() {
    use idim::robot::instrumental::{RobotIteration, identify_robot_iv};
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let noise: Noise = "paper".parse().unwrap();
    let data = simulated(&robot, &noise, 20.0, 3);
    let run = identify_robot_iv(
        &robot,
        &base,
        &data,
        &RobotSettings::default(),
        &RobotIteration::default(),
    )
    .unwrap();
    assert!(
        run.converged(),
        "IV stopped after {} iterations",
        run.history.len() - 1
    );
    let truth = base.values(&robot.true_parameters());
    let gap = |e: &idim::robot::identify::RobotEstimate, k: usize| {
        (e.theta[k] - truth[k]).abs() / e.std[k]
    };
    for (k, name) in run.iv.names.iter().enumerate() {
        let (value, std, g) = (run.iv.theta[k], run.iv.std[k], gap(&run.iv, k));
        assert!(
            g < 3.0,
            "IV {name}: {value} ± {std} against {} ({g:.1} σ)",
            truth[k]
        );
    }
    let worst_ls = (0..truth.len())
        .map(|k| gap(&run.ls, k))
        .fold(0.0, f64::max);
    assert!(
        worst_ls > 5.0,
        "LS's worst gap is {worst_ls:.1} σ: this noise should bias it"
    );
}

/// A loop whose gains are too high for its joint's inertia at 1 kHz rings, and the
/// identification says so: the planar arm's elbow with kv 40, gτ 30 (its velocity loop's
/// pole far above the Nyquist frequency) puts nearly all its effort above the decimate
/// filter's pass band; with the description's gains a joint puts under 1 % there.
#[test]
fn a_ringing_loop_is_named() {
    use idim::robot::identify::{RINGING_SHARE, effort_above_passband};
    use idim::signal::Decimator;
    let dir = tempfile::tempdir().unwrap();
    let path = common::planar_variant(
        dir.path(),
        "ringing.toml",
        &[("kv = 4.0", "kv = 40.0"), ("gtau = 6.0", "gtau = 30.0")],
    );
    let decimator = Decimator::new(RobotSettings::default().nd).unwrap();
    let emps: Noise = "emps".parse().unwrap();
    let healthy = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let data = simulated(&healthy, &emps, 3.0, 1);
    for tau in &data.tau {
        let share = effort_above_passband(tau, &decimator).unwrap();
        assert!(share < 0.01, "a healthy loop: {share}");
    }
    let robot = RobotDescription::load(&path).unwrap();
    let data = simulated(&robot, &emps, 3.0, 1);
    let elbow = effort_above_passband(&data.tau[1], &decimator).unwrap();
    assert!(elbow > RINGING_SHARE, "the ringing elbow: {elbow}");
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let estimate =
        identify_robot_ls(&robot.model, &base, &data, &RobotSettings::default()).unwrap();
    assert_eq!(estimate.effort_above_passband[1], elbow);
}

/// The share above the pass band is a share: in [0, 1] for what a bench records, a ramp,
/// a step at the record's end, a square wave at Nyquist on a large offset, one spike
/// (against var(τ) alone it reached 223 % and 504 %).
#[test]
fn the_effort_above_the_pass_band_is_a_share() {
    use idim::robot::identify::effort_above_passband;
    use idim::signal::Decimator;
    let decimator = Decimator::new(RobotSettings::default().nd).unwrap();
    let n = 3000;
    let signals: Vec<Vec<f64>> = vec![
        (0..n).map(|i| i as f64 * 1e-3).collect(),
        (0..n).map(|i| if i > n - 5 { 50.0 } else { 0.0 }).collect(),
        (0..n)
            .map(|i| 1e3 + if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect(),
        (0..n).map(|i| if i == n / 2 { 1.0 } else { 0.0 }).collect(),
    ];
    for (k, tau) in signals.iter().enumerate() {
        let share = effort_above_passband(tau, &decimator).unwrap();
        assert!((0.0..=1.0).contains(&share), "signal {k}: {share}");
    }
    let nyquist = &signals[2];
    let share = effort_above_passband(nyquist, &decimator).unwrap();
    assert!(share > 0.99, "{share}");
}

/// `offset_missing` per joint: the planar arm in a horizontal plane (no gravity, whose
/// cos q columns would nearly span a constant), simulated with offsets of 0.3 and −0.2
/// N·m, identified with terms that have none: each joint names its offset (measured
/// 2026-12-22: 0.303 and −0.200 N·m, 72 % and 53 % of the residual). Identified with the
/// offset, or on data without one, nothing is said (UR5 without offsets: shares under
/// 0.6 % on three seeds, against the 5 % limit).
#[test]
fn a_joints_missing_offset_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let flat = ("gravity = [0, 0, -9.81]", "gravity = [0, 0, 0]");
    let plain = common::planar_variant(dir.path(), "plain.toml", &[flat]);
    let with_offset = common::planar_variant(
        dir.path(),
        "offset.toml",
        &[
            flat,
            (
                "terms = \"armature + viscous + coulomb\"",
                "terms = \"armature + viscous + coulomb + offset\"",
            ),
            ("Fc = 1.2 }", "Fc = 1.2, offset = 0.3 }"),
            ("Fc = 0.6 }", "Fc = 0.6, offset = -0.2 }"),
        ],
    );
    let data = |truth: &std::path::Path, name: &str| {
        let out = dir.path().join(name).to_str().unwrap().to_string();
        common::idim_ok(&[
            "simulate",
            "--robot",
            truth.to_str().unwrap(),
            "--noise",
            "encoder=5e-8,ar1=0.2@0.95",
            "--out",
            &out,
        ]);
        out
    };
    let offsets = |data: &str, robot: &std::path::Path| -> Vec<String> {
        let report: serde_json::Value = common::idim_json(&[
            "identify",
            data,
            "--robot",
            robot.to_str().unwrap(),
            "--method",
            "ls",
            "--format",
            "json",
        ]);
        report["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|w| w["code"] == "offset_missing")
            .map(|w| w["message"].as_str().unwrap().to_string())
            .collect()
    };
    let shifted = data(&with_offset, "offset.csv");
    let named = offsets(&shifted, &plain);
    assert_eq!(named.len(), 2, "{named:?}");
    assert!(
        named[0].starts_with("joint `shoulder`: an offset of 0.3"),
        "{named:?}"
    );
    assert!(
        named[1].starts_with("joint `elbow`: an offset of -0.2"),
        "{named:?}"
    );
    assert!(offsets(&shifted, &with_offset).is_empty());
    assert!(offsets(&data(&plain, "plain.csv"), &plain).is_empty());
}

/// The Panda arm (../shared/robots, 7 joints, the hand merged into the last body), as UR5:
/// noise-free but for a 5e-8 rad encoder, 20 s of the Fourier excitation. Rank 62 (43
/// inertial, pinocchio's, with 7 Fv, 7 Fc and 5 Ia), and every base parameter within 3 of
/// its σ of the truth (measured 2026-12-19: at most 1.2σ). Joints 3–7 have the wrists'
/// gains: with the arm's, joints 1, 3 and 4 rang (`loop_rings` named them at once).
#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn ls_recovers_pandas_base_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("panda.toml");
    let urdf = common::shared_robot("panda_arm.urdf");
    let mut text = format!(
        "urdf = {:?}\n[defaults]\nterms = \"armature + viscous + coulomb\"\nkp = 50.0\nkv = 5.0\ngtau = 20.0\numax = 10.0\n\
         values = {{ Ia = 0.05, Fv = 0.5, Fc = 1.0 }}\n",
        urdf.display().to_string()
    );
    for j in 3..=7 {
        text.push_str(&format!("[joints.panda_joint{j}]\nkv = 1.0\ngtau = 10.0\n"));
    }
    std::fs::write(&path, text).unwrap();
    let robot = RobotDescription::load(&path).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    assert_eq!(base.rank(), 43 + 19);
    let noise: Noise = "emps".parse().unwrap();
    let data = simulated(&robot, &noise, 20.0, 1);
    let estimate = identify_robot_ls(&robot.model, &base, &data, &white_sigmas()).unwrap();
    let truth = base.values(&robot.true_parameters());
    for (k, name) in estimate.names.iter().enumerate() {
        let (value, std) = (estimate.theta[k], estimate.std[k]);
        let gap = (value - truth[k]).abs() / std;
        assert!(
            gap < 3.0,
            "{name}: {value} ± {std} against {} ({gap:.1} σ)",
            truth[k]
        );
    }
    assert!(
        estimate.effort_above_passband.iter().all(|s| *s < 0.05),
        "{:?}",
        estimate.effort_above_passband
    );
}

/// A record too short for UR5 (4 s): LS's estimate has negative armatures on the wrists, so
/// its inertia matrix is not positive definite, and the loop simulated at it for IV's
/// instruments diverges. The reason says so, and what to do, instead of only that
/// the state diverged (found 2026-12-22: it printed the diverged state, 1e260 in full).
#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn ivs_failure_on_a_short_record_says_the_estimate_is_not_physical() {
    use idim::robot::instrumental::{RobotIteration, identify_robot_iv};
    let dir = tempfile::tempdir().unwrap();
    let robot = RobotDescription::load(&common::ur5_description_file(dir.path())).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let noise: Noise = "encoder=5e-8,ar1=0.2@0.95".parse().unwrap();
    let data = simulated(&robot, &noise, 4.0, 1);
    let run = identify_robot_iv(
        &robot,
        &base,
        &data,
        &RobotSettings::default(),
        &RobotIteration::default(),
    );
    // At once, or after an iteration (then IV stops diverged at its last good iterate, as
    // on the axis); either way the reason is the same.
    let error = match run {
        Err(e) => e.to_string(),
        Ok(run) => match run.stop {
            idim::estimation::StopReason::Diverged { iteration, why } => {
                assert_eq!(
                    run.history.len(),
                    iteration,
                    "the last good iterate is kept"
                );
                why
            }
            other => panic!("IV stopped {other:?}, expected diverged"),
        },
    };
    assert!(error.contains("not positive definite at"), "{error}");
    assert!(error.contains("use a longer or richer one"), "{error}");
    assert!(!error.contains("e260") && error.len() < 1000, "{error}");
}

/// `validate` of an estimate that is no physical robot's (LS on UR5's 2 s under the `paper`
/// noise) simulates the validation record's loop at the physical robot nearest it and says
/// so, instead of a loop that diverged and no simulated error at all (issue 33: the 7-joint
/// log's `validate` printed none).
#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn validate_simulates_a_non_physical_estimate_at_the_nearest_physical_robot() {
    let dir = tempfile::tempdir().unwrap();
    let robot = common::ur5_description_file(dir.path());
    let robot = robot.to_str().unwrap();
    let record = |name: &str, seconds: &str, seed: &str| {
        let path = dir.path().join(name);
        common::idim_ok(&[
            "simulate",
            "--robot",
            robot,
            "--duration",
            seconds,
            "--noise",
            "paper",
            "--seed",
            seed,
            "--out",
            path.to_str().unwrap(),
        ]);
        path.to_str().unwrap().to_string()
    };
    let (train, test) = (record("train.csv", "2", "1"), record("test.csv", "4", "9"));
    let args = [
        "validate", &train, "--with", &test, "--robot", robot, "--method", "ls",
    ];
    let json: Vec<&str> = args.iter().copied().chain(["--format", "json"]).collect();
    let report: serde_json::Value = common::idim_json(&json);
    let ls = &report["results"][0];
    let sigmas = ls["simulated_physical_sigmas"]
        .as_f64()
        .unwrap_or_else(|| panic!("{ls}"));
    assert!(sigmas > 3.0, "{sigmas}");
    assert!(ls.get("not_simulated").is_none(), "{ls}");
    for joint in ls["joints"].as_array().unwrap() {
        for key in [
            "simulated_position_rel_error_pct",
            "simulated_torque_rel_error_pct",
        ] {
            assert!(joint[key].as_f64().is_some_and(f64::is_finite), "{joint}");
        }
    }
    let table = common::idim_ok(&args);
    assert!(
        table.contains("LS: simulated at the physical robot nearest the estimate ("),
        "{table}"
    );
}

/// LS's estimate whose inertia matrix is not positive definite along the record (UR5, 2 s
/// under the `paper` noise: a wrist's inertia below zero) is said to be no physical robot's,
/// naming the joint that leads the weakest direction, before any simulation from it is
/// tried; the measured 7-joint log had such an estimate and nothing said so. IV's
/// iterations start from the physical robot nearest it instead (on this record IV still
/// diverges at its second iterate: 2 s do not determine UR5).
#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn an_ls_estimate_that_is_no_physical_robot_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let robot = common::ur5_description_file(dir.path());
    let robot = robot.to_str().unwrap();
    let data = dir.path().join("short.csv");
    let data = data.to_str().unwrap();
    common::idim_ok(&[
        "simulate",
        "--robot",
        robot,
        "--duration",
        "2",
        "--noise",
        "paper",
        "--out",
        data,
    ]);
    let report: serde_json::Value = common::idim_json(&[
        "identify", data, "--robot", robot, "--method", "ls", "--format", "json",
    ]);
    let warnings = report["warnings"].as_array().unwrap();
    let not_physical = warnings
        .iter()
        .find(|w| w["code"] == "not_physical")
        .unwrap_or_else(|| panic!("{warnings:?}"));
    let joint = not_physical["joint"].as_str().unwrap();
    let message = not_physical["message"].as_str().unwrap();
    assert!(joint.starts_with("wrist_"), "{not_physical}");
    assert!(
        message.starts_with(&format!(
            "joint `{joint}`: at LS's estimate the inertia matrix"
        )) && message.contains("of 16 postures along the record"),
        "{message}"
    );
    // It is far from every physical robot too (8.9 σ; p ≤ 4.5e-4 over UR5's 42 constraint
    // dimensions), and said so; and IV starts from the physical robot nearest it (issue
    // 33), not from LS's estimate.
    assert!(
        warnings.iter().any(|w| w["code"] == "inconsistent"),
        "{warnings:?}"
    );
    let description = RobotDescription::load(std::path::Path::new(robot)).unwrap();
    let base = BaseParameters::of_model(&description.model, 60, 1);
    let records = RobotData::load(std::path::Path::new(data), &description).unwrap();
    let run = idim::robot::instrumental::identify_robot_iv(
        &description,
        &base,
        &records,
        &RobotSettings::default(),
        &idim::robot::instrumental::RobotIteration::default(),
    )
    .unwrap();
    assert!(!run.ls.non_physical_postures.is_empty());
    let start = idim::robot::identify::RobotEstimate {
        theta: run.history[0].clone(),
        ..run.ls.clone()
    };
    let d = idim::robot::nearest_physical::physical_distance(&description.model, &base, &start);
    // 0 to the search's precision (its last stage stops at d² ≤ 10⁻⁴).
    assert!(
        d.nearest.sigmas < 1e-2,
        "IV's start is {} σ from a physical robot",
        d.nearest.sigmas
    );
}

/// A robot joint with Coulomb friction by direction is said to have its Fc+ and Fc− take
/// in the effort's offset (the report said nothing, and they read as friction alone).
#[test]
fn a_joints_directional_coulomb_is_said_to_take_in_the_offset() {
    let dir = tempfile::tempdir().unwrap();
    let robot = common::planar_variant(
        dir.path(),
        "arm.toml",
        &[
            (
                "[joints.elbow]\n",
                "[joints.elbow]\nterms = \"armature + viscous + coulomb(directions = 2)\"\n",
            ),
            (
                "values = { Ia = 0.02, Fv = 0.4, Fc = 0.6 }",
                "values = { Ia = 0.02, Fv = 0.4, \"Fc+\" = 0.6, \"Fc-\" = 0.5 }",
            ),
        ],
    );
    let robot = robot.to_str().unwrap();
    let data = dir.path().join("run.csv");
    let data = data.to_str().unwrap();
    common::idim_ok(&[
        "simulate",
        "--robot",
        robot,
        "--duration",
        "4",
        "--out",
        data,
    ]);
    let out = common::idim_ok(&["identify", data, "--robot", robot, "--method", "ls"]);
    assert!(
        out.contains(
            "joint `elbow`: with coulomb(directions = 2), Fc+ and Fc− take in any constant offset"
        ),
        "{out}"
    );
    assert!(!out.contains("joint `shoulder`: with coulomb"), "{out}");
}

/// `position_periodic` per joint: the planar arm's elbow simulated with a 0.05 rad ripple of
/// 0.18 N·m and identified with terms that have none is named, with the period and the
/// term to add (measured 2026-12-24: 0.05 rad, 0.187 N·m, 35 % of its residual, F = 506);
/// identified with the ripple, or on data without one, nothing is said.
#[test]
fn a_joints_missing_ripple_is_named() {
    use idim::robot::warnings::data_warnings;
    let dir = tempfile::tempdir().unwrap();
    let rippled = common::planar_variant(
        dir.path(),
        "rippled.toml",
        &[
            (
                "[joints.elbow]\n",
                "[joints.elbow]\nterms = \"armature + viscous + coulomb + ripple(period = 0.05)\"\n",
            ),
            (
                "values = { Ia = 0.02, Fv = 0.4, Fc = 0.6 }",
                "values = { Ia = 0.02, Fv = 0.4, Fc = 0.6, ripple_sin1 = 0.15, ripple_cos1 = 0.1 }",
            ),
        ],
    );
    let rippled = RobotDescription::load(&rippled).unwrap();
    let plain = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let noise: Noise = "encoder=5e-8,ar1=0.2@0.95".parse().unwrap();
    let codes = |robot: &RobotDescription, data: &RobotData| {
        let base = BaseParameters::of_model(&robot.model, 60, 1);
        let ls = identify_robot_ls(&robot.model, &base, data, &RobotSettings::default()).unwrap();
        data_warnings(robot, &ls)
            .into_iter()
            .filter(|w| w.code == "position_periodic")
            .collect::<Vec<_>>()
    };
    let with_ripple = simulated(&rippled, &noise, 20.0, 1);
    let named = codes(&plain, &with_ripple);
    assert_eq!(named.len(), 1, "{named:?}");
    assert_eq!(named[0].joint, "elbow");
    assert!(
        named[0]
            .message
            .contains("a 0.05 rad position-periodic residual")
            && named[0].message.contains("ripple(period = 5.0"),
        "{}",
        named[0].message
    );
    assert!(
        codes(&rippled, &with_ripple).is_empty(),
        "the ripple is modelled"
    );
    let without = simulated(&plain, &noise, 20.0, 1);
    assert!(codes(&plain, &without).is_empty(), "no ripple in the data");
}

/// `[base] leading` names a paper's representatives: they lead base parameters (on the
/// planar arm `IaR.shoulder` for the default's `IyyR.shoulder`, `mR.elbow` for
/// `mxR.shoulder`), the rank and the model are the same (LS's fitted efforts, so its
/// residual σ per joint, agree to rounding), and a parameter that cannot lead or is no
/// standard parameter is refused by name.
#[test]
fn the_descriptions_base_representatives_lead_and_the_fit_is_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let plain = common::planar_variant(dir.path(), "plain.toml", &[]);
    let text = std::fs::read_to_string(&plain).unwrap();
    let with = |name: &str, leading: &str| {
        let path = dir.path().join(name);
        std::fs::write(&path, format!("{text}\n[base]\nleading = [{leading}]\n")).unwrap();
        path.to_str().unwrap().to_string()
    };
    let led = with("led.toml", "\"Ia.shoulder\", \"m.elbow\"");
    let plain = plain.to_str().unwrap();
    let data = dir.path().join("d.csv");
    let data = data.to_str().unwrap();
    common::idim_ok(&[
        "simulate",
        "--robot",
        plain,
        "--duration",
        "8",
        "--noise",
        "real",
        "--out",
        data,
    ]);
    let ls = |robot: &str| -> serde_json::Value {
        common::idim_json(&[
            "identify", data, "--robot", robot, "--method", "ls", "--format", "json",
        ])
    };
    let (a, b) = (ls(plain), ls(&led));
    let names = |r: &serde_json::Value| -> Vec<String> {
        r["base_parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["name"].as_str().unwrap().to_string())
            .collect()
    };
    let (na, nb) = (names(&a), names(&b));
    assert_eq!(na.len(), nb.len());
    assert!(na.contains(&"IyyR.shoulder".to_string()), "{na:?}");
    assert!(
        nb.contains(&"IaR.shoulder".to_string()) && nb.contains(&"mR.elbow".to_string()),
        "{nb:?}"
    );
    let sigmas = |r: &serde_json::Value| -> Vec<f64> {
        r["results"][0]["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["residual_std"].as_f64().unwrap())
            .collect()
    };
    for (x, y) in sigmas(&a).iter().zip(sigmas(&b)) {
        assert!((x - y).abs() <= 1e-9 * x, "residual σ {x} and {y}");
    }
    let describe = common::idim_ok(&["robot", "describe", "--robot", &led]);
    assert!(
        describe.contains("as the description's [base] asks: Ia.shoulder, m.elbow"),
        "{describe}"
    );
    for (leading, expected) in [
        (
            "\"m.shoulder\"",
            "`m.shoulder` cannot lead a base parameter",
        ),
        (
            "\"Q.shoulder\"",
            "`Q.shoulder` is not one of the model's standard parameters",
        ),
    ] {
        let robot = with("bad.toml", leading);
        let error = common::idim_fails(dir.path(), &["robot", "describe", "--robot", &robot]);
        assert!(
            error.contains("bad.toml")
                && error.contains("[base] leading")
                && error.contains(expected),
            "{error}"
        );
    }
}
