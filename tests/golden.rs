//! Every batch output, byte for byte, against the files in `tests/golden/`.
//!
//! The axis's files were written by the binary before the settings redesign (issue 11), the
//! robots' (`robot_*`: the planar arm everywhere, UR5 with `IDIM_ROBOTS_DIR`) before the axis
//! and the robots become one system (issue 32), so this test proves that restructuring the
//! code changed no output. A change that is meant to change an
//! output rewrites the files with `IDIM_BLESS=1 cargo test --test golden -- --include-ignored`
//! and says why in its commit.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

/// One recorded invocation: the golden file's stem and the arguments.
struct Case {
    name: &'static str,
    args: &'static [&'static str],
}

/// Cases on the data set shipped in `data/` (run everywhere).
const EMBEDDED: &[Case] = &[
    Case {
        name: "identify_table",
        args: &["identify", "data/emps_synthetic.csv"],
    },
    Case {
        name: "identify_json",
        args: &["identify", "data/emps_synthetic.csv", "--format", "json"],
    },
    Case {
        name: "identify_poor_asym_json",
        args: &[
            "identify",
            "data/emps_synthetic.csv",
            "--preset",
            "poor",
            "--friction",
            "asymmetric",
            "--noise-model",
            "every",
            "--alignment",
            "forward",
            "--format",
            "json",
        ],
    },
    Case {
        name: "identify_custom_json",
        args: &[
            "identify",
            "data/emps_synthetic.csv",
            "--fq",
            "80",
            "--nd",
            "5",
            "--max-ar",
            "4",
            "--kp",
            "150",
            "--theta0",
            "90,10,5,0",
            "--offset",
            "--acf-lags",
            "30",
            "--requantise",
            "5e-6",
            "--format",
            "json",
        ],
    },
    Case {
        name: "identify_ls_table",
        args: &[
            "identify",
            "data/emps_synthetic.csv",
            "--method",
            "ls",
            "--derivatives",
            "irwsm",
        ],
    },
    Case {
        name: "validate_json",
        args: &[
            "validate",
            "data/emps_synthetic.csv",
            "--with",
            "data/emps_synthetic.csv",
            "--format",
            "json",
        ],
    },
    Case {
        name: "validate_table",
        args: &[
            "validate",
            "data/emps_synthetic.csv",
            "--with",
            "data/emps_synthetic.csv",
        ],
    },
    Case {
        name: "montecarlo_json",
        args: &["montecarlo", "--runs", "3", "--format", "json"],
    },
    Case {
        name: "montecarlo_table",
        args: &[
            "montecarlo",
            "--runs",
            "3",
            "--setting",
            "poor",
            "--noise",
            "white",
        ],
    },
    Case {
        name: "tui_script",
        args: &[
            "tui",
            "data/emps_synthetic.csv",
            "--script",
            "tests/golden/session.script",
            "--size",
            "100x30",
        ],
    },
];

/// Cases on the EMPS benchmark files (`$IDIM_EMPS_DIR`); `{emps}` stands for that folder.
const EMPS: &[Case] = &[
    Case {
        name: "emps_benchmark_json",
        args: &[
            "identify",
            "{emps}/DATA_EMPS.mat",
            "--preset",
            "benchmark",
            "--method",
            "ls",
            "--format",
            "json",
        ],
    },
    Case {
        name: "emps_identify_json",
        args: &[
            "identify",
            "{emps}/DATA_EMPS.mat",
            "--friction",
            "asymmetric",
            "--format",
            "json",
        ],
    },
    Case {
        name: "emps_identify_table",
        args: &["identify", "{emps}/DATA_EMPS.mat"],
    },
    Case {
        name: "emps_validate_json",
        args: &[
            "validate",
            "{emps}/DATA_EMPS.mat",
            "--with",
            "{emps}/DATA_EMPS_PULSES.mat",
            "--preset",
            "benchmark",
            "--format",
            "json",
        ],
    },
    Case {
        name: "emps_validate_table",
        args: &[
            "validate",
            "{emps}/DATA_EMPS.mat",
            "--with",
            "{emps}/DATA_EMPS_PULSES.mat",
        ],
    },
];

/// Robot cases on the planar arm and its data from the independent simulator, both in
/// `data/robots/` (run everywhere), recorded before the axis and the robots became one
/// system (issue 32).
const PLANAR: &[Case] = &[
    Case {
        name: "robot_planar_describe",
        args: &["robot", "describe", "--robot", "data/robots/planar_2r.toml"],
    },
    Case {
        name: "robot_planar_identify_table",
        args: &[
            "identify",
            "data/robots/independent/planar_train.mat",
            "--robot",
            "data/robots/planar_2r.toml",
            "--method",
            "every",
        ],
    },
    Case {
        name: "robot_planar_identify_json",
        args: &[
            "identify",
            "data/robots/independent/planar_train.mat",
            "--robot",
            "data/robots/planar_2r.toml",
            "--method",
            "every",
            "--format",
            "json",
        ],
    },
    Case {
        name: "robot_planar_validate_table",
        args: &[
            "validate",
            "data/robots/independent/planar_train.mat",
            "--with",
            "data/robots/independent/planar_validation.mat",
            "--robot",
            "data/robots/planar_2r.toml",
        ],
    },
    Case {
        name: "robot_planar_validate_json",
        args: &[
            "validate",
            "data/robots/independent/planar_train.mat",
            "--with",
            "data/robots/independent/planar_validation.mat",
            "--robot",
            "data/robots/planar_2r.toml",
            "--format",
            "json",
        ],
    },
    Case {
        name: "robot_planar_montecarlo_table",
        args: &[
            "montecarlo",
            "--robot",
            "data/robots/planar_2r.toml",
            "--runs",
            "10",
        ],
    },
    Case {
        name: "robot_planar_tui_script",
        args: &[
            "tui",
            "data/robots/independent/planar_train.mat",
            "--robot",
            "data/robots/planar_2r.toml",
            "--script",
            "tests/golden/robot_session.script",
            "--size",
            "100x30",
        ],
    },
];

/// Robot cases on UR5 (`$IDIM_ROBOTS_DIR`) and its data from the independent simulator;
/// `{robot}` stands for the folder of its description (written by the test), `{shared}` for
/// the robots' folder.
const UR5: &[Case] = &[
    Case {
        name: "robot_ur5_describe",
        args: &["robot", "describe", "--robot", "{robot}/ur5.toml"],
    },
    Case {
        name: "robot_ur5_identify_table",
        args: &[
            "identify",
            "data/robots/independent/ur5_train.mat",
            "--robot",
            "{robot}/ur5.toml",
            "--method",
            "every",
        ],
    },
    Case {
        name: "robot_ur5_identify_json",
        args: &[
            "identify",
            "data/robots/independent/ur5_train.mat",
            "--robot",
            "{robot}/ur5.toml",
            "--method",
            "every",
            "--format",
            "json",
        ],
    },
    Case {
        name: "robot_ur5_validate_json",
        args: &[
            "validate",
            "data/robots/independent/ur5_train.mat",
            "--with",
            "data/robots/independent/ur5_validation.mat",
            "--robot",
            "{robot}/ur5.toml",
            "--format",
            "json",
        ],
    },
    Case {
        name: "robot_ur5_montecarlo_json",
        args: &[
            "montecarlo",
            "--robot",
            "{robot}/ur5.toml",
            "--runs",
            "3",
            "--format",
            "json",
        ],
    },
    Case {
        name: "robot_ur5_tui_script",
        args: &[
            "tui",
            "data/robots/independent/ur5_train.mat",
            "--robot",
            "{robot}/ur5.toml",
            "--script",
            "tests/golden/robot_session.script",
            "--size",
            "100x30",
        ],
    },
];

fn golden_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// Runs one case from the package root. Each `(placeholder, folder)` of `places` is put in
/// the arguments, and the output has the folder written back as its placeholder.
fn run(case: &Case, places: &[(&str, &str)]) -> String {
    let args: Vec<String> = case
        .args
        .iter()
        .map(|a| {
            places
                .iter()
                .fold(a.to_string(), |a, (key, dir)| a.replace(key, dir))
        })
        .collect();
    let out = Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .env("LC_ALL", "C.UTF-8")
        .args(&args)
        .output()
        .expect("idim runs");
    assert!(
        out.status.success(),
        "{}: idim {args:?} failed:\n{}",
        case.name,
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("output is UTF-8");
    places
        .iter()
        .fold(text, |text, (key, dir)| text.replace(dir, key))
}

fn check(cases: &[Case], places: &[(&str, &str)]) {
    let bless = std::env::var_os("IDIM_BLESS").is_some();
    let mut differ = Vec::new();
    for case in cases {
        let got = run(case, places);
        let path = golden_dir().join(format!("{}.txt", case.name));
        if bless {
            std::fs::write(&path, &got).expect("golden file written");
            continue;
        }
        let want =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if got != want {
            let line = got
                .lines()
                .zip(want.lines())
                .position(|(a, b)| a != b)
                .map_or_else(|| "length".to_string(), |k| format!("line {}", k + 1));
            differ.push(format!("{} (first difference: {line})", case.name));
        }
    }
    assert!(differ.is_empty(), "outputs changed: {differ:?}");
}

#[test]
fn outputs_on_the_embedded_data_are_unchanged() {
    check(EMBEDDED, &[]);
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn outputs_on_the_emps_files_are_unchanged() {
    let dir = common::emps_file("DATA_EMPS.mat")
        .parent()
        .expect("a folder")
        .display()
        .to_string();
    check(EMPS, &[("{emps}", &dir)]);
}

#[test]
fn robot_outputs_on_the_planar_arm_are_unchanged() {
    check(PLANAR, &[]);
}

#[test]
#[ignore = "needs the robots' URDFs (set IDIM_ROBOTS_DIR)"]
fn robot_outputs_on_ur5_are_unchanged() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let description = common::ur5_description_file(dir.path());
    let robot = description
        .parent()
        .expect("a folder")
        .display()
        .to_string();
    let shared = common::shared_robot("ur5_robot.urdf")
        .parent()
        .expect("a folder")
        .display()
        .to_string();
    check(UR5, &[("{robot}", &robot), ("{shared}", &shared)]);
}
