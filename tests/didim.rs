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
