//! The IV cross-check of AIV read off AIV's own IV stage is the IV run it replaces: the same
//! estimate, σ, iterations, stop and residual, bit for bit, on the embedded data, on both
//! EMPS files, and with settings whose AIV stops otherwise (an iteration cap inside the IV
//! stage, where the run is made again).

mod common;

use idim::dataset::Dataset;
use idim::identify::Problem;
use idim::method::Method;
use idim::settings::RawSettings;

/// The cross-check read off AIV's run against the one run on its own.
fn assert_read_equals_run(data: &Dataset, raw: RawSettings, what: &str) {
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    let problem = Problem::new(data, &settings, &Method::ALL).unwrap();
    let mut aiv = problem.stepper(Method::Aiv);
    aiv.run().unwrap();
    let read = problem
        .iv_cross_check_after(&Method::ALL, Some(&aiv))
        .unwrap();
    let run = problem.iv_cross_check(&Method::ALL).unwrap();
    assert!(run.is_some(), "{what}: a cross-check");
    let text = |c: &Option<idim::result::CrossCheck>| format!("{c:?}");
    assert_eq!(text(&read), text(&run), "{what}");
}

#[test]
fn the_cross_check_read_off_aiv_is_the_iv_run_on_the_embedded_data() {
    let data = idim::embedded::default_dataset().unwrap();
    assert_read_equals_run(&data, RawSettings::default(), "defaults");
    let capped = RawSettings {
        max_iter: Some(2),
        ..Default::default()
    };
    assert_read_equals_run(&data, capped, "max_iter 2");
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_cross_check_read_off_aiv_is_the_iv_run_on_the_emps_files() {
    for name in ["DATA_EMPS.mat", "DATA_EMPS_PULSES.mat"] {
        assert_read_equals_run(&common::emps(name), RawSettings::default(), name);
    }
}
