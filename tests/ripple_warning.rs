//! The `position_periodic` warning, as a user meets it: on data with a screw ripple the
//! default model lacks, it fires and names the period; on data whose model is right it
//! stays silent, including the dwell trajectory whose filter transients recur at the same
//! positions every lap (they reached F = 40 on noise-free data before the direction check).

mod common;

use common::idim_ok as idim;

/// Simulates `model` at `params` on `trajectory` (a generated one, or a CSV to replay)
/// and returns the `position_periodic` warnings of identifying it with the default model.
fn ripple_warnings(trajectory: &[&str], model: &str, params: &str, noise: &str) -> Vec<String> {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("ripple.csv").display().to_string();
    let mut args = vec!["simulate", "--model", model, "--params", params];
    args.extend_from_slice(trajectory);
    args.extend_from_slice(&["--noise", noise, "--seed", "1", "--out", &data]);
    idim(&args);
    let report: serde_json::Value = serde_json::from_str(&idim(&[
        "identify", &data, "--method", "all", "--format", "json",
    ]))
    .unwrap();
    report["results"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r["warnings"].as_array().unwrap().clone())
        .filter(|w| w["code"] == "position_periodic")
        .map(|w| w["message"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn a_screw_ripple_the_model_lacks_is_named() {
    let warnings = ripple_warnings(
        &["--trajectory", "trapezoid"],
        "inertia + viscous + coulomb + ripple(period = 2.5e-3)",
        "95.1089,203.5034,20.3935,1.0,0.0",
        "real",
    );
    assert_eq!(warnings.len(), 3, "LS, IV and AIV: {warnings:?}");
    for w in &warnings {
        assert!(w.contains("a 2.50 mm position-periodic residual"), "{w}");
        assert!(w.contains("ripple(period = 2.5"), "{w}");
    }
}

#[test]
fn data_whose_model_is_right_raise_no_ripple_warning() {
    for noise in ["none", "real"] {
        let warnings = ripple_warnings(
            &["--trajectory", "trapezoid"],
            "inertia + viscous + coulomb",
            "95.1089,203.5034,20.3935",
            noise,
        );
        assert!(warnings.is_empty(), "{noise}: {warnings:?}");
    }
}

/// Moves at five speeds, each followed by a 0.5 s dwell, out and back, three times
/// (benches/warning_precision.py's dwell reference).
fn dwell_reference(path: &std::path::Path) {
    let (ts, mut q) = (1e-3f64, 0.0);
    let mut text = String::from("t,qm,qg,vir\n");
    let mut k = 0usize;
    for _ in 0..3 {
        for v in [0.02, 0.05, 0.1, 0.15, 0.2] {
            for (speed, duration) in [(v, 0.4), (0.0, 0.5), (-v, 0.4), (0.0, 0.5)] {
                for _ in 0..(duration / ts).round() as usize {
                    let t = k as f64 * ts;
                    let vir = 0.1 * (k as f64 * 1e-3).sin();
                    text += &format!("{t:.6},{q:.9},{q:.9},{vir:.6}\n");
                    q += speed * ts;
                    k += 1;
                }
            }
        }
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn transients_that_recur_at_the_same_positions_are_not_a_ripple() {
    let dir = tempfile::tempdir().unwrap();
    let dwell = dir.path().join("dwell.csv");
    dwell_reference(&dwell);
    let dwell = dwell.display().to_string();
    for plant in ["smooth", "exact"] {
        let warnings = ripple_warnings(
            &["--reference", &dwell, "--plant-friction", plant],
            "inertia + viscous + coulomb",
            "150,300,35",
            "none",
        );
        assert!(warnings.is_empty(), "{plant}: {warnings:?}");
    }
}
