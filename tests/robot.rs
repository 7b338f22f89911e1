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

/// A URDF the dynamics cannot represent is refused with the element named.
#[test]
fn unsupported_urdf_names_the_element() {
    use idim::robot::urdf::chain_from_urdf_text;
    let link = |name: &str| format!(r#"<link name="{name}"/>"#);
    let joint = |name: &str, kind: &str, parent: &str, child: &str, extra: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>{extra}</joint>"#
        )
    };
    let robot = |body: String| format!(r#"<robot name="r">{body}</robot>"#);
    let cases = [
        (
            robot(link("a") + &link("b") + &joint("free", "floating", "a", "b", "")),
            "joint `free` is floating",
        ),
        (
            robot(
                link("a")
                    + &link("b")
                    + &link("c")
                    + &joint("j1", "revolute", "a", "b", "")
                    + &joint("j2", "revolute", "b", "c", r#"<mimic joint="j1"/>"#),
            ),
            "joint `j2` mimics `j1`",
        ),
        (
            robot(
                link("a")
                    + &link("b")
                    + &link("c")
                    + &joint("j1", "revolute", "a", "b", "")
                    + &joint("j2", "revolute", "a", "c", "")
                    + &joint("j3", "revolute", "b", "c", ""),
            ),
            "link `c` is the child of joints `j2` and `j3`",
        ),
        (
            robot(link("a") + &joint("j1", "revolute", "a", "ghost", "")),
            "joint `j1` names link `ghost`",
        ),
        (
            robot(link("a") + &link("b") + &link("c") + &joint("j1", "revolute", "a", "b", "")),
            "2 links have no parent joint (a, c)",
        ),
        (
            robot(link("a") + &link("b") + &joint("j1", "fixed", "a", "b", "")),
            "no moving joint",
        ),
        (
            "<robot name=\"r\"><link name=\"a\">".to_string(),
            "not a URDF document",
        ),
    ];
    for (text, expected) in cases {
        let error = chain_from_urdf_text(&text, Vector3::zeros()).expect_err(expected);
        assert!(
            error.contains(expected),
            "expected «{expected}», got «{error}»"
        );
    }
}

/// Issue 34: what no robot has was accepted: origins, rpy, centres of mass and limits of NaN
/// or inf, an inertia with a negative principal moment, names given twice or empty, a joint
/// name a data column cannot hold, a loop of links cut off from the root (its joints silently
/// dropped), and chains so large that the work asked for gigabytes.
#[test]
fn urdf_numbers_names_and_sizes_no_robot_has_are_refused() {
    use idim::robot::urdf::chain_from_urdf_text;
    let link = |name: &str| format!(r#"<link name="{name}"/>"#);
    let body = |name: &str, origin: &str, inertia: &str| {
        format!(
            r#"<link name="{name}"><inertial><origin {origin}/><mass value="1"/><inertia {inertia}/></inertial></link>"#
        )
    };
    let unit = r#"ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1""#;
    let joint = |name: &str, parent: &str, child: &str, extra: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>{extra}</joint>"#
        )
    };
    let robot = |body: String| format!(r#"<robot name="r">{body}</robot>"#);
    let two = |extra: &str| robot(link("a") + &link("b") + &joint("j1", "a", "b", extra));
    let serial = |n: usize| {
        let links: String = (0..=n).map(|k| link(&format!("l{k}"))).collect();
        let joints: String = (0..n)
            .map(|k| {
                joint(
                    &format!("j{k}"),
                    &format!("l{k}"),
                    &format!("l{}", k + 1),
                    "",
                )
            })
            .collect();
        robot(links + &joints)
    };
    let cases = [
        (
            two(r#"<origin xyz="NaN 0 0"/>"#),
            "joint `j1`: its origin xyz must be finite",
        ),
        (
            two(r#"<origin rpy="0 inf 0"/>"#),
            "joint `j1`: its origin rpy must be finite",
        ),
        (
            two(r#"<limit lower="NaN" upper="1" effort="1" velocity="1"/>"#),
            "joint `j1`: its limit must be finite",
        ),
        (
            robot(link("a") + &body("b", r#"xyz="0 NaN 0""#, unit) + &joint("j1", "a", "b", "")),
            "link `b`: the inertial's origin, mass and inertia must be finite",
        ),
        (
            robot(
                link("a")
                    + &body(
                        "b",
                        r#"xyz="0 0 0""#,
                        r#"ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1""#,
                    )
                    + &joint("j1", "a", "b", ""),
            ),
            "link `b`: its inertia has a negative principal moment",
        ),
        (
            robot(
                link("a")
                    + &link("b")
                    + &link("c")
                    + &joint("j1", "a", "b", "")
                    + &joint("j1", "b", "c", ""),
            ),
            "joint `j1` is defined twice",
        ),
        (
            robot(link("a") + &link("a") + &link("b") + &joint("j1", "a", "b", "")),
            "link `a` is defined twice",
        ),
        (
            robot(link("a") + &link("b") + &joint("", "a", "b", "")),
            "a joint has an empty name",
        ),
        (
            robot(link("a") + &link("b") + &joint("elbow,x", "a", "b", "")),
            "joint `elbow,x`: its name holds ','",
        ),
        (
            robot(
                link("a")
                    + &link("b")
                    + &link("c")
                    + &link("d")
                    + &joint("j1", "a", "b", "")
                    + &joint("j2", "c", "d", "")
                    + &joint("j3", "d", "c", ""),
            ),
            "joints j2, j3 are not reached from the root link",
        ),
        (serial(17), "17 moving joints: more than the 16"),
        (serial(1001), "links and joints: more than the 2000"),
    ];
    for (text, expected) in cases {
        let error = chain_from_urdf_text(&text, Vector3::zeros()).expect_err(expected);
        assert!(
            error.contains(expected),
            "expected «{expected}», got «{error}»"
        );
    }
    assert_eq!(
        chain_from_urdf_text(&serial(16), Vector3::zeros())
            .unwrap()
            .joints
            .len(),
        16
    );
}

/// A missing file is an I/O error that names it.
#[test]
fn missing_urdf_names_the_file() {
    let error = read_chain("no/such/robot.urdf".as_ref(), Vector3::zeros()).unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with("no/such/robot.urdf: cannot read the file"),
        "{error}"
    );
}

/// A description in a fresh folder beside a copy of the planar arm's URDF.
fn description_with(toml: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo_file("data/robots/planar_2r.urdf"),
        dir.path().join("planar_2r.urdf"),
    )
    .unwrap();
    let path = dir.path().join("robot.toml");
    std::fs::write(&path, toml).unwrap();
    (dir, path)
}

/// The description's keys reach the model: defaults for every joint, a joint's own keys
/// over them, and the terms' columns named per joint with a revolute joint's units.
#[test]
fn description_sets_each_joints_terms_and_gains() {
    use idim::robot::RobotDescription;
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    assert_eq!(robot.joints[0].kp, Some(40.0));
    assert_eq!(robot.joints[1].gtau, Some(6.0));
    assert_eq!(robot.joints[1].umax, Some(10.0), "from [defaults]");
    let names = robot.model.parameter_names();
    assert_eq!(
        &names[10..13],
        ["Ia.shoulder", "Fv.shoulder", "Fc.shoulder"]
    );
    assert_eq!(
        &robot.model.parameter_units()[10..13],
        ["kg·m²", "N·m/(rad/s)", "N·m"]
    );
    let (_dir, path) = description_with(
        "urdf = \"planar_2r.urdf\"\n[defaults]\nterms = \"viscous\"\n[joints.elbow]\nterms = \"coulomb(directions = 2) + offset\"\n",
    );
    let robot = RobotDescription::load(&path).unwrap();
    let names = robot.model.parameter_names();
    assert_eq!(names.len(), 10 + 1 + 10 + 3);
    assert_eq!(&names[21..], ["Fc+.elbow", "Fc-.elbow", "offset.elbow"]);
    assert_eq!(
        robot.model.chain.gravity,
        Vector3::new(0.0, 0.0, -9.81),
        "the default gravity"
    );
}

/// Bad descriptions are errors that name the file, the line or the key, and what was expected.
#[test]
fn bad_description_names_the_key() {
    use idim::robot::RobotDescription;
    let cases = [
        ("[defaults]\nkp = 1\n", "missing field `urdf`"),
        (
            "urdf = \"planar_2r.urdf\"\n[defaults]\nkpp = 3\n",
            "line 3, column 1: unknown field `kpp`",
        ),
        (
            "urdf = \"planar_2r.urdf\"\ngravity = [0, \"x\", 1]\n",
            "line 2, column 15",
        ),
        (
            "urdf = \"planar_2r.urdf\"\n[joints.wrist]\nkp = 1\n",
            "has no moving joint `wrist`; its moving joints are shoulder, elbow",
        ),
        (
            "urdf = \"planar_2r.urdf\"\n[defaults]\nterms = \"inertia + viscous\"\n",
            "joint `shoulder`, terms: `inertia` is the axis's moving mass",
        ),
        (
            "urdf = \"planar_2r.urdf\"\n[joints.elbow]\nterms = \"viscous + wobble\"\n",
            "joint `elbow`, terms: term 2 (`wobble`): unknown term",
        ),
        (
            "urdf = \"planar_2r.urdf\"\n[joints.elbow]\ncontroller = \"pd(velocity = psychic)\"\n",
            "joint `elbow`, controller:",
        ),
        (
            "urdf = \"planar_2r.urdf\"\n[joints.elbow]\nkv = -2\n",
            "joint `elbow`, kv: expected a positive number, found -2",
        ),
        (
            "urdf = \"missing.urdf\"\n",
            "missing.urdf: cannot read the file",
        ),
    ];
    for (toml, expected) in cases {
        let (_dir, path) = description_with(toml);
        let error = RobotDescription::load(&path).unwrap_err().to_string();
        assert!(
            error.contains(expected),
            "expected «{expected}» in «{error}»"
        );
        if !expected.starts_with("missing.urdf") {
            assert!(
                error.starts_with(&path.display().to_string()),
                "names the file: {error}"
            );
        }
    }
}

/// The base parameters of the planar arm with its joint terms: the classic regrouping
/// (Khalil & Dombre): the elbow's mass onto the shoulder's first moment and inertia, the
/// shoulder's rotor inertia onto its link's Iyy; 11 of 26.
#[test]
fn planar_arm_base_parameters_are_the_classic_regrouping() {
    use idim::robot::RobotDescription;
    let robot = RobotDescription::load(&repo_file("data/robots/planar_2r.toml")).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    assert_eq!(base.rank(), 11);
    let iyy = base
        .parameters
        .iter()
        .find(|p| p.name == "IyyR.shoulder")
        .expect("IyyR.shoulder");
    let text = base.definition_text(iyy);
    assert!(
        text.starts_with("Iyy.shoulder + 0.202500·m.elbow + 1·Ia.shoulder"),
        "{text}"
    );
    let values = base.values(&robot.model.urdf_parameters());
    let k = base
        .parameters
        .iter()
        .position(|p| p.name == "mxR.shoulder")
        .unwrap();
    let chain = &robot.model.chain;
    let expected = chain.joints[0].body.first_moment.x + 0.45 * chain.joints[1].body.mass;
    assert!(
        (values[k] - expected).abs() < 1e-12,
        "{} against {expected}",
        values[k]
    );
}

/// A URDF that writes π/2 rounded (`1.57079632679`, as the TX40's does) has as many base
/// parameters as the exact one: the column that exact perpendicular axes make a
/// combination of others is independent only by rounding (1e-12 of the largest), which
/// numpy's default rank tolerance took for a base parameter (53 on the TX40 for 52).
#[test]
fn a_rounded_right_angle_makes_no_base_parameter() {
    let dir = tempfile::tempdir().unwrap();
    let base_of = |angle: &str| {
        let link = |name: &str, m: f64| {
            format!(
                "<link name=\"{name}\"><inertial><origin xyz=\"0.05 0.01 0.02\"/><mass value=\"{m}\"/>\
                 <inertia ixx=\"0.02\" ixy=\"0.001\" ixz=\"0.002\" iyy=\"0.03\" iyz=\"0.001\" izz=\"0.04\"/></inertial></link>"
            )
        };
        let joint = |name: &str, parent: &str, child: &str, origin: &str| {
            format!(
                "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{child}\"/>\
                 <origin {origin}/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"3\"/></joint>"
            )
        };
        let urdf = format!(
            "<robot name=\"mdh\"><link name=\"base\"/>{}{}{}{}{}{}</robot>",
            joint("j1", "base", "l1", "xyz=\"0 0 0.3\" rpy=\"0 0 0\""),
            link("l1", 4.0),
            joint(
                "j2",
                "l1",
                "l2",
                &format!("xyz=\"0 0 0\" rpy=\"-{angle} 0 0\"")
            ),
            link("l2", 3.0),
            joint(
                "j3",
                "l2",
                "l3",
                &format!("xyz=\"0.225 0 0\" rpy=\"0 0 {angle}\"")
            ),
            link("l3", 2.0),
        );
        let name = format!("mdh_{}.urdf", angle.len());
        std::fs::write(dir.path().join(&name), urdf).unwrap();
        let toml = dir.path().join(format!("mdh_{}.toml", angle.len()));
        std::fs::write(
            &toml,
            format!("urdf = \"{name}\"\n[defaults]\nterms = \"armature + viscous + coulomb\"\n"),
        )
        .unwrap();
        let robot = idim::robot::RobotDescription::load(&toml).unwrap();
        BaseParameters::of_model(&robot.model, 60, 1)
    };
    let exact = base_of("1.5707963267948966");
    let rounded = base_of("1.57079632679");
    // The same number (the column pivoting may pick other representatives of the same
    // combinations: IxxR for IyyR, IaR for IzzR, as ties break by rounding).
    assert_eq!(rounded.rank(), exact.rank());
    assert!(
        rounded.largest_left_out < 1e-10 && rounded.smallest_kept > 1e-4,
        "the gap: kept down to {:e}, left out up to {:e}",
        rounded.smallest_kept,
        rounded.largest_left_out
    );
}

#[test]
fn the_rank_tolerance_is_the_square_root_of_epsilon() {
    assert_eq!(
        idim::robot::base_parameters::RANK_TOLERANCE,
        f64::EPSILON.sqrt()
    );
}
