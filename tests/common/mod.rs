//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use idim::dataset::Dataset;

/// Environment variable naming the folder with the EMPS benchmark files.
pub const EMPS_DIR_VAR: &str = "IDIM_EMPS_DIR";

/// Path of an EMPS benchmark file. Tests that call this are `#[ignore]`d by default; when
/// they run, a missing variable or file is a failure, never a skip.
pub fn emps_file(name: &str) -> PathBuf {
    let dir = std::env::var(EMPS_DIR_VAR).unwrap_or_else(|_| {
        panic!("{EMPS_DIR_VAR} is not set: point it at the folder with the EMPS benchmark files (e.g. ../shared/emps)")
    });
    let path = PathBuf::from(dir).join(name);
    assert!(
        path.is_file(),
        "EMPS benchmark file {} is missing",
        path.display()
    );
    std::fs::canonicalize(&path).expect("an existing file has a canonical path")
}

/// Loads an EMPS benchmark file.
pub fn emps(name: &str) -> Dataset {
    Dataset::load(&emps_file(name)).expect("the EMPS file loads")
}

/// The reference vectors made by tests/reference/make_vectors.py.
pub fn vectors() -> serde_json::Value {
    serde_json::from_str(include_str!("../reference/vectors.json")).expect("vectors.json parses")
}

/// A JSON array of numbers as a vector.
pub fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// The deterministic test signal of make_vectors.py.
pub fn test_signal(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let kf = k as f64;
            (0.01 * kf).sin() + 0.3 * (0.37 * kf).sin() + 0.1 * ((7919 * k) % 101) as f64 / 101.0
        })
        .collect()
}

/// Largest |a − b| relative to the largest |b|.
pub fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "lengths differ");
    let scale = b
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
        / scale
}

/// Named tolerances of the tests (relative unless the test says otherwise).
pub mod tol {
    /// The same arithmetic in another order or form (a closed form against a loop, a
    /// transfer function against its sections): rounding only.
    pub const ROUNDING: f64 = 1e-12;
    /// Against the reference vectors of scipy and statsmodels: another implementation of
    /// the same formula, printed with 17 digits.
    pub const REFERENCE: f64 = 1e-9;
    /// A discretisation against the exact answer it approximates (RK4 sub-steps, slopes of a
    /// smoother on a polynomial).
    pub const DISCRETISATION: f64 = 1e-6;
}

/// Runs the `idim` binary with `args`; its standard output (the run must succeed, else the
/// test fails with its standard error).
pub fn idim_ok(args: &[&str]) -> String {
    idim_ok_in(std::path::Path::new("."), args)
}

/// [`idim_ok`] of a command that writes a JSON report (`--format json`), parsed.
pub fn idim_json(args: &[&str]) -> serde_json::Value {
    let out = idim_ok(args);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("idim {args:?}: not JSON ({e}): {out}"))
}

/// [`idim_ok`] run in the folder `dir` (relative paths in `args` are from there).
pub fn idim_ok_in(dir: &std::path::Path, args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("idim runs");
    assert!(
        out.status.success(),
        "idim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8")
}

/// Runs idim in `dir`, which must fail; its standard error.
pub fn idim_fails(dir: &std::path::Path, args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("idim runs");
    assert!(!out.status.success(), "idim {args:?} succeeded");
    String::from_utf8(out.stderr).expect("UTF-8")
}

/// The columns of an idim CSV (comment lines skipped), by name.
pub fn read_csv(path: &std::path::Path) -> Vec<(String, Vec<f64>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let names: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for line in lines {
        for (c, field) in columns.iter_mut().zip(line.split(',')) {
            c.push(field.parse().unwrap());
        }
    }
    names.into_iter().zip(columns).collect()
}

pub fn column<'a>(table: &'a [(String, Vec<f64>)], name: &str) -> &'a [f64] {
    &table.iter().find(|(n, _)| n == name).unwrap().1
}

/// Environment variable naming the folder with the robots' URDFs (`../shared/robots`).
pub const ROBOTS_DIR_VAR: &str = "IDIM_ROBOTS_DIR";

/// Path of a URDF in the shared robots folder. Tests that call this are `#[ignore]`d by
/// default; when they run, a missing variable or file is a failure, never a skip.
pub fn shared_robot(name: &str) -> PathBuf {
    let dir = std::env::var(ROBOTS_DIR_VAR).unwrap_or_else(|_| {
        panic!("{ROBOTS_DIR_VAR} is not set: point it at the folder with the robots' URDFs (e.g. ../shared/robots)")
    });
    let path = PathBuf::from(dir).join(name);
    assert!(path.is_file(), "robot file {} is missing", path.display());
    // Absolute: a description written in a temporary folder names it (the variable may be
    // given relative to the package, as `../shared/robots`).
    std::fs::canonicalize(&path).expect("an existing file has a canonical path")
}

/// A UR5 description written in `dir` (the URDF from the shared robots folder): every joint
/// armature + viscous + coulomb (Ia 0.05, Fv 0.5, Fc 1.0), the arm's gains kp 50, kv 10,
/// gτ 20, ±10, and the wrists' kv 1, gτ 10 (with the arm's, a wrist's sampled loop rings).
/// The independent experiments of `tests/reference/independent_robot.py` use the same.
pub fn ur5_description_file(dir: &std::path::Path) -> PathBuf {
    let path = dir.join("ur5.toml");
    let urdf = shared_robot("ur5_robot.urdf");
    let wrist = "kv = 1.0\ngtau = 10.0\n";
    std::fs::write(
        &path,
        format!(
            "urdf = {:?}\n[defaults]\nterms = \"armature + viscous + coulomb\"\nkp = 50.0\nkv = 10.0\ngtau = 20.0\numax = 10.0\n\
             values = {{ Ia = 0.05, Fv = 0.5, Fc = 1.0 }}\n[joints.wrist_1_joint]\n{wrist}[joints.wrist_2_joint]\n{wrist}[joints.wrist_3_joint]\n{wrist}",
            urdf.display().to_string()
        ),
    )
    .unwrap();
    path
}

/// Path of a file of this repository.
pub fn repo_file(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The planar arm's description with each `(from, to)` replaced once, written beside a copy
/// of its URDF in `dir`; panics when a `from` is not in the description.
pub fn planar_variant(dir: &std::path::Path, name: &str, edits: &[(&str, &str)]) -> PathBuf {
    std::fs::copy(
        repo_file("data/robots/planar_2r.urdf"),
        dir.join("planar_2r.urdf"),
    )
    .unwrap();
    let mut text = std::fs::read_to_string(repo_file("data/robots/planar_2r.toml")).unwrap();
    for (from, to) in edits {
        assert!(
            text.contains(from),
            "the planar description has no `{from}`"
        );
        text = text.replacen(from, to, 1);
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// A Monte Carlo of the classic model (M, Fv, Fc at the benchmark's published values) on
/// the trapezoid under the EMPS controller, one lap, with these noise, settings and methods.
pub fn classic_monte_carlo(
    noise: idim::synthetic::Noise,
    settings: Vec<(String, idim::settings::RawSettings)>,
    methods: Vec<idim::method::Method>,
) -> idim::montecarlo::McConfig {
    idim::montecarlo::McConfig {
        noise,
        plant: Default::default(),
        model: idim::model::Model::classic(idim::model::Friction::Symmetric, false).unwrap(),
        truth: vec![95.1089, 203.5034, 20.3935],
        controller: idim::simulation::Controller::EMPS,
        trajectory: Default::default(),
        laps: 1,
        settings,
        methods,
    }
}

/// `seconds` of the default Fourier excitation of `robot`'s chain at the default step.
pub fn robot_reference(robot: &idim::robot::RobotDescription, seconds: f64) -> Vec<Vec<f64>> {
    let ts = idim::robot::simulate::Stepping::default().ts;
    idim::robot::excitation::fourier_reference(
        &robot.model.chain,
        &idim::robot::excitation::FourierExcitation::default(),
        ts,
        (seconds / ts) as usize,
    )
}

/// `seconds` of `robot`'s closed loop on [`robot_reference`] under the robot issues' noise
/// (a fine encoder, an AR(1) torque disturbance), seed `seed`.
pub fn robot_experiment(
    robot: &idim::robot::RobotDescription,
    seconds: f64,
    seed: u64,
) -> idim::robot::data::RobotData {
    idim::robot::simulate::simulate_experiment(
        robot,
        robot_reference(robot, seconds),
        idim::robot::simulate::Stepping::default(),
        &"encoder=5e-8,ar1=0.2@0.95".parse().unwrap(),
        seed,
        format!("{seconds} s, seed {seed}"),
    )
    .unwrap()
}
