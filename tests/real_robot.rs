//! Real robots' records read as they come: the logger's own files and column names, no time
//! column, motor-side positions and currents through a coupled transmission, a coupled
//! motor's own terms; and the Stäubli TX40's measured record (FIGAROH's examples) read with
//! `data/robots/tx40.toml`, against FIGAROH's published figures.

mod common;

use common::{column, idim_fails, read_csv};

use std::path::{Path, PathBuf};

/// The planar arm's description with `edits` (see `common::planar_variant`) written in
/// `dir` as `name`, and `seconds` of its closed loop simulated into `dir/run.csv`; the
/// description's path.
fn simulated_planar(dir: &Path, name: &str, edits: &[(&str, &str)], seconds: &str) -> String {
    let robot = common::planar_variant(dir, name, edits);
    let robot = robot.to_str().unwrap().to_string();
    common::idim_ok_in(
        dir,
        &[
            "simulate",
            "--robot",
            &robot,
            "--duration",
            seconds,
            "--out",
            "run.csv",
        ],
    );
    robot
}

/// The base parameters' estimates of an `identify --format json` report's first method.
fn estimates(json: &str) -> Vec<(String, f64, f64)> {
    let report: serde_json::Value = serde_json::from_str(json).unwrap();
    report["results"][0]["base_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["value"].as_f64().unwrap(),
                p["std"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect()
}

/// Each joint's LS residual σ of an `identify --format json` report.
fn residual_sigmas(json: &str) -> Vec<f64> {
    let report: serde_json::Value = serde_json::from_str(json).unwrap();
    report["results"][0]["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["residual_std"].as_f64().unwrap())
        .collect()
}

/// A joint-side record of the planar arm converted by hand to what a motor-side logger
/// writes — two files, its own column names, `;` in one, currents, the references on the
/// motor side too, no time — reads through a description of that layout and transmission
/// into the same estimates as the record.
#[test]
fn a_motor_side_record_in_the_loggers_own_files_gives_the_joint_side_estimates() {
    let dir = tempfile::tempdir().unwrap();
    let arm = simulated_planar(dir.path(), "arm.toml", &[], "4");
    let arm = arm.as_str();
    let run = read_csv(&dir.path().join("run.csv"));
    let t = column(&run, "t");
    let rate = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
    // Motor 2 turns with both joints: motor angles = R (q - offset), R = [[50, 0], [30, 40]];
    // joint torques = Rᵀ motor torques, so τm2 = τ2/40 and τm1 = (τ1 - 30 τm2)/50; the
    // drives log currents, τm / gain.
    let (offset, gain) = ([0.3, -0.2], [0.5, 2.0]);
    let (q1, q2) = (column(&run, "q_shoulder"), column(&run, "q_elbow"));
    let (tau1, tau2) = (column(&run, "tau_shoulder"), column(&run, "tau_elbow"));
    let (g1, g2) = (column(&run, "qg_shoulder"), column(&run, "qg_elbow"));
    let mut positions = String::from("enc_b;enc_a;ref_a;ref_b\n");
    let mut currents = String::from("note,i_a,i_b\n");
    for k in 0..t.len() {
        let (a, b) = (q1[k] - offset[0], q2[k] - offset[1]);
        let (ga, gb) = (g1[k] - offset[0], g2[k] - offset[1]);
        positions.push_str(&format!(
            "{:e};{:e};{:e};{:e}\n",
            30.0 * a + 40.0 * b,
            50.0 * a,
            50.0 * ga,
            30.0 * ga + 40.0 * gb
        ));
        let tm2 = tau2[k] / 40.0;
        let tm1 = (tau1[k] - 30.0 * tm2) / 50.0;
        currents.push_str(&format!("x,{:e},{:e}\n", tm1 / gain[0], tm2 / gain[1]));
    }
    let log = dir.path().join("log");
    std::fs::create_dir(&log).unwrap();
    std::fs::write(log.join("encoders.csv"), positions).unwrap();
    std::fs::write(log.join("drives.csv"), currents).unwrap();
    let described = common::planar_variant(
        dir.path(),
        "logged.toml",
        &[(
            "[defaults]",
            &format!(
                "[record]\nrate = {rate}\n[record.q]\nfile = \"encoders.csv\"\ncolumns = [\"enc_a\", \"enc_b\"]\n\
                 [record.qg]\nfile = \"encoders.csv\"\ncolumns = [\"ref_a\", \"ref_b\"]\n\
                 [record.tau]\nfile = \"drives.csv\"\ncolumns = [\"i_a\", \"i_b\"]\nscale = [0.5, 2.0]\n\
                 [transmission]\nmatrix = [[50, 0], [30, 40]]\noffset = [0.3, -0.2]\n\n[defaults]"
            ),
        )],
    );
    // `robot describe` says how the record is read and turned into the joints' signals.
    let described_text = common::idim_ok_in(
        dir.path(),
        &["robot", "describe", "--robot", described.to_str().unwrap()],
    );
    for line in [
        "  drives.csv: tau_shoulder ← i_a × 0.5, tau_elbow ← i_b × 2",
        "  encoders.csv: q_shoulder ← enc_a, q_elbow ← enc_b",
        "motor side: joint angles = R⁻¹ · motor angles + offset, joint efforts = Rᵀ · motor efforts (a coupled transmission)",
    ] {
        assert!(
            described_text.contains(line),
            "no `{line}` in:\n{described_text}"
        );
    }
    let ls = ["identify", "--method", "ls", "--format", "json", "--robot"];
    let direct = estimates(&common::idim_ok_in(
        dir.path(),
        &[&ls[..], &[arm, "run.csv"]].concat(),
    ));
    let logged = estimates(&common::idim_ok_in(
        dir.path(),
        &[&ls[..], &[described.to_str().unwrap(), "log"]].concat(),
    ));
    assert_eq!(direct.len(), logged.len());
    for ((name, a, sa), (other, b, _)) in direct.iter().zip(&logged) {
        assert_eq!(name, other);
        assert!(
            (a - b).abs() <= 1e-6 * sa.max(a.abs()),
            "{name}: {a} from the record, {b} from the motor-side log"
        );
    }
    // One of the files named is the data folder's file as well.
    let via_file = estimates(&common::idim_ok_in(
        dir.path(),
        &[&ls[..], &[described.to_str().unwrap(), "log/drives.csv"]].concat(),
    ));
    assert_eq!(via_file, logged);
}

/// Files without a header (issue 33): the columns given by position from 1, a tab-delimited
/// file for the positions (a counter column first, the joints out of order) and a
/// comma-delimited one for the torques, no time: read into the same LS estimates as the
/// record, bit for bit; `robot describe` says which column is read for which signal. The
/// torques one value a line, sample by sample (`values_per_sample`), read the same.
#[test]
fn headerless_files_are_read_by_column_position() {
    let dir = tempfile::tempdir().unwrap();
    let arm = simulated_planar(dir.path(), "arm.toml", &[], "4");
    let run = read_csv(&dir.path().join("run.csv"));
    let t = column(&run, "t");
    let rate = ((t.len() - 1) as f64 / (t[t.len() - 1] - t[0])).round();
    let (q1, q2) = (column(&run, "q_shoulder"), column(&run, "q_elbow"));
    let (tau1, tau2) = (column(&run, "tau_shoulder"), column(&run, "tau_elbow"));
    let (mut positions, mut torques) = (String::new(), String::new());
    for k in 0..t.len() {
        positions.push_str(&format!("{k}\t{:e}\t{:e}\n", q2[k], q1[k]));
        torques.push_str(&format!("{:e},{:e}\n", tau1[k], tau2[k]));
    }
    let log = dir.path().join("log");
    std::fs::create_dir(&log).unwrap();
    std::fs::write(log.join("pos.txt"), positions).unwrap();
    std::fs::write(log.join("trq.csv"), torques).unwrap();
    let layout = |q: &str| {
        format!(
            "[record]\nrate = {rate}\n[record.q]\nfile = \"pos.txt\"\ncolumns = {q}\n\
             [record.tau]\nfile = \"trq.csv\"\ncolumns = [1, 2]\n\n[defaults]"
        )
    };
    let described = common::planar_variant(
        dir.path(),
        "logged.toml",
        &[("[defaults]", &layout("[3, 2]"))],
    );
    let described = described.to_str().unwrap();
    let text = common::idim_ok_in(dir.path(), &["robot", "describe", "--robot", described]);
    assert!(
        text.contains("  pos.txt: q_shoulder ← column 3, q_elbow ← column 2"),
        "{text}"
    );
    // Fixed filters: a record without references would have them chosen from its motion.
    let ls = [
        "identify", "--method", "ls", "--fq", "60", "--nd", "10", "--format", "json", "--robot",
    ];
    let direct = estimates(&common::idim_ok_in(
        dir.path(),
        &[&ls[..], &[arm.as_str(), "run.csv"]].concat(),
    ));
    let logged = estimates(&common::idim_ok_in(
        dir.path(),
        &[&ls[..], &[described, "log"]].concat(),
    ));
    assert_eq!(direct, logged);
    // The torques one value a line, sample by sample (a spare channel third in each
    // sample): the same estimates.
    let mut one_a_line = String::from("# tau_shoulder, tau_elbow, spare; sample by sample\n");
    for k in 0..t.len() {
        one_a_line.push_str(&format!("{:e}\n{:e}\n0\n", tau1[k], tau2[k]));
    }
    std::fs::write(log.join("trq.txt"), one_a_line).unwrap();
    let sample_major = layout("[3, 2]").replace(
        "file = \"trq.csv\"\ncolumns = [1, 2]",
        "file = \"trq.txt\"\ncolumns = [1, 2]\nvalues_per_sample = 3",
    );
    let sample_major =
        common::planar_variant(dir.path(), "one.toml", &[("[defaults]", &sample_major)]);
    let one = estimates(&common::idim_ok_in(
        dir.path(),
        &[&ls[..], &[sample_major.to_str().unwrap(), "log"]].concat(),
    ));
    assert_eq!(direct, one);
    let text = common::idim_ok_in(
        dir.path(),
        &[
            "robot",
            "describe",
            "--robot",
            sample_major.to_str().unwrap(),
        ],
    );
    assert!(
        text.contains("  trq.txt: tau_shoulder ← value 1 of each 3 (one a line)"),
        "{text}"
    );
    // A position beyond the file's fields, a name beside positions in one file, position 0.
    for (q, expected) in [
        (
            "[3, 4]",
            "no column 4 (the description's [record] gives it for q_elbow): the first row has 3 fields",
        ),
        (
            "[3, \"x\"]",
            "is given by name (`x`) and q_shoulder by position (3)",
        ),
        (
            "[0, 2]",
            "[record.q] columns: expected a column name, or a position from 1 in a file without a header, found 0",
        ),
    ] {
        let wrong = common::planar_variant(dir.path(), "wrong.toml", &[("[defaults]", &layout(q))]);
        let error = idim_fails(
            dir.path(),
            &[&ls[..], &[wrong.to_str().unwrap(), "log"]].concat(),
        );
        assert!(error.contains(expected), "{q}: {error}");
    }
}

/// A coupled motor's own inertia and friction act on its velocity (q̇1 + q̇2 here) and reach
/// both joints: simulated with them (the record written motor side, as the robot logs it),
/// they are found again by every method, within three σ.
#[test]
fn a_coupled_motors_own_terms_are_identified() {
    let dir = tempfile::tempdir().unwrap();
    let coupled = simulated_planar(
        dir.path(),
        "coupled.toml",
        &[(
            "[defaults]",
            "[transmission]\nmatrix = [[20, 0], [20, 20]]\n\
             [transmission.motor.elbow]\nterms = \"armature + viscous + coulomb\"\n\
             values = { Ia = 0.03, Fv = 0.5, Fc = 0.4 }\n\n[defaults]",
        )],
        "20",
    );
    let coupled = coupled.as_str();
    let header = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    assert!(
        header.contains("# motor side:"),
        "the record says it is the motors'"
    );
    let report = common::idim_ok_in(
        dir.path(),
        &[
            "identify", "--robot", coupled, "run.csv", "--method", "ls,iv", "--format", "json",
        ],
    );
    let value: serde_json::Value = serde_json::from_str(&report).unwrap();
    let names: Vec<String> = estimates(&report).into_iter().map(|p| p.0).collect();
    assert!(
        names.contains(&"Fvm.elbow".to_string()) && names.contains(&"Fcm.elbow".to_string()),
        "the motor's friction is identifiable: {names:?}"
    );
    let iv = &value["results"][1];
    assert_eq!(iv["method"], "iv");
    for p in iv["base_parameters"].as_array().unwrap() {
        let name = p["name"].as_str().unwrap();
        if let Some(truth) = match name {
            "Fvm.elbow" => Some(0.5),
            "Fcm.elbow" => Some(0.4),
            _ => None,
        } {
            let (estimate, std) = (p["value"].as_f64().unwrap(), p["std"].as_f64().unwrap());
            assert!(
                (estimate - truth).abs() < 3.0 * std + 1e-3 * truth,
                "{name}: {estimate} ± {std}, truth {truth}"
            );
        }
    }
}

/// A record without references (LS alone) is filtered at its motion's band unless the user
/// chooses filters: the table says so on its second line, the JSON in `filters_from_motion`,
/// and a given `--fq` (or `--fp`, `--nd`) keeps the user's; a closed-loop record keeps the
/// fixed filters. Each joint's line gives the residual's share of its effort.
#[test]
fn a_log_without_references_is_filtered_at_its_motions_band() {
    let dir = tempfile::tempdir().unwrap();
    let arm = simulated_planar(dir.path(), "arm.toml", &[], "20");
    let arm = arm.as_str();
    let run = read_csv(&dir.path().join("run.csv"));
    let kept: Vec<&(String, Vec<f64>)> =
        run.iter().filter(|(n, _)| !n.starts_with("qg_")).collect();
    let mut log = kept
        .iter()
        .map(|(n, _)| n.as_str())
        .collect::<Vec<_>>()
        .join(",")
        + "\n";
    for k in 0..kept[0].1.len() {
        let row: Vec<String> = kept.iter().map(|(_, c)| c[k].to_string()).collect();
        log += &(row.join(",") + "\n");
    }
    std::fs::write(dir.path().join("log.csv"), log).unwrap();
    let table = common::idim_ok_in(
        dir.path(),
        &["identify", "log.csv", "--robot", arm, "--method", "ls"],
    );
    let second = table.lines().nth(1).unwrap();
    assert!(
        second.starts_with(
            "filters from the motion: 99 % of joint `shoulder`'s velocity energy is below"
        ),
        "{table}"
    );
    assert!(table.contains("% of its effort;"), "{table}");
    let json = |args: &[&str]| -> serde_json::Value {
        let out = common::idim_ok_in(
            dir.path(),
            &[
                &[
                    "identify", "--robot", arm, "--method", "ls", "--format", "json",
                ][..],
                args,
            ]
            .concat(),
        );
        serde_json::from_str(&out).unwrap()
    };
    let chosen = json(&["log.csv"]);
    let band = &chosen["filters_from_motion"];
    // The Fourier reference's top harmonic is 0.5 Hz; the band (99 % of the velocity's
    // energy) lies just above it.
    let hz = band["band_hz"].as_f64().unwrap();
    assert!((0.45..0.8).contains(&hz), "{band}");
    assert_eq!(
        band["nd"], 99,
        "capped at 200 rows of the 19,900 samples: {band}"
    );
    assert!(chosen["results"][0]["joints"][0]["effort_unexplained"].is_number());
    assert!(
        json(&["log.csv", "--fq", "30"])
            .get("filters_from_motion")
            .is_none()
    );
    assert!(
        json(&["run.csv"]).get("filters_from_motion").is_none(),
        "closed loop: fixed filters"
    );
}

/// A logger's own single-file log as the 7-joint arm's was — its own column names,
/// time stamps in milliseconds 1 to 3 ms apart, rows logged twice, no reference, no
/// controller used — is read through one description (no `file`: the file given), and
/// `validate` trains LS on one half and predicts the other with the default settings.
#[test]
fn a_loggers_log_split_in_halves_is_validated_with_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    simulated_planar(dir.path(), "arm.toml", &[], "40");
    let run = read_csv(&dir.path().join("run.csv"));
    let t = column(&run, "t");
    let signals = ["q_shoulder", "q_elbow", "tau_shoulder", "tau_elbow"];
    let series: Vec<&[f64]> = signals.iter().map(|n| column(&run, n)).collect();
    let header = "stamp_ms,pos1,pos2,trq1,trq2\n";
    let (mut halves, mut k, mut step) = ([header.to_string(), header.to_string()], 0, 0);
    while k < t.len() {
        let row: Vec<String> = series.iter().map(|s| s[k].to_string()).collect();
        let half = usize::from(k >= t.len() / 2);
        halves[half] += &format!("{},{}\n", t[k] * 1e3, row.join(","));
        if step % 16 == 5 {
            // The logger read the same state again, 0.4 ms later.
            halves[half] += &format!("{},{}\n", t[k] * 1e3 + 0.4, row.join(","));
        }
        k += [1, 2, 1, 3][step % 4];
        step += 1;
    }
    std::fs::write(dir.path().join("first.csv"), &halves[0]).unwrap();
    std::fs::write(dir.path().join("second.csv"), &halves[1]).unwrap();
    let logged = common::planar_variant(
        dir.path(),
        "logged.toml",
        &[(
            "[defaults]",
            "[record]\ntime = \"resample\"\n[record.t]\ncolumn = \"stamp_ms\"\nscale = 1e-3\n\
             [record.q]\ncolumns = [\"pos1\", \"pos2\"]\n[record.tau]\ncolumns = [\"trq1\", \"trq2\"]\n\n[defaults]",
        )],
    );
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(dir.path())
        .args(["validate", "first.csv", "--with", "second.csv", "--robot"])
        .args([logged.to_str().unwrap(), "--format", "json"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("repeat the previous row's values"),
        "{stderr}"
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        report["filters_from_motion"]["band_hz"].is_number(),
        "{report}"
    );
    let ls = &report["results"][0];
    assert_eq!(ls["method"], "ls");
    for joint in ls["joints"].as_array().unwrap() {
        let error = joint["torque_rel_error_pct"].as_f64().unwrap();
        assert!(error < 5.0, "{joint}");
    }
}

/// A joint's Coulomb friction through a smooth sign (`coulomb(smooth = v)`, Fc tanh(q̇/v), as
/// real joints' friction is often fitted) is simulated and identified by the same law: LS
/// and IV find Fc within three σ, with or without the low-speed cut; the term reads back
/// in its canonical text and a wrong argument is named.
#[test]
fn a_smooth_coulomb_law_is_simulated_and_identified() {
    let dir = tempfile::tempdir().unwrap();
    let smooth = simulated_planar(
        dir.path(),
        "smooth.toml",
        &[(
            "[joints.elbow]",
            "[joints.elbow]\nterms = \"armature + viscous + coulomb(smooth = 0.05)\"",
        )],
        "20",
    );
    let smooth = smooth.as_str();
    let described = common::idim_ok_in(dir.path(), &["robot", "describe", "--robot", smooth]);
    assert!(
        described.contains("armature + viscous + coulomb(smooth = 0.05)"),
        "{described}"
    );
    for cut in ["0.1", "0"] {
        let report: serde_json::Value = serde_json::from_str(&common::idim_ok_in(
            dir.path(),
            &[
                "identify",
                "run.csv",
                "--robot",
                smooth,
                "--method",
                "ls,iv",
                "--low-speed",
                cut,
                "--format",
                "json",
            ],
        ))
        .unwrap();
        for result in report["results"].as_array().unwrap() {
            let fc = result["base_parameters"]
                .as_array()
                .unwrap()
                .iter()
                .find(|p| p["name"] == "Fc.elbow")
                .unwrap();
            let (value, std) = (fc["value"].as_f64().unwrap(), fc["std"].as_f64().unwrap());
            assert!((value - 0.6).abs() < 3.0 * std + 1e-3, "cut {cut}: {fc}");
        }
    }
    let wrong = common::planar_variant(
        dir.path(),
        "wrong.toml",
        &[(
            "[joints.elbow]",
            "[joints.elbow]\nterms = \"coulomb(smooth = 0.05, directions = 2)\"",
        )],
    );
    let error = idim_fails(
        dir.path(),
        &["robot", "describe", "--robot", wrong.to_str().unwrap()],
    );
    assert!(
        error.contains("give `smooth` or `directions = 2`, not both"),
        "{error}"
    );
}

/// What is wrong in a described layout or a transmission is said with the section and the
/// joints.
#[test]
fn a_wrong_layout_or_transmission_names_its_section() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("a.csv"), "x,y\n1,2\n").unwrap();
    let cases: [(&str, &str); 6] = [
        (
            "[record.q]\nfile = \"a.csv\"\ncolumns = [\"x\"]\n[record.tau]\nfile = \"a.csv\"\ncolumns = [\"x\", \"y\"]\n",
            "[record.q] columns: expected 2 names (or positions), one per moving joint in the chain's order (shoulder, elbow), found 1",
        ),
        (
            "[record.q]\nfile = \"a.csv\"\ncolumns = [\"x\", \"y\"]\n",
            "[record.tau] is missing",
        ),
        (
            "[record.q]\nfile = \"a.csv\"\ncolumns = [\"x\", \"z\"]\n[record.tau]\nfile = \"a.csv\"\ncolumns = [\"x\", \"y\"]\n",
            "column `x` is named for both",
        ),
        (
            "[transmission]\nmatrix = [[1, 2], [2, 4]]\n",
            "[transmission]: the matrix is singular",
        ),
        (
            "[transmission]\nratio = [10]\n",
            "[transmission] ratio: expected 2 numbers, one per moving joint (shoulder, elbow), found 1",
        ),
        (
            "[transmission]\nratio = [10, 10]\n[transmission.motor.wrist]\nterms = \"viscous\"\n",
            "[transmission.motor.wrist]: a motor is named by the joint it drives; the moving joints are shoulder, elbow",
        ),
    ];
    for (i, (section, needle)) in cases.iter().enumerate() {
        let robot = common::planar_variant(
            dir.path(),
            &format!("r{i}.toml"),
            &[("[defaults]", &format!("{section}\n[defaults]"))],
        );
        let error = idim_fails(
            dir.path(),
            &[
                "identify",
                "--robot",
                robot.to_str().unwrap(),
                "a.csv",
                "--method",
                "ls",
            ],
        );
        assert!(error.contains(needle), "case {i}: {error}");
        assert_eq!(error.trim_end().lines().count(), 1, "one line: {error}");
    }
    // A column the file does not have names the file and what it has.
    let robot = common::planar_variant(
        dir.path(),
        "missing.toml",
        &[(
            "[defaults]",
            "[record]\nrate = 1000\n[record.q]\nfile = \"a.csv\"\ncolumns = [\"x\", \"y\"]\n[record.tau]\nfile = \"b.csv\"\ncolumns = [\"i1\", \"i2\"]\n[defaults]",
        )],
    );
    std::fs::write(dir.path().join("b.csv"), "i1,i3\n1,2\n").unwrap();
    let error = idim_fails(
        dir.path(),
        &[
            "identify",
            "--robot",
            robot.to_str().unwrap(),
            ".",
            "--method",
            "ls",
        ],
    );
    assert!(
        error.contains("b.csv") && error.contains("no column `i2`") && error.contains("i1, i3"),
        "{error}"
    );
}

/// Environment variable naming the folder of the TX40's record as shipped
/// (`../shared/real_robots/tx40`).
const TX40_DIR_VAR: &str = "IDIM_TX40_DIR";

/// The TX40's folder; a missing variable or file fails the test, never skips it.
fn tx40_dir() -> PathBuf {
    let dir = std::env::var(TX40_DIR_VAR).unwrap_or_else(|_| {
        panic!("{TX40_DIR_VAR} is not set: point it at the TX40's record (e.g. ../shared/real_robots/tx40)")
    });
    let dir = PathBuf::from(dir);
    for file in [
        "pos_read_data.csv",
        "curr_data.csv",
        "tx40_mdh_modified.urdf",
    ] {
        assert!(
            dir.join(file).is_file(),
            "{} is missing",
            dir.join(file).display()
        );
    }
    std::fs::canonicalize(dir).unwrap()
}

/// The project's TX40 description, its URDF path pointed at `tx40_dir()`, written in `dir`;
/// without the coupled motor's terms when `coupled` is false.
fn tx40_description(dir: &Path, coupled: bool) -> PathBuf {
    let text = std::fs::read_to_string(common::repo_file("data/robots/tx40.toml")).unwrap();
    let shipped = "urdf = \"../../../shared/real_robots/tx40/tx40_mdh_modified.urdf\"";
    assert!(
        text.contains(shipped),
        "the description names the URDF where CI has it"
    );
    let urdf = tx40_dir().join("tx40_mdh_modified.urdf");
    let mut text = text.replace(shipped, &format!("urdf = {:?}", urdf.display().to_string()));
    if !coupled {
        let at = text.find("[transmission.motor.joint_6]").unwrap();
        text.truncate(at);
    }
    let path = dir.join(if coupled {
        "tx40.toml"
    } else {
        "tx40_uncoupled.toml"
    });
    std::fs::write(&path, text).unwrap();
    path
}

fn base_parameter_count(dir: &Path, robot: &Path) -> usize {
    let json = common::idim_ok_in(
        dir,
        &[
            "robot",
            "describe",
            "--robot",
            robot.to_str().unwrap(),
            "--format",
            "json",
        ],
    );
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["base_parameters"].as_array().unwrap().len()
}

/// FIGAROH 1.0.2's LS residual σ per joint on this record at its filters (issue 33).
const FIGAROH_RESIDUAL_SIGMA: [f64; 6] = [3.87, 4.64, 2.63, 1.09, 4.41, 1.87];

/// The TX40 from its files as shipped: 58 base parameters with the URDF as it is (its π/2
/// written `1.57079632679`), 61 with the coupled wrist's motor; at FIGAROH's filters the LS
/// residual σ of every joint at or below FIGAROH's, joints 5 and 6 at most 1.7 and 1.1 N·m
/// with the coupling, and the coupled motor's friction positive.
#[test]
#[ignore = "needs the TX40 record: set IDIM_TX40_DIR (../shared/real_robots/tx40)"]
fn the_tx40_as_shipped_identifies_below_figaroh() {
    let dir = tempfile::tempdir().unwrap();
    let (coupled, uncoupled) = (
        tx40_description(dir.path(), true),
        tx40_description(dir.path(), false),
    );
    assert_eq!(base_parameter_count(dir.path(), &uncoupled), 58);
    assert_eq!(base_parameter_count(dir.path(), &coupled), 61);
    let data = tx40_dir();
    let data = data.to_str().unwrap();
    let figaroh = ["--fq", "100", "--nd", "10", "--low-speed", "0"];
    let run = |robot: &Path| {
        common::idim_ok_in(
            dir.path(),
            &[
                &["identify", data, "--robot", robot.to_str().unwrap()][..],
                &["--method", "ls", "--format", "json"],
                &figaroh,
            ]
            .concat(),
        )
    };
    let without = residual_sigmas(&run(&uncoupled));
    let with = run(&coupled);
    let sigmas = residual_sigmas(&with);
    for (j, ((s, w), f)) in sigmas
        .iter()
        .zip(&without)
        .zip(FIGAROH_RESIDUAL_SIGMA)
        .enumerate()
    {
        assert!(
            *s <= f && *w <= f,
            "joint {}: {s} (coupled), {w} against FIGAROH's {f}",
            j + 1
        );
    }
    assert!(sigmas[4] <= 1.7 && sigmas[5] <= 1.1, "{sigmas:?}");
    assert!(
        without[4] > 4.0,
        "without the coupling joint 5 keeps its residual: {without:?}"
    );
    // With the defaults: the band from the record, each joint's residual share printed.
    let defaults = common::idim_ok_in(
        dir.path(),
        &[
            "identify",
            data,
            "--robot",
            coupled.to_str().unwrap(),
            "--method",
            "ls",
        ],
    );
    assert!(
        defaults.contains(
            "filters from the motion: 99 % of joint `joint_3`'s velocity energy is below 3.33 Hz"
        ),
        "{defaults}"
    );
    assert_eq!(
        defaults.matches("% of its effort;").count(),
        6,
        "{defaults}"
    );
    tx40_is_five_sigmas_from_a_physical_robot(&with);
    for (name, estimate, _) in estimates(&with) {
        if name == "Fvm.joint_6" || name == "Fcm.joint_6" {
            assert!(estimate > 0.0, "{name} = {estimate}");
        }
    }
}

/// The TX40's LS estimate (coupled wrist, FIGAROH's filters) is 4.98 σ from every physical
/// robot: idim's distance at or just above Clarabel's infimum (within 0.1 %), held mostly
/// by joint 5's link, and no `inconsistent` warning: with 45 constraint dimensions, noise
/// takes a physical robot's estimate that far.
fn tx40_is_five_sigmas_from_a_physical_robot(report: &str) {
    let value: serde_json::Value = serde_json::from_str(report).unwrap();
    let fixture: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(common::repo_file(
            "tests/reference/nearest_physical_tx40.json",
        ))
        .unwrap(),
    )
    .unwrap();
    // Clarabel's, by `tests/reference/nearest_physical.py` on this report.
    let clarabel = fixture["distance_sigmas"]["ls"].as_f64().unwrap();
    let d = value["results"][0]["physical"]["distance_sigmas"]
        .as_f64()
        .unwrap();
    assert!(
        (clarabel - 1e-6..clarabel * 1.001).contains(&d) && clarabel > 4.9,
        "{d} against Clarabel's {clarabel}"
    );
    // Joint 5's link and terms hold most of it (3.3 σ left without their constraints)…
    let joints = value["results"][0]["physical"]["joints"]
        .as_array()
        .unwrap();
    let holding = joints
        .iter()
        .min_by(|a, b| {
            let without = |j: &serde_json::Value| {
                j["distance_without_its_constraints_sigmas"]
                    .as_f64()
                    .unwrap()
            };
            without(a).total_cmp(&without(b))
        })
        .unwrap();
    assert_eq!(holding["joint"], "joint_5", "{joints:?}");
    // …but over 45 constraint dimensions a physical robot's estimate is as far by chance.
    let p = value["results"][0]["physical"]["p_value"].as_f64().unwrap();
    assert!(p > 0.5, "p {p}");
    assert!(
        !value["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == "inconsistent"),
        "{}",
        value["warnings"]
    );
}

/// The TX40's excitation designed on its URDF's limits (no controller is described: the
/// prediction takes the arm to follow its reference): every position within its range on
/// the written trajectory, no speed or effort limit passed, and a base regressor far better
/// conditioned than the design FIGAROH's TX40 example reports (about 2e12) and than the
/// project's default excitation.
#[test]
#[ignore = "needs the TX40 record: set IDIM_TX40_DIR (../shared/real_robots/tx40)"]
fn the_tx40s_designed_excitation_beats_figarohs_condition_number() {
    let dir = tempfile::tempdir().unwrap();
    let robot = tx40_description(dir.path(), true);
    let report: serde_json::Value = serde_json::from_str(&common::idim_ok_in(
        dir.path(),
        &[
            "robot",
            "excite",
            "--robot",
            robot.to_str().unwrap(),
            "--noise-sd",
            "1",
            "--out",
            "design.csv",
            "--format",
            "json",
        ],
    ))
    .unwrap();
    let (condition, default) = (
        report["condition"].as_f64().unwrap(),
        report["default_condition"].as_f64().unwrap(),
    );
    assert!(
        condition < 2e12 && condition <= default,
        "{condition} against {default}"
    );
    let table = read_csv(&dir.path().join("design.csv"));
    for row in report["limits"].as_array().unwrap() {
        let joint = row["joint"].as_str().unwrap();
        let (lower, upper) = (
            row["lower"].as_f64().unwrap(),
            row["upper"].as_f64().unwrap(),
        );
        let q = column(&table, &format!("qg_{joint}"));
        assert!(q.iter().all(|x| (lower..=upper).contains(x)), "{joint}");
        for use_ in ["speed_use", "effort_use"] {
            assert!(
                row[use_].as_f64().unwrap() <= 1.0,
                "{joint}: {use_} {}",
                row[use_]
            );
        }
    }
}

/// The planar arm's description, and two 10 s records of it in `dir`, `a.csv` and
/// `b.csv`: AR(1) noise of 0.2, noise and excitation seeds 1 and 2.
fn two_planar_records(dir: &Path) -> String {
    let robot = common::repo_file("data/robots/planar_2r.toml");
    let robot = robot.to_str().unwrap().to_string();
    for (seed, out) in [("1", "a.csv"), ("2", "b.csv")] {
        common::idim_ok_in(
            dir,
            &[
                "simulate",
                "--robot",
                &robot,
                "--noise",
                "ar1=0.2@0.95",
                "--seed",
                seed,
                "--excitation-seed",
                seed,
                "--duration",
                "10",
                "--out",
                out,
            ],
        );
    }
    robot
}

/// Several records in one identification (`identify A B … --robot R`): each filtered and
/// decimated on its own, their rows stacked. A record given twice gives its own estimate
/// with σ/√2 and twice its rows; two records of other seeds together give smaller σ than
/// either; records of other rates are refused, and so is MORE without --robot.
#[test]
fn several_records_are_identified_together() {
    let dir = tempfile::tempdir().unwrap();
    let robot = two_planar_records(dir.path());
    let robot = robot.as_str();
    let ls = |records: &[&str]| {
        let mut args = vec!["identify"];
        args.extend_from_slice(records);
        args.extend_from_slice(&["--robot", robot, "--method", "ls", "--format", "json"]);
        let json = common::idim_ok_in(dir.path(), &args);
        let report: serde_json::Value = serde_json::from_str(&json).unwrap();
        let rows: Vec<u64> = report["results"][0]["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["rows"].as_u64().unwrap())
            .collect();
        (estimates(&json), rows)
    };
    let (a, a_rows) = ls(&["a.csv"]);
    let (b, _) = ls(&["b.csv"]);
    let (twice, twice_rows) = ls(&["a.csv", "a.csv"]);
    assert_eq!(twice_rows, a_rows.iter().map(|r| 2 * r).collect::<Vec<_>>());
    for ((name, value, std), (_, value2, std2)) in a.iter().zip(&twice) {
        assert!(
            (value - value2).abs() <= 1e-9 * value.abs().max(1e-6),
            "{name}"
        );
        let ratio = std2 / std * 2f64.sqrt();
        assert!(
            (ratio - 1.0).abs() < 0.01,
            "{name}: σ ratio {ratio} of 1/√2"
        );
    }
    let (both, _) = ls(&["a.csv", "b.csv"]);
    for ((name, _, std), ((_, _, sa), (_, _, sb))) in both.iter().zip(a.iter().zip(&b)) {
        assert!(*std < sa.min(*sb), "{name}: {std} against {sa} and {sb}");
    }
    // Every other row of a: 500 Hz.
    let text = std::fs::read_to_string(dir.path().join("a.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let mut half = vec![lines.next().unwrap().to_string()];
    half.extend(lines.step_by(2).map(str::to_string));
    std::fs::write(dir.path().join("half.csv"), half.join("\n") + "\n").unwrap();
    let error = idim_fails(
        dir.path(),
        &["identify", "a.csv", "half.csv", "--robot", robot],
    );
    assert!(
        error.contains("half.csv: sampled at 500 Hz, a.csv at 1000 Hz"),
        "{error}"
    );
    let error = idim_fails(dir.path(), &["identify", "a.csv", "b.csv"]);
    assert!(error.contains("--robot"), "{error}");
}

/// `validate --params FILE` scores given parameters through the same filters: LS's own
/// base values, written as a table, validate exactly as LS does; the description's URDF
/// (the truth of the simulation) validates at least as well as LS; a table that is not one
/// is refused with the line and what was expected.
#[test]
fn given_parameters_are_validated_beside_the_estimates() {
    let dir = tempfile::tempdir().unwrap();
    let robot = two_planar_records(dir.path());
    let robot = robot.as_str();
    let ls = common::idim_ok_in(
        dir.path(),
        &[
            "identify", "a.csv", "--robot", robot, "--method", "ls", "--format", "json",
        ],
    );
    let table: String = estimates(&ls)
        .iter()
        .map(|(name, value, _)| format!("{name} {value:e}\n"))
        .collect();
    std::fs::write(dir.path().join("ls.txt"), format!("# LS of a.csv\n{table}")).unwrap();
    let validate = |params: &str| {
        let json = common::idim_ok_in(
            dir.path(),
            &[
                "validate", "a.csv", "--with", "b.csv", "--robot", robot, "--method", "ls",
                "--params", params, "--format", "json",
            ],
        );
        let report: serde_json::Value = serde_json::from_str(&json).unwrap();
        let errors: Vec<f64> = report["results"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["torque_rel_error_pct"].as_f64().unwrap())
            .collect();
        (
            report["results"][1]["method"].as_str().unwrap().to_string(),
            errors,
        )
    };
    let (method, errors) = validate("ls.txt");
    assert_eq!(method, "given");
    assert!((errors[0] - errors[1]).abs() < 1e-9, "{errors:?}");
    let urdf = common::repo_file("data/robots/planar_2r.urdf");
    let (_, errors) = validate(urdf.to_str().unwrap());
    assert!(
        errors[1] <= errors[0] * 1.05,
        "the truth against LS: {errors:?}"
    );
    for (text, expected) in [
        ("mxR.shoulder 2\n", "missing: mz.shoulder"),
        (
            "m.shoulder 4\nfoo 2\n",
            "line 2: `foo` is neither a base parameter",
        ),
        (
            "m.shoulder 4\nm.shoulder 5\n",
            "line 2: `m.shoulder` is given again (first on line 1)",
        ),
        ("m.shoulder four\n", "line 1: `four` is not a finite number"),
        ("m.shoulder 4 kg\n", "line 1: expected `name value`"),
        ("# nothing\n", "no parameters"),
    ] {
        std::fs::write(dir.path().join("bad.txt"), text).unwrap();
        let error = idim_fails(
            dir.path(),
            &[
                "validate", "a.csv", "--with", "b.csv", "--robot", robot, "--params", "bad.txt",
            ],
        );
        assert!(
            error.contains("bad.txt") && error.contains(expected),
            "{text:?}: {error}"
        );
    }
    let other = common::repo_file("data/robots/rp_arm.urdf");
    let error = idim_fails(
        dir.path(),
        &[
            "validate",
            "a.csv",
            "--with",
            "b.csv",
            "--robot",
            robot,
            "--params",
            other.to_str().unwrap(),
        ],
    );
    assert!(
        error.contains("its moving joints are turn, slide"),
        "{error}"
    );
}

/// A friction no physical joint has is named (the axis's `implausible`, per joint): the
/// elbow's viscous friction simulated at 0 and identified by LS on a short noisy record
/// comes out more than 3 σ below zero, and the warning gives its value and σ. (A value
/// within 3 σ of zero is not named: the record does not determine its sign.)
#[test]
fn a_negative_friction_is_named_with_its_joint() {
    let dir = tempfile::tempdir().unwrap();
    common::planar_variant(
        dir.path(),
        "no_fv.toml",
        &[(
            "Ia = 0.02, Fv = 0.4, Fc = 0.6",
            "Ia = 0.02, Fv = 0.0, Fc = 0.6",
        )],
    );
    common::idim_ok_in(
        dir.path(),
        &[
            "simulate",
            "--robot",
            "no_fv.toml",
            "--noise",
            "paper",
            "--duration",
            "10",
            "--out",
            "run.csv",
        ],
    );
    let json = common::idim_ok_in(
        dir.path(),
        &[
            "identify",
            "run.csv",
            "--robot",
            "no_fv.toml",
            "--method",
            "ls",
            "--format",
            "json",
        ],
    );
    let fv = estimates(&json)
        .into_iter()
        .find(|(name, _, _)| name == "Fv.elbow")
        .unwrap();
    assert!(fv.1 + 3.0 * fv.2 < 0.0, "{fv:?}");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    let warning = report["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "implausible")
        .unwrap_or_else(|| panic!("no implausible warning: {}", report["warnings"]));
    assert_eq!(warning["joint"], "elbow");
    let message = warning["message"].as_str().unwrap();
    assert!(
        message.starts_with("IDIM-LS: joint `elbow`: Fv.elbow = -") && message.contains("(σ 0."),
        "{message}"
    );
}
