//! The Monte Carlo: deterministic whatever the number of threads, and shards merge into
//! exactly the summary of one run.

mod common;

use idim::montecarlo::{JsonlLine, McConfig, read_jsonl, summarise};
use idim::settings::{Preset, RawSettings};
use idim::synthetic::NoisePreset;

/// A Monte Carlo small enough to shard four ways in a test: 8 runs from seed 3, one setting.
const SMALL_RUN: [&str; 8] = [
    "--runs",
    "8",
    "--seed",
    "3",
    "--setting",
    "good",
    "--format",
    "json",
];

fn config() -> McConfig {
    common::classic_monte_carlo(
        NoisePreset::Paper.into(),
        vec![
            (
                "good".into(),
                RawSettings {
                    preset: Some(Preset::Good),
                    ..Default::default()
                },
            ),
            (
                "poor".into(),
                RawSettings {
                    preset: Some(Preset::Poor),
                    ..Default::default()
                },
            ),
        ],
        idim::method::Method::ALL.to_vec(),
    )
}

fn jsonl(config: &McConfig, records: &[idim::montecarlo::RunRecord]) -> String {
    let mut text = serde_json::to_string(&JsonlLine::Header {
        config: Box::new(config.clone()),
    })
    .unwrap()
        + "\n";
    for r in records {
        text += &(serde_json::to_string(&JsonlLine::Run { record: r.clone() }).unwrap() + "\n");
    }
    text
}

#[test]
fn the_summary_does_not_depend_on_threads_and_shards_merge_exactly() {
    let c = config();
    let one = c.run(10, 4, 1, &|_| {}).unwrap();
    let two = c.run(10, 4, 2, &|_| {}).unwrap();
    assert_eq!(one, two, "records differ between 1 and 2 threads");
    let s1 = serde_json::to_string(&summarise(&c, &one).unwrap()).unwrap();
    let s2 = serde_json::to_string(&summarise(&c, &two).unwrap()).unwrap();
    assert_eq!(s1, s2);
    // Two shards: seeds 10..11 and 12..13, merged through their JSONL files, in any order.
    let a = c.run(10, 2, 2, &|_| {}).unwrap();
    let b = c.run(12, 2, 1, &|_| {}).unwrap();
    let (merged_config, records) = read_jsonl(&[
        ("b.jsonl".into(), jsonl(&c, &b)),
        ("a.jsonl".into(), jsonl(&c, &a)),
    ])
    .unwrap();
    assert_eq!(merged_config, c);
    let merged = serde_json::to_string(&summarise(&merged_config, &records).unwrap()).unwrap();
    assert_eq!(merged, s1, "merged shards differ from one run");
}

#[test]
fn overlapping_or_mismatched_shards_are_refused() {
    let c = config();
    let a = c.run(1, 2, 2, &|_| {}).unwrap();
    let (cfg, mut records) = read_jsonl(&[("a.jsonl".into(), jsonl(&c, &a))]).unwrap();
    records.extend(a.clone());
    let err = summarise(&cfg, &records).unwrap_err().to_string();
    assert!(err.contains("appears twice"), "{err}");
    let mut other = c.clone();
    other.noise = NoisePreset::White.into();
    let err = read_jsonl(&[
        ("a.jsonl".into(), jsonl(&c, &a)),
        ("b.jsonl".into(), jsonl(&other, &a)),
    ])
    .unwrap_err()
    .to_string();
    assert!(err.contains("b.jsonl") && err.contains("differs"), "{err}");
}

#[test]
fn summary_statistics_are_those_of_the_runs() {
    let c = config();
    let records = c.run(1, 5, 2, &|_| {}).unwrap();
    let s = summarise(&c, &records).unwrap();
    assert_eq!(s.runs, 5);
    let poor_ls = s
        .results
        .iter()
        .find(|m| m.setting == "poor" && m.method == idim::result::Method::Ls)
        .unwrap();
    let m = &poor_ls.parameters["M"];
    let values: Vec<f64> = records
        .iter()
        .map(|r| {
            r.settings
                .iter()
                .find(|x| x.setting == "poor")
                .unwrap()
                .methods[0]
                .theta[0]
        })
        .collect();
    let mean = values.iter().sum::<f64>() / 5.0;
    let sd = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
    assert!((m.mean - mean).abs() < 1e-12 && (m.emp_std - sd).abs() < 1e-12);
    assert!((m.bias_pct - 100.0 * (mean - 95.1089) / 95.1089).abs() < 1e-9);
    assert!(m.ratio_ci[0] < m.ratio && m.ratio < m.ratio_ci[1]);
    // The paper's poor-setting effect: LS mass biased low.
    assert!(m.bias_pct < -10.0, "LS mass bias {} %", m.bias_pct);
}

/// `--trajectory speeds`: every run follows the speed ladder, the configuration says so in
/// its JSON and reads back, and the trapezoid (the default) is left out of what is written,
/// so that earlier records and outputs read and print as before.
#[test]
fn a_ladder_monte_carlo_runs_on_the_ladder_and_says_so() {
    use idim::synthetic::{EMPS_TS, ReferenceShape, speed_ladder_reference, trapezoid_reference};
    let trapezoid = config();
    assert_eq!(
        trapezoid.experiment(1).reference,
        trapezoid_reference(EMPS_TS, 1)
    );
    let written = serde_json::to_string(&trapezoid).unwrap();
    assert!(!written.contains("trajectory"), "{written}");
    let ladder = McConfig {
        trajectory: ReferenceShape::Speeds,
        laps: ReferenceShape::Speeds.default_laps(),
        ..config()
    };
    assert_eq!(
        ladder.experiment(1).reference,
        speed_ladder_reference(EMPS_TS, 2)
    );
    let written = serde_json::to_string(&ladder).unwrap();
    assert!(written.contains(r#""trajectory":"speeds""#), "{written}");
    let back: McConfig = serde_json::from_str(&written).unwrap();
    assert_eq!(back, ladder);
}

/// Shards that leave seeds out between them are refused: the summary says "seeds a..b" and
/// would claim runs it does not hold (seeds 10, 11, 14 and 15 had been summarised as
/// "4 runs (seeds 10..13)").
#[test]
fn shards_that_leave_seeds_out_are_refused() {
    let c = config();
    let mut records = c.run(10, 2, 2, &|_| {}).unwrap();
    records.extend(c.run(14, 2, 2, &|_| {}).unwrap());
    let err = summarise(&c, &records).unwrap_err().to_string();
    assert!(err.contains("leave out seeds 12..13"), "{err}");
    let one_gap = idim::montecarlo::missing_seeds([1, 2, 4].into_iter()).unwrap();
    assert!(one_gap.contains("leave out seed 3:"), "{one_gap}");
    assert_eq!(idim::montecarlo::missing_seeds([1, 2, 3].into_iter()), None);
}

/// Issue 35: `--shard K/N` splits the seeds into N contiguous, near-equal parts; four
/// shards run as separate processes, each writing its per-run file, merge into exactly the
/// one big run's summary (the JSON byte for byte). The parts cover the seeds once, and a
/// malformed K/N is refused with what was expected.
#[test]
fn four_shard_processes_merge_into_the_one_big_run() {
    use idim::montecarlo::Shard;
    for (runs, count) in [(100, 4), (10, 3), (7, 7), (1000, 9)] {
        let mut next = 5;
        for index in 1..=count {
            let (seed, n) = Shard { index, count }.seeds(5, runs);
            assert_eq!(seed, next, "{runs} runs, shard {index}/{count}");
            assert!(n.abs_diff(runs / count) <= 1);
            next = seed + n as u64;
        }
        assert_eq!(next, 5 + runs as u64);
    }
    for bad in ["0/4", "5/4", "4", "a/b", "1/0"] {
        assert!(bad.parse::<Shard>().unwrap_err().contains("K/N"), "{bad}");
    }
    let too_small = common::idim_fails(
        std::path::Path::new("."),
        &["montecarlo", "--runs", "3", "--shard", "1/2"],
    );
    assert!(
        too_small.contains("--shard 1/2 of --runs 3 has 1 run"),
        "{too_small}"
    );
    let dir = tempfile::tempdir().unwrap();
    let common_args: Vec<&str> = std::iter::once("montecarlo").chain(SMALL_RUN).collect();
    let whole = common::idim_ok(&common_args);
    let shards: Vec<std::path::PathBuf> = (1..=4)
        .map(|k| dir.path().join(format!("shard{k}.jsonl")))
        .collect();
    let children: Vec<std::process::Child> = shards
        .iter()
        .enumerate()
        .map(|(k, path)| {
            std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
                .args(&common_args)
                .args([
                    "--shard",
                    &format!("{}/4", k + 1),
                    "--per-run",
                    path.to_str().unwrap(),
                ])
                .stdout(std::process::Stdio::null())
                .spawn()
                .expect("idim starts")
        })
        .collect();
    for mut child in children {
        assert!(child.wait().unwrap().success());
    }
    let mut merge = vec!["montecarlo", "merge", "--format", "json"];
    merge.extend(shards.iter().map(|p| p.to_str().unwrap()));
    assert_eq!(common::idim_ok(&merge), whole);
}

/// Issue 35: `idim montecarlo plan` writes the Slurm array script; its body, run by `sh` as
/// four array tasks would run it (SLURM_ARRAY_TASK_ID 1–4), writes the shards' files, and
/// their merge is the one big run's JSON byte for byte. The GNU parallel script is valid
/// `sh` (GNU parallel is not on this machine to run it).
#[test]
fn the_plan_s_array_tasks_merge_into_the_one_big_run() {
    let dir = tempfile::tempdir().unwrap();
    let mc_args = SMALL_RUN;
    let whole = common::idim_ok(&[&["montecarlo"][..], &mc_args].concat());
    let idim = env!("CARGO_BIN_EXE_idim");
    let plan = |scheduler: &str| {
        common::idim_ok(
            &[
                &[
                    "montecarlo",
                    "plan",
                    "--shards",
                    "4",
                    "--scheduler",
                    scheduler,
                ][..],
                &["--idim", idim, "--"],
                &mc_args,
            ]
            .concat(),
        )
    };
    let script = dir.path().join("array.sh");
    std::fs::write(&script, plan("slurm")).unwrap();
    for task in 1..=4 {
        let status = std::process::Command::new("sh")
            .arg(&script)
            .current_dir(dir.path())
            .env("SLURM_ARRAY_TASK_ID", task.to_string())
            .status()
            .unwrap();
        assert!(status.success(), "array task {task}");
    }
    let files: Vec<String> = (1..=4)
        .map(|k| {
            dir.path()
                .join(format!("shard-{k}.jsonl"))
                .display()
                .to_string()
        })
        .collect();
    let mut merge = vec!["montecarlo", "merge", "--format", "json"];
    merge.extend(files.iter().map(String::as_str));
    assert_eq!(common::idim_ok(&merge), whole);

    let parallel = dir.path().join("parallel.sh");
    std::fs::write(&parallel, plan("parallel")).unwrap();
    let syntax = std::process::Command::new("sh")
        .arg("-n")
        .arg(&parallel)
        .status()
        .unwrap();
    assert!(
        syntax.success(),
        "{}",
        std::fs::read_to_string(&parallel).unwrap()
    );
}

/// What the plan sets itself is refused in the Monte Carlo's arguments, and so is a shard
/// of fewer than two runs, before any script is written.
#[test]
fn a_plan_refuses_what_it_sets_and_shards_too_small() {
    let dir = tempfile::tempdir().unwrap();
    let error = common::idim_fails(
        dir.path(),
        &[
            "montecarlo",
            "plan",
            "--shards",
            "2",
            "--",
            "--runs",
            "8",
            "--threads",
            "2",
        ],
    );
    assert!(error.contains("--threads is set by the plan"), "{error}");
    let error = common::idim_fails(
        dir.path(),
        &["montecarlo", "plan", "--shards", "8", "--", "--runs", "8"],
    );
    assert!(
        error.contains("--shard 8/8 of --runs 8 has 1 run"),
        "{error}"
    );
}
