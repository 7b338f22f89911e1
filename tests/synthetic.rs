//! The paper's pattern on synthetic data with known parameters (docs/method.md §12.3, T1–T5):
//! the embedded data set (`paper` noise, seed 1) and a second seed simulated here.

use idim::embedded::default_dataset;
use idim::identify::{Identification, identify};
use idim::model::{Friction, Model};
use idim::result::Method;
use idim::settings::{Preset, RawSettings};
use idim::simulation::{Controller, Integration};
use idim::synthetic::Experiment;
use idim::synthetic::{NoisePreset, trapezoid_reference};

const TRUTH: [f64; 3] = [95.1089, 203.5034, 20.3935];

fn run(data: &idim::dataset::Dataset, preset: Preset) -> Identification {
    let raw = RawSettings {
        preset: Some(preset),
        ..Default::default()
    };
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    identify(data, &settings, &Method::ALL).unwrap()
}

fn mass_error(id: &Identification, method: Method) -> f64 {
    let r = id.results.iter().find(|r| r.method == method).unwrap();
    (r.estimate.theta[0] - TRUTH[0]) / TRUTH[0]
}

fn second_seed() -> idim::dataset::Dataset {
    let e = Experiment {
        reference: trapezoid_reference(1e-3, 4),
        ts: 1e-3,
        controller: Controller::EMPS,
        model: Model::classic(Friction::Symmetric, false).unwrap(),
        theta: TRUTH.to_vec(),
        noise: NoisePreset::Paper.into(),
        seed: 2,
        integration: Integration::default(),
        extra_volts: None,
        start: None,
    };
    let out = e.run().unwrap();
    e.dataset(&out, "synthetic seed 2")
}

#[test]
fn good_setting_ls_and_iv_mass_within_one_percent() {
    for data in [default_dataset().unwrap(), second_seed()] {
        let id = run(&data, Preset::Good);
        for m in [Method::Ls, Method::Iv, Method::Aiv] {
            let e = mass_error(&id, m);
            assert!(
                e.abs() < 0.01,
                "{}: {m:?} mass error {:.3} %",
                data.source,
                100.0 * e
            );
        }
    }
}

#[test]
fn poor_setting_shows_the_pattern_of_table_2() {
    for data in [default_dataset().unwrap(), second_seed()] {
        let id = run(&data, Preset::Poor);
        assert_eq!(id.settings.nd(), 3);
        let ls = mass_error(&id, Method::Ls);
        assert!(
            ls < -0.10,
            "{}: LS mass error {:.1} % is not clearly biased low",
            data.source,
            100.0 * ls
        );
        let iv = mass_error(&id, Method::Iv);
        assert!(
            iv.abs() < 0.015,
            "{}: IV mass error {:.2} %",
            data.source,
            100.0 * iv
        );
        let aiv = mass_error(&id, Method::Aiv);
        assert!(
            aiv.abs() < 0.01,
            "{}: AIV mass error {:.2} %",
            data.source,
            100.0 * aiv
        );
        let by = |m: Method| id.results.iter().find(|r| r.method == m).unwrap();
        let (iv_r, aiv_r) = (by(Method::Iv), by(Method::Aiv));
        for j in 0..3 {
            assert!(
                aiv_r.estimate.rel_std_pct[j] < iv_r.estimate.rel_std_pct[j],
                "{}: AIV %σ of {} not below IV's",
                data.source,
                aiv_r.names[j]
            );
        }
        // T3.
        assert!(aiv_r.estimate.rel_std_pct[0] < 0.5 * iv_r.estimate.rel_std_pct[0]);
        assert!(aiv_r.estimate.whiteness.ljung_box.q < 0.5 * iv_r.estimate.whiteness.ljung_box.q);
    }
}

#[test]
fn iv_and_aiv_converge_within_fifteen_iterations() {
    let data = default_dataset().unwrap();
    for preset in [Preset::Good, Preset::Poor] {
        let id = run(&data, preset);
        for r in id.results.iter().filter(|r| r.method != Method::Ls) {
            assert_eq!(
                r.estimate.stop.stop_reason.name(),
                "converged",
                "{:?} {preset:?}",
                r.method
            );
            assert!(r.estimate.stop.iterations.unwrap() <= 15);
            assert!(r.history.last().unwrap().change < 1e-6);
        }
    }
}

#[test]
fn identification_is_deterministic() {
    let data = default_dataset().unwrap();
    let a = idim::report::identify::json(&run(&data, Preset::Good));
    let b = idim::report::identify::json(&run(&data, Preset::Good));
    assert_eq!(a, b);
}

/// The settings table's `affects` tells the truth: a setting that does not affect a method
/// leaves its result as it was (the interface relies on it to rerun AIV alone).
#[test]
fn a_setting_leaves_the_methods_it_does_not_affect_unchanged() {
    use idim::settings::{RawSettings, SETTINGS};
    let data = default_dataset().unwrap();
    let changed: &[(&str, &str)] = &[
        ("max_ar", "5"),
        ("noise_model", "every"),
        ("kp", "150"),
        ("kv", "230"),
        ("delay", "1"),
        ("controller", "pd(velocity = one-step)"),
        ("max_iter", "3"),
        ("theta0", "90,10,5"),
        ("didim_jacobian", "sensitivity"),
    ];
    let base = identify(
        &data,
        &RawSettings::default()
            .validate(data.sample_rate(), &data.scalars)
            .unwrap(),
        &Method::EVERY,
    )
    .unwrap();
    for spec in SETTINGS
        .iter()
        .filter(|s| s.affects.len() < Method::EVERY.len())
    {
        let (_, text) = changed
            .iter()
            .find(|(k, _)| *k == spec.key)
            .unwrap_or_else(|| panic!("no test value for `{}`", spec.key));
        let mut raw = RawSettings::default();
        (spec.set)(&mut raw, spec.read(text).unwrap());
        let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
        let id = identify(&data, &settings, &Method::EVERY).unwrap();
        for m in Method::EVERY.iter().filter(|m| !spec.affects.contains(m)) {
            let before = base.results.iter().find(|r| r.method == *m).unwrap();
            let after = id.results.iter().find(|r| r.method == *m).unwrap();
            assert_eq!(
                before.estimate.theta, after.estimate.theta,
                "{} moved {m:?}",
                spec.key
            );
            assert_eq!(
                before.estimate.std, after.estimate.std,
                "{} moved {m:?}",
                spec.key
            );
        }
    }
}

/// A recompute that reuses part of the old session (AIV alone after a max-AR turn; LS and
/// IV alone after an fq turn) reports what a session built from scratch reports, also when
/// the old session's methods had been stepped or reset.
#[test]
fn a_recompute_that_reuses_work_equals_one_from_scratch() {
    use idim::session::Session;
    use std::sync::Arc;
    let data = Arc::new(default_dataset().unwrap());
    let validate = |pairs: &[(&str, &str)]| {
        let mut raw = RawSettings::default();
        for (key, text) in pairs {
            let spec = idim::settings::SETTINGS
                .iter()
                .find(|s| s.key == *key)
                .unwrap();
            (spec.set)(&mut raw, spec.read(text).unwrap());
        }
        raw.validate(data.sample_rate(), &data.scalars).unwrap()
    };
    let json = |s: &Session| idim::report::identify::json(&s.identification());
    // From a session at its stop: an AR-cap change keeps AIV's IV stage.
    let stopped = Session::new(data.clone(), &validate(&[])).unwrap();
    for change in [
        vec![("max_ar", "5")],
        vec![("max_ar", "1")],
        vec![("max_ar", "30")],
        vec![("max_ar", "3"), ("noise_model", "every")],
    ] {
        let settings = validate(&change);
        let reused = stopped.recomputed(&settings).unwrap();
        let fresh = Session::new(data.clone(), &settings).unwrap();
        assert_eq!(json(&reused), json(&fresh), "{change:?}");
    }
    let mut old = Session::new(data.clone(), &validate(&[])).unwrap();
    old.reset(Method::Iv);
    old.reset(Method::Aiv);
    old.step(Method::Aiv).unwrap();
    for change in [
        vec![("fq", "65")],
        vec![("max_ar", "5")],
        vec![("fq", "65"), ("max_ar", "5")],
        vec![("kp", "150")],
    ] {
        let settings = validate(&change);
        let reused = old.recomputed(&settings).unwrap();
        let fresh = Session::new(data.clone(), &settings).unwrap();
        assert_eq!(json(&reused), json(&fresh), "{change:?}");
    }
}

/// The AIV–IV cross-check runs with the default settings (IV on Butterworth derivatives,
/// AIV on IRW ones): on data where both are right they agree, no warning, and the verdict
/// says to report AIV; the check used IV recomputed on AIV's derivatives.
#[test]
fn the_cross_check_runs_with_the_defaults_and_agrees_where_both_are_right() {
    let data = default_dataset().unwrap();
    let settings = RawSettings::default()
        .validate(data.sample_rate(), &data.scalars)
        .unwrap();
    let id = identify(&data, &settings, &Method::ALL).unwrap();
    let aiv = id.results.iter().find(|r| r.method == Method::Aiv).unwrap();
    let cross = aiv
        .iv_cross_check
        .as_ref()
        .expect("IV on AIV's derivatives ran");
    assert_eq!(cross.derivatives, idim::settings::DerivativeSource::Irwsm);
    assert!(
        aiv.warnings.iter().all(|w| w.code != "aiv_iv_disagree"),
        "{:?}",
        aiv.warnings
    );
    let v = idim::warnings::verdict(&id.results).expect("a verdict");
    assert!(v.agree() && v.report() == Some(Method::Aiv), "{v:?}");
    // With one derivative source for all, IV itself is the comparison: no second run.
    let same = RawSettings {
        derivatives: Some(idim::settings::DerivativeSource::Irwsm),
        ..Default::default()
    }
    .validate(data.sample_rate(), &data.scalars)
    .unwrap();
    let id = identify(&data, &same, &Method::ALL).unwrap();
    assert!(id.results[2].iv_cross_check.is_none());
    assert!(idim::warnings::verdict(&id.results).is_some());
}
