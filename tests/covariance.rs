//! The lag-window covariance (`--covariance lag-window`): σ that hold where the paper's
//! white-residual σ do not, checked against the spread of a Monte Carlo.
//!
//! With the `real` noise (fine encoder, AR(1) force disturbance, pole 0.95) LS's and IV's
//! white-residual σ are about half the estimates' spread (ratio 0.50–0.54 over 200 runs);
//! the lag-window σ come within [0.75, 1.33] of it, as the issues ask of AIV's.

mod common;

use idim::estimation::CovarianceForm;
use idim::method::Method;
use idim::montecarlo::summarise;
use idim::settings::{Preset, RawSettings};
use idim::synthetic::NoisePreset;

fn setting(name: &str, covariance: CovarianceForm) -> (String, RawSettings) {
    (
        name.into(),
        RawSettings {
            preset: Some(Preset::Good),
            covariance: Some(covariance),
            ..Default::default()
        },
    )
}

#[test]
fn lag_window_sigmas_hold_where_white_ones_are_half_the_spread() {
    let config = common::classic_monte_carlo(
        NoisePreset::Real.into(),
        vec![
            setting("white", CovarianceForm::White),
            setting("lag-window", CovarianceForm::LagWindow),
        ],
        vec![Method::Ls, Method::Iv],
    );
    let records = config.run(1, 100, 2, &|_| {}).unwrap();
    let summary = summarise(&config, &records).unwrap();
    for result in &summary.results {
        assert_eq!(
            result.failed.count, 0,
            "{} {:?}",
            result.setting, result.method
        );
        for (name, p) in &result.parameters {
            let what = format!(
                "{} {:?} {name}: ratio {:.2}",
                result.setting, result.method, p.ratio
            );
            match result.setting.as_str() {
                "white" => assert!(p.ratio < 0.65, "{what}"),
                _ => assert!((0.75..=1.33).contains(&p.ratio), "{what}"),
            }
            // The form changes the σ, never the estimate.
            let other = summary
                .results
                .iter()
                .find(|o| o.method == result.method && o.setting != result.setting)
                .unwrap();
            assert_eq!(p.mean, other.parameters[name].mean, "{what}");
        }
    }
}
