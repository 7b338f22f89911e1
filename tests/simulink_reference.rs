//! The EMPS benchmark's own simulation (its Simulink model, run by the benchmark's
//! `Simulation_EMPS.m` with M = 95.1089, Fv = 203.5034, Fc = 20.3935, OF = −3.1648; the
//! copy in `emps_trapezoid_simulink_reference.csv`, README.txt of the EMPS folder): data
//! the program did not make, whose model is known exactly. Its force satisfies
//! F = M q̈ + Fv q̇ + Fc sgn q̇ + OF to 5e-15 N.
//!
//! Two facts of that run, found by fitting its controller output (docs/validation.md):
//! - its controller is the EMPS PD law with the two-step velocity and a one-sample output
//!   delay (the Simulink unit delay), on its own time step tec = 0.99998396 ms;
//! - it reads the recorded reference `qg` by time, interpolated at its own instants, so
//!   the reference of the run is `qg` resampled at `ts_s` (on the sample index it is
//!   0.8 V rms from the law; resampled, 3e-12 V).
//!
//! Ignored by default (they need the EMPS files); CI runs them.

mod common;

use common::{emps_file, max_rel_diff};
use idim::model::{Friction, Model};
use idim::simulation::{Controller, Integration, Measurement, simulate_closed_loop};

/// The parameters of the run (M, Fv, Fc, OF).
const TRUTH: [f64; 4] = [95.1089, 203.5034, 20.3935, -3.1648];
const GTAU: f64 = 35.15065188248547;

/// The Simulink run: its instants, position and force, and the reference it read.
struct SimulinkRun {
    t: Vec<f64>,
    q: Vec<f64>,
    force: Vec<f64>,
    qg: Vec<f64>,
}

fn columns(name: &str, wanted: &[usize]) -> Vec<Vec<f64>> {
    let path = emps_file(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut out = vec![Vec::new(); wanted.len()];
    for line in text.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        for (column, &j) in out.iter_mut().zip(wanted) {
            column.push(fields[j].parse::<f64>().unwrap());
        }
    }
    out
}

/// Linear interpolation of (x, y) at `at` (x increasing; clamped at the ends).
fn interpolate(x: &[f64], y: &[f64], at: f64) -> f64 {
    let k = x.partition_point(|&v| v <= at);
    if k == 0 {
        return y[0];
    }
    if k == x.len() {
        return y[x.len() - 1];
    }
    let a = (at - x[k - 1]) / (x[k] - x[k - 1]);
    y[k - 1] + a * (y[k] - y[k - 1])
}

fn simulink_run() -> SimulinkRun {
    let run = columns("emps_trapezoid_simulink_reference.csv", &[0, 1, 4]);
    let recorded = columns("emps_trapezoid.csv", &[0, 2]);
    let qg = run[0]
        .iter()
        .map(|&t| interpolate(&recorded[0], &recorded[1], t))
        .collect();
    SimulinkRun {
        t: run[0].clone(),
        q: run[1].clone(),
        force: run[2].clone(),
        qg,
    }
}

/// The run as a data file: t, qm, qg, vir with the file's gains.
fn write_data(run: &SimulinkRun, dir: &std::path::Path) -> String {
    let mut text = format!("# gtau = {GTAU:?}\n# kp = 160.18\n# kv = 243.45\nt,qm,qg,vir\n");
    for k in 0..run.t.len() {
        text.push_str(&format!(
            "{:?},{:?},{:?},{:?}\n",
            run.t[k],
            run.q[k],
            run.qg[k],
            run.force[k] / GTAU
        ));
    }
    let path = dir.join("simulink_run.csv");
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn report(args: &[&str]) -> serde_json::Value {
    let mut all = args.to_vec();
    all.extend(["--format", "json"]);
    common::idim_json(&all)
}

fn codes(result: &serde_json::Value) -> Vec<String> {
    result["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["code"].as_str().unwrap().to_string())
        .collect()
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_simulator_replays_the_benchmarks_simulink_run() {
    let run = simulink_run();
    let ts = (run.t[run.t.len() - 1] - run.t[0]) / (run.t.len() - 1) as f64;
    let controller = Controller {
        kp: 160.18,
        kv: 243.45,
        gtau: GTAU,
        delay: 1,
        ..Controller::EMPS
    };
    let model = Model::classic(Friction::Symmetric, true).unwrap();
    let sim = simulate_closed_loop(
        &run.qg,
        ts,
        &controller,
        &model,
        &TRUTH,
        &Integration::exact(1.0),
        &Measurement {
            start: Some((0.0, 0.0)),
            ..Measurement::default()
        },
    )
    .unwrap();
    let position = max_rel_diff(&sim.q, &run.q);
    let force: Vec<f64> = sim.nu.iter().map(|v| v * GTAU).collect();
    let force_error = max_rel_diff(&force, &run.force);
    // Measured 2026-12-22: 4.4e-7 of the largest position (0.1 µm) and 1.2e-3 of the peak
    // force, the exact sticking plant against Simulink's own solver.
    assert!(
        position < 1e-5,
        "position: largest error {position} of the largest position"
    );
    assert!(
        force_error < 5e-3,
        "force: largest error {force_error} of the peak force"
    );
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn every_method_recovers_the_simulink_runs_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let data = write_data(&simulink_run(), dir.path());
    let report = report(&[
        "identify",
        &data,
        "--method",
        "every",
        "--offset",
        "--controller",
        "pd(velocity = two-step, delay = 1)",
    ]);
    // Warnings that say the model, the controller or a method is wrong: the truth
    // contradicts every one of them here.
    let contradicted = [
        "model_error",
        "aiv_iv_disagree",
        "residual_ratio",
        "implausible",
        "not_excited",
        "position_periodic",
        "offset_missing",
        "controller_misfit",
        "cap_reached",
        "diverged",
    ];
    for result in report["results"].as_array().unwrap() {
        let method = result["method"].as_str().unwrap();
        for (name, truth) in ["M", "Fv", "Fc", "offset"].iter().zip(TRUTH) {
            let value = result["parameters"][name]["value"].as_f64().unwrap();
            // Measured 2026-12-22: within 0.17 % (DIDIM's offset); LS 0.10 %.
            assert!(
                ((value - truth) / truth).abs() < 5e-3,
                "{method} {name} = {value} (truth {truth})"
            );
        }
        let fired = codes(result);
        assert!(
            !fired.iter().any(|c| contradicted.contains(&c.as_str())),
            "{method}: {fired:?}"
        );
    }
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_defaults_name_the_simulink_runs_delay_and_offset() {
    let dir = tempfile::tempdir().unwrap();
    let data = write_data(&simulink_run(), dir.path());
    let report = report(&["identify", &data, "--method", "every"]);
    for result in report["results"].as_array().unwrap() {
        let method = result["method"].as_str().unwrap();
        let warnings = result["warnings"].as_array().unwrap();
        let says = |code: &str| {
            warnings
                .iter()
                .find(|w| w["code"] == code)
                .map(|w| w["message"].as_str().unwrap().to_string())
        };
        let offset =
            says("offset_missing").unwrap_or_else(|| panic!("{method}: no offset_missing"));
        // The offset it would fit, on the default model's residual: −3.13 N against −3.16.
        assert!(
            offset.contains("-3.1") && offset.contains("--offset"),
            "{method}: {offset}"
        );
        if method != "ls" {
            let delay = says("controller_misfit")
                .unwrap_or_else(|| panic!("{method}: no controller_misfit"));
            assert!(delay.contains("--delay 1"), "{method}: {delay}");
        }
    }
}
