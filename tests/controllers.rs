//! Every controller variant, recovered: data simulated by `idim simulate --controller LAW`
//! (the `emps` noise), identified with the matching `--controller`: IV and AIV within 1 %
//! of the truth. Identified with the default description, the controller-fit diagnostic
//! names the law that fits (or says that none does).

mod common;

use common::idim_ok as idim;

const TRUTH: [(&str, f64); 3] = [("M", 95.1089), ("Fv", 203.5034), ("Fc", 20.3935)];

/// Simulates under `law`; identifies with it (IV and AIV within 1 %) and with the default
/// law, whose controller-fit warning must contain `named` (or be absent for None).
fn recovered(law: &str, named: Option<&str>) {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("law.csv").display().to_string();
    idim(&[
        "simulate",
        "--controller",
        law,
        "--noise",
        "emps",
        "--seed",
        "2",
        "--out",
        &data,
    ]);
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["identify", &data, "--method", "all", "--format", "json"];
        args.extend_from_slice(extra);
        serde_json::from_str(&idim(&args)).unwrap()
    };
    let matching = json(&["--controller", law]);
    for r in matching["results"].as_array().unwrap() {
        let method = r["method"].as_str().unwrap();
        if method == "ls" {
            continue;
        }
        for (name, truth) in TRUTH {
            let v = r["parameters"][name]["value"].as_f64().unwrap();
            let error = (v - truth).abs() / truth;
            assert!(
                error < 0.01,
                "{law}, {method}: {name} = {v} ({:.2} %)",
                100.0 * error
            );
        }
        let misfit = r["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == "controller_misfit");
        assert!(!misfit, "{law}, {method}: the matching law is not a misfit");
    }
    let default = json(&[]);
    let warning = default["results"][1]["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "controller_misfit")
        .map(|w| w["message"].as_str().unwrap().to_string());
    match (named, warning) {
        (Some(needle), Some(message)) => assert!(message.contains(needle), "{law}: {message}"),
        (None, None) => {}
        (named, warning) => panic!("{law}: expected {named:?}, warned {warning:?}"),
    }
}

#[test]
fn one_step_velocity() {
    recovered(
        "pd(velocity = one-step)",
        Some(r#"set --controller "pd(velocity = one-step)""#),
    );
}

#[test]
fn filtered_velocity() {
    recovered(
        "pd(velocity = filtered(hz = 100))",
        Some(r#"set --controller "pd(velocity = filtered(hz = 100))""#),
    );
}

#[test]
fn an_integral() {
    recovered(
        "pid(ki = 20, velocity = two-step)",
        Some("no law tried fits"),
    );
}

#[test]
fn feedforward() {
    recovered(
        "pd(velocity = two-step, kvff = 1, kaff = 0.05)",
        Some("no law tried fits"),
    );
}

#[test]
fn a_delay_of_two_samples() {
    recovered(
        "pd(velocity = one-step, delay = 2)",
        Some(r#"set --controller "pd(velocity = one-step)" --delay 2"#),
    );
}

/// The true velocity (a tachometer) is not among the laws tried on a record (it is not
/// recorded); the one-step difference explains the output to 3 %, below the 5 % at which
/// a law is said not to fit.
#[test]
fn true_velocity() {
    recovered("pd(velocity = true)", None);
}

#[test]
fn a_lower_saturation() {
    recovered(
        "pd(velocity = two-step, saturation = 3)",
        Some("peaks at 3.000 V against the declared saturation of 10 V"),
    );
}
