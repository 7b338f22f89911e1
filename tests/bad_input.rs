//! Bad and degenerate input, as users produce it: every case ends within 20 s, either with
//! a non-zero exit and one line that names the file, line, column or flag and what was
//! expected, or with exit 0, finite numbers and a warning that says what the data cannot
//! support. No input file changes.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a case may take.
const LIMIT: Duration = Duration::from_secs(20);

struct Outcome {
    ok: bool,
    stdout: String,
    stderr: String,
}

/// idim started on `args` in `dir`, with no input, its output and its errors piped.
fn started(dir: &Path, args: &[&str]) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(dir)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("idim starts")
}

/// Runs idim in `dir`, killing it at the time limit (which fails the test).
fn idim(dir: &Path, args: &[&str]) -> Outcome {
    let mut child = started(dir, args);
    // Read while it runs, so that an output larger than a pipe's buffer cannot block it.
    let stdout = drained(child.stdout.take().expect("a pipe"));
    let stderr = drained(child.stderr.take().expect("a pipe"));
    let started = Instant::now();
    loop {
        if child.try_wait().expect("a status").is_some() {
            break;
        }
        if started.elapsed() > LIMIT {
            let _ = child.kill();
            panic!("idim {args:?} did not finish within {LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let status = child.wait().expect("a status");
    Outcome {
        ok: status.success(),
        stdout: stdout.join().expect("the reader"),
        stderr: stderr.join().expect("the reader"),
    }
}

/// A thread that reads `pipe` to its end.
fn drained(mut pipe: impl std::io::Read + Send + 'static) -> std::thread::JoinHandle<String> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        let _ = pipe.read_to_end(&mut bytes);
        String::from_utf8_lossy(&bytes).into_owned()
    })
}

fn fails(dir: &Path, args: &[&str], needle: &str) {
    let o = idim(dir, args);
    assert!(!o.ok, "{args:?} should fail:\n{}", o.stdout);
    let err = o.stderr.trim();
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line:\n{err}");
    assert!(err.contains(needle), "{args:?}: `{needle}` not in:\n{err}");
    assert!(
        !err.contains("panicked") && !err.contains("ParseError"),
        "{args:?}:\n{err}"
    );
}

/// The planar arm's description as `arm.toml` in `dir` and a 3 s experiment of it as
/// `run.csv` beside it; the description's path.
fn simulated_arm(dir: &Path) -> String {
    let robot = common::planar_variant(dir, "arm.toml", &[]);
    let robot = robot.to_str().unwrap().to_string();
    let o = idim(
        dir,
        &[
            "simulate",
            "--robot",
            &robot,
            "--duration",
            "3",
            "--out",
            "run.csv",
        ],
    );
    assert!(o.ok, "{}", o.stderr);
    robot
}

fn warns(dir: &Path, args: &[&str], code: &str) {
    let o = idim(dir, args);
    assert!(o.ok, "{args:?} failed:\n{}", o.stderr);
    assert!(
        o.stdout.contains(&format!("[{code}]")),
        "{args:?}: no {code} warning:\n{}",
        o.stdout
    );
    for word in ["NaN", "inf"] {
        assert!(
            !o.stdout.contains(word),
            "{args:?}: {word} printed:\n{}",
            o.stdout
        );
    }
}

/// The embedded data set's rows, as (header, data lines).
fn embedded() -> (String, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv"),
    )
    .unwrap();
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty());
    let header = lines.next().unwrap().to_string();
    (
        header,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
}

/// Writes a CSV made from the embedded data by `edit` (column index of qm, qg, vir, t).
fn variant(dir: &Path, name: &str, edit: impl Fn(&mut Vec<Vec<String>>, Columns)) -> String {
    let (header, mut rows) = embedded();
    let names: Vec<&str> = header.split(',').collect();
    let col = |n: &str| names.iter().position(|c| *c == n).unwrap();
    edit(
        &mut rows,
        Columns {
            t: col("t"),
            qm: col("qm"),
            vir: col("vir"),
        },
    );
    let body: Vec<String> = rows.iter().map(|r| r.join(",")).collect();
    std::fs::write(dir.join(name), format!("{header}\n{}\n", body.join("\n"))).unwrap();
    name.to_string()
}

#[derive(Clone, Copy)]
struct Columns {
    t: usize,
    qm: usize,
    vir: usize,
}

fn scale(rows: &mut [Vec<String>], j: usize, mut f: impl FnMut(f64) -> f64) {
    for r in rows.iter_mut() {
        r[j] = format!("{:?}", f(r[j].parse::<f64>().unwrap()));
    }
}

fn digest(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    files.sort();
    files
}

#[test]
fn data_that_used_to_hang_gets_an_error_that_names_the_cause() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let big = variant(d, "big.csv", |r, c| r[100][c.qm] = "1e308".into());
    let scaled = variant(d, "scaled.csv", |r, c| scale(r, c.qm, |v| v * 1e300));
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv"),
        d.join("good.csv"),
    )
    .unwrap();
    std::fs::write(d.join("s.script"), "step\n").unwrap();
    let before = digest(d);
    fails(
        d,
        &["identify", &big, "--method", "ls"],
        "big.csv: column `qm`, line",
    );
    fails(d, &["identify", &scaled], "out of range");
    fails(d, &["validate", &big, "--with", "good.csv"], "big.csv");
    fails(d, &["bench", &big, "--repeat", "1"], "big.csv");
    fails(d, &["tui", &big, "--script", "s.script"], "big.csv");
    fails(d, &["identify", "good.csv", "--fq", "1e-6"], "`fq`");
    fails(
        d,
        &[
            "identify",
            "good.csv",
            "--preset",
            "benchmark",
            "--nd",
            "200",
            "--method",
            "ls",
        ],
        "nd = 200",
    );
    fails(d, &["identify", "good.csv", "--nd", "100000"], "`nd`");
    fails(d, &["identify", "good.csv", "--fp", "1e-3"], "rows");
    fails(d, &["identify", "good.csv", "--nd", "2000"], "rows");
    fails(
        d,
        &["identify", "good.csv", "--low-speed-margin", "101"],
        "`low_speed_margin`: expected from 0 to 100",
    );
    fails(
        d,
        &[
            "identify",
            "good.csv",
            "--low-speed-margin",
            "100",
            "--low-speed",
            "0.3",
        ],
        "with a margin of 100 rows (low_speed_margin) leaves",
    );
    fails(d, &["montecarlo", "--threads", "1000000"], "threads");
    assert_eq!(before, digest(d), "an input changed");
}

#[test]
fn outputs_never_overwrite_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv"),
        d.join("x.csv"),
    )
    .unwrap();
    std::fs::write(d.join("s.script"), "step\n").unwrap();
    std::fs::write(d.join("victim.txt"), "snapshot victim\n").unwrap();
    let before = digest(d);
    fails(
        d,
        &["simulate", "--reference", "x.csv", "--out", "x.csv"],
        "refusing to overwrite",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--script",
            "s.script",
            "--screen-out",
            "x.csv",
        ],
        "refusing to overwrite",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--script",
            "s.script",
            "--screen-out",
            "s.script",
        ],
        "refusing to overwrite",
    );
    fails(
        d,
        &["tui", "x.csv", "--script", "victim.txt"],
        "refusing to overwrite",
    );
    fails(d, &["simulate", "--out", "y.mat"], ".csv");
    assert_eq!(before, digest(d), "an input changed");
    let o = idim(d, &["simulate", "--out", "sub/none.csv"]);
    assert!(!o.ok && o.stderr.contains("sub/none.csv"), "{}", o.stderr);
    assert!(
        !o.stderr.contains(".tmp"),
        "the error names the temporary file: {}",
        o.stderr
    );
}

/// Found 2026-12-22: `simulate --robot R --out R` wrote its CSV over the description (and
/// `--out` over its URDF), and `montecarlo --per-run` over a `--config` file or, with
/// `--robot`, over the description. Every output of a robot command, and the per-run file,
/// is checked against the run's inputs; the robot's `simulate` asks for a .csv name as the
/// axis's does.
#[test]
fn robot_and_monte_carlo_outputs_never_overwrite_their_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let robot = common::planar_variant(d, "arm.toml", &[]);
    let robot = robot.to_str().unwrap();
    std::fs::write(d.join("cfg.toml"), "fq = 60\n").unwrap();
    let before = digest(d);
    for out in ["arm.toml", "planar_2r.urdf"] {
        fails(
            d,
            &[
                "simulate",
                "--robot",
                robot,
                "--duration",
                "1",
                "--out",
                out,
            ],
            ".csv",
        );
        fails(
            d,
            &[
                "montecarlo",
                "--robot",
                robot,
                "--runs",
                "2",
                "--duration",
                "1",
                "--method",
                "ls",
                "--per-run",
                out,
            ],
            "refusing to overwrite",
        );
    }
    assert_eq!(before, digest(d), "an input changed");
    // The robot interface's screens: nor over the URDF, the settings file or the theme.
    let data = d.join("run.csv");
    let data = data.to_str().unwrap();
    let o = idim(
        d,
        &[
            "simulate",
            "--robot",
            robot,
            "--duration",
            "2",
            "--out",
            data,
        ],
    );
    assert!(o.ok, "{}", o.stderr);
    std::fs::write(d.join("s.script"), "key s\n").unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("themes/mono.toml"),
        d.join("look.toml"),
    )
    .unwrap();
    let before = digest(d);
    for out in [
        "planar_2r.urdf",
        "cfg.toml",
        "look.toml",
        "run.csv",
        "s.script",
    ] {
        fails(
            d,
            &[
                "tui",
                data,
                "--robot",
                robot,
                "--config",
                "cfg.toml",
                "--theme",
                "look.toml",
                "--script",
                "s.script",
                "--size",
                "80x24",
                "--screen-out",
                out,
            ],
            "refusing to overwrite",
        );
    }
    assert_eq!(before, digest(d), "an input changed");
    // A description named as text is still an input.
    std::fs::copy(d.join("arm.toml"), d.join("arm.txt")).unwrap();
    let before = digest(d);
    fails(
        d,
        &[
            "simulate",
            "--robot",
            "arm.txt",
            "--duration",
            "1",
            "--out",
            "arm.txt",
        ],
        "refusing to overwrite",
    );
    fails(
        d,
        &[
            "montecarlo",
            "--runs",
            "2",
            "--setting",
            "good",
            "--config",
            "cfg.toml",
            "--per-run",
            "cfg.toml",
        ],
        "refusing to overwrite",
    );
    assert_eq!(before, digest(d), "an input changed");
}

#[test]
fn counts_and_sizes_are_refused_before_allocating() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    fails(
        d,
        &["simulate", "--out", "a.csv", "--duration", "1e6"],
        "duration",
    );
    fails(
        d,
        &["simulate", "--out", "a.csv", "--duration", "1e9"],
        "duration",
    );
    fails(d, &["montecarlo", "--runs", "1000000000"], "runs");
    fails(d, &["montecarlo", "--runs", "1"], "runs");
    fails(d, &["bench", "--repeat", "1000000000"], "repeat");
    fails(d, &["bench", "--repeat", "0"], "repeat");
}

#[test]
fn monte_carlo_shards_are_checked_when_merged() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = idim(
        d,
        &[
            "montecarlo",
            "--runs",
            "2",
            "--setting",
            "good",
            "--per-run",
            "runs.jsonl",
        ],
    );
    assert!(o.ok, "{}", o.stderr);
    let text = std::fs::read_to_string(d.join("runs.jsonl")).unwrap();
    let mut lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let header = serde_json::to_string(&lines[0]).unwrap();
    std::fs::write(d.join("header.jsonl"), format!("{header}\n")).unwrap();
    fails(d, &["montecarlo", "merge", "header.jsonl"], "no run");
    let theta = lines[1]
        .pointer_mut("/record/settings/0/methods/0/theta")
        .expect("a theta array");
    theta.as_array_mut().unwrap().pop();
    let short: Vec<String> = lines
        .iter()
        .map(|l| serde_json::to_string(l).unwrap())
        .collect();
    std::fs::write(d.join("short.jsonl"), short.join("\n") + "\n").unwrap();
    fails(
        d,
        &["montecarlo", "merge", "short.jsonl"],
        "short.jsonl: line 2: run of seed",
    );
    // Issue 18: θ = 1e308 gave σ – and a ratio of 0.00, a negative σ was accepted, and the
    // errors named no file or line.
    let edited = |pointer: &str, value: f64, name: &str| {
        let mut lines: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        let v = lines[2].pointer_mut(pointer).expect("the value");
        *v = serde_json::json!(value);
        let out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        std::fs::write(d.join(name), out.join("\n") + "\n").unwrap();
    };
    edited("/record/settings/0/methods/0/theta/0", 1e308, "huge.jsonl");
    fails(
        d,
        &["montecarlo", "merge", "huge.jsonl"],
        "huge.jsonl: line 3: run of seed",
    );
    edited("/record/settings/0/methods/1/std/1", -1.0, "negative.jsonl");
    fails(
        d,
        &["montecarlo", "merge", "runs.jsonl", "negative.jsonl"],
        "negative.jsonl: line 3: run of seed",
    );
    // Issue 34: a setting of no method and no error was counted as a run.
    let mut lines: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    *lines[2]
        .pointer_mut("/record/settings/0/methods")
        .expect("the methods") = serde_json::json!([]);
    let out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    std::fs::write(d.join("empty.jsonl"), out.join("\n") + "\n").unwrap();
    fails(
        d,
        &["montecarlo", "merge", "empty.jsonl"],
        "empty.jsonl: line 3: run of seed 2, good: no method's outcome and no error",
    );
}

#[test]
fn data_that_cannot_identify_anything_is_refused_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let zero = variant(d, "vir_zero.csv", |r, c| scale(r, c.vir, |_| 0.0));
    let still = variant(d, "still.csv", |r, c| scale(r, c.qm, |_| 0.25));
    let short = variant(d, "short.csv", |r, _| r.truncate(300));
    let slow = variant(d, "fs100.csv", |r, c| scale(r, c.t, |t| t * 10.0));
    let ms = variant(d, "ms.csv", |r, c| scale(r, c.t, |t| t * 1000.0));
    let dup = {
        let text = std::fs::read_to_string(d.join(&short)).unwrap();
        let text = text.replacen("t,", "qm,", 1);
        std::fs::write(d.join("dup.csv"), text).unwrap();
        "dup.csv"
    };
    fails(d, &["identify", &zero], "`vir` is zero everywhere");
    // Issue 18: one stray 1e-300 passed the zero check and gave NaN.
    let stray = variant(d, "vir_stray.csv", |r, c| {
        scale(r, c.vir, |_| 0.0);
        r[0][c.vir] = "1e-300".into();
    });
    fails(d, &["identify", &stray], "`vir` is zero everywhere");
    fails(
        d,
        &["validate", "short.csv", "--with", &zero],
        "`vir` is zero everywhere",
    );
    fails(d, &["identify", &still], "never changes");
    fails(d, &["identify", &short], "rows");
    fails(
        d,
        &["validate", &short, "--with", &slow, "--nd", "1"],
        "sampled at",
    );
    fails(d, &["identify", &ms], "seconds");
    fails(d, &["identify", dup], "appears twice");
    fails(d, &["identify", &short, "--kp", "-1"], "positive");
    fails(
        d,
        &["identify", &short, "--offset", "--no-offset"],
        "--offset",
    );
    fails(
        d,
        &["identify", &short, "--alignment", "sideways"],
        "sideways",
    );
}

#[test]
fn estimates_the_data_cannot_support_carry_a_warning() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let onedir = variant(d, "onedir.csv", |r, _| r.truncate(3100));
    let glitch = variant(d, "glitch.csv", |r, c| {
        let v: f64 = r[1000][c.qm].parse().unwrap();
        r[1000][c.qm] = format!("{:?}", v + 10.0);
    });
    let noise = variant(d, "noise.csv", |r, c| {
        let mut x = 1u64;
        scale(r, c.vir, |_| {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
    });
    warns(
        d,
        &[
            "identify",
            &onedir,
            "--friction",
            "asymmetric",
            "--method",
            "ls",
        ],
        "not_excited",
    );
    warns(d, &["identify", &glitch, "--method", "ls"], "position_jump");
    warns(d, &["identify", &noise, "--method", "ls"], "implausible");
    let good = variant(d, "good.csv", |_, _| {});
    warns(
        d,
        &["identify", &good, "--fq", "0.1", "--method", "ls"],
        "fq_below_motion",
    );
}

#[test]
fn csv_dialects_are_read() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let (header, rows) = embedded();
    let body: Vec<String> = rows.iter().map(|r| r.join(";")).collect();
    let text = format!(
        "\u{feff}\"{}\"\n{}\n",
        header.replace(',', "\";\""),
        body.join("\n")
    );
    std::fs::write(d.join("semi.csv"), text).unwrap();
    let o = idim(d, &["identify", "semi.csv", "--method", "ls"]);
    assert!(o.ok, "{}", o.stderr);
    let tab = format!(
        "{}\n{}\n",
        header.replace(',', "\t"),
        rows.iter()
            .map(|r| r.join("\t"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    std::fs::write(d.join("tab.csv"), tab).unwrap();
    assert!(idim(d, &["identify", "tab.csv", "--method", "ls"]).ok);
    std::fs::write(d.join("bad.csv"), "t;qm;qg;vir\n0;1;2\n").unwrap();
    fails(d, &["identify", "bad.csv"], "delimiter `;`");
}

#[test]
fn mat_files_that_are_not_v5_get_one_clear_line() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut hdf =
        b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Dec 14 2026 HDF5 schema 1.00 ."
            .to_vec();
    hdf.resize(512, b' ');
    hdf.extend_from_slice(b"\x89HDF\r\n\x1a\n");
    std::fs::write(d.join("v73.mat"), &hdf).unwrap();
    fails(d, &["identify", "v73.mat"], "MAT v7.3 is HDF5");
    std::fs::write(d.join("junk.mat"), vec![0x5a; 4000]).unwrap();
    fails(d, &["identify", "junk.mat"], "junk.mat");
}

#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn damaged_copies_of_the_benchmark_file_get_one_clear_line() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let bytes = std::fs::read(common::emps_file("DATA_EMPS.mat")).unwrap();
    std::fs::write(d.join("truncated.mat"), &bytes[..bytes.len() / 2]).unwrap();
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 3] ^= 0xff;
    std::fs::write(d.join("flipped.mat"), &flipped).unwrap();
    for name in ["truncated.mat", "flipped.mat"] {
        let o = idim(d, &["identify", name, "--method", "ls"]);
        if o.ok {
            continue; // a flipped byte inside a number is still a readable file
        }
        let err = o.stderr.trim();
        assert_eq!(err.lines().count(), 1, "{name}: {err}");
        assert!(
            err.contains(name) && !err.contains("ParseError"),
            "{name}: {err}"
        );
    }
}

#[test]
fn a_missing_file_and_a_mismatched_rate_are_said_once() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let o = idim(d, &["identify", "nosuch.csv"]);
    assert!(!o.ok);
    assert_eq!(o.stderr.matches("No such file").count(), 1, "{}", o.stderr);
    let good = variant(d, "good.csv", |_, _| {});
    let slow = variant(d, "slow.csv", |r, c| scale(r, c.t, |t| t * 10.0));
    fails(
        d,
        &["validate", &good, "--with", &slow],
        "slow.csv: sampled at 100",
    );
}

/// Issue 18's lost files: the interface's export over a data file named `idim-report.csv`,
/// `--screen-out` over the `--theme` file, a hard link to an input, a snapshot name that
/// leads out of the `--screen-out` folder, and scripts whose save or export failed exiting 0.
#[test]
fn no_output_overwrites_an_input_under_any_name_and_a_failed_write_fails_the_script() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let out = d.join("out");
    std::fs::create_dir(&out).unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    std::fs::copy(&data, d.join("idim-report.csv")).unwrap();
    std::fs::copy(&data, d.join("x.csv")).unwrap();
    std::fs::hard_link(d.join("x.csv"), d.join("link.csv")).unwrap();
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("themes/dark.toml"),
        d.join("t.toml"),
    )
    .unwrap();
    std::fs::write(d.join("export.script"), "export\n").unwrap();
    std::fs::write(d.join("save.script"), "save\n").unwrap();
    std::fs::write(d.join("s.script"), "step\n").unwrap();
    std::fs::write(d.join("escape.script"), "snapshot ../escaped\n").unwrap();
    let before = digest(d);
    fails(
        d,
        &["tui", "idim-report.csv", "--script", "export.script"],
        "refusing to overwrite",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--theme",
            "t.toml",
            "--script",
            "s.script",
            "--screen-out",
            "t.toml",
        ],
        "refusing to overwrite",
    );
    fails(
        d,
        &["simulate", "--reference", "x.csv", "--out", "link.csv"],
        "refusing to overwrite",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--script",
            "s.script",
            "--screen-out",
            "link.csv",
        ],
        "refusing to overwrite",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--script",
            "escape.script",
            "--screen-out",
            "out/final.txt",
        ],
        "plain file name",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--config",
            "no/such/idim.toml",
            "--script",
            "save.script",
        ],
        "settings not saved",
    );
    fails(
        d,
        &[
            "tui",
            "x.csv",
            "--config",
            "no/such/idim.toml",
            "--script",
            "export.script",
        ],
        "not exported",
    );
    assert_eq!(before, digest(d), "an input changed or a file appeared");
    assert!(!d.join("escaped.txt").exists());
}

/// Issue 18's panics and unbounded reads: a Monte Carlo truth of four values identified
/// without an offset, four values with asymmetric friction, an autocorrelation count that
/// overflows or allocates gigabytes, a device or a FIFO as data, a compressed MAT bomb (under
/// an 800 MB address-space limit, which the old inflation ran out of), a script's run count.
#[test]
fn what_used_to_panic_or_exhaust_memory_gets_one_clear_line() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let four = ["montecarlo", "--runs", "2", "--params", "120,260,27.5,-2"];
    fails(
        d,
        &[&four[..], &["--no-offset"]].concat(),
        "identifies M,Fv,Fc",
    );
    fails(
        d,
        &[&four[..], &["--no-offset", "--regimes"]].concat(),
        "identifies M,Fv,Fc",
    );
    fails(
        d,
        &[&four[..], &["--friction", "asymmetric"]].concat(),
        "expected 5 values (M,Fv+,Fc+,Fv-,Fc-), found 4",
    );
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    for lags in ["9223372036854775807", "1000000000"] {
        fails(d, &["identify", data, "--acf-lags", lags], "from 1 to 1000");
    }
    std::fs::write(d.join("lags.toml"), "acf_lags = 9223372036854775807\n").unwrap();
    std::fs::write(d.join("s.script"), "step\n").unwrap();
    fails(
        d,
        &["tui", data, "--config", "lags.toml", "--script", "s.script"],
        "lags.toml: key `acf_lags`",
    );
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.csv")).unwrap();
    fails(
        d,
        &["identify", "zero.csv"],
        "zero.csv: is a device, not a regular file",
    );
    let fifo = std::process::Command::new("mkfifo")
        .arg(d.join("fifo.csv"))
        .status();
    if fifo.is_ok_and(|s| s.success()) {
        fails(
            d,
            &["identify", "fifo.csv"],
            "fifo.csv: is a FIFO (named pipe), not a regular file",
        );
    }
    std::fs::write(d.join("runs.script"), "mc_runs 1000000000\n").unwrap();
    fails(
        d,
        &["tui", data, "--script", "runs.script"],
        "from 1 to 2000",
    );
    write_mat_bomb(&d.join("bomb.mat"));
    let out = Command::new("sh")
        .current_dir(d)
        .arg("-c")
        .arg(format!(
            "ulimit -v 800000; exec '{}' identify bomb.mat",
            env!("CARGO_BIN_EXE_idim")
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("expand beyond 512 MB"),
        "{err}"
    );
}

/// A MAT v5 file of one compressed element that inflates to 1 GiB of zeros.
fn write_mat_bomb(path: &Path) {
    use std::io::Write as _;
    let mut out = b"MATLAB 5.0 MAT-file, bomb".to_vec();
    out.resize(116, b' ');
    out.extend_from_slice(&[0; 8]);
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    let chunk = vec![0u8; 1 << 20];
    for _ in 0..1024 {
        z.write_all(&chunk).unwrap();
    }
    let z = z.finish().unwrap();
    out.extend_from_slice(&15u32.to_le_bytes());
    out.extend_from_slice(&(z.len() as u32).to_le_bytes());
    out.extend_from_slice(&z);
    std::fs::write(path, out).unwrap();
}

/// Issue 18: a missing required argument was reported with no name, and a mistyped flag
/// with no suggestion.
#[test]
fn a_command_line_error_names_what_is_missing_and_suggests_the_flag_meant() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    fails(d, &["identify"], "not provided: <DATA>");
    fails(d, &["validate", "x.csv"], "--with <OTHER>");
    fails(d, &["simulate"], "--out <FILE.csv>");
    fails(d, &["completions"], "<SHELL>");
    fails(
        d,
        &["identify", "x.csv", "--frction", "asymmetric"],
        "similar argument exists: '--friction'",
    );
}

/// Issue 18: columns idim does not read (a text label, an empty column, a trailing comma, a
/// quoted note with a comma) were refused although the README says they are ignored, and a
/// `# kp = 1` comment among the data silently changed kp.
#[test]
fn columns_idim_does_not_read_are_ignored_and_a_gain_among_the_data_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv"),
    )
    .unwrap();
    std::fs::write(d.join("plain.csv"), &text).unwrap();
    let mut header_seen = false;
    let mut extra = String::new();
    let mut late_gain = String::new();
    for (i, line) in text.lines().enumerate() {
        if line.starts_with('#') || line.is_empty() {
            extra.push_str(line);
            extra.push('\n');
            late_gain.push_str(line);
            late_gain.push('\n');
            continue;
        }
        if !header_seen {
            header_seen = true;
            extra.push_str(&format!("label,{line},,note,\n"));
        } else {
            extra.push_str(&format!("run{i},{line},,\"a, b\",\n"));
        }
        late_gain.push_str(line);
        late_gain.push('\n');
        if i == 500 {
            late_gain.push_str("# kp = 1\n");
        }
    }
    std::fs::write(d.join("extra.csv"), extra).unwrap();
    std::fs::write(d.join("late.csv"), late_gain).unwrap();
    let plain = idim(d, &["identify", "plain.csv"]);
    let other = idim(d, &["identify", "extra.csv"]);
    assert!(other.ok, "{}", other.stderr);
    let body = |s: &str| s.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert_eq!(body(&plain.stdout), body(&other.stdout));
    fails(
        d,
        &["identify", "late.csv"],
        "line 502: `# kp = 1` comes after the header",
    );
}

/// Issue 18: a Monte Carlo in which every run failed exited 0.
#[test]
fn a_monte_carlo_with_no_estimate_fails() {
    let tmp = tempfile::tempdir().unwrap();
    fails(
        tmp.path(),
        &["montecarlo", "--runs", "2", "--params", "95,1e11,20"],
        "no run of any method gave an estimate",
    );
}

/// Issue 18: `--gtau 1e300` printed NaN diagnostics and σ `(inf%)`, `--kv 1e-300` a singular
/// system naming no setting, and `--requantise 1` "IRW smoothing: non-finite values".
#[test]
fn gains_and_encoder_steps_no_bench_has_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    for (flag, value, name) in [
        ("--gtau", "1e300", "`gtau`"),
        ("--kv", "1e-300", "`kv`"),
        ("--kp", "1e9", "`kp`"),
        ("--requantise", "1", "`encoder_step`"),
    ] {
        fails(d, &["identify", data, flag, value], name);
    }
}

/// Values far outside a setting's range are echoed in a few digits (1e300, not 301
/// digits), and the interface without a terminal says what to use instead, once.
#[test]
fn extreme_values_are_echoed_short_and_the_interface_without_a_terminal_says_what_to_use() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    for (args, said) in [
        (&["--fq", "1e300"][..], "1e300 Hz is outside (0, 500) Hz"),
        (&["--fq", "1e-300"][..], "1e-300 Hz"),
        (&["--fp", "1e300", "--nd", "2"][..], "1e300 Hz is outside"),
        (&["--fp", "1e-300"][..], "1e-300"),
    ] {
        let o = idim(d, &[&["identify", data][..], args].concat());
        let err = o.stderr.trim();
        let longest_digits = err
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(!o.ok, "{args:?}");
        assert!(err.contains(said), "{args:?}: `{said}` not in {err}");
        assert!(longest_digits < 20, "{args:?}: {err}");
    }
    fails(d, &["tui", data], "give --script FILE for a headless run");
    let o = idim(d, &["tui", data]);
    assert_eq!(o.stderr.matches("not one").count(), 1, "{}", o.stderr);
}

/// With `--method all`, a method that fails does not hide the others: their results are
/// printed (table and JSON, with the failures), the error names the method, and the
/// command exits non-zero.
#[test]
fn one_method_failing_leaves_the_others_results_and_fails_the_command() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    // The Butterworth derivatives (LS, IV) cannot be made at 1e-6 Hz; AIV's IRWSM can.
    let o = idim(d, &["identify", data, "--fq", "1e-6"]);
    assert!(!o.ok);
    assert!(o.stdout.contains("IDIM-AIV"), "{}", o.stdout);
    assert!(o.stdout.contains("IDIM-LS gave no result"), "{}", o.stdout);
    let err = o.stderr.trim();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("IDIM-LS gave no result") && err.contains("raise fq"),
        "{err}"
    );
    let o = idim(d, &["identify", data, "--fq", "1e-6", "--format", "json"]);
    assert!(!o.ok);
    let json: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
    assert_eq!(json["results"].as_array().unwrap().len(), 1);
    assert_eq!(json["results"][0]["method"], "aiv");
    let failed: Vec<&str> = json["failures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["method"].as_str().unwrap())
        .collect();
    assert_eq!(failed, ["ls", "iv"]);
    // validate too: AIV validated, LS and IV named, exit 1.
    let o = idim(d, &["validate", data, "--with", data, "--fq", "1e-6"]);
    assert!(!o.ok);
    assert!(o.stdout.contains("IDIM-AIV") && o.stdout.contains("IDIM-IV gave no result"));
    assert!(o.stderr.trim().lines().count() == 1, "{}", o.stderr);
    // One method asked for, and it fails: the plain error.
    fails(
        d,
        &["identify", data, "--fq", "1e-6", "--method", "ls"],
        "raise fq",
    );
}

/// Issue 18: output to a closed stdout exited 0 (a broken pipe was taken for success), and
/// a full disk said "No space left on device" without saying where. A report cut short is
/// a failure: 141 for a reader that went away (the shell's status of a process ended by
/// SIGPIPE, which `set -o pipefail` sees), 1 with one line naming standard output for any
/// other write error; the headless interface's screen likewise.
#[cfg(target_os = "linux")]
#[test]
fn a_report_that_cannot_be_written_is_not_a_success() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    let script = tempfile::NamedTempFile::new().unwrap();
    let script = script.path().to_str().unwrap();
    let commands: [&[&str]; 3] = [
        &["identify", data],
        &["completions", "bash"],
        &["tui", data, "--script", script],
    ];
    for args in commands {
        // The reader closes its end before idim writes: the write fails with EPIPE.
        let mut child = started(Path::new(env!("CARGO_MANIFEST_DIR")), args);
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("a status");
        assert_eq!(out.status.code(), Some(141), "{args:?} into a closed pipe");
        assert!(out.stderr.is_empty(), "{args:?}: {:?}", out.stderr);
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .expect("/dev/full");
        let out = Command::new(env!("CARGO_BIN_EXE_idim"))
            .args(args)
            .stdin(Stdio::null())
            .stdout(full)
            .stderr(Stdio::piped())
            .output()
            .expect("a status");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?} into a full device");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains("standard output"), "{args:?}: {err}");
    }
}

/// Issue 34: started with standard output closed (`identify DATA >&-`), idim printed nothing
/// and exited 0 (Rust's runtime had put /dev/null there). It fails with one line naming
/// standard output, as for a full device; `>/dev/null` and a harness's null output still
/// succeed.
#[cfg(target_os = "linux")]
#[test]
fn a_closed_standard_output_is_a_failure() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    for (redirect, code) in [(">&-", 1), (">/dev/null", 0)] {
        let out = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "exec \"$0\" identify \"$1\" --method ls {redirect}"
            ))
            .arg(env!("CARGO_BIN_EXE_idim"))
            .arg(data)
            .stdin(Stdio::null())
            .stderr(Stdio::piped())
            .output()
            .expect("a status");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{redirect}: {err}");
        if code == 1 {
            assert_eq!(err.trim().lines().count(), 1, "{err}");
            assert!(err.contains("standard output"), "{err}");
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_idim"))
        .args(["identify", data, "--method", "ls"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .output()
        .expect("a status");
    assert!(out.status.success(), "a null standard output");
}

/// What a path is, without following a link: compared before and after a run.
#[cfg(unix)]
fn kind(path: &Path) -> &'static str {
    use std::os::unix::fs::FileTypeExt as _;
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return "nothing";
    };
    let t = meta.file_type();
    match () {
        _ if t.is_symlink() => "link",
        _ if t.is_char_device() => "char device",
        _ if t.is_fifo() => "fifo",
        _ if t.is_file() => "file",
        _ => "other",
    }
}

/// Issue 34: write-to-temporary-then-rename replaced a device or a link at the output with a
/// regular file (as root, `montecarlo --per-run /dev/full` replaced the machine's
/// `/dev/full`). Each output is written through what is not a regular file: the link stays a
/// link, the device a device, and a device's error is the command's.
#[cfg(unix)]
#[test]
fn outputs_on_links_and_devices_are_written_through_never_replaced() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    std::os::unix::fs::symlink("/dev/null", d.join("null.csv")).unwrap();
    std::os::unix::fs::symlink("/proc/self/fd/1", d.join("stdout.csv")).unwrap();
    std::fs::write(d.join("kept.csv"), "old").unwrap();
    std::os::unix::fs::symlink("kept.csv", d.join("to_kept.csv")).unwrap();
    std::fs::write(d.join("s.script"), "step\n").unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/emps_synthetic.csv");
    let data = data.to_str().unwrap();
    fn runs<'a>(data: &'a str, out: &'a str) -> Vec<Vec<&'a str>> {
        vec![
            vec!["simulate", "--duration", "1", "--out", out],
            vec![
                "montecarlo",
                "--runs",
                "2",
                "--setting",
                "good",
                "--per-run",
                out,
            ],
            vec![
                "tui",
                data,
                "--script",
                "s.script",
                "--size",
                "80x24",
                "--screen-out",
                out,
            ],
        ]
    }
    for out in ["null.csv", "stdout.csv", "to_kept.csv"] {
        for args in runs(data, out) {
            let o = idim(d, &args);
            assert!(o.ok, "{args:?}: {}", o.stderr);
            assert_eq!(kind(&d.join(out)), "link", "{args:?} replaced the link");
        }
    }
    assert_eq!(kind(&d.join("kept.csv")), "file");
    assert_ne!(std::fs::read(d.join("kept.csv")).unwrap(), b"old");
    // A device of the machine's own, made here so that the test replaces nothing real.
    let made = Command::new("mknod")
        .arg(d.join("full.csv"))
        .args(["c", "1", "7"])
        .status();
    if made.is_ok_and(|s| s.success()) {
        for args in runs(data, "full.csv") {
            let o = idim(d, &args);
            assert!(!o.ok, "{args:?}: a full device accepted the write");
            assert!(o.stderr.contains("full.csv"), "{args:?}: {}", o.stderr);
            assert_eq!(kind(&d.join("full.csv")), "char device", "{args:?}");
        }
    } else {
        use std::os::unix::fs::MetadataExt as _;
        let uid = std::fs::metadata("/proc/self").map(|m| m.uid());
        assert_ne!(uid.ok(), Some(0), "as root (CI) the device must be made");
    }
}

/// Issue 34: robot files were read without the bounded reader the data, settings, themes and
/// scripts use: a description or URDF on `/dev/zero` read 2 GB, on a FIFO it hung for ever.
/// Each is refused unread, the message naming the file and what it is.
#[cfg(unix)]
#[test]
fn robot_files_on_devices_and_fifos_are_refused_unread() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    common::planar_variant(d, "arm.toml", &[]);
    common::planar_variant(
        d,
        "zero_urdf.toml",
        &[("urdf = \"planar_2r.urdf\"", "urdf = \"zero.urdf\"")],
    );
    common::planar_variant(
        d,
        "fifo_urdf.toml",
        &[("urdf = \"planar_2r.urdf\"", "urdf = \"fifo.urdf\"")],
    );
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.urdf")).unwrap();
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.toml")).unwrap();
    let fifos = ["fifo.urdf", "fifo.toml"].map(|f| {
        Command::new("mkfifo")
            .arg(d.join(f))
            .status()
            .is_ok_and(|s| s.success())
    });
    let mut cases = vec![
        ("zero.toml", "zero.toml: cannot read the file: is a device"),
        (
            "zero_urdf.toml",
            "zero.urdf: cannot read the file: is a device",
        ),
    ];
    if fifos == [true, true] {
        cases.push(("fifo.toml", "fifo.toml: cannot read the file: is a FIFO"));
        cases.push((
            "fifo_urdf.toml",
            "fifo.urdf: cannot read the file: is a FIFO",
        ));
    }
    for (robot, needle) in cases {
        fails(d, &["robot", "describe", "--robot", robot], needle);
        fails(
            d,
            &[
                "simulate",
                "--robot",
                robot,
                "--duration",
                "1",
                "--out",
                "a.csv",
            ],
            needle,
        );
    }
}

/// Issue 34's aborts and hangs on robots: a gravity of 1e308 panicked in the SVD, a joint's
/// own `fq = 1e-9` ran for ever (nalgebra's SVD loops on a NaN), `fq = 1e308` was refused
/// with 309 digits and no joint name, and `--fp 60 --nd 10` was taken where the axis refuses
/// it. Each ends at once with the setting, the joint and the file named.
#[test]
fn robot_settings_that_aborted_or_hung_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    simulated_arm(d);
    common::planar_variant(
        d,
        "heavy.toml",
        &[("gravity = [0, 0, -9.81]", "gravity = [1e308, 1e308, 0]")],
    );
    common::planar_variant(d, "slow.toml", &[("kv = 4.0", "kv = 4.0\nfq = 1e-9")]);
    common::planar_variant(d, "fast.toml", &[("kv = 4.0", "kv = 4.0\nfq = 1e308")]);
    fn identify(robot: &str) -> Vec<&str> {
        vec!["identify", "run.csv", "--robot", robot, "--method", "ls"]
    }
    fails(
        d,
        &["robot", "describe", "--robot", "heavy.toml"],
        "heavy.toml: gravity",
    );
    fails(
        d,
        &identify("slow.toml"),
        "non-finite derivatives of joint `elbow`",
    );
    fails(
        d,
        &identify("fast.toml"),
        "[joints.elbow] fq in fast.toml: 1e308 Hz is outside (0, 500) Hz",
    );
    let mut both = identify("arm.toml");
    both.extend(["--fp", "60", "--nd", "10"]);
    fails(d, &both, "not below the decimated Nyquist frequency 50 Hz");
    // A finite 1e308 gain was shown as inf; the axis's range holds for a joint's gains.
    common::planar_variant(d, "strong.toml", &[("kv = 4.0", "kv = 1e308")]);
    fails(
        d,
        &["robot", "describe", "--robot", "strong.toml"],
        "strong.toml: joint `elbow`, kv: expected a value from 1e-6 to 1000000, found 1e308",
    );
}

/// Grammar values that ran for ever or were silently overridden: a ripple period of 1e-300
/// (38 s on a 5 s record), a controller key given twice (the last was kept), and a velocity
/// filter at or above the data's Nyquist frequency, on the axis and on a robot's joint.
#[test]
fn grammar_values_that_hung_or_were_overridden_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let simulate = |extra: &[&'static str]| {
        let mut args = vec!["simulate", "--duration", "2", "--out", "run.csv"];
        args.extend_from_slice(extra);
        args
    };
    fails(
        d,
        &simulate(&["--model", "inertia + viscous + ripple(period = 1e-300)"]),
        "`period` is at least 1e-6",
    );
    fails(
        d,
        &simulate(&["--controller", "pd(kvff = 1, kvff = 2)"]),
        "`kvff` is given twice",
    );
    fails(
        d,
        &simulate(&["--controller", "pd(velocity = filtered(hz = 500))"]),
        "invalid setting `controller`: `filtered(hz = 500)` is not below the Nyquist frequency of the data, 500 Hz",
    );
    let o = idim(
        d,
        &simulate(&["--controller", "pd(velocity = filtered(hz = 499))"]),
    );
    assert!(o.ok, "{}", o.stderr);
    fails(
        d,
        &[
            "identify",
            "run.csv",
            "--method",
            "ls",
            "--controller",
            "pd(velocity = filtered(hz = 800))",
        ],
        "is not below the Nyquist frequency of the data, 500 Hz",
    );
    common::planar_variant(
        d,
        "filtered.toml",
        &[(
            "kv = 4.0",
            "kv = 4.0\ncontroller = \"pd(velocity = filtered(hz = 700))\"",
        )],
    );
    fails(
        d,
        &[
            "simulate",
            "--robot",
            "filtered.toml",
            "--duration",
            "1",
            "--out",
            "arm.csv",
        ],
        "[joints.elbow] controller in filtered.toml: `filtered(hz = 700)` is not below",
    );
}

/// `simulate --robot` reads its settings file and refuses the axis's settings: a missing
/// `--config` exited 0 and `--kp` was dropped without a word.
#[test]
fn robot_simulate_reads_its_config_and_refuses_the_axis_settings() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let robot = common::planar_variant(d, "arm.toml", &[]);
    let robot = robot.to_str().unwrap();
    let simulate = |extra: &[&'static str]| {
        let mut args = vec![
            "simulate",
            "--robot",
            robot,
            "--duration",
            "1",
            "--out",
            "arm.csv",
        ];
        args.extend_from_slice(extra);
        args
    };
    fails(d, &simulate(&["--config", "missing.toml"]), "missing.toml");
    fails(d, &simulate(&["--kp", "30"]), "`kp`");
    assert!(
        !d.join("arm.csv").exists(),
        "a refused run wrote its output"
    );
    std::fs::write(d.join("shared.toml"), "fq = 30\n").unwrap();
    let o = idim(d, &simulate(&["--config", "shared.toml"]));
    assert!(o.ok, "{}", o.stderr);
}

/// Robot data that cannot identify a joint is refused naming it: an effort of zero gave
/// every parameter 0 with σ NaN and a verdict of "report LS"; a joint that never moves got
/// a message without its name.
#[test]
fn robot_data_that_cannot_identify_a_joint_names_it() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let robot = simulated_arm(d);
    let robot = robot.as_str();
    let text = std::fs::read_to_string(d.join("run.csv")).unwrap();
    let with_column = |name: &str, value: &str, file: &str| {
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let at = header.iter().position(|h| *h == name).expect("the column");
        let mut out = header.join(",") + "\n";
        for line in lines {
            let mut cells: Vec<&str> = line.split(',').collect();
            cells[at] = value;
            out.push_str(&(cells.join(",") + "\n"));
        }
        std::fs::write(d.join(file), out).unwrap();
    };
    with_column("tau_elbow", "0", "still_effort.csv");
    with_column("q_shoulder", "0.3", "still_joint.csv");
    for command in ["identify", "validate"] {
        let mut args = vec![command, "still_effort.csv", "--robot", robot];
        if command == "validate" {
            args.extend(["--with", "run.csv"]);
        }
        fails(d, &args, "the effort of joint `elbow` is zero everywhere");
    }
    fails(
        d,
        &["identify", "still_joint.csv", "--robot", robot],
        "joint `shoulder` does not move",
    );
    // One glitch sample gave "singular system" instead of the sample.
    let glitch: String = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .enumerate()
        .map(|(i, l)| {
            let mut cells: Vec<String> = l.split(',').map(str::to_string).collect();
            if i == 1001 {
                cells[1] = (cells[1].parse::<f64>().unwrap() + 3.0).to_string();
            }
            cells.join(",") + "\n"
        })
        .collect();
    std::fs::write(d.join("glitch.csv"), glitch).unwrap();
    fails(
        d,
        &["identify", "glitch.csv", "--robot", robot],
        "column `q_shoulder`, sample 1001: the position jumps by 3 and back at the next sample",
    );
}

/// A long bad value is named by its start and length, not echoed in full: a 100 KB
/// `--model` came back twice, in one 300 KB line.
#[test]
fn a_long_bad_value_is_not_echoed_in_full() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let model = format!("inertia + {}", "x".repeat(100_000));
    std::fs::write(d.join("long.toml"), format!("model = \"{model}\"\n")).unwrap();
    for args in [
        vec!["simulate", "--out", "a.csv", "--model", model.as_str()],
        vec!["simulate", "--out", "a.csv", "--config", "long.toml"],
    ] {
        let o = idim(d, &args);
        assert!(!o.ok);
        let err = o.stderr.trim();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.len() < 1000, "{} bytes", err.len());
        assert!(err.contains("(100000 characters)"), "{err}");
    }
}

/// The robot's CSV reader is the axis's: what a logger writes is read (a byte-order mark,
/// `;` or tab, quoted names, a note column), a column named twice is refused (it was taken
/// silently), and a value out of any unit's range is named.
#[test]
fn robot_csv_is_read_as_the_axis_reads_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let robot = simulated_arm(d);
    let robot = robot.as_str();
    let text = std::fs::read_to_string(d.join("run.csv")).unwrap();
    let data: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    let reference = idim(
        d,
        &["identify", "run.csv", "--robot", robot, "--method", "ls"],
    );
    assert!(reference.ok, "{}", reference.stderr);
    let rewritten = |f: &dyn Fn(usize, &str) -> String| -> String {
        data.iter()
            .enumerate()
            .map(|(i, l)| f(i, l) + "\n")
            .collect()
    };
    let variants = [
        (
            "bom.csv",
            format!("\u{feff}{}", rewritten(&|_, l| l.to_string())),
        ),
        ("semicolon.csv", rewritten(&|_, l| l.replace(',', ";"))),
        ("tab.csv", rewritten(&|_, l| l.replace(',', "\t"))),
        (
            "quoted.csv",
            rewritten(&|i, l| match i {
                0 => l
                    .split(',')
                    .map(|n| format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(","),
                _ => l.to_string(),
            }),
        ),
        (
            "note.csv",
            rewritten(&|i, l| format!("{l},{}", if i == 0 { "note" } else { "ok" })),
        ),
    ];
    for (name, text) in &variants {
        std::fs::write(d.join(name), text).unwrap();
        let o = idim(d, &["identify", name, "--robot", robot, "--method", "ls"]);
        assert!(o.ok, "{name}: {}", o.stderr);
        assert_eq!(
            o.stdout.replace(name, "run.csv"),
            reference.stdout,
            "{name}"
        );
    }
    let twice = rewritten(&|i, l| {
        let first = l.split(',').nth(1).unwrap();
        if i == 0 {
            format!("{l},q_shoulder")
        } else {
            format!("{l},{first}")
        }
    });
    std::fs::write(d.join("twice.csv"), twice).unwrap();
    fails(
        d,
        &["identify", "twice.csv", "--robot", robot],
        "column `q_shoulder` appears twice in the header",
    );
    let glitch = rewritten(&|i, l| match i {
        100 => {
            let mut cells: Vec<&str> = l.split(',').collect();
            cells[1] = "1e300";
            cells.join(",")
        }
        _ => l.to_string(),
    });
    std::fs::write(d.join("glitch.csv"), glitch).unwrap();
    fails(
        d,
        &["identify", "glitch.csv", "--robot", robot],
        "column `q_shoulder`, sample 100: value 1e300 is out of range",
    );
}

/// A robot record that does not excite a combination of base parameters is refused naming
/// them: a joint that only moves one way cannot tell its Coulomb friction from an offset
/// (it said "singular system" and named nothing).
#[test]
fn a_combination_the_record_does_not_excite_is_named() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        common::repo_file("data/robots/emps_axis.urdf"),
        dir.path().join("emps_axis.urdf"),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("oneway.toml"),
        "urdf = \"emps_axis.urdf\"\n[defaults]\nterms = \"viscous + coulomb + offset\"\n",
    )
    .unwrap();
    let mut csv = String::from("t,q_axis,qg_axis,tau_axis\n");
    for k in 0..5000 {
        let t = k as f64 / 1000.0;
        let w = 2.0 * std::f64::consts::PI;
        let (q, qd, qdd) = (
            0.1 * t + 0.01 * (w * t).sin(),
            0.1 + 0.01 * w * (w * t).cos(),
            -0.01 * w * w * (w * t).sin(),
        );
        let tau = 95.0 * qdd + 200.0 * qd + 23.0 + 0.5 * (37.0 * t).sin();
        csv += &format!("{t},{q},{q},{tau}\n");
    }
    std::fs::write(dir.path().join("oneway.csv"), csv).unwrap();
    fails(
        dir.path(),
        &[
            "identify",
            "oneway.csv",
            "--robot",
            "oneway.toml",
            "--method",
            "ls",
        ],
        "the data do not tell apart Fc.axis, offset.axis",
    );
}

/// `run.csv` in `dir` written again as `name` without the columns `drop` says to leave out.
fn without_columns(dir: &Path, name: &str, drop: impl Fn(&str) -> bool) {
    let text = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..header.len()).filter(|&i| !drop(header[i])).collect();
    let mut out = String::new();
    for line in std::iter::once(header.join(",")).chain(lines.map(str::to_string)) {
        let fields: Vec<&str> = line.split(',').collect();
        out += &keep
            .iter()
            .map(|&i| fields[i])
            .collect::<Vec<_>>()
            .join(",");
        out.push('\n');
    }
    std::fs::write(dir.join(name), out).unwrap();
}

/// A robot record without references (a measured log: positions and efforts only) is read:
/// `identify` runs LS and says why only LS, a method that simulates the loop named alone is
/// refused with the reason, `validate` gives the inverse model's errors and says why there
/// is no simulation; one joint's reference without the other's is refused naming both.
#[test]
fn a_robot_record_without_references_is_identified_by_ls() {
    let dir = tempfile::tempdir().unwrap();
    let robot = simulated_arm(dir.path());
    without_columns(dir.path(), "log.csv", |n| n.starts_with("qg_"));
    let o = idim(dir.path(), &["identify", "log.csv", "--robot", &robot]);
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stdout.starts_with("IDIM-LS of robot planar_2r"),
        "{}",
        o.stdout
    );
    assert!(
        o.stderr
            .contains("has no references (qg_<joint> columns): LS only"),
        "{}",
        o.stderr
    );
    fails(
        dir.path(),
        &[
            "identify", "log.csv", "--robot", &robot, "--method", "didim",
        ],
        "DIDIM simulates the closed loop on the reference, and log.csv has no `qg_<joint>` columns",
    );
    let v = idim(
        dir.path(),
        &[
            "validate", "run.csv", "--with", "log.csv", "--robot", &robot, "--method", "ls",
        ],
    );
    assert!(v.ok, "{}", v.stderr);
    assert!(v.stdout.contains("LS      (all)"), "{}", v.stdout);
    assert!(
        v.stdout
            .contains("LS: no closed-loop simulation: log.csv has no references"),
        "{}",
        v.stdout
    );
    without_columns(dir.path(), "half.csv", |n| n == "qg_elbow");
    fails(
        dir.path(),
        &["identify", "half.csv", "--robot", &robot, "--method", "ls"],
        "column `qg_shoulder` is given and `qg_elbow` is not",
    );
}

/// A joint whose effort the model leaves mostly unexplained is warned of, by name (a log's
/// default filters left 84 % of a joint's torque in the residual, and nothing said so).
#[test]
fn a_joints_unexplained_effort_is_warned_of() {
    let dir = tempfile::tempdir().unwrap();
    let robot_path = simulated_arm(dir.path());
    let robot = idim::robot::RobotDescription::load(Path::new(&robot_path)).unwrap();
    let mut data = idim::robot::data::RobotData::load(&dir.path().join("run.csv"), &robot).unwrap();
    // A force no term has, as large as the elbow's effort: a 7 Hz sine of its RMS, √2 high.
    let rms = (data.tau[1].iter().map(|v| v * v).sum::<f64>() / data.tau[1].len() as f64).sqrt();
    for (tau, t) in data.tau[1].iter_mut().zip(&data.t) {
        *tau += 2f64.sqrt() * rms * (2.0 * std::f64::consts::PI * 7.0 * t).sin();
    }
    let names = robot.model.chain.joint_names();
    std::fs::write(dir.path().join("forced.csv"), data.to_csv(&names, &[])).unwrap();
    let o = idim(
        dir.path(),
        &[
            "identify",
            "forced.csv",
            "--robot",
            &robot_path,
            "--method",
            "ls",
        ],
    );
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stdout.contains("joint `elbow`: the model leaves")
            && o.stdout.contains("of its effort unexplained"),
        "{}",
        o.stdout
    );
    assert!(
        !o.stdout.contains("joint `shoulder`: the model leaves"),
        "{}",
        o.stdout
    );
    let clean = idim(
        dir.path(),
        &[
            "identify",
            "run.csv",
            "--robot",
            &robot_path,
            "--method",
            "ls",
        ],
    );
    assert!(!clean.stdout.contains("unexplained"), "{}", clean.stdout);
}

/// A logger's record (irregular stamps, now and then the same state stamped twice) is
/// refused with its intervals measured and the way to take it named; with `[record] time =
/// "resample"` the repeated rows are dropped and counted, the rest resampled onto the median
/// interval, and LS runs; another `time` is refused saying what is expected.
#[test]
fn a_loggers_irregular_record_is_resampled_when_the_description_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let robot = simulated_arm(dir.path());
    let text = std::fs::read_to_string(dir.path().join("run.csv")).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let mut log = format!("{}\n", lines.next().unwrap());
    let rows: Vec<&str> = lines.collect();
    let (mut k, mut step, mut repeated) = (0, 0, 0);
    while k < rows.len() {
        log += &format!("{}\n", rows[k]);
        if step % 17 == 5 {
            // The same state again, stamped 0.4 ms later.
            let (t, rest) = rows[k].split_once(',').unwrap();
            log += &format!("{},{rest}\n", t.parse::<f64>().unwrap() + 4e-4);
            repeated += 1;
        }
        k += [1, 2, 1, 3][step % 4];
        step += 1;
    }
    std::fs::write(dir.path().join("log.csv"), log).unwrap();
    fails(
        dir.path(),
        &["identify", "log.csv", "--robot", &robot, "--method", "ls"],
        "the intervals range from 0.0004 to 0.003 s): a logger's clock is taken as it is with `[record] time = \"resample\"`",
    );
    let resampling = common::planar_variant(
        dir.path(),
        "log.toml",
        &[("[defaults]", "[record]\ntime = \"resample\"\n\n[defaults]")],
    );
    let resampling = resampling.to_str().unwrap();
    let o = idim(
        dir.path(),
        &[
            "identify", "log.csv", "--robot", resampling, "--method", "ls",
        ],
    );
    assert!(o.ok, "{}", o.stderr);
    assert!(
        o.stderr.contains(&format!("{repeated} of "))
            && o.stderr.contains("repeat the previous row's values"),
        "{repeated} repeated:\n{}",
        o.stderr
    );
    assert!(o.stderr.contains("resampled linearly onto"), "{}", o.stderr);
    assert!(
        o.stdout.starts_with("IDIM-LS of robot planar_2r"),
        "{}",
        o.stdout
    );
    let wrong = common::planar_variant(
        dir.path(),
        "wrong.toml",
        &[("[defaults]", "[record]\ntime = \"fast\"\n\n[defaults]")],
    );
    fails(
        dir.path(),
        &[
            "identify",
            "log.csv",
            "--robot",
            wrong.to_str().unwrap(),
            "--method",
            "ls",
        ],
        "[record] time = \"fast\": expected \"regular\"",
    );
}

/// A record without a time column (the TX40's files) is read at the description's
/// `[record] rate`; a record with both a `t` and a rate, or a rate that is no rate, is
/// refused saying which.
#[test]
fn a_record_without_time_is_read_at_the_described_rate() {
    let dir = tempfile::tempdir().unwrap();
    let robot = simulated_arm(dir.path());
    without_columns(dir.path(), "untimed.csv", |n| n == "t");
    let rated = |name: &str, rate: &str| {
        let edit = format!("[record]\nrate = {rate}\n\n[defaults]");
        let path = common::planar_variant(dir.path(), name, &[("[defaults]", &edit)]);
        path.to_str().unwrap().to_string()
    };
    let at_1khz = rated("rated.toml", "1000");
    let timed = idim(
        dir.path(),
        &[
            "identify", "run.csv", "--robot", &robot, "--method", "ls", "--format", "json",
        ],
    );
    let untimed = idim(
        dir.path(),
        &[
            "identify",
            "untimed.csv",
            "--robot",
            &at_1khz,
            "--method",
            "ls",
            "--format",
            "json",
        ],
    );
    assert!(untimed.ok, "{}", untimed.stderr);
    let values = |o: &Outcome| -> Vec<f64> {
        let json: serde_json::Value = serde_json::from_str(&o.stdout).unwrap();
        json["results"][0]["base_parameters"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["value"].as_f64().unwrap())
            .collect()
    };
    let (a, b) = (values(&timed), values(&untimed));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1e-9), "{a:?}\n{b:?}");
    }
    fails(
        dir.path(),
        &["identify", "run.csv", "--robot", &at_1khz, "--method", "ls"],
        "the record has a column `t` and the description a [record] rate = 1000: give one of them",
    );
    fails(
        dir.path(),
        &[
            "identify",
            "untimed.csv",
            "--robot",
            &robot,
            "--method",
            "ls",
        ],
        "no column `t`",
    );
    let zero = rated("zero.toml", "0");
    fails(
        dir.path(),
        &[
            "identify",
            "untimed.csv",
            "--robot",
            &zero,
            "--method",
            "ls",
        ],
        "[record] rate = 0: expected a sample rate above 0",
    );
}
