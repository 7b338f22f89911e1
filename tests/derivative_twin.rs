//! The noise-free twin's bias (`derivative_bias` in the JSON, the `derivative_bias`
//! warning): what a method's own derivatives do to its estimate on this record.
//!
//! On a noise-free record of idim's own simulator the twin is that record simulated again at
//! the estimate instead of the truth, so the twin's bias must be the estimate's error itself
//! (to the change of the bias between the two parameter vectors, a second-order term). That
//! is a closed-form check of the twin: it holds for IV and AIV, in the good and the poor
//! preset, and for the zoh and centred alignments, whose biases differ by a factor of ten.

mod common;

const TRUTH: [f64; 3] = [95.1089, 203.5034, 20.3935];

fn report(data: &str, flags: &[&str]) -> serde_json::Value {
    let mut args = vec!["identify", data, "--method", "all", "--format", "json"];
    args.extend_from_slice(flags);
    common::idim_json(&args)
}

/// The trapezoid simulated by idim without noise (exact position, no disturbance), in `dir`.
fn noise_free_record(dir: &std::path::Path) -> String {
    let data = dir.join("none.csv").to_str().unwrap().to_string();
    common::idim_ok(&[
        "simulate",
        "--out",
        &data,
        "--trajectory",
        "trapezoid",
        "--noise",
        "none",
        "--seed",
        "1",
    ]);
    data
}

#[test]
fn on_a_noise_free_record_the_twins_bias_is_the_estimates_error() {
    let dir = tempfile::tempdir().unwrap();
    let data = noise_free_record(dir.path());
    let data = data.as_str();
    for flags in [&[][..], &["--preset", "poor"], &["--alignment", "centred"]] {
        let json = report(data, flags);
        for r in json["results"].as_array().unwrap() {
            let method = r["method"].as_str().unwrap();
            let bias = &r["derivative_bias"];
            if method == "ls" {
                assert!(bias.is_null(), "LS has no twin");
                continue;
            }
            let bias = common::floats(bias);
            let errors: Vec<f64> = ["M", "Fv", "Fc"]
                .iter()
                .zip(TRUTH)
                .map(|(name, t)| r["parameters"][name]["value"].as_f64().unwrap() - t)
                .collect();
            // The twin is simulated at the estimate, not the truth: the bias there differs
            // by about the bias times the estimate's relative error (centred: 0.9 % on Fv);
            // and an iteration stops within its tolerance of its fixed point (1e-6).
            let relative = errors
                .iter()
                .zip(TRUTH)
                .map(|(e, t)| (e / t).abs())
                .fold(0.0, f64::max);
            for (j, name) in ["M", "Fv", "Fc"].iter().enumerate() {
                let error = errors[j];
                assert!(
                    (bias[j] - error).abs()
                        <= (0.01 + 3.0 * relative) * error.abs() + 1e-6 * TRUTH[j],
                    "{method} {flags:?} {name}: error {error:e}, twin {:e}",
                    bias[j]
                );
            }
        }
    }
}

/// The warning names the parameters past their σ with the bias in % and in σ, and the
/// verdict then reports IV; with the defaults on the same trajectory and the paper's noise
/// (the embedded data) nothing is said.
#[test]
fn a_bias_beyond_the_sigma_is_named_and_aiv_is_not_reported() {
    let dir = tempfile::tempdir().unwrap();
    let data = noise_free_record(dir.path());
    let data = data.as_str();
    let json = report(data, &["--preset", "poor"]);
    let aiv = json["results"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == "aiv")
        .unwrap();
    let message = aiv["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["code"] == "derivative_bias")
        .expect("AIV is biased beyond its σ here")["message"]
        .as_str()
        .unwrap()
        .to_string();
    assert!(
        message.contains("M +") && message.contains(" σ)"),
        "{message}"
    );
    let verdict = json["verdict"].as_str().unwrap();
    assert!(
        verdict.contains("AIV is biased beyond its σ by its own derivatives")
            && verdict.contains("report IV"),
        "{verdict}"
    );
    let embedded = common::repo_file("data/emps_synthetic.csv");
    let json = report(embedded.to_str().unwrap(), &[]);
    for r in json["results"].as_array().unwrap() {
        let codes: Vec<&str> = r["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["code"].as_str().unwrap())
            .collect();
        assert!(!codes.contains(&"derivative_bias"), "{codes:?}");
    }
}
