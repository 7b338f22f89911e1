//! Every term of the model grammar, recovered: data simulated by `idim simulate` with the
//! term in the truth (the `emps` noise: the benchmark's 5e-8 m encoder, no force noise, so
//! what is measured is each estimator's own error), identified by `idim identify` with the
//! same `--model`: LS, IV, AIV and DIDIM within 2 % of every parameter, ripple amplitudes
//! within 5 % (docs/model.md). On the two-harmonic ripple DIDIM takes its full Gauss–Newton
//! step (`--didim-jacobian sensitivity`): with the paper's step it does not converge there
//! (docs/model.md), which is checked too; the one-harmonic ripple checks the paper's step.

mod common;

use common::idim_ok as idim;

/// Simulates `model` at `truth` on `trajectory` and identifies it with every method (LS, IV,
/// AIV and DIDIM, with `extra` flags); each
/// parameter must be within `tolerance` (a fraction), or `ripple_tolerance` for the ripple
/// amplitudes, of the truth.
fn recovers(trajectory: &str, model: &str, truth: &[f64], tolerance: f64, ripple_tolerance: f64) {
    recovers_by(trajectory, model, truth, (tolerance, ripple_tolerance), &[]);
}

fn recovers_by(
    trajectory: &str,
    model: &str,
    truth: &[f64],
    (tolerance, ripple_tolerance): (f64, f64),
    extra: &[&str],
) {
    let dir = tempfile::tempdir().unwrap();
    let params = truth
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let data = simulated(dir.path(), trajectory, model, &params);
    let mut args = vec![
        "identify", &data, "--model", model, "--method", "every", "--format", "json",
    ];
    args.extend_from_slice(extra);
    let report: serde_json::Value = serde_json::from_str(&idim(&args)).unwrap();
    let results = report["results"].as_array().unwrap();
    assert_eq!(results.len(), 4, "{model}: the methods");
    assert_eq!(
        order_of(model).len(),
        truth.len(),
        "{model}: one value per parameter"
    );
    for r in results {
        let method = r["method"].as_str().unwrap();
        let parameters = r["parameters"].as_object().unwrap();
        let estimates: Vec<(String, f64)> = order_of(model)
            .into_iter()
            .map(|n| (n.clone(), parameters[&n]["value"].as_f64().unwrap()))
            .collect();
        for ((name, estimate), truth) in estimates.iter().zip(truth) {
            let limit = if name.starts_with("ripple") {
                ripple_tolerance
            } else {
                tolerance
            };
            let error = (estimate - truth).abs() / truth.abs();
            assert!(
                error <= limit,
                "{model}, {method}: {name} = {estimate} against {truth} ({:.2} %)",
                100.0 * error
            );
        }
    }
}

/// `idim simulate` of `model` at `params` on `trajectory` with the `emps` noise (seed 3),
/// written in `dir`; its path.
fn simulated(dir: &std::path::Path, trajectory: &str, model: &str, params: &str) -> String {
    let data = dir.join("term.csv").display().to_string();
    idim(&[
        "simulate",
        "--trajectory",
        trajectory,
        "--model",
        model,
        "--params",
        params,
        "--noise",
        "emps",
        "--seed",
        "3",
        "--out",
        &data,
    ]);
    data
}

/// The parameter names of `model` in θ order, as the library lays them out.
fn order_of(model: &str) -> Vec<String> {
    let terms = idim::model::parse_terms(model).unwrap();
    idim::model::Model::new(terms).unwrap().names()
}

const EMPS: [f64; 3] = [95.1089, 203.5034, 20.3935];

fn with_emps(extra: &[f64]) -> Vec<f64> {
    EMPS.iter().chain(extra).copied().collect()
}

/// DIDIM with its full Gauss–Newton step; with the paper's step it does not converge on
/// these data, and says what to try (docs/model.md: started at the truth, its iterates
/// leave it).
#[test]
fn ripple_is_recovered() {
    let model = "inertia + viscous + coulomb + ripple(period = 2.5e-3, harmonics = 2)";
    let truth = with_emps(&[4.0, -2.0, 3.0, 2.0]);
    recovers_by(
        "trapezoid",
        model,
        &truth,
        (0.02, 0.05),
        &["--didim-jacobian", "sensitivity"],
    );
    let dir = tempfile::tempdir().unwrap();
    let params: Vec<String> = truth.iter().map(|v| v.to_string()).collect();
    let data = simulated(dir.path(), "trapezoid", model, &params.join(","));
    let report: serde_json::Value = serde_json::from_str(&idim(&[
        "identify", &data, "--model", model, "--method", "didim", "--format", "json",
    ]))
    .unwrap();
    let didim = &report["results"][0];
    assert_eq!(didim["stop_reason"], "cap_reached", "{didim}");
    let advice = didim["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "didim_jacobian")
        .unwrap_or_else(|| panic!("{}", didim["warnings"]));
    let message = advice["message"].as_str().unwrap();
    assert!(
        message.contains("--didim-jacobian sensitivity"),
        "{message}"
    );
}

/// The largest relative error of the ripple amplitudes, per method, identified on `data`
/// with `--alignment alignment`, and whether the method warned `ripple_alignment`.
fn ripple_errors(
    data: &str,
    model: &str,
    truth: &[f64],
    alignment: &str,
) -> Vec<(String, f64, bool)> {
    let report: serde_json::Value = serde_json::from_str(&idim(&[
        "identify",
        data,
        "--model",
        model,
        "--method",
        "all",
        "--alignment",
        alignment,
        "--format",
        "json",
    ]))
    .unwrap();
    let names = order_of(model);
    report["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let largest = names
                .iter()
                .zip(truth)
                .filter(|(name, _)| name.starts_with("ripple"))
                .map(|(name, t)| {
                    let estimate = r["parameters"][name]["value"].as_f64().unwrap();
                    (estimate - t).abs() / t.abs()
                })
                .fold(0.0, f64::max);
            let warned = r["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w["code"] == "ripple_alignment");
            (r["method"].as_str().unwrap().to_string(), largest, warned)
        })
        .collect()
}

/// `zoh4` differences the interval's mean acceleration from a fourth-order velocity at the
/// samples; `zoh`'s centred one loses 1 % at 40 Hz, where the ripple's high-speed rows sit.
/// Measured 2026-12-22 on these data: AIV's largest ripple error 0.56 % → 0.08 %, LS's
/// 2.3 % → 1.6 % (the rest is the 60 Hz Butterworth's own droop). LS, IV and AIV, whose
/// columns take the measured derivatives, say so under `zoh` (`ripple_alignment`), and
/// not under `zoh4`.
#[test]
fn zoh4_takes_the_central_difference_droop_out_of_the_ripple() {
    let model = "inertia + viscous + coulomb + ripple(period = 2.5e-3, harmonics = 2)";
    let truth = with_emps(&[4.0, -2.0, 3.0, 2.0]);
    let dir = tempfile::tempdir().unwrap();
    let params: Vec<String> = truth.iter().map(|v| v.to_string()).collect();
    let data = simulated(dir.path(), "trapezoid", model, &params.join(","));
    let zoh = ripple_errors(&data, model, &truth, "zoh");
    let zoh4 = ripple_errors(&data, model, &truth, "zoh4");
    for ((method, before, warned), (_, after, warned_zoh4)) in zoh.iter().zip(&zoh4) {
        assert!(
            after < before,
            "{method}: zoh4 {after} against zoh {before}"
        );
        assert!(warned, "{method} under zoh");
        assert!(!warned_zoh4, "{method} under zoh4");
    }
    let aiv = |errors: &[(String, f64, bool)]| errors.iter().find(|e| e.0 == "aiv").unwrap().1;
    assert!(aiv(&zoh) > 0.004, "AIV with zoh: {}", aiv(&zoh));
    assert!(aiv(&zoh4) < 0.002, "AIV with zoh4: {}", aiv(&zoh4));
}

/// One harmonic, DIDIM included (measured 2026-12-22: DIDIM within 0.2 %, 14 iterations).
#[test]
fn a_one_harmonic_ripple_is_recovered_by_every_method() {
    recovers(
        "trapezoid",
        "inertia + viscous + coulomb + ripple(period = 2.5e-3)",
        &with_emps(&[4.0, -2.0]),
        0.02,
        0.05,
    );
}

#[test]
fn a_spring_with_an_offset_is_recovered() {
    recovers(
        "trapezoid",
        "inertia + viscous + coulomb + offset + position",
        &with_emps(&[-3.0, 200.0]),
        0.02,
        0.05,
    );
}

#[test]
fn rotary_gravity_is_recovered() {
    recovers(
        "trapezoid",
        "inertia + viscous + coulomb + gravity",
        &with_emps(&[50.0, 10.0]),
        0.02,
        0.05,
    );
}

#[test]
fn quadratic_viscous_friction_is_recovered_on_the_speed_ladder() {
    recovers(
        "speeds",
        "inertia + viscous + coulomb + quadratic_viscous",
        &with_emps(&[500.0]),
        0.02,
        0.05,
    );
}

/// Coulomb friction through a smooth sign, Fc tanh(q̇/v) in the plant and the regressor
/// alike (the axis side of issue 33's `coulomb(smooth = …)`).
#[test]
fn smooth_coulomb_friction_is_recovered() {
    recovers(
        "trapezoid",
        "inertia + viscous + coulomb(smooth = 0.005)",
        &with_emps(&[]),
        0.02,
        0.05,
    );
}

#[test]
fn asymmetric_friction_is_recovered() {
    recovers(
        "trapezoid",
        "inertia + viscous(directions = 2) + coulomb(directions = 2)",
        &[95.1540, 166.7061, 20.1440, 240.4236, 20.6277],
        0.02,
        0.05,
    );
}

/// The shorthands are the same terms: `--friction asymmetric` identifies exactly what the
/// declared model does.
#[test]
fn the_shorthand_and_the_declared_model_give_the_same_numbers() {
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/data/emps_synthetic.csv");
    let shorthand = idim(&[
        "identify",
        data,
        "--friction",
        "asymmetric",
        "--method",
        "all",
    ]);
    let declared = idim(&[
        "identify",
        data,
        "--model",
        "inertia + viscous(directions = 2) + coulomb(directions = 2)",
        "--method",
        "all",
    ]);
    assert_eq!(shorthand, declared);
}

/// Stribeck friction (Fs = 10 N, vs = 10 mm/s) on the speed ladder, whose plateaus from 2 to
/// 16 mm/s are where the term acts. The default low-speed cut (0.1 of the 0.2 m/s top: 20
/// mm/s) leaves exactly those rows out, and Fs came out 6.8 / 10.7 / 7.2 / 5.4 (LS, IV, AIV,
/// DIDIM; 2353984 for DIDIM with the `paper` noise): every method says so (`stribeck_cut`)
/// and proposes a cut of at most vs/4. With it (0.01) AIV and DIDIM are within 2 %
/// (measured 2026-12-22: −0.9 % and +0.1 %), and LS and IV, still −3.5 % and −2.5 %, say
/// why (`stribeck_fq`: their Butterworth velocity at fq = 60 Hz is 3.8 % low at fp = 40
/// Hz) and propose fq = 120 Hz. With both, every method is within 2 % (LS −0.7 %, IV
/// −0.6 %), and what is left is `stribeck_margin`: with `--low-speed-margin 3` too every
/// method is within 1 % and no Stribeck warning is left.
#[test]
fn a_low_speed_cut_above_the_stribeck_velocity_is_named_and_the_proposed_cut_recovers_fs() {
    let model = "inertia + viscous + coulomb + stribeck(velocity = 0.01)";
    let dir = tempfile::tempdir().unwrap();
    let data = simulated(dir.path(), "speeds", model, "95.1089,203.5034,20.3935,10");
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["identify", &data, "--model", model, "--method", "every"];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--format", "json"]);
        serde_json::from_str(&idim(&args)).unwrap()
    };
    let says = |r: &serde_json::Value, code: &str| {
        r["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"] == code)
    };
    let fired = |r: &serde_json::Value| says(r, "stribeck_cut");
    let default = run(&[]);
    for r in default["results"].as_array().unwrap() {
        assert!(fired(r), "{}: no stribeck_cut warning", r["method"]);
        let text = r["warnings"].to_string();
        assert!(text.contains("lower --low-speed to 0.01"), "{text}");
    }
    let proposed = run(&["--low-speed", "0.01"]);
    for r in proposed["results"].as_array().unwrap() {
        assert!(
            !fired(r),
            "{}: stribeck_cut at the proposed cut",
            r["method"]
        );
        let butterworth = r["method"] == "ls" || r["method"] == "iv";
        assert_eq!(says(r, "stribeck_fq"), butterworth, "{}", r["warnings"]);
        if butterworth {
            assert!(r["warnings"].to_string().contains("raise --fq to 120"));
        }
    }
    let within = |r: &serde_json::Value, limit: f64| {
        for (name, truth) in [
            ("M", 95.1089),
            ("Fv", 203.5034),
            ("Fc", 20.3935),
            ("Fs", 10.0),
        ] {
            let value = r["parameters"][name]["value"].as_f64().unwrap();
            assert!(
                ((value - truth) / truth).abs() < limit,
                "{}: {name} = {value}",
                r["method"]
            );
        }
    };
    let both = run(&["--low-speed", "0.01", "--fq", "120"]);
    for r in both["results"].as_array().unwrap() {
        assert!(!fired(r) && !says(r, "stribeck_fq"), "{}", r["warnings"]);
        assert!(says(r, "stribeck_margin"), "{}", r["warnings"]);
        assert!(
            r["warnings"]
                .to_string()
                .contains("set --low-speed-margin 3")
        );
        within(r, 0.02);
    }
    // The margin too: measured 2026-12-22, Fs −0.07 / −0.06 / −0.44 / −0.05 % (LS, IV, AIV,
    // DIDIM) against −0.72 / −0.56 / −0.92 / +0.12 % without it, M within 0.06 %.
    let all = run(&[
        "--low-speed",
        "0.01",
        "--fq",
        "120",
        "--low-speed-margin",
        "3",
    ]);
    for r in all["results"].as_array().unwrap() {
        let stribeck = r["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["code"].as_str().unwrap().starts_with("stribeck"));
        assert!(!stribeck, "{}", r["warnings"]);
        within(r, 0.01);
    }
}
