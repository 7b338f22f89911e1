//! Property-based tests of every reader of user input: arbitrary bytes, and arbitrary
//! mutations of valid files, never panic, never hang, and every error names its file.
//! (CI runs them with the rest; proptest's default 256 cases per property, fewer where a
//! case computes.)

use std::io::Write as _;

use idim::dataset::Dataset;
use proptest::prelude::*;

/// A valid CSV data set of `rows` samples (a moving axis with a controller output).
fn valid_csv(rows: usize) -> String {
    let mut s = String::from("# kp = 160.18\nt,qm,qg,vir\n");
    for k in 0..rows {
        let t = k as f64 * 1e-3;
        let q = 0.1 * (3.0 * t).sin();
        s.push_str(&format!("{t},{q},{q},{}\n", (5.0 * t).cos()));
    }
    s
}

/// A valid MAT v5 file of the same data: uncompressed double vectors, or one compressed
/// element per variable.
fn valid_mat(rows: usize, compressed: bool) -> Vec<u8> {
    let mut out = vec![b' '; 116];
    out[..25].copy_from_slice(b"MATLAB 5.0 MAT-file, test");
    out.extend_from_slice(&[0; 8]);
    out.extend_from_slice(&0x0100u16.to_le_bytes());
    out.extend_from_slice(b"IM");
    let t: Vec<f64> = (0..rows).map(|k| k as f64 * 1e-3).collect();
    let q: Vec<f64> = t.iter().map(|t| 0.1 * (3.0 * t).sin()).collect();
    let v: Vec<f64> = t.iter().map(|t| (5.0 * t).cos()).collect();
    for (name, values) in [("t", &t), ("qm", &q), ("qg", &q), ("vir", &v)] {
        let matrix = matrix_element(name, values);
        if compressed {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
            z.write_all(&matrix).unwrap();
            let z = z.finish().unwrap();
            out.extend_from_slice(&15u32.to_le_bytes());
            out.extend_from_slice(&(z.len() as u32).to_le_bytes());
            out.extend_from_slice(&z);
        } else {
            out.extend_from_slice(&matrix);
        }
    }
    out
}

fn element(kind: u32, data: &[u8]) -> Vec<u8> {
    let mut out = kind.to_le_bytes().to_vec();
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(data);
    out.resize(out.len().div_ceil(8) * 8, 0);
    out
}

fn matrix_element(name: &str, values: &[f64]) -> Vec<u8> {
    let mut body = element(6, &[6u32.to_le_bytes(), 0u32.to_le_bytes()].concat());
    body.extend(element(
        5,
        &[(values.len() as i32).to_le_bytes(), 1i32.to_le_bytes()].concat(),
    ));
    body.extend(element(1, name.as_bytes()));
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    body.extend(element(9, &bytes));
    element(14, &body)
}

/// `bytes` with `edits` applied: (position share, kind, byte) → flip, insert or delete.
fn mutate(mut bytes: Vec<u8>, edits: &[(f64, u8, u8)]) -> Vec<u8> {
    for &(at, kind, byte) in edits {
        if bytes.is_empty() {
            break;
        }
        let i = ((at * bytes.len() as f64) as usize).min(bytes.len() - 1);
        match kind % 3 {
            0 => bytes[i] ^= byte | 1,
            1 => bytes.insert(i, byte),
            _ => {
                bytes.remove(i);
            }
        }
    }
    bytes
}

fn edits() -> impl Strategy<Value = Vec<(f64, u8, u8)>> {
    prop::collection::vec((0.0..1.0f64, any::<u8>(), any::<u8>()), 1..8)
}

/// Loads `bytes` as a file named `name` and checks the error, if any, names it.
fn load_named(name: &str, bytes: &[u8]) -> Result<(), TestCaseError> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).unwrap();
    if let Err(e) = Dataset::load(&path) {
        let text = e.to_string();
        prop_assert!(text.contains(name), "error does not name the file: {text}");
        prop_assert!(text.lines().count() == 1, "more than one line: {text}");
    }
    Ok(())
}

#[test]
fn the_valid_files_are_valid() {
    Dataset::from_csv_str("v.csv", &valid_csv(400)).unwrap();
    for compressed in [false, true] {
        let bytes = valid_mat(400, compressed);
        let vars = idim::matv5::read(&bytes).unwrap();
        assert_eq!(vars.len(), 4);
        assert_eq!(vars[1].name, "qm");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("valid.mat");
        std::fs::write(&path, &bytes).unwrap();
        let data = Dataset::load(&path).unwrap();
        assert_eq!(data.len(), 400);
    }
}

proptest! {
    #[test]
    fn csv_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2000)) {
        // Either a data set that passed every check, or an error that names the file.
        match Dataset::from_csv_str("x.csv", &String::from_utf8_lossy(&bytes)) {
            Ok(d) => prop_assert!(d.len() >= 300 && d.qm.iter().all(|v| v.is_finite())),
            Err(e) => prop_assert!(e.to_string().contains("x.csv"), "{e}"),
        }
    }

    #[test]
    fn mutated_csv_files_give_an_error_naming_the_file_or_data(e in edits()) {
        let bytes = mutate(valid_csv(400).into_bytes(), &e);
        load_named("mutated.csv", &bytes)?;
    }

    #[test]
    fn mat_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..4000)) {
        // Variables only from bytes that hold at least the 128-byte header, else a reason in
        // words.
        match idim::matv5::read(&bytes) {
            Ok(_) => prop_assert!(bytes.len() >= 128),
            Err(e) => prop_assert!(e.to_string().len() > 10, "{e}"),
        }
    }

    #[test]
    fn mutated_mat_files_give_an_error_naming_the_file_or_data(e in edits(), compressed in any::<bool>()) {
        let bytes = mutate(valid_mat(400, compressed), &e);
        load_named("mutated.mat", &bytes)?;
    }

    #[test]
    fn settings_files_never_panic(text in "[a-z_ =\"0-9.,\\[\\]\n-]{0,200}") {
        if let Err(e) = idim::settings::file::parse(&text) {
            prop_assert!(!e.is_empty());
        }
    }

    #[test]
    fn theme_files_never_panic_and_name_the_file(text in "[a-z_ =\"#0-9\\[\\]\n]{0,200}") {
        if let Err(e) = idim::tui::theme::Theme::parse("user.toml", &text, 0) {
            prop_assert!(e.to_string().contains("user.toml"), "{e}");
        }
    }

    #[test]
    fn any_raw_settings_validate_or_name_a_setting(
        fq in prop::option::of(-1e3..1e4f64),
        fp in prop::option::of(-1e3..1e4f64),
        nd in prop::option::of(0usize..100_000),
        max_ar in prop::option::of(0usize..1000),
        kp in prop::option::of(-10.0..1e6f64),
        delay in prop::option::of(0usize..5),
        theta0 in prop::option::of(prop::collection::vec(-1e3..1e3f64, 0..6)),
        acf_lags in prop::option::of(0usize..10_000),
    ) {
        let raw = idim::settings::RawSettings {
            fq, fp, nd, max_ar, kp, delay, theta0, acf_lags, ..Default::default()
        };
        if let Err(e) = raw.validate(1000.0, &Default::default()) {
            prop_assert!(e.to_string().starts_with("invalid setting `"), "{e}");
        }
    }
}

/// Script lines from a small alphabet of real words, numbers and junk.
fn script_line() -> impl Strategy<Value = String> {
    let words = prop::sample::select(vec![
        "set",
        "select",
        "knob",
        "method",
        "fq",
        "max_ar",
        "kp",
        "nd",
        "aiv",
        "iv",
        "ls",
        "step",
        "run",
        "reset",
        "key",
        "j",
        "k",
        "l",
        "h",
        "Enter",
        "Esc",
        "q",
        "mc_runs",
        "x",
        "-1",
        "0",
        "1e9",
        "nan",
        "70",
        "snapshot",
        "toggle_signals",
        "help",
        "",
    ]);
    prop::collection::vec(words, 0..4).prop_map(|w| w.join(" "))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn script_lines_never_panic(lines in prop::collection::vec(script_line(), 1..4)) {
        let data = idim::embedded::default_dataset().unwrap();
        let options = idim::tui::Options { theme: Some("dark".into()), ..Default::default() };
        let launch = idim::tui::launch(&options, data).unwrap();
        let mut session = idim::tui::script::Headless::new(launch.data, launch.app, 80, 24);
        for line in &lines {
            // A line runs or is refused with a reason; either way the screen is whole.
            if let Err(message) = session.line(line) {
                prop_assert!(!message.trim().is_empty(), "{line:?}: an empty error");
            }
            prop_assert_eq!(session.screen().lines().count(), 24, "{:?}", line);
            if session.app.quit {
                break;
            }
        }
    }
}
