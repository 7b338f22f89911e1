//! Tests on the public EMPS benchmark files. They need the files, so they are ignored by
//! default; CI runs them with `IDIM_EMPS_DIR=../shared/emps` and `--include-ignored`, and
//! there a missing file fails the test.

mod common;

use common::emps;
use idim::identify::identify;
use idim::model::Friction;
use idim::result::{Method, MethodResult};
use idim::settings::{Preset, RawSettings};
use idim::simulation::{Controller, Integration, Measurement, simulate_closed_loop};
use idim::synthetic::relative_error_pct;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn one(results: &[MethodResult], m: Method) -> &MethodResult {
    results.iter().find(|r| r.method == m).unwrap()
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn benchmark_preset_reproduces_the_published_ls_estimates() {
    let data = emps("DATA_EMPS.mat");
    let raw = RawSettings {
        preset: Some(Preset::Benchmark),
        ..Default::default()
    };
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    assert!(settings.model().has_offset() && settings.fq() == 100.0 && settings.nd() == 10);
    let id = identify(&data, &settings, &[Method::Ls]).unwrap();
    let ls = &id.results[0];
    // Published (Script_IDIM_LS.m): value, std.
    let published = [
        (95.10893506, 0.10848),
        (203.50343887, 1.14603),
        (20.39345275, 0.10123),
        (-3.16480729, 0.04437),
    ];
    for (j, (value, std)) in published.iter().enumerate() {
        // idim matches to 8 digits; the issue asks for 4 significant digits.
        assert!(
            rel(ls.estimate.theta[j], *value) < 1e-6,
            "{} = {} (published {value})",
            ls.names[j],
            ls.estimate.theta[j]
        );
        assert!(
            rel(ls.estimate.std[j], *std) < 0.02,
            "σ {} = {} (published {std})",
            ls.names[j],
            ls.estimate.std[j]
        );
    }
    assert!(
        (ls.estimate.idim_rel_error_pct - 4.0834).abs() < 5e-4,
        "{}",
        ls.estimate.idim_rel_error_pct
    );
    assert!(
        (ls.estimate.condition_number - 25.988).abs() < 5e-3,
        "{}",
        ls.estimate.condition_number
    );
    assert_eq!(ls.estimate.samples_used, 2480);
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn benchmark_preset_with_asymmetric_friction_reproduces_the_published_estimates() {
    let data = emps("DATA_EMPS.mat");
    let raw = RawSettings {
        preset: Some(Preset::Benchmark),
        friction: Some(Friction::Asymmetric),
        ..Default::default()
    };
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    assert!(
        !settings.model().has_offset(),
        "the preset leaves the offset out for asymmetric friction"
    );
    let id = identify(&data, &settings, &[Method::Ls]).unwrap();
    let ls = &id.results[0];
    assert_eq!(ls.names, ["M", "Fv+", "Fc+", "Fv-", "Fc-"]);
    let published = [95.1540, 166.7061, 20.1440, 240.4236, 20.6277];
    for (j, value) in published.iter().enumerate() {
        assert!(
            rel(ls.estimate.theta[j], *value) < 5e-5,
            "{} = {} (published {value})",
            ls.names[j],
            ls.estimate.theta[j]
        );
    }
    assert!(
        (ls.estimate.idim_rel_error_pct - 3.1117).abs() < 5e-4,
        "{}",
        ls.estimate.idim_rel_error_pct
    );
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn replaying_the_reference_reproduces_the_measured_position() {
    let data = emps("DATA_EMPS.mat");
    let model = idim::model::Model::classic(Friction::Symmetric, true).unwrap();
    let controller = Controller {
        kp: data.scalars.kp.unwrap(),
        kv: data.scalars.kv.unwrap(),
        gtau: data.scalars.gtau.unwrap(),
        ..Controller::EMPS
    };
    let theta = [95.1089, 203.5034, 20.3935, -3.1648];
    let start = idim::simulation::measured_start(&data.qm, data.ts);
    for eps in [0.0, 1e-4] {
        let run = simulate_closed_loop(
            &data.qg,
            data.ts,
            &controller,
            &model,
            &theta,
            &Integration {
                substeps: 10,
                coulomb_eps: eps,
                ..Integration::default()
            },
            &Measurement {
                start,
                ..Measurement::default()
            },
        )
        .unwrap();
        let err = relative_error_pct(&data.qm, &run.q);
        // The benchmark's own simulation documents 0.013752 %; replay on the sample index from
        // the recorded initial state does ten times better (measured 0.0011 %; the project's
        // reference implementation 0.0012 %, docs/method.md §12).
        assert!(
            err < 0.013752 / 4.0,
            "ε {eps}: position relative error {err} %"
        );
    }
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_papers_aiv_on_real_data_runs_and_warns() {
    let data = emps("DATA_EMPS.mat");
    // The paper's method: noise model every iteration, forward slopes, every row.
    let raw = RawSettings {
        offset: Some(true),
        noise_model: Some(idim::estimation::NoiseSchedule::Every),
        alignment: Some(idim::smoothing::SlopeAlignment::Forward),
        low_speed: Some(0.0),
        ..Default::default()
    };
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    let id = identify(&data, &settings, &Method::ALL).unwrap();
    let aiv = one(&id.results, Method::Aiv);
    let codes: Vec<&str> = aiv.warnings.iter().map(|w| w.code).collect();
    assert!(codes.contains(&"ar_dc_gain"), "{codes:?}");
    assert!(codes.contains(&"residual_ratio"), "{codes:?}");
    // Mass stays right; friction is implausible (docs/method.md, "What the real data showed", item 5).
    let iv = one(&id.results, Method::Iv);
    assert!(rel(aiv.estimate.theta[0], iv.estimate.theta[0]) < 0.02);
    assert!(aiv.estimate.theta[1] > 1.3 * iv.estimate.theta[1]);
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn csv_and_mat_copies_give_the_same_estimates() {
    let mat = emps("DATA_EMPS.mat");
    let mut csv = emps("emps_trapezoid.csv");
    assert_eq!(mat.qm, csv.qm);
    assert_eq!(mat.vir, csv.vir);
    csv.scalars = mat.scalars; // the CSV copy has no scalars
    let raw = RawSettings {
        preset: Some(Preset::Benchmark),
        ..Default::default()
    };
    let s = raw.validate(mat.sample_rate(), &mat.scalars).unwrap();
    let a = identify(&mat, &s, &[Method::Ls]).unwrap();
    let b = identify(&csv, &s, &[Method::Ls]).unwrap();
    assert_eq!(a.results[0].estimate.theta, b.results[0].estimate.theta);
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn cross_test_on_the_pulse_data_matches_the_published_relative_error() {
    let train = emps("DATA_EMPS.mat");
    let test = emps("DATA_EMPS_PULSES.mat");
    assert!(test.pulses.is_some());
    let raw = RawSettings {
        preset: Some(Preset::Benchmark),
        ..Default::default()
    };
    let settings = raw.validate(train.sample_rate(), &train.scalars).unwrap();
    let v = idim::validate::cross_validate(&train, &test, &settings, &[Method::Ls]).unwrap();
    let ls = &v.results[0];
    // Published: 5.9824 %; the issue asks for 3 significant digits.
    assert!(
        (ls.idim_rel_error_pct - 5.9824).abs() < 5e-3,
        "{}",
        ls.idim_rel_error_pct
    );
    assert!(
        ls.position_rel_error_pct < 1.0,
        "{}",
        ls.position_rel_error_pct
    );
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn requantising_the_real_position_shows_the_papers_poor_filter_effect() {
    let data = emps("DATA_EMPS.mat");
    let raw = RawSettings {
        preset: Some(Preset::Poor),
        offset: Some(true),
        encoder_step: Some(5e-6),
        ..Default::default()
    };
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    let id = identify(&data, &settings, &Method::ALL).unwrap();
    let (ls, iv, aiv) = (
        one(&id.results, Method::Ls),
        one(&id.results, Method::Iv),
        one(&id.results, Method::Aiv),
    );
    assert!(
        ls.estimate.theta[0] < 80.0,
        "LS mass {}",
        ls.estimate.theta[0]
    );
    assert!(
        rel(iv.estimate.theta[0], 95.4) < 0.015,
        "IV mass {}",
        iv.estimate.theta[0]
    );
    assert!(aiv.estimate.rel_std_pct[0] < 0.5 * iv.estimate.rel_std_pct[0]);
}

/// IV and AIV identified on DATA_EMPS with asymmetric friction and IRW derivatives for
/// both (the same derivatives and alignment), cross-tested on DATA_EMPS_PULSES.
fn asymmetric_iv_aiv_cross_test(
    alignment: Option<idim::smoothing::SlopeAlignment>,
) -> (
    idim::settings::Settings,
    Vec<idim::validate::MethodValidation>,
) {
    let train = emps("DATA_EMPS.mat");
    let test = emps("DATA_EMPS_PULSES.mat");
    let raw = RawSettings {
        friction: Some(Friction::Asymmetric),
        derivatives: Some(idim::settings::DerivativeSource::Irwsm),
        alignment,
        ..Default::default()
    };
    let settings = raw.validate(train.sample_rate(), &train.scalars).unwrap();
    let v = idim::validate::cross_validate(&train, &test, &settings, &[Method::Iv, Method::Aiv])
        .unwrap();
    assert_eq!(
        (
            v.results[0].identified.method,
            v.results[1].identified.method
        ),
        (Method::Iv, Method::Aiv)
    );
    (settings, v.results)
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn default_aiv_on_real_data_agrees_with_iv_and_cross_tests_better_than_the_benchmark() {
    // The defaults (noise model once, ZOH slopes, low-speed cut).
    let (settings, results) = asymmetric_iv_aiv_cross_test(None);
    assert_eq!(settings.alignment(), idim::smoothing::SlopeAlignment::Zoh);
    let (iv, aiv) = (&results[0], &results[1]);
    let (ti, ta) = (
        &iv.identified.estimate.theta,
        &aiv.identified.estimate.theta,
    );
    // Issue 8: AIV within 1 % (M) and 5 % (friction) of IV on the same derivatives.
    assert!(rel(ta[0], ti[0]) < 0.01, "M: AIV {} IV {}", ta[0], ti[0]);
    for j in 1..5 {
        assert!(
            rel(ta[j], ti[j]) < 0.05,
            "{}: AIV {} IV {}",
            aiv.identified.names[j],
            ta[j],
            ti[j]
        );
    }
    assert!(
        aiv.idim_rel_error_pct <= 5.9824,
        "AIV cross-test {} %",
        aiv.idim_rel_error_pct
    );
    assert!(
        iv.idim_rel_error_pct <= 5.9824,
        "IV cross-test {} %",
        iv.idim_rel_error_pct
    );
}

/// On DATA_EMPS the defaults' AIV is far from IV on the same derivatives: the default table
/// and JSON carry `aiv_iv_disagree` and a verdict to report IV; so does the paper's variant.
#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_cross_check_flags_aiv_on_real_data_with_the_defaults() {
    let data = emps("DATA_EMPS.mat");
    for raw in [
        RawSettings::default(),
        RawSettings {
            noise_model: Some(idim::estimation::NoiseSchedule::Every),
            alignment: Some(idim::smoothing::SlopeAlignment::Forward),
            ..Default::default()
        },
    ] {
        let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
        let id = identify(&data, &settings, &Method::ALL).unwrap();
        let aiv = one(&id.results, Method::Aiv);
        assert!(
            aiv.warnings.iter().any(|w| w.code == "aiv_iv_disagree"),
            "{:?}",
            aiv.warnings
        );
        let v = idim::warnings::verdict(&id.results).unwrap();
        assert!(!v.agree() && v.report() == Some(Method::Iv), "{v:?}");
        let json: serde_json::Value =
            serde_json::from_str(&idim::report::identify::json(&id)).unwrap();
        assert!(json["verdict"].as_str().unwrap().contains("report IV"));
        assert!(json["results"][2]["iv_cross_check"]["theta"].is_array());
    }
}

/// The declared EMPS law (two-step velocity, no delay) explains the recorded controller
/// output of both files best, with the misfits tests/reference/controller_fit.py computes
/// apart from idim (the pulses file's extra input subtracted), and no warning fires.
#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_declared_controller_fits_the_recorded_output() {
    use idim::controller_fit::VelocityEstimate::{OneStep, TwoStep};
    let reference = [
        (
            "DATA_EMPS.mat",
            [
                (TwoStep, 0, 0.0036549596467261064),
                (TwoStep, 1, 0.05441412838292924),
                (OneStep, 0, 0.050175454995563744),
                (OneStep, 2, 0.11664099898379617),
            ],
        ),
        (
            "DATA_EMPS_PULSES.mat",
            [
                (TwoStep, 0, 0.051459606319433894),
                (TwoStep, 2, 0.2129207249103679),
                (OneStep, 0, 0.07628216566830558),
                (OneStep, 1, 0.11228132768459961),
            ],
        ),
    ];
    for (name, figures) in reference {
        let data = emps(name);
        let settings = RawSettings::default()
            .validate(data.sample_rate(), &data.scalars)
            .unwrap();
        let id = identify(&data, &settings, &Method::ALL).unwrap();
        let fit = id.data.controller_fit.as_ref().expect("a fit");
        assert_eq!(fit.best, fit.declared, "{name}");
        for (velocity, delay, misfit) in figures {
            let c = fit
                .candidates
                .iter()
                .find(|c| c.velocity == velocity && c.delay == delay)
                .unwrap();
            assert!(rel(c.rms_misfit, misfit) < 1e-9, "{name} {c:?} vs {misfit}");
        }
        let codes: Vec<&str> = id
            .results
            .iter()
            .flat_map(|r| r.warnings.iter().map(|w| w.code))
            .collect();
        assert!(!codes.contains(&"controller_misfit"), "{name}: {codes:?}");
    }
}

/// A replay of the pulses experiment keeps its extra input: `simulate --reference
/// DATA_EMPS_PULSES.mat` writes the `pulses_N` column, so the record's controller output
/// is the declared law plus the pulses, as on the bench (the column was lost, and every
/// identification of such a file said that no law fits its controller output).
#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn a_simulated_pulse_experiment_keeps_its_pulses() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("pulses.csv");
    let pulses = common::emps_file("DATA_EMPS_PULSES.mat");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .args(["simulate", "--noise", "emps", "--reference"])
        .arg(&pulses)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let data = idim::dataset::Dataset::load(&out).unwrap();
    let recorded = emps("DATA_EMPS_PULSES.mat");
    assert_eq!(
        data.pulses, recorded.pulses,
        "the pulses are written as read"
    );
    let settings = RawSettings::default()
        .validate(data.sample_rate(), &data.scalars)
        .unwrap();
    let id = identify(&data, &settings, &[Method::Iv]).unwrap();
    let codes: Vec<&str> = id.results[0].warnings.iter().map(|w| w.code).collect();
    assert!(!codes.contains(&"controller_misfit"), "{codes:?}");
}
