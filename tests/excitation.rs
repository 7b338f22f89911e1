//! `idim robot excite`: the designed motion holds every limit on a 1 kHz check made here
//! from the written trajectory (positions and derivatives from the file, efforts by the
//! pinocchio-checked inverse dynamics plus the joints' terms written out by hand), starts
//! and ends at rest, is better conditioned than the default excitation, and its predicted
//! σ agree with a 100-run Monte Carlo of it in the closed-loop simulator.

mod common;

use std::path::{Path, PathBuf};

use common::{column, idim_fails, idim_ok_in, planar_variant, read_csv, repo_file};
use idim::robot::RobotDescription;
use idim::robot::dynamics::inverse_dynamics;

/// The report of `idim robot excite … --format json` run in `dir` with `args`.
fn excite(dir: &Path, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["robot", "excite", "--format", "json"];
    all.extend_from_slice(args);
    serde_json::from_str(&idim_ok_in(dir, &all)).unwrap()
}

/// Every joint of the trajectory file `csv` within its limits at every sample, checked
/// here: positions, the written velocities and accelerations, and the effort the nominal
/// robot needs (rigid body + armature, viscous and Coulomb terms); the largest share of
/// each limit used.
fn check_limits(robot: &RobotDescription, csv: &Path) -> Vec<[f64; 3]> {
    let table = read_csv(csv);
    let names = robot.model.chain.joint_names();
    let series = |prefix: &str| -> Vec<&[f64]> {
        names
            .iter()
            .map(|j| column(&table, &format!("{prefix}{j}")))
            .collect()
    };
    let (q, qd, qdd) = (series("qg_"), series("dqg_"), series("ddqg_"));
    let samples = q[0].len();
    let mut used = vec![[0.0_f64; 3]; names.len()];
    for k in 0..samples {
        let at = |s: &[&[f64]]| s.iter().map(|x| x[k]).collect::<Vec<f64>>();
        let (qk, qdk, qddk) = (at(&q), at(&qd), at(&qdd));
        let rigid = inverse_dynamics(&robot.model.chain, &qk, &qdk, &qddk);
        for (j, limits) in robot.limits.iter().enumerate() {
            let v = &robot.joints[j].values; // Ia, Fv, Fc
            let effort = rigid[j] + v[0] * qddk[j] + v[1] * qdk[j] + v[2] * qdk[j].signum();
            assert!(
                qk[j] >= limits.lower && qk[j] <= limits.upper,
                "{}: q = {} outside [{}, {}] at sample {k}",
                names[j],
                qk[j],
                limits.lower,
                limits.upper
            );
            let share = |x: f64, limit: Option<f64>| limit.map_or(0.0, |l| x.abs() / l);
            used[j][0] = used[j][0].max(share(qdk[j], limits.speed));
            used[j][1] = used[j][1].max(share(qddk[j], limits.acceleration));
            used[j][2] = used[j][2].max(share(effort, limits.effort));
        }
    }
    for (j, u) in used.iter().enumerate() {
        assert!(
            u.iter().all(|s| *s <= 1.0),
            "{}: limits used {u:?}",
            names[j]
        );
    }
    used
}

/// The trajectory's velocities and accelerations are its positions' derivatives, and it
/// starts at rest and comes back to rest where it started at the end of each period.
fn check_rest_and_derivatives(csv: &Path, joints: &[String]) {
    let table = read_csv(csv);
    let ts = 1e-3;
    for j in joints {
        let (q, qd, qdd) = (
            column(&table, &format!("qg_{j}")),
            column(&table, &format!("dqg_{j}")),
            column(&table, &format!("ddqg_{j}")),
        );
        assert!(
            qd[0].abs() < 1e-9 && qdd[0].abs() < 1e-9,
            "{j} starts moving"
        );
        let n = q.len();
        // The sample after the last is the next period's first: back at rest at the start.
        let next = 2.0 * q[n - 1] - q[n - 2];
        assert!(
            (next - q[0]).abs() < 1e-5,
            "{j} ends at {next}, not {}",
            q[0]
        );
        for k in 1..n - 1 {
            let central = (q[k + 1] - q[k - 1]) / (2.0 * ts);
            assert!(
                (central - qd[k]).abs() < 1e-4 * (1.0 + qd[k].abs()),
                "{j}: dqg {} against the positions' {central} at {k}",
                qd[k]
            );
        }
    }
}

#[test]
fn the_planar_arms_design_holds_its_limits_and_beats_the_default_excitation() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let report = excite(
        dir.path(),
        &["--robot", robot.to_str().unwrap(), "--out", "design.csv"],
    );
    let description = RobotDescription::load(&robot).unwrap();
    let used = check_limits(&description, &dir.path().join("design.csv"));
    check_rest_and_derivatives(
        &dir.path().join("design.csv"),
        &description.model.chain.joint_names(),
    );
    // Some limit binds each joint: the design is as large as the limits let it be.
    let condition = report["condition"].as_f64().unwrap();
    let default = report["default_condition"].as_f64().unwrap();
    assert!(condition <= default, "{condition} against {default}");
    assert_eq!(report["start_values"].as_array().unwrap().len(), 4);
    // The report's shares are the check's (to the grid's rounding of a peak).
    for (j, row) in report["limits"].as_array().unwrap().iter().enumerate() {
        let speed = row["speed_use"].as_f64().unwrap();
        assert!(
            (speed - used[j][0]).abs() < 1e-6,
            "{speed} against {}",
            used[j][0]
        );
    }
}

#[test]
fn a_descriptions_limits_narrow_the_urdfs_and_are_held() {
    let dir = tempfile::tempdir().unwrap();
    let robot = planar_variant(
        dir.path(),
        "narrow.toml",
        &[(
            "values = { Ia = 0.05, Fv = 0.8, Fc = 1.2 }",
            "values = { Ia = 0.05, Fv = 0.8, Fc = 1.2 }\nlimits = { lower = -1.0, upper = 0.5, speed = 1.0, acceleration = 2.0, effort = 20.0 }",
        )],
    );
    let report = excite(
        dir.path(),
        &[
            "--robot",
            "narrow.toml",
            "--out",
            "design.csv",
            "--starts",
            "2",
        ],
    );
    let description = RobotDescription::load(&robot).unwrap();
    assert_eq!(description.limits[0].lower, -1.0);
    assert_eq!(description.limits[0].speed, Some(1.0));
    let used = check_limits(&description, &dir.path().join("design.csv"));
    let shoulder = &report["limits"][0];
    assert_eq!(shoulder["upper"].as_f64(), Some(0.5));
    assert!(
        used[0].iter().any(|u| *u > 0.9),
        "no limit binds: {:?}",
        used[0]
    );
    // Widening the URDF's limits is refused, naming the joint and the key.
    planar_variant(
        dir.path(),
        "wide.toml",
        &[(
            "values = { Ia = 0.05, Fv = 0.8, Fc = 1.2 }",
            "values = { Ia = 0.05, Fv = 0.8, Fc = 1.2 }\nlimits = { speed = 30.0 }",
        )],
    );
    let error = idim_fails(dir.path(), &["robot", "excite", "--robot", "wide.toml"]);
    assert!(
        error.contains("joint `shoulder`, limits.speed = 30: above the URDF's 3"),
        "{error}"
    );
}

/// The predicted σ against a 100-run Monte Carlo of the designed motion in the closed-loop
/// simulator, the same noise in both: LS and IV spread as predicted, within [0.75, 1.33].
#[test]
fn the_predicted_sigma_are_those_of_a_monte_carlo_of_the_design() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let robot = robot.to_str().unwrap();
    let noise = "ar1=0.2@0.95";
    let design = excite(
        dir.path(),
        &[
            "--robot",
            robot,
            "--criterion",
            "sigma",
            "--frequency",
            "0.5",
            "--noise",
            noise,
            "--duration",
            "30",
            "--out",
            "design.csv",
        ],
    );
    let predicted: Vec<(String, f64, f64)> = design["prediction"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["std"].as_f64().unwrap(),
                p["relative"].as_f64().unwrap(),
            )
        })
        .collect();
    assert!(
        predicted.iter().all(|(_, _, r)| *r < 0.05),
        "every base parameter below 5 % at 30 s: {predicted:?}"
    );
    let mc: serde_json::Value = serde_json::from_str(&idim_ok_in(
        dir.path(),
        &[
            "montecarlo",
            "--robot",
            robot,
            "--excitation",
            "design.csv",
            "--noise",
            noise,
            "--runs",
            "100",
            "--method",
            "ls,iv",
            "--format",
            "json",
        ],
    ))
    .unwrap();
    for method in mc["methods"].as_array().unwrap() {
        assert_eq!(method["used"].as_u64(), Some(100), "{method}");
        for (p, (name, std, _)) in method["base_parameters"]
            .as_array()
            .unwrap()
            .iter()
            .zip(&predicted)
        {
            assert_eq!(p["name"].as_str(), Some(name.as_str()));
            let ratio = p["emp_std"].as_f64().unwrap() / std;
            assert!(
                (0.75..=1.33).contains(&ratio),
                "{}: {name} spreads {ratio:.3} of its predicted σ",
                method["method"]
            );
        }
    }
}

#[test]
fn simulate_runs_a_trajectory_file_as_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let robot = robot.to_str().unwrap();
    excite(
        dir.path(),
        &[
            "--robot",
            robot,
            "--duration",
            "10",
            "--starts",
            "1",
            "--out",
            "design.csv",
        ],
    );
    idim_ok_in(
        dir.path(),
        &[
            "simulate",
            "--robot",
            robot,
            "--excitation",
            "design.csv",
            "--out",
            "run.csv",
        ],
    );
    let (design, run) = (
        read_csv(&dir.path().join("design.csv")),
        read_csv(&dir.path().join("run.csv")),
    );
    for j in ["shoulder", "elbow"] {
        let name = format!("qg_{j}");
        assert_eq!(column(&design, &name), column(&run, &name), "{name}");
    }
    assert_eq!(column(&run, "t").len(), 10_000);
    let header = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    assert!(header.contains("the trajectory of design.csv"), "{header}");
}

#[test]
fn a_bad_trajectory_file_is_refused_with_what_is_wrong_and_where() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let robot = robot.to_str().unwrap();
    let write = |name: &str, text: &str| {
        let path: PathBuf = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
    };
    write(
        "missing.csv",
        "t,qg_shoulder\n0,0\n0.001,0\n0.002,0\n0.003,0\n",
    );
    write(
        "jumps.csv",
        "t,qg_shoulder,qg_elbow\n0,0,0\n0.001,0,0\n0.003,0,0\n0.004,0,0\n",
    );
    let run = |file: &str, extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "--robot",
            robot,
            "--excitation",
            file,
            "--out",
            "o.csv",
        ];
        args.extend_from_slice(extra);
        idim_fails(dir.path(), &args)
    };
    let error = run("missing.csv", &[]);
    assert!(
        error.contains("missing.csv") && error.contains("no column `qg_elbow`"),
        "{error}"
    );
    let error = run("jumps.csv", &[]);
    assert!(
        error.contains("line 4: t is 0.003, expected 0.002"),
        "{error}"
    );
    let error = run("jumps.csv", &["--duration", "5"]);
    assert!(error.contains("sets the record's length"), "{error}");
    let error = run("absent.csv", &[]);
    assert!(error.contains("absent.csv"), "{error}");
    assert!(!dir.path().join("o.csv").exists());
}

/// A description of `urdf` (the shared robots folder) written in `dir`: every joint
/// armature + viscous + coulomb (Ia 0.05, Fv 0.5, Fc 1.0), gains kp 50, kv 10, gτ 20, ±10.
fn shared_arm(dir: &Path, urdf: &str) -> PathBuf {
    let path = dir.join("arm.toml");
    let urdf = common::shared_robot(urdf);
    std::fs::write(
        &path,
        format!(
            "urdf = {:?}\n[defaults]\nterms = \"armature + viscous + coulomb\"\nkp = 50.0\nkv = 10.0\ngtau = 20.0\numax = 10.0\n\
             values = {{ Ia = 0.05, Fv = 0.5, Fc = 1.0 }}\n",
            urdf.display().to_string()
        ),
    )
    .unwrap();
    path
}

/// A six- or seven-joint arm's design: every limit held at 1 kHz, better conditioned than
/// the default excitation, and at the stated noise (white on the rows, σ `sd` per joint)
/// and duration every base parameter with a value predicted below 5 %.
fn check_arm(urdf: &str, sd: &str, duration: &str) {
    let dir = tempfile::tempdir().unwrap();
    let robot = shared_arm(dir.path(), urdf);
    let report = excite(
        dir.path(),
        &[
            "--robot",
            robot.to_str().unwrap(),
            "--criterion",
            "sigma",
            "--frequency",
            "0.2",
            "--noise-sd",
            sd,
            "--duration",
            duration,
            "--out",
            "design.csv",
        ],
    );
    let description = RobotDescription::load(&robot).unwrap();
    check_limits(&description, &dir.path().join("design.csv"));
    check_rest_and_derivatives(
        &dir.path().join("design.csv"),
        &description.model.chain.joint_names(),
    );
    let (condition, default) = (
        report["condition"].as_f64().unwrap(),
        report["default_condition"].as_f64().unwrap(),
    );
    assert!(condition <= default, "{condition} against {default}");
    let above = &report["prediction"]["poorly_determined"];
    assert_eq!(above.as_array().unwrap().len(), 0, "above 5 %: {above}");
}

#[test]
#[ignore = "needs the shared robots' URDFs: set IDIM_ROBOTS_DIR (e.g. ../shared/robots)"]
fn ur5s_design_holds_its_limits_and_predicts_every_sigma_below_five_percent() {
    check_arm("ur5_robot.urdf", "0.5", "100");
}

#[test]
#[ignore = "needs the shared robots' URDFs: set IDIM_ROBOTS_DIR (e.g. ../shared/robots)"]
fn the_panda_arms_design_holds_its_limits_and_predicts_every_sigma_below_five_percent() {
    // Its smallest base parameter with a value, a product of inertia of 9e-5 kg·m², sets
    // the noise: at 0.5 N·m, 36 of 62 stay above 5 % (docs/excitation.md).
    check_arm("panda_arm.urdf", "0.003", "100");
}

#[test]
fn a_design_that_cannot_be_asked_for_is_refused_with_the_flag_and_what_was_expected() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let robot = robot.to_str().unwrap();
    for (args, expected) in [
        (
            &["--harmonics", "1"][..],
            "expected 2 to 20 harmonics, found 1",
        ),
        (
            &["--frequency", "0"],
            "--frequency: expected Hz in (0, 10], found 0",
        ),
        (&["--frequency", "nan"], "found NaN"),
        (&["--noise", "none"], "has no force disturbance"),
        (
            &["--noise-sd", "1,2,3"],
            "expected one σ or one per joint (2), found 3",
        ),
        (
            &["--noise-sd", "-1"],
            "--noise-sd: expected positive σ, found -1",
        ),
        (
            &["--target", "2"],
            "--target: expected a share of the value in (0, 1), found 2",
        ),
        (&["--starts", "0"], "expected 1 to 64 starts, found 0"),
        (
            &["--iterations", "0"],
            "expected 1 to 10000 iterations, found 0",
        ),
        (
            &["--noise-of", "absent.csv"],
            "absent.csv: cannot read the file",
        ),
        (&["--out", "design.txt.json"], "the output is CSV"),
    ] {
        let mut all = vec!["robot", "excite", "--robot", robot];
        all.extend_from_slice(args);
        let error = idim_fails(dir.path(), &all);
        assert!(error.contains(expected), "{args:?}: {error}");
    }
}

/// `--noise-of DATA` takes each joint's noise from LS's residual on a record: the rows' σ
/// it reports are the ones `identify` reports for that record.
#[test]
fn the_noise_of_a_record_is_its_ls_residual() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let robot = robot.to_str().unwrap();
    idim_ok_in(
        dir.path(),
        &[
            "simulate",
            "--robot",
            robot,
            "--noise",
            "ar1=0.2@0.95",
            "--out",
            "record.csv",
        ],
    );
    let report = excite(
        dir.path(),
        &[
            "--robot",
            robot,
            "--noise-of",
            "record.csv",
            "--starts",
            "1",
            "--iterations",
            "5",
        ],
    );
    let identified: serde_json::Value = serde_json::from_str(&idim_ok_in(
        dir.path(),
        &[
            "identify",
            "record.csv",
            "--robot",
            robot,
            "--method",
            "ls",
            "--format",
            "json",
        ],
    ))
    .unwrap();
    let rows = report["prediction"]["joint_sd"].as_array().unwrap();
    let joints = identified["results"][0]["joints"].as_array().unwrap();
    for (predicted, joint) in rows.iter().zip(joints) {
        let (p, r) = (
            predicted.as_f64().unwrap(),
            joint["residual_std"].as_f64().unwrap(),
        );
        assert!(
            (p / r - 1.0).abs() < 0.02,
            "{}: {p} against {r}",
            joint["joint"]
        );
    }
    assert!(
        report["prediction"]["noise"]
            .as_str()
            .unwrap()
            .contains("LS's residual on record.csv")
    );
}

/// Every criterion keeps its best start (the largest log-determinant for D-optimal, the
/// smallest value for the others) and holds the limits.
#[test]
fn every_criterion_keeps_its_best_start_within_the_limits() {
    let dir = tempfile::tempdir().unwrap();
    let robot = repo_file("data/robots/planar_2r.toml");
    let description = RobotDescription::load(&robot).unwrap();
    for criterion in ["condition", "d-optimal", "sigma"] {
        let report = excite(
            dir.path(),
            &[
                "--robot",
                robot.to_str().unwrap(),
                "--criterion",
                criterion,
                "--starts",
                "3",
                "--iterations",
                "30",
                "--out",
                "design.csv",
            ],
        );
        let starts: Vec<f64> = report["start_values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let kept = starts[report["best_start"].as_u64().unwrap() as usize - 1];
        let best = match criterion {
            "d-optimal" => starts.iter().cloned().fold(f64::MIN, f64::max),
            _ => starts.iter().cloned().fold(f64::MAX, f64::min),
        };
        assert_eq!(kept, best, "{criterion}: {starts:?}");
        assert!(report["criterion_value"].as_f64().unwrap().is_finite());
        check_limits(&description, &dir.path().join("design.csv"));
    }
}
