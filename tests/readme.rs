//! The README's generated parts are current: the settings reference (from the settings
//! table) and the commands' shell completions and man page build. A change to the table
//! rewrites the README's copy with `IDIM_BLESS=1 cargo test --test readme`.

mod common;

use std::path::Path;
use std::process::Command;

use common::idim_ok as idim;

const BEGIN: &str = "<!-- settings reference: generated from src/settings/table.rs -->\n";
const END: &str = "<!-- end of settings reference -->";

/// Held while a test reads and rewrites a document: the settings reference and the screens
/// both rewrite the README when blessing, and tests run side by side (without it, one
/// test's write of the old text undid the other's).
static DOCUMENTS: std::sync::Mutex<()> = std::sync::Mutex::new(());

fn readme_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")
}

#[test]
fn the_settings_reference_in_the_readme_is_current() {
    let path = readme_path();
    let _documents = DOCUMENTS.lock().unwrap_or_else(|e| e.into_inner());
    let text = std::fs::read_to_string(&path).expect("README.md");
    let start = text
        .find(BEGIN)
        .expect("the README has the settings reference markers")
        + BEGIN.len();
    let end = start + text[start..].find(END).expect("the end marker");
    let want = idim::settings::reference::markdown();
    if std::env::var_os("IDIM_BLESS").is_some() {
        let new = format!("{}{want}{}", &text[..start], &text[end..]);
        std::fs::write(&path, new).expect("README.md written");
        return;
    }
    assert_eq!(
        &text[start..end],
        want,
        "the README's settings reference is stale: run IDIM_BLESS=1 cargo test --test readme"
    );
}

#[test]
fn every_setting_has_a_flag_a_default_and_help() {
    for s in idim::settings::SETTINGS {
        assert!(
            !s.flag.is_empty() && !s.default.is_empty() && !s.help_line().is_empty(),
            "{}",
            s.key
        );
    }
}

#[test]
fn completions_and_the_man_page_name_every_setting_flag() {
    let bash = idim(&["completions", "bash"]);
    let man = idim(&["man"]);
    assert!(
        man.starts_with(".ie") || man.contains(".TH"),
        "not roff:\n{}",
        &man[..man.len().min(200)]
    );
    for s in idim::settings::SETTINGS {
        assert!(
            bash.contains(&format!("--{}", s.flag)),
            "bash completion lacks --{}",
            s.flag
        );
    }
    for shell in ["zsh", "fish"] {
        assert!(idim(&["completions", shell]).contains("max-ar"), "{shell}");
    }
}

/// The screens of the README (the main one) and of docs/interface.md (all of them), made by
/// `idim tui DATA_EMPS.mat --script tests/screens/NAME.script`.
#[test]
#[ignore = "needs the EMPS files (set IDIM_EMPS_DIR)"]
fn the_screen_captures_in_the_docs_are_current() {
    let dir = std::env::var("IDIM_EMPS_DIR").expect("IDIM_EMPS_DIR names the EMPS folder");
    let data = Path::new(&dir).join("DATA_EMPS.mat");
    assert!(data.is_file(), "{} is missing", data.display());
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs: [(&str, &[&str]); 2] = [
        ("README.md", &["main"]),
        (
            "docs/interface.md",
            &["main", "iterations", "history", "signals", "montecarlo"],
        ),
    ];
    let mut stale = Vec::new();
    let _documents = DOCUMENTS.lock().unwrap_or_else(|e| e.into_inner());
    for (doc, names) in docs {
        let path = root.join(doc);
        let mut text = std::fs::read_to_string(&path).expect("the document");
        for name in names {
            let block = format!("```text\n{}\n```\n", capture(&data, name).trim_end());
            let begin = format!("<!-- screen {name} -->\n");
            let start = text
                .find(&begin)
                .unwrap_or_else(|| panic!("{doc}: no `{begin}` marker"))
                + begin.len();
            let end = start
                + text[start..]
                    .find("<!-- end screen -->")
                    .expect("an end marker");
            if text[start..end] != block {
                stale.push(format!("{doc}: {name}"));
                text = format!("{}{block}{}", &text[..start], &text[end..]);
            }
        }
        if std::env::var_os("IDIM_BLESS").is_some() {
            std::fs::write(&path, text).expect("the document written");
        }
    }
    assert!(
        std::env::var_os("IDIM_BLESS").is_some() || stale.is_empty(),
        "stale screens {stale:?}: run IDIM_BLESS=1 cargo test --test readme -- --include-ignored"
    );
}

/// The screen a script of `tests/screens/` ends on, at 100×30.
fn capture(data: &Path, name: &str) -> String {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("tests/screens/{name}.script"));
    let out = Command::new(env!("CARGO_BIN_EXE_idim"))
        .args([
            "tui",
            data.to_str().unwrap(),
            "--script",
            script.to_str().unwrap(),
            "--size",
            "100x30",
        ])
        .env("LC_ALL", "C.UTF-8")
        .output()
        .expect("idim runs");
    assert!(
        out.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The README stays the user's document: short, with the two commands of its quick start.
#[test]
fn the_readme_is_short_and_starts_in_two_commands() {
    let text = std::fs::read_to_string(readme_path()).expect("README.md");
    assert!(text.lines().count() < 400, "{} lines", text.lines().count());
    let quick = &text[text.find("## Quick start").expect("a quick start")..];
    let quick = &quick[..quick[3..].find("\n## ").map_or(quick.len(), |i| i + 3)];
    let commands: Vec<&str> = quick
        .lines()
        .filter(|l| l.starts_with("    ") && !l.trim().is_empty())
        .collect();
    assert_eq!(commands.len(), 2, "{commands:?}");
    assert!(commands[0].contains("cargo run") && commands[1].contains("cargo test"));
    for link in [
        "docs/interface.md",
        "docs/contributing.md",
        "docs/performance.md",
    ] {
        assert!(text.contains(link), "no link to {link}");
        assert!(Path::new(env!("CARGO_MANIFEST_DIR")).join(link).is_file());
    }
}
