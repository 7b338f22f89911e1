//! Issue 8: the exact, sticking plant; the estimators on data of a plant law their
//! instruments do not share (exact Coulomb with sticking, the real encoder, a coloured force
//! disturbance); and the regime matrix.

use idim::identify::identify;
use idim::model::{Friction, Model};
use idim::montecarlo::{McConfig, summarise};
use idim::result::Method;
use idim::settings::{Preset, RawSettings};
use idim::simulation::{Controller, Integration, Measurement, simulate_closed_loop};
use idim::synthetic::{Experiment, NoisePreset, trapezoid_reference};

/// The hidden-style truth of issue 8: M, Fv, Fc, offset.
const TRUTH: [f64; 4] = [120.0, 260.0, 27.5, -2.0];

fn model() -> Model {
    Model::classic(Friction::Symmetric, true).unwrap()
}

/// A loop that applies only `extra` volts (kp = kv = 0: no feedback).
fn open_loop(n: usize, extra: f64, start: (f64, f64), static_ratio: f64) -> Vec<(f64, f64)> {
    let controller = Controller {
        kp: 0.0,
        kv: 0.0,
        ..Controller::EMPS
    };
    let volts = vec![extra; n];
    let out = simulate_closed_loop(
        &vec![0.0; n],
        1e-3,
        &controller,
        &model(),
        &TRUTH,
        &Integration::exact(static_ratio),
        &Measurement {
            extra_volts: Some(&volts),
            start: Some(start),
            ..Measurement::default()
        },
    )
    .unwrap();
    out.q.iter().copied().zip(out.qd.iter().copied()).collect()
}

#[test]
fn a_stick_phase_holds_while_the_force_is_within_the_static_friction() {
    let gtau = Controller::EMPS.gtau;
    // Net force (applied − offset) at 1.3·Fc, static friction 1.5·Fc: it holds.
    let volts = (1.3 * TRUTH[2] + TRUTH[3]) / gtau;
    let held = open_loop(500, volts, (0.1, 0.0), 1.5);
    assert!(
        held.iter().all(|&(q, v)| q == 0.1 && v == 0.0),
        "moved: {:?}",
        held.iter().find(|s| s.0 != 0.1)
    );
    // At 1.6·Fc it breaks away in the force's direction, and the Coulomb (not the static)
    // friction acts once it slides: v' = (F − OF − Fc − Fv v)/M.
    let volts = (1.6 * TRUTH[2] + TRUTH[3]) / gtau;
    let moving = open_loop(3, volts, (0.1, 0.0), 1.5);
    let net = 1.6 * TRUTH[2] - TRUTH[2];
    let (lambda, c) = (-TRUTH[1] / TRUTH[0], net / TRUTH[0]);
    let v1 = -c / lambda * (1.0 - (lambda * 1e-3).exp());
    assert!(moving[1].1 > 0.0);
    assert!(
        (moving[1].1 - v1).abs() < 1e-12 * v1.abs().max(1.0),
        "{} {v1}",
        moving[1].1
    );
}

#[test]
fn a_reversal_comes_at_the_time_of_the_closed_form_and_then_the_axis_sticks() {
    // No applied force but the offset's balance: from 0.01 m/s the axis slows under
    // viscous and Coulomb friction, v(t) = (v0 + Fc/Fv)·e^{−Fv t/M} − Fc/Fv, and stops at
    // t* = (M/Fv)·ln(1 + Fv v0/Fc); with no force left it stays stopped.
    let (m, fv, fc) = (TRUTH[0], TRUTH[1], TRUTH[2]);
    let v0 = 0.01;
    let volts = TRUTH[3] / Controller::EMPS.gtau; // cancels the offset force
    let states = open_loop(200, volts, (0.0, v0), 1.0);
    let t_stop = m / fv * (1.0 + fv * v0 / fc).ln();
    let first_stopped = states.iter().position(|s| s.1 == 0.0).unwrap();
    assert_eq!(
        first_stopped,
        (t_stop / 1e-3).ceil() as usize,
        "t* = {t_stop}"
    );
    let q_stop = fc / fv * (-t_stop) + (v0 + fc / fv) * m / fv * (1.0 - (-fv * t_stop / m).exp());
    for s in &states[first_stopped..] {
        assert!((s.0 - q_stop).abs() < 1e-12, "{} {q_stop}", s.0);
        assert_eq!(s.1, 0.0);
    }
}

fn hidden_style(seed: u64) -> idim::dataset::Dataset {
    let e = Experiment {
        reference: trapezoid_reference(1e-3, 4),
        ts: 1e-3,
        controller: Controller::EMPS,
        model: model(),
        theta: TRUTH.to_vec(),
        noise: NoisePreset::Real.noise(),
        seed,
        integration: Integration::exact(1.0),
        extra_volts: None,
        start: None,
    };
    let run = e.run().unwrap();
    e.dataset(&run, "exact plant")
}

#[test]
fn aiv_and_iv_hold_on_the_exact_plant_with_the_real_encoder_and_a_coloured_disturbance() {
    for seed in [21, 22, 23] {
        let data = hidden_style(seed);
        for preset in [Preset::Good, Preset::Poor] {
            let raw = RawSettings {
                preset: Some(preset),
                offset: Some(true),
                ..Default::default()
            };
            let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
            let id = identify(&data, &settings, &Method::ALL).unwrap();
            for r in id.results.iter().filter(|r| r.method != Method::Ls) {
                for (j, &truth) in TRUTH.iter().enumerate().take(3) {
                    let value = r.estimate.theta[j];
                    let what = format!("seed {seed} {preset:?} {:?} {}", r.method, r.names[j]);
                    assert!(
                        ((value - truth) / truth).abs() < 0.02,
                        "{what}: {value} (truth {truth})"
                    );
                    if r.method == Method::Aiv {
                        let z = (value - truth) / r.estimate.std[j];
                        assert!(z.abs() < 3.0, "{what}: {z:.1} σ from the truth");
                    }
                }
            }
        }
    }
}

#[test]
fn a_hundred_run_monte_carlo_on_the_exact_plant_has_aiv_unbiased_with_right_sigmas() {
    let raw = |p| RawSettings {
        preset: Some(p),
        offset: Some(true),
        ..Default::default()
    };
    let config = McConfig {
        noise: NoisePreset::Real.noise(),
        plant: Integration::exact(1.0),
        model: model(),
        truth: TRUTH.to_vec(),
        controller: Controller::EMPS,
        trajectory: Default::default(),
        laps: idim::synthetic::DEFAULT_LAPS,
        settings: vec![
            ("good".into(), raw(Preset::Good)),
            ("poor".into(), raw(Preset::Poor)),
        ],
        methods: idim::method::Method::ALL.to_vec(),
    };
    let records = config.run(1, 100, 0, &|_| {}).unwrap();
    let summary = summarise(&config, &records).unwrap();
    for m in summary.results.iter().filter(|m| m.method == Method::Aiv) {
        assert_eq!(m.runs_used, 100, "{} failed: {:?}", m.setting, m.failed);
        for (name, p) in &m.parameters {
            assert!(
                p.bias_pct.abs() <= 1.0,
                "{} {name}: bias {} %",
                m.setting,
                p.bias_pct
            );
            assert!(
                (0.75..=1.33).contains(&p.ratio),
                "{} {name}: σ ratio {}",
                m.setting,
                p.ratio
            );
        }
    }
}

#[test]
fn the_regime_matrix_runs_every_regime_with_the_same_seeds() {
    let config = McConfig {
        noise: NoisePreset::None.noise(),
        plant: Integration::default(),
        model: Model::classic(Friction::Symmetric, false).unwrap(),
        truth: model().published_parameters()[..3].to_vec(),
        controller: Controller::EMPS,
        trajectory: Default::default(),
        laps: 1,
        settings: vec![("good".into(), RawSettings::default())],
        methods: idim::method::Method::ALL.to_vec(),
    };
    let matrix = idim::regimes::regime_matrix();
    let results = idim::regimes::run_regimes(&config, &matrix, 5, 2, 0, &|_, _| {}).unwrap();
    assert_eq!(results.len(), 8);
    for r in &results {
        assert_eq!(r.summary.runs, 2);
        assert_eq!(r.summary.first_seed, 5);
        assert_eq!(r.summary.settings.noise, r.regime.noise());
    }
    let table = idim::report::regimes::table(&results);
    assert!(
        table.contains("5e-8 ar1 exact") && table.contains("5e-6 none smooth"),
        "{table}"
    );
    assert_eq!(table.lines().count(), 3 + 8 * 3);
}
