//! The closed-loop simulator: integration accuracy, saturation, delay, the reference.

use idim::model::{Friction, Model};
use idim::simulation::{Controller, Integration, Measurement, simulate_closed_loop};
use idim::synthetic::trapezoid_reference;

const THETA: [f64; 3] = [95.1089, 203.5034, 20.3935];

mod common;

use common::tol;

/// Agreement of two computations of the same arithmetic, V.
const EXACT: f64 = tol::ROUNDING;

fn run(
    reference: &[f64],
    integration: Integration,
    controller: Controller,
) -> idim::simulation::SimOutput {
    let model = Model::classic(Friction::Symmetric, false).unwrap();
    simulate_closed_loop(
        reference,
        1e-3,
        &controller,
        &model,
        &THETA,
        &integration,
        &Measurement::default(),
    )
    .unwrap()
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

#[test]
fn the_reference_is_four_laps_of_the_emps_trapezoid() {
    let r = trapezoid_reference(1e-3, 4);
    assert_eq!(r.len(), 25_024);
    let stroke = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!((stroke - 0.246).abs() < 0.005, "stroke {stroke}");
    assert!(
        r.last().unwrap().abs() < tol::REFERENCE,
        "ends at {}",
        r.last().unwrap()
    );
    assert_eq!(idim::warnings::reference_period(&r), Some(6256));
}

#[test]
fn halving_the_sub_step_changes_the_solution_by_little() {
    let r = trapezoid_reference(1e-3, 1);
    let a = run(
        &r,
        Integration {
            substeps: 10,
            coulomb_eps: 1e-4,
            ..Integration::default()
        },
        Controller::EMPS,
    );
    let b = run(
        &r,
        Integration {
            substeps: 20,
            coulomb_eps: 1e-4,
            ..Integration::default()
        },
        Controller::EMPS,
    );
    // docs/method.md §4.3: ≈ 4e-11, 2e-8, 4e-6 (max-relative).
    assert!(
        max_rel(&a.q, &b.q) < tol::DISCRETISATION,
        "q {}",
        max_rel(&a.q, &b.q)
    );
    assert!(
        max_rel(&a.qd, &b.qd) < tol::DISCRETISATION,
        "qd {}",
        max_rel(&a.qd, &b.qd)
    );
    assert!(
        max_rel(&a.qdd, &b.qdd) < 1e-4,
        "qdd {}",
        max_rel(&a.qdd, &b.qdd)
    );
}

#[test]
fn the_loop_tracks_the_reference_and_respects_the_saturation() {
    let r = trapezoid_reference(1e-3, 1);
    let out = run(&r, Integration::default(), Controller::EMPS);
    let err = r
        .iter()
        .zip(&out.q)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err < 2e-3, "tracking error {err} m");
    // A 1 m step saturates the drive.
    let mut step = vec![1.0; 500];
    step[0] = 0.0; // the plant starts at rest at the first reference sample
    let sat = run(&step, Integration::default(), Controller::EMPS);
    assert!(sat.nu.iter().all(|v| v.abs() <= 10.0 + 1e-12));
    assert!(
        sat.nu
            .iter()
            .any(|v| (v.abs() - 10.0).abs() < tol::ROUNDING)
    );
}

#[test]
fn a_controller_delay_shifts_the_applied_output_by_one_sample() {
    let r = trapezoid_reference(1e-3, 1);
    let delayed = run(
        &r,
        Integration::default(),
        Controller {
            delay: 1,
            ..Controller::EMPS
        },
    );
    assert_eq!(delayed.nu[0], 0.0);
    let direct = run(&r, Integration::default(), Controller::EMPS);
    // The output applied at k is the PD law of sample k (direct) or of k − 1 (delayed),
    // each computed from that run's own measured positions.
    let law = |out: &idim::simulation::SimOutput, k: usize| {
        let c = Controller::EMPS;
        let velocity = (out.qm[k] - out.qm[k - 2]) / 2e-3;
        (c.kv * (c.kp * (r[k] - out.qm[k]) - velocity)).clamp(-10.0, 10.0)
    };
    let (mut direct_off, mut delayed_off, mut delayed_as_direct) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 3..r.len() {
        direct_off = direct_off.max((direct.nu[k] - law(&direct, k)).abs());
        delayed_off = delayed_off.max((delayed.nu[k] - law(&delayed, k - 1)).abs());
        delayed_as_direct = delayed_as_direct.max((delayed.nu[k] - law(&delayed, k)).abs());
    }
    assert!(direct_off < EXACT, "direct: {direct_off}");
    assert!(delayed_off < EXACT, "delayed: {delayed_off}");
    // Ignoring the delay would make this zero: the output moves by volts within a sample.
    assert!(
        delayed_as_direct > 0.1,
        "the delay changed nothing: {delayed_as_direct}"
    );
}

#[test]
fn a_non_positive_mass_is_floored_for_the_simulation_only() {
    let r = trapezoid_reference(1e-3, 1);
    let model = Model::classic(Friction::Symmetric, false).unwrap();
    let out = simulate_closed_loop(
        &r,
        1e-3,
        &Controller::EMPS,
        &model,
        &[-5.0, 200.0, 20.0],
        &Integration::default(),
        &Measurement::default(),
    )
    .unwrap();
    assert!(out.mass_floored);
    assert!(out.q.iter().all(|v| v.is_finite()));
}

#[test]
fn the_embedded_data_set_is_reproduced_by_its_documented_command() {
    // data/README.md: idim simulate --out data/emps_synthetic.csv --trajectory trapezoid --noise paper --seed 1
    let e = idim::synthetic::Experiment {
        reference: trapezoid_reference(1e-3, 4),
        ts: 1e-3,
        controller: Controller::EMPS,
        model: Model::classic(Friction::Symmetric, false).unwrap(),
        theta: THETA.to_vec(),
        noise: idim::synthetic::NoisePreset::Paper.into(),
        seed: 1,
        integration: Integration::default(),
        extra_volts: None,
        start: None,
    };
    let run = e.run().unwrap();
    let command =
        "idim simulate --out data/emps_synthetic.csv --trajectory trapezoid --noise paper --seed 1";
    let csv = e.to_csv(&run, command, false);
    assert!(
        csv == include_str!("../data/emps_synthetic.csv"),
        "the simulator no longer reproduces data/emps_synthetic.csv"
    );
}
