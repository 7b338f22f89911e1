//! The rigid-body dynamics and base parameters of `idim::robot` against pinocchio 4.1.0:
//! reference vectors made by `tests/reference/robot_dynamics.py` at seeded random states
//! of a 2-joint planar arm, a revolute–prismatic arm (this repository's `data/robots/`),
//! UR5 and the Franka Panda arm (`../shared/robots/`, found through `IDIM_ROBOTS_DIR`).

mod common;

use std::path::PathBuf;

use common::{floats, max_rel_diff, repo_file, shared_robot};
use idim::robot::base_parameters::{random_states, stacked_regressor};
use idim::robot::dynamics::{forward_dynamics, inverse_dynamics, mass_matrix, regressor};
use idim::robot::urdf::read_chain;
use idim::robot::{BaseParameters, Chain};
use nalgebra::{DMatrix, DVector, Vector3};
use serde_json::Value;

const RELATIVE: f64 = 1e-9;

fn reference() -> Value {
    serde_json::from_str(include_str!("reference/robot_dynamics.json"))
        .expect("the reference parses")
}

fn robot<'a>(reference: &'a Value, name: &str) -> &'a Value {
    reference["robots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"] == name)
        .unwrap_or_else(|| panic!("{name} is in the reference"))
}

fn urdf_path(record: &Value) -> PathBuf {
    let path = record["urdf"].as_str().unwrap();
    match path.strip_prefix("../shared/robots/") {
        Some(file) => shared_robot(file),
        None => repo_file(path),
    }
}

fn chain_of(record: &Value) -> Chain {
    let gravity = Vector3::from_column_slice(&floats(&reference()["gravity"]));
    read_chain(&urdf_path(record), gravity).expect("the URDF reads")
}

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(floats).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn assert_close(what: &str, found: &[f64], expected: &[f64]) {
    let diff = max_rel_diff(found, expected);
    assert!(
        diff < RELATIVE,
        "{what}: relative difference {diff:e}\nfound    {found:?}\nexpected {expected:?}"
    );
}

/// Every check of one robot against its reference record.
fn check_against_pinocchio(name: &str) {
    let reference = reference();
    let record = robot(&reference, name);
    let chain = chain_of(record);
    let joints: Vec<&str> = record["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    let ours: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(ours, joints, "{name}: the moving joints, in order");
    let standard: Vec<f64> = record["standard_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(floats)
        .collect();
    assert_close(
        &format!("{name}: standard parameters"),
        &chain.standard_parameters(),
        &standard,
    );
    for (k, state) in record["states"].as_array().unwrap().iter().enumerate() {
        check_state(&chain, &format!("{name} state {k}"), state);
    }
}

fn check_state(chain: &Chain, what: &str, state: &Value) {
    let (q, v, a) = (
        floats(&state["q"]),
        floats(&state["v"]),
        floats(&state["a"]),
    );
    let w = regressor(chain, &q, &v, &a);
    let expected_w = matrix(&state["regressor"]);
    assert_close(
        &format!("{what}: regressor"),
        w.as_slice(),
        expected_w.as_slice(),
    );
    let tau = inverse_dynamics(chain, &q, &v, &a);
    assert_close(
        &format!("{what}: inverse dynamics"),
        tau.as_slice(),
        &floats(&state["tau"]),
    );
    let from_regressor = &w * DVector::from_vec(chain.standard_parameters());
    assert_close(
        &format!("{what}: regressor · parameters"),
        from_regressor.as_slice(),
        &floats(&state["tau"]),
    );
    let m = mass_matrix(chain, &q);
    assert_close(
        &format!("{what}: inertia matrix"),
        m.as_slice(),
        matrix(&state["mass_matrix"]).as_slice(),
    );
    let ddq =
        forward_dynamics(chain, &q, &v, &floats(&state["tau_applied"])).expect("forward dynamics");
    assert_close(
        &format!("{what}: forward dynamics"),
        ddq.as_slice(),
        &floats(&state["ddq"]),
    );
}

/// The base parameters: pinocchio's rank, and at fresh states the base regressor times the
/// base parameters gives the efforts of the standard ones.
fn check_base_parameters(name: &str) {
    let reference = reference();
    let record = robot(&reference, name);
    let chain = chain_of(record);
    let base = BaseParameters::of_chain(&chain, 60, 7);
    assert_eq!(
        base.rank() as u64,
        record["base_rank"].as_u64().unwrap(),
        "{name}: rank against scipy's QR of pinocchio's regressor"
    );
    let standard = chain.standard_parameters();
    let values = DVector::from_vec(base.values(&standard));
    let fresh = stacked_regressor(&chain, &random_states(&chain, 40, 99));
    let full = &fresh * DVector::from_vec(standard);
    let reduced = base.base_regressor(&fresh) * values;
    let diff = max_rel_diff(reduced.as_slice(), full.as_slice());
    assert!(
        diff < 1e-10,
        "{name}: base regressor reproduces the efforts to {diff:e}"
    );
}

#[test]
fn planar_2r_matches_pinocchio() {
    check_against_pinocchio("planar_2r");
    check_base_parameters("planar_2r");
}

#[test]
fn revolute_prismatic_arm_matches_pinocchio() {
    check_against_pinocchio("rp_arm");
    check_base_parameters("rp_arm");
}

#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn ur5_matches_pinocchio() {
    check_against_pinocchio("ur5");
    check_base_parameters("ur5");
}

#[test]
#[ignore = "needs the robot URDFs of ../shared/robots (set IDIM_ROBOTS_DIR)"]
fn panda_matches_pinocchio() {
    check_against_pinocchio("panda");
    check_base_parameters("panda");
}
