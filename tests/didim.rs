//! DIDIM, the closed-loop output-error method: within 2 % of the truth in the paper-noise
//! and `real`-noise Monte Carlos, with the good and the poor settings (docs/validation.md).

use idim::method::Method;
use idim::model::{Friction, Model};
use idim::montecarlo::{McConfig, summarise};
use idim::settings::{Preset, RawSettings};
use idim::simulation::{Controller, Integration};
use idim::synthetic::NoisePreset;

fn monte_carlo(noise: NoisePreset) {
    let raw = |p| RawSettings {
        preset: Some(p),
        ..Default::default()
    };
    let config = McConfig {
        noise: noise.noise(),
        plant: Integration::default(),
        model: Model::classic(Friction::Symmetric, false).unwrap(),
        truth: vec![95.1089, 203.5034, 20.3935],
        controller: Controller::EMPS,
        trajectory: Default::default(),
        laps: idim::synthetic::DEFAULT_LAPS,
        settings: vec![
            ("good".into(), raw(Preset::Good)),
            ("poor".into(), raw(Preset::Poor)),
        ],
        methods: vec![Method::Didim],
    };
    let records = config.run(1, 100, 0, &|_| {}).unwrap();
    let summary = summarise(&config, &records).unwrap();
    assert_eq!(summary.results.len(), 2, "good and poor");
    for m in &summary.results {
        assert_eq!(m.method, Method::Didim);
        assert_eq!(m.failed.count, 0, "{}: {:?}", m.setting, m.failed);
        for (name, p) in &m.parameters {
            assert!(
                p.bias_pct.abs() < 2.0,
                "{noise:?} {}: {name} bias {:.2} %",
                m.setting,
                p.bias_pct
            );
        }
    }
}

#[test]
fn didim_is_within_two_percent_under_the_paper_noise() {
    monte_carlo(NoisePreset::Paper);
}

#[test]
fn didim_is_within_two_percent_under_the_real_noise() {
    monte_carlo(NoisePreset::Real);
}

/// The spectral radius at `theta` of the linearised map of DIDIM's paper step,
/// G = −(ZᵀZ)⁻¹Zᵀ(J − Z) on the rows solved on, Z the simulated regressor and J the
/// simulated force's sensitivity: the paper's iteration settles on a fixed point only
/// where this is below 1.
fn paper_step_gain(data: &idim::dataset::Dataset, raw: RawSettings, theta: &[f64]) -> f64 {
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    let problem = idim::identify::Problem::new(data, &settings, &[Method::Didim]).unwrap();
    let reg = problem.regression_of(Method::Didim);
    let z = reg.simulator.instruments(theta).unwrap().z;
    let force = idim::estimation::simulated_force(&z, theta);
    let j = idim::estimation::force_sensitivity(&reg.simulator, theta, &force).unwrap();
    let rows: Vec<usize> = match reg.kept_mask() {
        Some(kept) => (0..kept.len()).filter(|&i| kept[i]).collect(),
        None => (0..z.nrows()).collect(),
    };
    let (z, j) = (z.select_rows(rows.iter()), j.select_rows(rows.iter()));
    let normal = (z.transpose() * &z).cholesky().unwrap();
    let g = -normal.solve(&(z.transpose() * (j - &z)));
    g.complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// `model` simulated at `truth` on the trapezoid (the `emps` noise, seed 3) and the paper
/// step's gain there.
fn paper_step_gain_on(model: &str, truth: &str) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("term.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .args([
            "simulate",
            "--trajectory",
            "trapezoid",
            "--model",
            model,
            "--params",
            truth,
        ])
        .args([
            "--noise",
            "emps",
            "--seed",
            "3",
            "--out",
            path.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    let data = idim::dataset::Dataset::load(&path).unwrap();
    let raw = RawSettings {
        model: Some(idim::model::Terms(idim::model::parse_terms(model).unwrap())),
        ..Default::default()
    };
    let theta: Vec<f64> = truth.split(',').map(|v| v.parse().unwrap()).collect();
    paper_step_gain(&data, raw, &theta)
}

/// Why DIDIM's paper step (the simulated regressor as its Jacobian) leaves the truth on a
/// two-harmonic 2.5 mm ripple, and the full Gauss–Newton step does not: the linearised
/// paper iteration at the truth contracts on the classic model and on one harmonic, and
/// expands on two (docs/model.md; measured 0.14, 0.34 and 1.06 on 2026-12-22).
#[test]
fn the_paper_step_contracts_on_the_classic_model_and_not_on_a_short_ripple() {
    let data = idim::embedded::default_dataset().unwrap();
    let classic = paper_step_gain(&data, RawSettings::default(), &[95.1089, 203.5034, 20.3935]);
    let ripple = "inertia + viscous + coulomb + ripple(period = 2.5e-3";
    let one = paper_step_gain_on(&format!("{ripple})"), "95.1089,203.5034,20.3935,4,-2");
    let two = paper_step_gain_on(
        &format!("{ripple}, harmonics = 2)"),
        "95.1089,203.5034,20.3935,4,-2,3,2",
    );
    assert!(classic < 0.5, "classic model: gain {classic}");
    assert!(one < 1.0, "one harmonic: gain {one}");
    assert!(two > 1.0, "two harmonics: gain {two}");
}
