//! The `idim` binary: bad input gets one clear line and a non-zero exit, never a panic.

use std::process::Command;

fn idim(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_idim"))
        .args(args)
        .output()
        .expect("idim runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let path = dir.path().join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

fn good_csv(rows: usize) -> String {
    let mut s = String::from("t,qm,qg,vir\n");
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        s.push_str(&format!(
            "{t},{},{},{}\n",
            (t * 3.0).sin() * 0.1,
            (t * 3.0).sin() * 0.1,
            (t * 5.0).cos()
        ));
    }
    s
}

fn assert_fails_with(args: &[&str], needle: &str) {
    let (ok, _, err) = idim(args);
    assert!(!ok, "{args:?} should fail");
    assert!(
        err.contains(needle),
        "{args:?}: stderr does not mention `{needle}`:\n{err}"
    );
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    assert!(
        err.trim().lines().count() <= 3,
        "{args:?}: more than a short message:\n{err}"
    );
}

#[test]
fn bad_files_are_reported_with_file_column_and_line() {
    let dir = tempfile::tempdir().unwrap();
    assert_fails_with(&["identify", "/no/such/file.csv"], "/no/such/file.csv");
    let mut lines: Vec<String> = good_csv(400).lines().map(String::from).collect();
    lines[5] = "0.004,zz,0,0".into();
    let f = write(&dir, "text.csv", &(lines.join("\n") + "\n"));
    assert_fails_with(
        &["identify", &f],
        "line 6, column `qm`: `zz` is not a number",
    );
    lines[5] = "0.004,NaN,0,0".into();
    let f = write(&dir, "nan.csv", &(lines.join("\n") + "\n"));
    assert_fails_with(
        &["identify", &f],
        "column `qm`, line 6: value NaN is not finite",
    );
    let f = write(
        &dir,
        "missing.csv",
        &good_csv(400).replace("t,qm,qg,vir", "t,qm,qg,volts"),
    );
    assert_fails_with(&["identify", &f], "column `vir` is missing");
    let f = write(&dir, "two.csv", "t,qm,qg,vir\n0,0,0,0\n0.001,0,0,0\n");
    assert_fails_with(&["identify", &f], "2 samples; at least 300");
    let mut lines: Vec<String> = good_csv(400).lines().map(String::from).collect();
    lines[10] = lines[9].clone();
    let f = write(&dir, "time.csv", &(lines.join("\n") + "\n"));
    assert_fails_with(&["identify", &f], "does not increase");
    let f = write(&dir, "data.xyz", "hello");
    assert_fails_with(&["identify", &f], "unknown file type");
    let f = write(&dir, "bad.mat", "not a mat file at all");
    assert_fails_with(&["identify", &f], "not a readable MAT v5 file");
}

#[test]
fn bad_settings_are_refused_with_their_name() {
    let dir = tempfile::tempdir().unwrap();
    let f = write(&dir, "ok.csv", &good_csv(2000));
    assert_fails_with(&["identify", &f, "--nd", "0"], "`nd`");
    assert_fails_with(
        &["identify", &f, "--fq", "700"],
        "`fq`: 700 Hz is outside (0, 500) Hz",
    );
    assert_fails_with(&["identify", &f, "--max-ar", "0"], "`max_ar`");
    assert_fails_with(&["identify", &f, "--delay", "11"], "`delay`");
    assert_fails_with(
        &["identify", &f, "--friction", "asymmetric", "--offset"],
        "cannot be identified",
    );
    assert_fails_with(&["identify", &f, "--theta0", "-1,0,0"], "`theta0`");
    assert_fails_with(
        &["simulate", "--out", "/tmp/x.csv", "--params", "-95,200,20"],
        "mass M must be positive",
    );
    assert_fails_with(
        &["simulate", "--out", "/tmp/x.csv", "--params", "95,200"],
        "expected 3 values",
    );
}

#[test]
fn simulate_writes_a_data_set_that_identify_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim.csv").display().to_string();
    let (ok, _, err) = idim(&[
        "simulate",
        "--out",
        &out,
        "--duration",
        "8",
        "--noise",
        "emps",
        "--seed",
        "3",
        "--states",
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("# seed = 3") && text.contains("# truth = M = 95.1089"));
    assert!(text.lines().any(|l| l == "t,qm,qg,vir,q,qd,qdd"));
    let (ok, json, err) = idim(&["identify", &out, "--method", "ls", "--format", "json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let m = v["results"][0]["parameters"]["M"]["value"]
        .as_f64()
        .unwrap();
    assert!((m - 95.1089).abs() / 95.1089 < 0.01, "M = {m}");
    assert_eq!(v["data"]["samples"], 8000);
}

#[test]
fn json_report_has_the_stable_names() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim.csv").display().to_string();
    assert!(
        idim(&[
            "simulate",
            "--out",
            &out,
            "--duration",
            "13",
            "--noise",
            "paper"
        ])
        .0
    );
    let (ok, json, err) = idim(&["identify", &out, "--format", "json", "--offset"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in ["path", "samples", "sample_rate"] {
        assert!(v["data"].get(key).is_some(), "data.{key}");
    }
    assert_eq!(v["settings"]["nd"], 10);
    let results = v["results"].as_array().unwrap();
    let methods: Vec<&str> = results
        .iter()
        .map(|r| r["method"].as_str().unwrap())
        .collect();
    assert_eq!(methods, ["ls", "iv", "aiv"]);
    for r in results {
        for p in ["M", "Fv", "Fc", "offset"] {
            for f in ["value", "std", "rel_std_pct"] {
                assert!(
                    r["parameters"][p][f].is_number(),
                    "{}.parameters.{p}.{f}",
                    r["method"]
                );
            }
        }
        for key in [
            "iterations",
            "stop_reason",
            "ar_order",
            "residual_variance",
            "samples_used",
            "whiteness",
            "warnings",
        ] {
            assert!(r.get(key).is_some(), "{}.{key}", r["method"]);
        }
        let w = &r["whiteness"];
        assert!(w["bound"].is_number() && w["acf"].is_array() && w["outside"].is_number());
        for key in ["lags", "dof", "q", "p_value"] {
            assert!(w["ljung_box"].get(key).is_some(), "ljung_box.{key}");
        }
    }
    assert!(results[0]["ar_order"].is_null() && results[2]["ar_order"].is_number());
}

/// The settings file the interface writes is read by every command: its values apply, a
/// flag overrides them, a refused value names the file and its key, a missing file is an
/// error (the interface alone creates it on save).
#[test]
fn every_command_reads_the_settings_file_the_interface_writes() {
    let dir = tempfile::tempdir().unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/data/emps_synthetic.csv");
    let config = write(&dir, "idim.toml", "nd = 6\nfriction = \"asymmetric\"\n");
    let (ok, out, err) = idim(&["identify", data, "--config", &config, "--method", "ls"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("nd 6") && out.contains("asymmetric friction"),
        "{out}"
    );
    let (ok, out, _) = idim(&["identify", data, "--config", &config, "--nd", "5"]);
    assert!(ok && out.contains("nd 5"), "{out}");
    let (ok, out, err) = idim(&[
        "validate", data, "--with", data, "--config", &config, "--method", "ls", "--format", "json",
    ]);
    assert!(ok, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(json["settings"]["nd"], 6, "{out}");
    let (ok, out, err) = idim(&[
        "montecarlo",
        "--runs",
        "2",
        "--config",
        &config,
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("Fv+"),
        "the asymmetric model of the file: {out}"
    );
    let gains = write(&dir, "gains.toml", "kp = 100\n");
    let sim = dir.path().join("sim.csv");
    let (ok, _, err) = idim(&[
        "simulate",
        "--out",
        sim.to_str().unwrap(),
        "--config",
        &gains,
    ]);
    assert!(ok, "{err}");
    assert!(
        std::fs::read_to_string(&sim)
            .unwrap()
            .contains("# kp = 100")
    );
    let bad = write(&dir, "bad.toml", "fq = 1e300\n");
    assert_fails_with(
        &["identify", data, "--config", &bad],
        "bad.toml: key `fq`: 1e300 Hz",
    );
    assert_fails_with(
        &["bench", data, "--config", "no-such.toml"],
        "no-such.toml: cannot read the settings file",
    );
}

/// Data recorded under a one-sample output delay, identified with the default law (no
/// delay): the controller-fit diagnostic says which delay to set, and with it is quiet.
#[test]
fn a_controller_delay_the_data_contradict_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let sim = dir.path().join("delayed.csv");
    let sim = sim.to_str().unwrap();
    let (ok, _, err) = idim(&["simulate", "--out", sim, "--delay", "1", "--noise", "emps"]);
    assert!(ok, "{err}");
    let (ok, out, err) = idim(&["identify", sim, "--format", "json", "--delay", "0"]);
    assert!(ok, "{err}");
    let json: serde_json::Value = serde_json::from_str(&out).unwrap();
    let fit = &json["data"]["controller_fit"];
    assert_eq!(fit["best"]["delay"], 1, "{fit}");
    assert_eq!(fit["best"]["velocity"], "two-step", "{fit}");
    let warned: Vec<&str> = json["results"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["warnings"].as_array().unwrap())
        .filter(|w| w["code"] == "controller_misfit")
        .map(|w| w["message"].as_str().unwrap())
        .collect();
    assert_eq!(warned.len(), 2, "IV and AIV, not LS: {warned:?}");
    assert!(warned[0].ends_with("set --delay 1"), "{}", warned[0]);
    let (ok, out, _) = idim(&["identify", sim, "--format", "json", "--delay", "1"]);
    assert!(ok && !out.contains("controller_misfit"));
}

/// `compare` identifies each model and reports its numbers; a model the grammar refuses is
/// named.
#[test]
fn compare_reports_every_model_and_names_a_bad_one() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/data/emps_synthetic.csv");
    let (ok, out, err) = idim(&[
        "compare",
        data,
        "--model",
        "inertia + viscous + coulomb",
        "--model",
        "inertia + viscous + coulomb + offset + position",
        "--with",
        data,
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let models = report["models"].as_array().unwrap();
    assert_eq!(models.len(), 2);
    assert_eq!(models[0]["parameters"], 3);
    assert_eq!(models[1]["parameters"], 5);
    for m in models {
        let (n, s2, b) = (
            m["rows"].as_f64().unwrap(),
            m["residual_variance"].as_f64().unwrap(),
            m["parameters"].as_f64().unwrap(),
        );
        let aic = m["aic"].as_f64().unwrap();
        assert!((aic - (n * s2.ln() + 2.0 * b)).abs() < 1e-9, "{m}");
        assert!(m["cross_test_idim_error_pct"].as_f64().unwrap() > 0.0);
    }
    assert_fails_with(
        &["compare", data, "--model", "inertia + ripple"],
        "`period = …` is required",
    );
}

/// `idim robot describe`: the chain, the standard parameters and the base parameters, as
/// a table and as JSON whose base values follow from its definitions.
#[test]
fn robot_describe_prints_the_base_parameters() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let idim_ok = |args: &[&str]| {
        let (ok, out, err) = idim(args);
        assert!(ok, "idim {args:?}: {err}");
        out
    };
    let table = idim_ok(&["robot", "describe", "--robot", robot]);
    assert!(table.contains("base parameters: 11 of 26"), "{table}");
    assert!(table.contains("IyyR.shoulder"), "{table}");
    let out = idim_ok(&["robot", "describe", "--robot", robot, "--format", "json"]);
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(report["base_rank"], 11);
    assert_eq!(report["joints"][1]["parent"], "shoulder");
    let standard: std::collections::HashMap<String, f64> = report["standard_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["name"].as_str().unwrap().to_string(),
                p["value"].as_f64().unwrap(),
            )
        })
        .collect();
    for base in report["base_parameters"].as_array().unwrap() {
        let from_definition: f64 = base["definition"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(name, c)| c.as_f64().unwrap() * standard[name])
            .sum();
        let value = base["value"].as_f64().unwrap();
        assert!(
            (value - from_definition).abs() <= 1e-12 * value.abs().max(1.0),
            "{base}"
        );
    }
    assert_fails_with(
        &["robot", "describe", "--robot", "no/such.toml"],
        "no/such.toml: cannot read the file",
    );
}

/// `idim simulate --robot` writes an n-joint CSV that `idim identify --robot` reads: the
/// base parameters come back near the description's truth; the trapezoid excitation is
/// named in the file's header.
#[test]
fn robot_simulate_then_identify() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("arm.csv");
    let out = out.to_str().unwrap();
    let (ok, _, err) = idim(&[
        "simulate",
        "--robot",
        robot,
        "--out",
        out,
        "--duration",
        "12",
        "--noise",
        "emps",
    ]);
    assert!(ok, "{err}");
    assert!(err.contains("wrote 12000 samples of 2 joints"), "{err}");
    let text = std::fs::read_to_string(out).unwrap();
    assert!(text.contains("\nt,q_shoulder,qg_shoulder,tau_shoulder,q_elbow,qg_elbow,tau_elbow\n"));
    let (ok, json, err) = idim(&[
        "identify", out, "--robot", robot, "--method", "ls", "--format", "json",
    ]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(report["base_parameters"].as_array().unwrap().len(), 11);
    assert_eq!(report["results"][0]["method"], "ls");
    // The shape: each base parameter with its value, σ and definition at the top,
    // the reported method's (the verdict's: LS when it alone ran).
    let first = &report["base_parameters"][0];
    assert_eq!(first["method"], "ls");
    assert_eq!(report["verdict"]["report"], "ls");
    assert_eq!(
        first["value"],
        report["results"][0]["base_parameters"][0]["value"]
    );
    assert!(
        first["std"].is_number() && first["definition"].is_object(),
        "{first}"
    );
    let params = report["results"][0]["base_parameters"].as_array().unwrap();
    assert_eq!(params.len(), 11);
    let fc = params.iter().find(|p| p["name"] == "Fc.shoulder").unwrap();
    let value = fc["value"].as_f64().unwrap();
    assert!(
        (value - 1.2).abs() < 0.02,
        "Fc.shoulder {value} against 1.2"
    );
    // The table's whiteness p-values read as the axis's do: none below the smallest normal
    // double printed as a denormal or as 0.00e0, "<1e-300" instead (issue 18).
    let (ok, table, err) = idim(&["identify", out, "--robot", robot]);
    assert!(ok, "{err}");
    let p_values: Vec<&str> = table
        .split("Ljung–Box p ")
        .skip(1)
        .map(|rest| rest.split([',', ')']).next().unwrap())
        .collect();
    assert_eq!(p_values.len(), 6, "{table}");
    for p in p_values {
        let readable = p == "<1e-300"
            || p.parse::<f64>().is_ok_and(|v| {
                let mantissa = p.split('e').next().unwrap();
                v >= 1e-300
                    && if v < 1e-3 {
                        mantissa.len() == 3 && mantissa != "0.0"
                    } else {
                        p.len() == 5 && p.starts_with("0.")
                    }
            });
        assert!(readable, "p-value {p:?} in\n{table}");
    }
    let trapezoid = dir.path().join("trapezoid.csv");
    let trapezoid = trapezoid.to_str().unwrap();
    let (ok, _, err) = idim(&[
        "simulate",
        "--robot",
        robot,
        "--out",
        trapezoid,
        "--duration",
        "6",
        "--excitation",
        "trapezoid",
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(trapezoid).unwrap();
    assert!(
        text.contains("; trapezoid excitation, top speed 1.5"),
        "{}",
        &text[..600]
    );
    assert_fails_with(
        &["identify", robot, "--robot", robot, "--method", "ls"],
        "no column `t`",
    );
}

/// Simulates the planar arm for `seconds` with a light AR(1) torque disturbance into `dir`.
fn planar_experiment(dir: &tempfile::TempDir, name: &str, seed: &str, excitation: &str) -> String {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let out = dir.path().join(name).display().to_string();
    let (ok, _, err) = idim(&[
        "simulate",
        "--robot",
        robot,
        "--out",
        &out,
        "--duration",
        "12",
        "--noise",
        "encoder=5e-8,ar1=0.1@0.95",
        "--seed",
        seed,
        "--excitation-seed",
        excitation,
    ]);
    assert!(ok, "{err}");
    out
}

/// `idim validate --robot`: identified on one experiment, each method's efforts and a
/// closed-loop simulation of another excitation come within a few % per joint; AIV's JSON
/// names each joint's noise model.
#[test]
fn robot_validate_predicts_another_experiment() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let dir = tempfile::tempdir().unwrap();
    let train = planar_experiment(&dir, "train.csv", "1", "1");
    let test = planar_experiment(&dir, "test.csv", "2", "2");
    let (ok, json, err) = idim(&[
        "validate", &train, "--with", &test, "--robot", robot, "--method", "ls,aiv", "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    let results = report["results"].as_array().unwrap();
    assert_eq!(results.len(), 2);
    for r in results {
        for j in r["joints"].as_array().unwrap() {
            let idm = j["torque_rel_error_pct"].as_f64().unwrap();
            let simulated = j["simulated_torque_rel_error_pct"].as_f64().unwrap();
            let position = j["simulated_position_rel_error_pct"].as_f64().unwrap();
            assert!(idm < 6.0 && simulated < 6.0 && position < 0.1, "{r}");
        }
    }
    let (ok, json, err) = idim(&[
        "identify", &train, "--robot", robot, "--method", "aiv", "--format", "json",
    ]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    for j in report["results"][0]["joints"].as_array().unwrap() {
        assert!(j["ar_order"].as_u64().unwrap() >= 1, "{j}");
        assert!(j["ljung_box_p"].is_number(), "{j}");
    }
}

/// The settings every joint shares (fq, nd, …) are taken with `--robot`; the axis's
/// per-joint ones are refused by name, never ignored.
#[test]
fn robot_commands_take_the_shared_settings_and_refuse_the_axis_ones() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let dir = tempfile::tempdir().unwrap();
    let data = planar_experiment(&dir, "arm.csv", "1", "1");
    let ls = |extra: &[&str]| {
        let mut args = vec![
            "identify", &data, "--robot", robot, "--method", "ls", "--format", "json",
        ];
        args.extend_from_slice(extra);
        let (ok, json, err) = idim(&args);
        assert!(ok, "{err}");
        let report: serde_json::Value = serde_json::from_str(&json).unwrap();
        report["results"][0]["joints"][0]["rows"].as_u64().unwrap()
    };
    assert_ne!(ls(&[]), ls(&["--nd", "5"]), "--nd changes the rows");
    assert_fails_with(
        &["identify", &data, "--robot", robot, "--kp", "3"],
        "invalid setting `kp`: expected none with a robot",
    );
    assert_fails_with(&["identify", &data, "--robot", robot, "--fq", "900"], "fq");
}

/// `idim montecarlo --robot`: a small run prints every base parameter for every method.
#[test]
fn robot_montecarlo_reports_each_base_parameter() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let (ok, json, err) = idim(&[
        "montecarlo",
        "--robot",
        robot,
        "--runs",
        "3",
        "--duration",
        "6",
        "--noise",
        "encoder=5e-8,ar1=0.1@0.95",
        "--method",
        "ls,iv",
        "--format",
        "json",
    ]);
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&json).unwrap();
    let methods = report["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 2);
    for m in methods {
        assert_eq!(m["used"], 3, "{m}");
        assert_eq!(m["base_parameters"].as_array().unwrap().len(), 11);
        assert!(m["base_parameters"][0]["ratio"].is_number(), "{m}");
    }
}

/// AIV on 45 rows (`--low-speed 0.99`): its first stage diverges before any noise model is
/// fitted, and the report of its last good iterate has no AR order to print; it panicked
/// indexing the empty noise models (found 2026-12-25).
#[test]
fn an_aiv_that_stops_before_its_noise_models_is_reported() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let dir = tempfile::tempdir().unwrap();
    let data = planar_experiment(&dir, "arm.csv", "1", "1");
    let args = [
        "identify",
        &data,
        "--robot",
        robot,
        "--method",
        "ls,aiv",
        "--low-speed",
        "0.99",
    ];
    let (ok, out, err) = idim(&[&args[..], &["--format", "json"]].concat());
    assert!(!err.contains("panicked"), "{err}");
    assert!(ok, "{err}");
    let report: serde_json::Value = serde_json::from_str(&out).unwrap();
    let aiv = &report["results"][1];
    assert_eq!(aiv["method"], "aiv");
    assert_eq!(aiv["converged"], false, "{aiv}");
    assert!(aiv["joints"][0]["ar_order"].is_null(), "{aiv}");
    let (ok, out, err) = idim(&args);
    assert!(ok && out.contains("AIV: condition number"), "{out}{err}");
}

/// A method that fails on a robot is named after the others are printed, and the command
/// fails; LS's table is still there. At `--low-speed 0.993` IV's first loop diverges even
/// from the physical robot nearest LS's estimate (its start since issue 33: at 0.99 it
/// now takes an iterate before diverging, and is reported).
#[test]
fn a_robot_method_that_fails_is_named_and_the_others_printed() {
    let robot = concat!(env!("CARGO_MANIFEST_DIR"), "/data/robots/planar_2r.toml");
    let dir = tempfile::tempdir().unwrap();
    let data = planar_experiment(&dir, "arm.csv", "1", "1");
    let (ok, out, err) = idim(&[
        "identify",
        &data,
        "--robot",
        robot,
        "--method",
        "ls,iv",
        "--low-speed",
        "0.993",
    ]);
    assert!(!ok, "{out}");
    assert!(out.contains("LS: condition number"), "{out}");
    assert!(err.contains("IDIM-IV gave no result"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
