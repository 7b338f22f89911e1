//! The interface without a terminal: pure state transitions, whole screens at fixed sizes
//! (insta snapshots of the text), a scripted session, and the numbers on screen against the
//! batch command's.

use std::sync::Arc;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use idim::embedded::default_dataset;
use idim::identify::identify;
use idim::result::Method;
use idim::tui::Options as TuiArgs;
use idim::tui::action::Action;
use idim::tui::app::{App, Command, Overlay, Screen, StatusKind};
use idim::tui::script::Headless;
use idim::tui::view::estimates::cell;
use idim::tui::{Launch, launch};

fn app_with(args: TuiArgs) -> (Arc<idim::dataset::Dataset>, App) {
    let Launch { data, app } = launch(&args, default_dataset().unwrap()).unwrap();
    (data, app)
}

/// An app on the embedded data with the model `terms` (the grammar of `--model`).
fn app_with_model(terms: &str) -> (Arc<idim::dataset::Dataset>, App) {
    app_with(TuiArgs {
        settings: idim::settings::RawSettings {
            model: Some(idim::model::Terms(idim::model::parse_terms(terms).unwrap())),
            ..Default::default()
        },
        theme: Some("dark".into()),
        ..Default::default()
    })
}

fn headless(width: u16, height: u16, ascii: bool) -> Headless {
    let (data, app) = app_with(TuiArgs {
        ascii,
        theme: Some("dark".into()),
        ..Default::default()
    });
    Headless::new(data, app, width, height)
}

fn key(c: char) -> KeyEvent {
    KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)
}

/// Ctrl-U: clears the text being typed (which starts as the value in force).
fn ctrl_u() -> KeyEvent {
    KeyEvent::new(KeyCode::Char('u'), KeyModifiers::CONTROL)
}

#[test]
fn turning_a_knob_asks_for_a_recompute_with_validated_settings() {
    let (_, mut app) = app_with(TuiArgs::default());
    let before = app.settings.clone();
    // The first knob is fq: → raises it by 5 Hz.
    let commands = app.update(Action::Increase);
    match commands.as_slice() {
        [Command::Recompute { settings: s, .. }] => assert_eq!(s.fq(), before.fq() + 5.0),
        other => panic!("expected one recompute, got {other:?}"),
    }
    assert_eq!(app.settings.fq(), 65.0);
    assert!(app.computing());
}

#[test]
fn fp_and_nd_follow_each_other() {
    let (_, mut app) = app_with(TuiArgs::default());
    app.update(Action::Down); // fp
    app.update(Action::Increase); // 45 Hz → nd = round(400/45) = 9
    assert_eq!(app.settings.nd(), 9);
    app.update(Action::Down); // nd
    app.update(Action::Increase); // nd 10 → fp = 40 Hz again
    assert_eq!(app.settings.nd(), 10);
    assert!((app.settings.fp() - 40.0).abs() < 1e-12);
}

#[test]
fn an_invalid_value_is_refused_and_the_last_valid_settings_stay() {
    let (_, mut app) = app_with(TuiArgs::default());
    let before = app.settings.clone();
    app.update(Action::Edit);
    app.key(ctrl_u());
    for c in "900".chars() {
        app.key(key(c));
    }
    let commands = app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    assert!(commands.is_empty());
    assert_eq!(app.settings, before);
    let (message, kind) = app.status.clone().unwrap();
    assert_eq!(kind, StatusKind::Error);
    assert!(
        message.contains("fq") && message.contains("Nyquist"),
        "{message}"
    );
    // Non-numbers too.
    app.update(Action::Edit);
    app.key(ctrl_u());
    app.key(key('x'));
    assert!(
        app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE))
            .is_empty()
    );
    let message = app.status.clone().unwrap().0;
    assert!(
        message.contains("fq: expected a number, found `x`"),
        "{message}"
    );
}

#[test]
fn quitting_by_q_and_ctrl_c_never_by_esc() {
    for k in [
        key('q'),
        KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL),
    ] {
        let (_, mut app) = app_with(TuiArgs::default());
        app.key(k);
        assert!(app.quit, "{k:?}");
    }
    // Esc closes help first, and on the main screen it only says how to quit (issue 18: one
    // Esc, or Esc Esc from the signals, lost the session).
    let esc = KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE);
    let (_, mut app) = app_with(TuiArgs::default());
    app.update(Action::ToggleHelp);
    app.update(Action::Cancel);
    assert!(!app.quit && app.overlay().is_none());
    app.key(esc);
    assert!(!app.quit);
    assert!(app.status.as_ref().unwrap().0.contains("q quits"));
    app.key(key('v'));
    app.key(esc);
    app.key(esc);
    assert!(!app.quit && app.screen() == Screen::Main);
}

/// An app on the embedded data as the live interface has it (asking before `q` quits),
/// writing its settings into `dir`.
fn live(dir: &std::path::Path) -> App {
    let (_, mut app) = app_with(TuiArgs::default());
    app.config_path = dir.join("idim.toml");
    app.ask_before_quit = true;
    app
}

/// Issue 34: `q` quit with knob turns not written, without a word. In the live interface it
/// now names them once and quits on a second `q`; another key in between, a write, or
/// Ctrl-C end the question; a script's `q` still quits at once.
#[test]
fn q_with_settings_not_written_asks_once_in_the_live_interface() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _, worker) = started(TuiArgs::default());
    let mut app = live(dir.path());
    app.key(key('q'));
    assert!(app.quit, "nothing turned: q quits");
    let mut app = live(dir.path());
    worker.send(app.update(Action::Increase));
    settle(&mut app, &worker);
    app.key(key('q'));
    assert!(!app.quit);
    let message = app.status.clone().unwrap().0;
    assert!(
        message.contains("fq not written") && message.contains("q again"),
        "{message}"
    );
    app.key(key('j'));
    app.key(key('q'));
    assert!(!app.quit, "a key in between asks again");
    app.key(key('q'));
    assert!(app.quit, "q q quits");
    let mut app = live(dir.path());
    worker.send(app.update(Action::Increase));
    settle(&mut app, &worker);
    worker.send(app.key(key('w')));
    settle(&mut app, &worker);
    assert!(dir.path().join("idim.toml").exists());
    app.key(key('q'));
    assert!(app.quit, "written: q quits");
    let mut app = live(dir.path());
    app.update(Action::Increase);
    app.key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    assert!(app.quit, "Ctrl-C quits at once");
    let (_, mut app) = app_with(TuiArgs::default());
    app.update(Action::Increase);
    app.key(key('q'));
    assert!(app.quit, "a script's q quits at once");
    drop(data);
}

/// Issue 18: keys passed through the help and the warnings (`l` turned fq behind them), `j`
/// on the θ table moved the hidden knob selection, and `l` on the "terminal too small"
/// screen changed fq. Nothing hidden changes now.
#[test]
fn keys_act_only_on_what_is_shown() {
    let (_, mut app) = app_with(TuiArgs::default());
    app.start();
    for overlay in [Action::ToggleHelp, Action::ToggleWarnings] {
        app.update(overlay);
        for k in [
            'l', 'h', 's', 'S', 'x', 'j', 'k', 'm', 'r', 'R', 'p', 'u', 'w', 'e',
        ] {
            assert!(app.key(key(k)).is_empty(), "{k} acted behind {overlay:?}");
        }
        assert!(app.overlay().is_some() && app.selected_knob == 0);
        app.update(Action::Cancel);
    }
    app.key(key('t'));
    assert_eq!(app.screen(), Screen::History);
    app.key(key('j'));
    app.key(key('j'));
    assert_eq!(app.selected_knob, 0, "the hidden knob selection moved");
    app.key(key('t'));
    app.set_terminal_size(50, 15);
    for k in ['l', 'h', 's', 'j', 'v', '?'] {
        assert!(
            app.key(key(k)).is_empty(),
            "{k} acted on the too-small screen"
        );
    }
    assert!(app.overlay().is_none() && app.screen() == Screen::Main && app.selected_knob == 0);
    app.key(key('q'));
    assert!(app.quit, "q still quits");
}

/// An arrow key whose sequence arrives split (Esc, then `[`, then `A`) acts as nothing; a
/// `[` typed well after an Esc is the key `[`.
#[test]
fn a_split_escape_sequence_is_dropped() {
    use idim::tui::action::SplitEscape;
    let esc = KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE);
    let t0 = std::time::Instant::now();
    let ms = |n| t0 + std::time::Duration::from_millis(n);
    let mut joiner = SplitEscape::default();
    assert_eq!(joiner.filter(esc, ms(0)), Some(esc));
    assert_eq!(joiner.filter(key('['), ms(5)), None);
    assert_eq!(joiner.filter(key('1'), ms(6)), None);
    assert_eq!(joiner.filter(key(';'), ms(6)), None);
    assert_eq!(joiner.filter(key('A'), ms(7)), None);
    assert_eq!(joiner.filter(key('l'), ms(8)), Some(key('l')));
    assert_eq!(joiner.filter(esc, ms(100)), Some(esc));
    assert_eq!(joiner.filter(key('['), ms(400)), Some(key('[')));
}

#[test]
fn stepping_needs_an_iterative_method_that_has_not_stopped() {
    let mut h = headless(100, 30, false);
    h.app.update(Action::SelectMethod(Method::Ls));
    assert!(h.app.update(Action::Step).is_empty());
    h.app.update(Action::SelectMethod(Method::Iv));
    assert!(
        h.app.update(Action::Step).is_empty(),
        "IV has converged already"
    );
    assert!(h.app.status.clone().unwrap().0.contains("x restarts"));
    let commands = h.app.update(Action::ResetIterations);
    assert_eq!(commands, vec![Command::Reset(Method::Iv)]);
}

#[test]
fn browsing_iterations_moves_the_cursor_within_the_history() {
    let mut h = headless(100, 30, false);
    h.app.update(Action::SelectMethod(Method::Aiv));
    let last = h.app.result(Method::Aiv).unwrap().history.len();
    assert_eq!(h.app.shown_iteration(Method::Aiv), Some(last));
    h.app.update(Action::PrevIteration);
    assert_eq!(h.app.shown_iteration(Method::Aiv), Some(last - 1));
    for _ in 0..100 {
        h.app.update(Action::PrevIteration);
    }
    assert_eq!(h.app.shown_iteration(Method::Aiv), Some(1));
    let first = h.app.shown_estimate(Method::Aiv).unwrap().theta.clone();
    assert_eq!(
        first,
        h.app.result(Method::Aiv).unwrap().history[0].estimate.theta
    );
    for _ in 0..100 {
        h.app.update(Action::NextIteration);
    }
    assert_eq!(h.app.shown_iteration(Method::Aiv), Some(last));
}

#[test]
fn main_screen_at_100x30() {
    insta::assert_snapshot!("main_100x30", headless(100, 30, false).screen());
}

#[test]
fn main_screen_at_80x24() {
    insta::assert_snapshot!("main_80x24", headless(80, 24, false).screen());
}

#[test]
fn main_screen_in_ascii() {
    let screen = headless(100, 30, true).screen();
    assert!(screen.is_ascii(), "non-ASCII characters in --ascii mode");
    insta::assert_snapshot!("main_100x30_ascii", screen);
}

#[test]
fn help_screen() {
    let mut h = headless(100, 30, false);
    h.line("help").unwrap();
    insta::assert_snapshot!("help_100x30", h.screen());
}

#[test]
fn signals_screen() {
    let mut h = headless(100, 30, false);
    h.line("toggle_signals").unwrap();
    assert_eq!(h.app.screen(), Screen::Signals);
    insta::assert_snapshot!("signals_100x30", h.screen());
    let mut a = headless(100, 30, true);
    a.line("toggle_signals").unwrap();
    let text = a.screen();
    assert!(text.is_ascii());
    insta::assert_snapshot!("signals_100x30_ascii", text);
}

#[test]
fn a_tiny_terminal_gets_a_message_not_a_panic() {
    for (w, h) in [(59, 30), (100, 19), (10, 3), (1, 1)] {
        let text = headless(w, h, false).screen();
        let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
        // One line that says so (cut to the width), and nothing else on the screen.
        assert!(lines.len() <= 1, "{w}x{h}: more than the message:\n{text}");
        let message = lines.first().map_or("", |l| l.trim());
        let full = "terminal too small (need 60×20; q quits)";
        assert!(
            !message.is_empty() && full.starts_with(message),
            "{w}x{h}: `{message}`"
        );
    }
    for (w, h) in [(60, 20), (61, 21), (120, 40), (200, 60)] {
        let text = headless(w, h, false).screen();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), h as usize, "{w}x{h}");
        assert!(
            lines.iter().all(|l| l.chars().count() <= w as usize),
            "{w}x{h}"
        );
        // The residual pane's title is shortened where the long one does not fit.
        for pane in [
            &["Knobs"][..],
            &["Estimates"],
            &["Iterations"],
            &["Residual autocorrelation", "ACF — "],
        ] {
            assert!(
                pane.iter().any(|p| text.contains(p)),
                "{w}x{h}: no {pane:?} pane:\n{text}"
            );
        }
        for name in ["M ", "Fv", "Fc"] {
            assert!(
                lines.iter().any(|l| l.contains(&format!("│{name}"))),
                "{w}x{h}: no {name} row"
            );
        }
    }
}

const SESSION: &[&str] = &[
    "set max_ar 3",
    "select method aiv",
    "reset",
    "step",
    "step",
    "step",
    "select method iv",
];

#[test]
fn scripted_session_is_deterministic_and_snapshotted() {
    let run = || {
        let mut h = headless(100, 30, false);
        for line in SESSION {
            h.line(line).unwrap();
        }
        h.screen()
    };
    let first = run();
    assert_eq!(first, run(), "two runs of the same script differ");
    insta::assert_snapshot!("scripted_session", first);
}

#[test]
fn numbers_on_screen_equal_the_batch_identification() {
    let mut h = headless(100, 30, false);
    h.line("set max_ar 3").unwrap();
    let screen = h.screen();
    let data = default_dataset().unwrap();
    let raw = idim::settings::RawSettings {
        max_ar: Some(3),
        ..Default::default()
    };
    let settings = raw.validate(data.sample_rate(), &data.scalars).unwrap();
    let id = identify(&data, &settings, &Method::ALL).unwrap();
    let json: serde_json::Value = serde_json::from_str(&idim::report::identify::json(&id)).unwrap();
    for r in json["results"].as_array().unwrap() {
        for (name, p) in r["parameters"].as_object().unwrap() {
            let text = cell(
                p["value"].as_f64().unwrap(),
                p["rel_std_pct"].as_f64().unwrap(),
                6,
            );
            assert!(
                screen.contains(&text),
                "{} {name}: `{text}` not on screen:\n{screen}",
                r["method"]
            );
        }
    }
}

#[test]
fn colours_follow_the_theme_and_selection_shows_without_colour() {
    use ratatui::style::Modifier;
    let (data, app) = app_with(TuiArgs {
        theme: Some("mono".into()),
        ..Default::default()
    });
    let mut h = Headless::new(data, app, 100, 30);
    h.screen();
    let buffer = h.terminal.backend().buffer().clone();
    // Row 2 is the first knob (selected): reverse video in the mono theme.
    let cell = &buffer[(2, 2)];
    assert!(cell.modifier.contains(Modifier::REVERSED), "{cell:?}");
    let (data, app) = app_with(TuiArgs {
        theme: Some("dark".into()),
        ..Default::default()
    });
    let mut h = Headless::new(data, app, 100, 30);
    let text = h.screen();
    let buffer = h.terminal.backend().buffer().clone();
    let row = text
        .lines()
        .position(|l| l.contains("! IDIM-"))
        .expect("a warning line");
    let col = text
        .lines()
        .nth(row)
        .unwrap()
        .chars()
        .position(|c| c == '!')
        .unwrap() as u16;
    assert_eq!(
        buffer[(col, row as u16)].fg,
        h.app.theme.color(idim::tui::theme::Role::Warning)
    );
}

/// Runs `idim tui --script SCRIPT ARGS…` and returns its output.
fn run_script(script: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .args(["tui", "--script", script.to_str().unwrap()])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn script_errors_name_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("s.txt");
    std::fs::write(&script, "set max_ar 3\nfrobnicate\n").unwrap();
    let out = run_script(&script, &["--size", "100x30"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("line 2") && err.contains("frobnicate"),
        "{err}"
    );
    std::fs::write(&script, "set max_ar 0\n").unwrap();
    let out = run_script(&script, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("line 1") && err.contains("max_ar"),
        "{err}"
    );
}

#[test]
fn script_snapshots_are_written_beside_the_screen_output() {
    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("s.txt");
    std::fs::write(&script, "# a comment\nsnapshot first\nset max_ar 2\n").unwrap();
    let out = dir.path().join("final.txt");
    let run = run_script(
        &script,
        &["--size", "100x30", "--screen-out", out.to_str().unwrap()],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let first = std::fs::read_to_string(dir.path().join("first.txt")).unwrap();
    let last = std::fs::read_to_string(&out).unwrap();
    let knob = |screen: &str| {
        let line = screen
            .lines()
            .find(|l| l.contains("max AR order"))
            .expect("the knob is on screen")
            .to_string();
        line.split('│')
            .nth(1)
            .unwrap_or_default()
            .split_whitespace()
            .last()
            .unwrap_or_default()
            .to_string()
    };
    assert_eq!(knob(&first), "10", "{first}");
    assert_eq!(knob(&last), "2Δ", "{last}");
}

#[test]
fn monte_carlo_screen_shows_predicted_against_empirical_sigma() {
    let mut h = headless(100, 30, false);
    h.line("mc_runs 6").unwrap();
    h.line("start_monte_carlo").unwrap();
    let mc = h.app.mc.clone().unwrap();
    assert_eq!(mc.records.len(), 6);
    assert!(!mc.running && !mc.cancelled);
    let screen = h.screen();
    assert!(
        screen.contains("6/6 runs done") && screen.contains("│AIV    M "),
        "{screen}"
    );
    // The table is the core's summary of these runs.
    let summary = idim::montecarlo::summarise(&mc.config, &mc.records).unwrap();
    let aiv_m = &summary
        .results
        .iter()
        .find(|m| m.method == Method::Aiv)
        .unwrap()
        .parameters["M"];
    assert!(screen.contains(&format!("{:.2}", aiv_m.ratio)), "{screen}");
    insta::assert_snapshot!("monte_carlo_100x30", screen);
    assert!(!screen.contains("earlier settings"));
    // Esc goes back to the main screen.
    h.line("cancel").unwrap();
    assert_eq!(h.app.screen(), Screen::Main);
    // A knob turned since: the runs shown are said to be of earlier settings.
    h.line("set fq 75").unwrap();
    h.line("toggle_monte_carlo").unwrap();
    let screen = h.screen();
    assert!(
        screen.contains("these runs are of earlier settings (fq changed since)"),
        "{screen}"
    );
}

#[test]
fn a_running_monte_carlo_can_be_cancelled() {
    use idim::tui::app::Reply;
    let (_, app) = app_with(TuiArgs::default());
    let config = idim::montecarlo::McConfig::for_settings(
        &app.raw,
        &app.settings,
        idim::synthetic::NoisePreset::Paper.into(),
    );
    let (tx, rx) = std::sync::mpsc::channel();
    let worker = idim::tui::mc_worker::McWorker::start(7, config, 1000, tx);
    worker.cancel();
    let mut runs = 0;
    loop {
        match rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("the worker answers")
        {
            Reply::McRun { id, .. } => {
                assert_eq!(id, 7);
                runs += 1;
            }
            Reply::McEnded { id, cancelled } => {
                assert_eq!(id, 7);
                assert!(cancelled);
                break;
            }
            other => panic!("unexpected {other:?}"),
        }
    }
    assert!(runs < 1000, "{runs} runs after cancelling");
}

#[test]
fn settings_files_round_trip_and_refuse_unknown_keys() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("idim.toml");
    let raw = idim::settings::RawSettings {
        fq: Some(75.0),
        max_ar: Some(4),
        offset: Some(true),
        ..Default::default()
    };
    idim::settings::file::save(&path, &raw).unwrap();
    assert_eq!(idim::settings::file::load(&path).unwrap(), raw);
    // The interface starts from the file; flags override it.
    let args = TuiArgs {
        config: Some(path.clone()),
        settings: idim::settings::RawSettings {
            max_ar: Some(6),
            ..Default::default()
        },
        ..Default::default()
    };
    let (_, app) = app_with(args);
    assert_eq!(
        (
            app.settings.fq(),
            app.settings.iteration().max_ar,
            app.settings.model().has_offset()
        ),
        (75.0, 6, true)
    );
    std::fs::write(&path, "fq = 60\nfrequency = 3\n").unwrap();
    let err = idim::settings::file::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("idim.toml") && err.contains("frequency"),
        "{err}"
    );
}

#[test]
fn the_warnings_popup_lists_every_warning_in_full() {
    let mut h = headless(100, 30, false);
    h.line("warnings").unwrap();
    assert_eq!(h.app.overlay(), Some(Overlay::Warnings { scroll: 0 }));
    let screen = h.screen();
    let all: Vec<String> = Method::ALL
        .iter()
        .filter_map(|m| h.app.result(*m))
        .flat_map(|r| r.warnings.iter().map(|w| w.code.to_string()))
        .collect();
    assert!(!all.is_empty());
    for code in &all {
        assert!(
            screen.contains(&format!("[{code}]")),
            "{code} missing:\n{screen}"
        );
    }
    insta::assert_snapshot!("warnings_100x30", screen);
    h.line("cancel").unwrap();
    assert!(h.app.overlay().is_none() && !h.app.quit);
}

/// Drains the worker's replies into the app until it has nothing pending (at most 60 s).
/// An app on the embedded data with its worker, its first results in.
fn started(args: TuiArgs) -> (Arc<idim::dataset::Dataset>, App, idim::tui::engine::Worker) {
    let (data, mut app) = app_with(args);
    let worker = idim::tui::engine::Worker::start(data.clone());
    worker.send(app.start());
    settle(&mut app, &worker);
    (data, app, worker)
}

fn settle(app: &mut App, worker: &idim::tui::engine::Worker) {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
    while app.computing() {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        let reply = worker
            .replies
            .recv_timeout(left)
            .expect("the engine answers within 60 s");
        let more = app.receive(reply);
        worker.send(more);
    }
}

/// A seeded stream of draws below `n` (a linear congruential generator: the storms repeat).
fn draws(seed: u64) -> impl FnMut(u64) -> u64 {
    let mut state = seed;
    move |n: u64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 33) % n
    }
}

/// Draws the app on a screen of `size`, as a resize does.
fn draw_at(app: &App, (w, h): (u16, u16)) {
    let mut terminal = ratatui::Terminal::new(ratatui::backend::TestBackend::new(w, h)).unwrap();
    terminal.draw(|f| idim::tui::view::render(app, f)).unwrap();
}

/// The app shows exactly `identify`'s numbers for the settings it is on.
fn assert_shows_the_batch_result(app: &App, data: &idim::dataset::Dataset) {
    let id = identify(data, &app.settings, app.methods()).unwrap();
    for r in &id.results {
        let shown = app.result(r.method).expect("a result per method");
        assert_eq!(shown.estimate.theta, r.estimate.theta, "{:?}", r.method);
        assert_eq!(shown.estimate.std, r.estimate.std, "{:?}", r.method);
    }
}

#[test]
fn bursts_of_keys_with_no_gap_end_on_the_batch_result_for_the_final_settings() {
    let (data, mut app) = app_with(TuiArgs {
        theme: Some("dark".into()),
        ..Default::default()
    });
    let worker = idim::tui::engine::Worker::start(data.clone());
    worker.send(app.start());
    let knobs = ["fq", "max_ar", "kp", "noise_model", "fp"];
    let mut next = draws(12345);
    let sizes = [(60, 20), (80, 24), (100, 30), (160, 48)];
    for burst in 0..40 {
        let knob = idim::tui::knobs::Knob::by_name(knobs[next(5) as usize]).unwrap();
        worker.send(app.update(Action::SelectKnob(knob)));
        for _ in 0..50 {
            // Mostly knob turns, now and then DIDIM added or removed.
            let c = match next(25) {
                0 => 'd',
                n if n % 2 == 0 => 'l',
                _ => 'h',
            };
            worker.send(app.key(key(c)));
            // Replies are taken as they come, as the interactive loop does between keys.
            while let Ok(reply) = worker.replies.try_recv() {
                let more = app.receive(reply);
                worker.send(more);
            }
        }
        // A resize between bursts: the next draw uses the new size.
        draw_at(&app, sizes[burst % sizes.len()]);
    }
    settle(&mut app, &worker);
    assert_shows_the_batch_result(&app, &data);
    // One more turn after the storm is computed too.
    worker.send(app.update(Action::SelectKnob(
        idim::tui::knobs::Knob::by_name("fq").unwrap(),
    )));
    worker.send(app.update(Action::Increase));
    settle(&mut app, &worker);
    assert_shows_the_batch_result(&app, &data);
}

#[test]
fn quitting_while_a_computation_runs_returns_at_once() {
    let (data, mut app) = app_with(TuiArgs::default());
    let worker = idim::tui::engine::Worker::start(data.clone());
    worker.send(app.start());
    worker.send(app.update(Action::Increase));
    assert!(app.computing());
    app.key(key('q'));
    assert!(app.quit);
    // What leaving the interface does. Had dropping the worker waited for its thread, the
    // thread would have ended and let go of the data set; it still holds it, mid-computation.
    drop(worker);
    assert!(
        Arc::strong_count(&data) > 1,
        "leaving waited for the computation to end"
    );
}

#[test]
fn every_turn_of_fp_moves_it_to_a_value_that_exists() {
    let (_, mut app) = app_with(TuiArgs::default());
    app.update(Action::SelectKnob(
        idim::tui::knobs::Knob::by_name("fp").unwrap(),
    ));
    let mut seen = vec![app.settings.fp()];
    for _ in 0..5 {
        let commands = app.update(Action::Increase);
        assert_eq!(
            commands.len(),
            1,
            "a turn that changes nothing: {:?}",
            app.status
        );
        seen.push(app.settings.fp());
    }
    let nd: Vec<usize> = seen
        .iter()
        .map(|fp| (400.0 / fp).round() as usize)
        .collect();
    assert_eq!(nd, vec![10, 9, 8, 7, 6, 5], "fp went {seen:?}");
}

#[test]
fn a_turn_shows_the_decimal_it_stepped_to_and_a_typed_fp_that_moved_is_said() {
    let (_, mut app) = app_with(TuiArgs::default());
    let kv = idim::tui::knobs::Knob::by_name("kv").unwrap();
    app.update(Action::SelectKnob(kv));
    app.update(Action::Increase);
    assert_eq!(kv.value(&app.settings, &app.raw), "244.45");
    app.update(Action::SelectKnob(
        idim::tui::knobs::Knob::by_name("fp").unwrap(),
    ));
    app.update(Action::Edit);
    app.key(ctrl_u());
    for c in "70".chars() {
        app.key(key(c));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    let (message, _) = app.status.clone().unwrap();
    assert!(message.contains("66.7 is in force"), "{message}");
    assert!(
        app.set_knob("max_ar", "5000")
            .unwrap_err()
            .contains("max_ar")
    );
}

#[test]
fn keys_act_on_what_is_shown() {
    let (_, mut app) = app_with(TuiArgs::default());
    // ↑↓ in another pane do not move the knob cursor; ←→ there do not turn a knob.
    app.update(Action::NextPane);
    assert_eq!(app.focus, idim::tui::app::Pane::Iterations);
    let (knob, settings) = (app.selected_knob, app.settings.clone());
    app.key(key('j'));
    app.key(key('l'));
    assert_eq!((app.selected_knob, &app.settings), (knob, &settings));
    // Knob keys do nothing unseen on the Monte Carlo screen.
    app.update(Action::PrevPane);
    app.update(Action::ToggleMonteCarlo);
    assert!(app.update(Action::Increase).is_empty());
    assert_eq!(app.settings, settings);
    // q in the help closes it and does not quit.
    app.update(Action::Cancel);
    app.update(Action::ToggleHelp);
    app.key(key('q'));
    assert!(!app.quit && app.overlay().is_none());
    // The ASCII help names the arrow keys.
    let mut h = headless(100, 30, true);
    h.line("help").unwrap();
    let text = h.screen();
    assert!(text.contains("Up k") && !text.contains("? k"), "{text}");
}

#[test]
fn the_acf_header_keeps_the_p_value_of_the_table_at_every_size() {
    for (w, h) in [(60, 20), (70, 22), (80, 24), (100, 30), (160, 48)] {
        let mut s = headless(w, h, false);
        let text = s.screen();
        let aiv = s.app.result(Method::Aiv).unwrap();
        let p = idim::number_format::p_value_text(aiv.estimate.whiteness.ljung_box.p_value);
        assert!(
            text.contains(&format!("p={p}")),
            "{w}x{h}: p={p} not whole:\n{text}"
        );
    }
}

#[test]
fn every_method_is_visible_with_whole_numbers_from_60x20_to_160x48() {
    for (w, h) in [(60, 20), (70, 22), (80, 24), (100, 30), (160, 48)] {
        let text = headless(w, h, false).screen();
        for name in ["M", "Fv", "Fc"] {
            let numbers = estimate_row(&text, name);
            assert_eq!(numbers.len(), 3, "{w}x{h}: {name} row {numbers:?}\n{text}");
        }
        let header = text.lines().find(|l| l.contains("AIV")).unwrap();
        for title in ["LS", "IV", "AIV"] {
            assert!(
                header
                    .split_whitespace()
                    .any(|t| t.trim_start_matches("IDIM-") == title),
                "{w}x{h}: `{title}` runs into its neighbour: {header}"
            );
        }
    }
}

#[test]
fn the_title_says_where_the_gains_come_from_and_a_c_locale_draws_ascii() {
    let mut h = headless(100, 30, false);
    assert!(h.screen().contains("gains from file"));
    h.line("set kp 150").unwrap();
    assert!(h.screen().contains("gains as set"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .args(["tui", "--script", "/dev/null"])
        .env("LC_ALL", "C")
        .output()
        .unwrap();
    let screen = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success() && screen.is_ascii() && screen.contains("Estimates"),
        "{screen}"
    );
}

#[test]
fn pin_undo_reset_all_and_export() {
    let dir = tempfile::tempdir().unwrap();
    let (data, app) = app_with(TuiArgs {
        config: Some(dir.path().join("idim.toml")),
        ..Default::default()
    });
    let mut h = Headless::new(data, app, 100, 30);
    h.line("pin").unwrap();
    h.line("set fq 80").unwrap();
    let screen = h.screen();
    assert!(screen.contains("Δ against the pinned"), "{screen}");
    // The σ stay beside each value; the change is on a row of its own.
    assert!(screen.contains("(0.12%)"), "{screen}");
    assert!(screen.contains(" Δ pinned "), "{screen}");
    h.line("set max_ar 4").unwrap();
    h.line("undo").unwrap();
    assert_eq!(
        (h.app.settings.fq(), h.app.settings.iteration().max_ar),
        (80.0, 10)
    );
    h.line("undo").unwrap();
    assert_eq!(h.app.settings.fq(), 60.0);
    h.line("set fq 90").unwrap();
    h.line("set kp 150").unwrap();
    h.line("reset_all").unwrap();
    assert_eq!(
        (h.app.settings.fq(), h.app.settings.controller().kp),
        (60.0, 160.18)
    );
    h.line("export").unwrap();
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("idim-report.json")).unwrap(),
    )
    .unwrap();
    let batch: serde_json::Value = serde_json::from_str(&idim::report::identify::json(
        &identify(&default_dataset().unwrap(), &h.app.settings, &Method::ALL).unwrap(),
    ))
    .unwrap();
    assert_eq!(json["results"], batch["results"]);
    // The export is identify's report: the data's summary too (the controller fit).
    assert_eq!(json["data"], batch["data"]);
    let csv = std::fs::read_to_string(dir.path().join("idim-report.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 9, "{csv}");
    assert!(
        csv.starts_with("method,parameter,unit,value,std,rel_std_pct\n"),
        "{csv}"
    );
    assert!(csv.contains("\naiv,Fv,N/(m/s),"), "{csv}");
}

#[test]
fn the_iteration_view_shows_the_iteration_browsed() {
    let mut h = headless(100, 30, false);
    h.line("select method aiv").unwrap();
    h.line("reset").unwrap();
    let text = h.screen();
    assert!(
        text.contains("θ⁰ 100.000") && text.contains("at θ⁰"),
        "{text}"
    );
    h.line("run").unwrap();
    let n = h.app.result(Method::Aiv).unwrap().history.len();
    for _ in 0..n {
        h.line("prev_iteration").unwrap();
    }
    let text = h.screen();
    assert!(
        text.contains(&format!("1/{n}")),
        "the table's iter row is not the browsed one:\n{text}"
    );
    assert!(
        text.contains("Δθ from θ⁰") && text.contains("M 9"),
        "{text}"
    );
    assert!(!text.contains("in_progress"), "{text}");
}

#[test]
fn the_signals_have_a_legend_and_a_time_axis() {
    let mut h = headless(100, 30, false);
    h.line("toggle_signals").unwrap();
    let text = h.screen();
    for word in ["t (s)", "measured", "simulated", "model"] {
        assert!(text.contains(word), "no `{word}`:\n{text}");
    }
}

/// The text of one pane: the part of each screen line between the pane's left border at
/// column `x` and the next border, for the rows from the line whose pane title contains
/// `title` to the pane's bottom border.
fn pane_lines(screen: &str, title: &str) -> Vec<String> {
    let lines: Vec<Vec<char>> = screen.lines().map(|l| l.chars().collect()).collect();
    let (top, x) = lines
        .iter()
        .enumerate()
        .find_map(|(y, l)| {
            let s: String = l.iter().collect();
            let at = s.find(title)?;
            let col = s[..at].chars().count();
            (0..col).rev().find(|&c| l[c] == '┌').map(|c| (y, c))
        })
        .unwrap_or_else(|| panic!("no pane `{title}`:\n{screen}"));
    lines[top + 1..]
        .iter()
        .take_while(|l| l.get(x) == Some(&'│'))
        .map(|l| l[x + 1..].iter().take_while(|c| **c != '│').collect())
        .collect()
}

/// The iteration strip on `screen` names every parameter of `r`, each followed by its final
/// value whole (five significant digits).
fn assert_strip_shows_theta_whole(
    screen: &str,
    r: &idim::result::MethodResult,
    (w, h): (u16, u16),
) {
    let theta = &r.history.last().unwrap().estimate.theta;
    let strip = pane_lines(screen, "Iterations").join(" ");
    let tokens: Vec<&str> = strip.split_whitespace().collect();
    for (name, value) in r.names.iter().zip(theta) {
        let at = tokens
            .iter()
            .position(|t| t == name)
            .unwrap_or_else(|| panic!("{w}x{h}: no {name} in the strip:\n{screen}"));
        assert_eq!(
            tokens[at + 1],
            idim::report::format::significant(*value, 5),
            "{w}x{h}:\n{screen}"
        );
    }
}

/// At every size a user's terminal has, every number on the screen is whole: the θ of the
/// iteration strip, the warnings where there is room (160×48), the Monte Carlo table (the
/// columns that do not fit are left out whole); the screens are snapshots.
#[test]
fn no_number_is_cut_at_60x20_80x24_100x30_or_160x48() {
    use idim::report::format::significant;
    for (w, h) in [(60u16, 20u16), (80, 24), (100, 30), (160, 48)] {
        let mut s = headless(w, h, false);
        let screen = s.screen();
        // 80×24 and 100×30 have their own snapshot tests.
        let snapshot = !matches!((w, h), (80, 24) | (100, 30));
        if snapshot {
            insta::assert_snapshot!(format!("main_{w}x{h}"), screen);
        }
        // The iteration strip: each name is followed by its whole value.
        let aiv = s.app.result(Method::Aiv).unwrap().clone();
        assert_strip_shows_theta_whole(&screen, &aiv, (w, h));
        // The warnings: in full where there is room, else cut visibly and pointed to.
        let pane = pane_lines(&screen, "Estimates").join(" ");
        let pane: String = pane.split_whitespace().collect::<Vec<_>>().join(" ");
        for warning in &aiv.warnings {
            let full = format!("IDIM-AIV {}: {}", warning.code, warning.message);
            if (w, h) == (160, 48) {
                assert!(
                    pane.contains(&full),
                    "{w}x{h}: `{full}` not in full:\n{screen}"
                );
            } else if pane.contains(warning.code) && !pane.contains(&full) {
                assert!(pane.contains('…') && pane.contains("in full"), "{screen}");
            }
        }
        // The Monte Carlo table.
        s.line("mc_runs 6").unwrap();
        s.line("start_monte_carlo").unwrap();
        let screen = s.screen();
        if snapshot || w == 80 {
            insta::assert_snapshot!(format!("monte_carlo_{w}x{h}"), screen);
        }
        let mc = s.app.mc.clone().unwrap();
        let summary = idim::montecarlo::summarise(&mc.config, &mc.records).unwrap();
        let table = pane_lines(&screen, "Monte Carlo");
        for m in &summary.results {
            for (name, p) in &m.parameters {
                let key = m.method.key().to_uppercase();
                let row = table
                    .iter()
                    .find(|l| l.split_whitespace().take(2).eq([key.as_str(), name]))
                    .unwrap_or_else(|| panic!("{w}x{h}: no {key} {name} row:\n{screen}"));
                let cells: Vec<&str> = row.split_whitespace().collect();
                for whole in [format!("{:.2}", p.bias_pct), format!("{:.2}", p.ratio)] {
                    assert!(cells.contains(&whole.as_str()), "{w}x{h}: {whole} in {row}");
                }
                if w >= 80 {
                    assert!(
                        cells.contains(&significant(p.emp_std, 4).as_str()),
                        "{w}x{h}: {row}"
                    );
                }
            }
        }
    }
}

/// The Monte Carlo run count is a knob of its screen: ←→ step it through the counts, the
/// screen says the count, and `g` starts that many runs.
#[test]
fn the_arrows_set_the_monte_carlo_run_count_on_its_screen() {
    let mut h = headless(100, 30, false);
    h.line("toggle_monte_carlo").unwrap();
    assert_eq!(h.app.mc_runs, 100);
    h.line("key l").unwrap();
    assert_eq!(h.app.mc_runs, 200);
    for _ in 0..4 {
        h.line("key h").unwrap();
    }
    assert_eq!(h.app.mc_runs, 10);
    for _ in 0..3 {
        h.line("key h").unwrap();
    }
    assert_eq!(h.app.mc_runs, 5, "the smallest count holds");
    assert!(h.screen().contains("next run count 5"), "{}", h.screen());
    h.line("start_monte_carlo").unwrap();
    assert_eq!(h.app.mc.as_ref().unwrap().records.len(), 5);
    // The knobs of the main screen did not move.
    assert_eq!(h.app.raw, idim::settings::RawSettings::default());
}

/// A refusal longer than the bottom line takes one row, cut with a mark that points to the
/// warnings window, which shows it whole: the panes never move for a message.
#[test]
fn a_long_status_message_is_cut_with_a_mark_and_shown_whole_by_the_warnings_window() {
    let mut h = headless(60, 20, false);
    let rows_before: Vec<String> = h.screen().lines().take(19).map(String::from).collect();
    h.line("select knob max_ar").unwrap();
    for k in ["Enter", "C-u", "5", "0", "0", "0", "Enter"] {
        h.line(&format!("key {k}")).unwrap();
    }
    let (message, kind) = h.app.status.clone().expect("the refusal is said");
    assert_eq!(kind, StatusKind::Error);
    assert!(message.chars().count() > 60, "{message}");
    let screen = h.screen();
    let last = screen.lines().last().unwrap();
    assert!(last.ends_with("… (! shows all)"), "{screen}");
    // The row above the status is the panes' (their bottom border), as before the message.
    let above = screen.lines().nth(18).unwrap();
    assert_eq!(above, rows_before[18], "{screen}");
    h.line("key !").unwrap();
    let window = h.screen();
    let shown: String = window
        .lines()
        .flat_map(str::split_whitespace)
        .map(|w| w.trim_matches(|c| "│▶┌┐└┘─!".contains(c)))
        .filter(|w| !w.is_empty())
        .collect::<Vec<_>>()
        .join(" ");
    let words: String = message.split_whitespace().collect::<Vec<_>>().join(" ");
    assert!(shown.contains(&words), "`{words}` not whole in:\n{window}");
}

/// `t` shows θ per iteration of the selected method, from θ⁰ to the stop, each number whole
/// and equal to the history's; ←→ move the browsed iteration, which the table marks.
#[test]
fn the_history_screen_lists_theta_per_iteration() {
    use idim::report::format::significant;
    let mut h = headless(100, 30, false);
    h.line("toggle_history").unwrap();
    assert_eq!(h.app.screen(), Screen::History);
    let aiv = h.app.result(Method::Aiv).unwrap().clone();
    let screen = h.screen();
    insta::assert_snapshot!("history_100x30", screen);
    for rec in &aiv.history {
        let row = screen
            .lines()
            .find(|l| {
                l.trim_start_matches('│')
                    .trim_start_matches('▶')
                    .split_whitespace()
                    .next()
                    == Some(&rec.iteration.to_string())
            })
            .unwrap_or_else(|| panic!("no row {}:\n{screen}", rec.iteration));
        for t in &rec.estimate.theta {
            assert!(row.contains(&significant(*t, 6)), "{row}");
        }
    }
    let marked = |s: &str| {
        s.lines()
            .find(|l| l.starts_with("│▶"))
            .and_then(|l| {
                l[l.find('▶').unwrap() + '▶'.len_utf8()..]
                    .split_whitespace()
                    .next()
            })
            .map(String::from)
    };
    assert_eq!(marked(&screen), Some(aiv.history.len().to_string()));
    h.line("key h").unwrap();
    h.line("key h").unwrap();
    assert_eq!(
        marked(&h.screen()),
        Some((aiv.history.len() - 2).to_string())
    );
    // Knobs stay as they were; Esc goes back.
    assert_eq!(h.app.raw, idim::settings::RawSettings::default());
    h.line("cancel").unwrap();
    assert_eq!(h.app.screen(), Screen::Main);
}

/// `r` puts the selected knob back to the program's default, not to the value given at
/// start, and says so (also when it was there already); `R` puts every knob back to its
/// start value.
#[test]
fn r_resets_a_knob_to_its_default_and_capital_r_to_the_start_values() {
    let (data, app) = app_with(TuiArgs {
        settings: idim::settings::RawSettings {
            fq: Some(80.0),
            ..Default::default()
        },
        ..Default::default()
    });
    let mut h = Headless::new(data, app, 100, 30);
    assert_eq!(h.app.settings.fq(), 80.0);
    h.line("select knob fq").unwrap();
    h.line("key r").unwrap();
    assert_eq!(h.app.settings.fq(), 60.0);
    let said = |h: &Headless| h.app.status.clone().map(|s| s.0).unwrap_or_default();
    assert!(
        said(&h).contains("fq") && said(&h).contains("default"),
        "{}",
        said(&h)
    );
    h.line("key r").unwrap();
    assert!(said(&h).contains("at its default already"), "{}", said(&h));
    assert!(!said(&h).contains("unchanged"));
    h.line("key R").unwrap();
    assert_eq!(h.app.settings.fq(), 80.0);
}

/// `x` then `s s s` typed faster than the reset is answered: each step counts (they were
/// refused against the stopped result still on screen, leaving one iteration of three).
#[test]
fn steps_typed_right_after_a_reset_all_count() {
    let (data, mut app) = app_with(TuiArgs::default());
    let worker = idim::tui::engine::Worker::start(data.clone());
    worker.send(app.start());
    settle(&mut app, &worker);
    app.update(Action::SelectMethod(Method::Aiv));
    for c in ['x', 's', 's', 's'] {
        worker.send(app.key(key(c)));
    }
    settle(&mut app, &worker);
    let aiv = app.result(Method::Aiv).unwrap();
    assert_eq!(aiv.history.len(), 3, "{:?}", app.status);
    // More steps than the method takes, in a burst, end at its stop, as `S` does.
    for _ in 0..40 {
        worker.send(app.key(key('s')));
    }
    settle(&mut app, &worker);
    assert_shows_the_batch_result(&app, &data);
}

/// At 60×20 the help wraps every description (no word cut by the window) and scrolls to its
/// last line.
#[test]
fn the_help_wraps_and_scrolls_at_60x20() {
    let mut h = headless(60, 20, false);
    h.line("help").unwrap();
    let mut seen = String::new();
    for _ in 0..80 {
        let screen = h.screen();
        for l in pane_lines(&screen, "Help") {
            seen.push_str(&l);
            seen.push(' ');
        }
        h.line("key j").unwrap();
    }
    let seen: String = seen.split_whitespace().collect::<Vec<_>>().join(" ");
    for a in idim::tui::action::ACTIONS {
        assert!(
            seen.contains(a.description),
            "`{}` not whole in the help at 60x20",
            a.description
        );
    }
}

/// A click selects the knob under it (the list scrolled or not) and the method of the
/// estimates column under it; clicks elsewhere, or with a window open, do nothing.
#[test]
fn a_click_selects_a_knob_or_a_method() {
    let mut h = headless(100, 30, false);
    let screen = h.screen();
    let row_of = |label: &str| {
        screen
            .lines()
            .position(|l| l.contains(label))
            .unwrap_or_else(|| panic!("no `{label}`:\n{screen}"))
    };
    h.line(&format!("click 5 {}", row_of("kp (1/s)"))).unwrap();
    assert_eq!(h.app.knob().name(), "kp");
    // The estimates: the header's IDIM-IV title is over IV's column.
    let header = screen.lines().find(|l| l.contains("IDIM-IV")).unwrap();
    let iv_column = header[..header.find("IDIM-IV").unwrap()].chars().count() + 3;
    h.line(&format!("click {iv_column} {}", row_of("││M ")))
        .unwrap();
    assert_eq!(h.app.method(), Method::Iv);
    // The labels column selects nothing; nor does a click with the help open.
    h.line(&format!("click 33 {}", row_of("││M "))).unwrap();
    assert_eq!(h.app.method(), Method::Iv);
    h.line("help").unwrap();
    h.line(&format!("click 5 {}", row_of("fq Butterworth")))
        .unwrap();
    assert_eq!(h.app.knob().name(), "kp");
    h.line("cancel").unwrap();
    // At 60×20 the knob list scrolls: the click follows what is shown.
    let mut small = headless(60, 20, false);
    small.line("select knob low_speed").unwrap();
    let screen = small.screen();
    let (row, _) = screen
        .lines()
        .enumerate()
        .find(|(_, l)| l.contains("max iterations"))
        .unwrap_or_else(|| panic!("{screen}"));
    small.line(&format!("click 4 {row}")).unwrap();
    assert_eq!(small.app.knob().name(), "max_iter");
}

/// Thousands of keys drawn from the whole key map (knobs, methods, steps, resets, browsing,
/// screens, pin, undo, reset all; not those that quit, write files or start a Monte Carlo),
/// sent with no gap and with resizes, to the real worker: afterwards the interface still
/// works, and once every method is run to its stop it shows exactly `identify`'s numbers for
/// the settings it ends on.
#[test]
fn a_storm_of_any_keys_ends_on_the_batch_result() {
    let (data, mut app) = app_with(TuiArgs {
        theme: Some("dark".into()),
        ..Default::default()
    });
    let worker = idim::tui::engine::Worker::start(data.clone());
    worker.send(app.start());
    let keys: Vec<KeyEvent> = [
        "j",
        "k",
        "h",
        "l",
        "h",
        "l",
        "m",
        "s",
        "S",
        "x",
        "[",
        "]",
        "a",
        "t",
        "v",
        "c",
        "!",
        "?",
        "p",
        "u",
        "R",
        "r",
        "Tab",
        "S-Tab",
        "Esc",
        "PgUp",
        "PgDn",
        "Up",
        "Down",
        "Left",
        "Right",
        // Shell and editor habits: Ctrl with the letters that write, step, reset, pin
        // (with two more turns, so that the storm still turns knobs as often).
        "h",
        "l",
        "h",
        "l",
        "C-w",
        "C-e",
        "C-s",
        "C-r",
        "C-x",
        "C-p",
        "+",
        "-",
        "<",
        ">",
        ":",
        "V",
        "/",
        "Enter",
        "Backspace",
        "C-u",
        "1",
        "0",
        ".",
    ]
    .iter()
    .map(|k| idim::tui::action::parse_key(k).unwrap_or_else(|| panic!("key {k}")))
    .collect();
    // The first 3000 keys turn, step and move; the last 1500 add typing, validating on a
    // typed path and searching the help (which take many keys as text).
    let moving = keys.len() - 9;
    let written = ["idim.toml", "idim-report.json", "idim-report.csv"];
    let existed: Vec<bool> = written
        .iter()
        .map(|f| std::path::Path::new(f).exists())
        .collect();
    let big_paste = "9".repeat(100_000);
    let mut next = draws(987654321);
    let sizes = [(60, 20), (80, 24), (100, 30), (160, 48)];
    for i in 0..4500 {
        let alphabet = if i < 3000 { &keys[..moving] } else { &keys[..] };
        let k = alphabet[next(alphabet.len() as u64) as usize];
        // The screen is drawn between every key and its result, at a size that changes
        // every 100 keys, and results are delivered at random moments: all that has come,
        // one waited for, or none.
        let commands = app.key(k);
        // A paste now and then, as one event: typed into a field, or ignored as keys.
        match next(40) {
            0 => app.paste("wqRX\n"),
            1 => app.paste(&big_paste),
            _ => {}
        }
        let size = sizes[(i / 100) % sizes.len()];
        draw_at(&app, size);
        worker.send(commands);
        assert!(!app.quit, "key {i} quit");
        match next(3) {
            0 => {
                while let Ok(reply) = worker.replies.try_recv() {
                    let more = app.receive(reply);
                    worker.send(more);
                }
            }
            1 if app.computing() => {
                let reply = worker
                    .replies
                    .recv_timeout(std::time::Duration::from_secs(60))
                    .expect("the engine answers within 60 s");
                let more = app.receive(reply);
                worker.send(more);
            }
            _ => {}
        }
        draw_at(&app, size);
    }
    settle(&mut app, &worker);
    for (file, existed) in written.iter().zip(existed) {
        assert_eq!(
            std::path::Path::new(file).exists(),
            existed,
            "the storm wrote {file} (a Ctrl key did the plain key's action)"
        );
    }
    // The storm did turn knobs (a storm that only browsed would prove little).
    assert!(app.generation() > 50, "{} recomputes", app.generation());
    // Back to the main screen, every method run to its stop.
    app.set_terminal_size(100, 30);
    while app.overlay().is_some() || app.screen() != Screen::Main {
        worker.send(app.update(Action::Cancel));
    }
    for m in [Method::Iv, Method::Aiv] {
        worker.send(app.update(Action::SelectMethod(m)));
        worker.send(app.update(Action::Run));
        settle(&mut app, &worker);
    }
    assert_shows_the_batch_result(&app, &data);
}

/// The help has a legend of every mark the screens use, in the glyphs in force.
#[test]
fn the_help_explains_the_symbols() {
    for ascii in [false, true] {
        let mut h = headless(100, 30, ascii);
        h.line("help").unwrap();
        let mut seen = String::new();
        for _ in 0..60 {
            seen.push_str(&h.screen());
            h.line("key j").unwrap();
        }
        let g = if ascii {
            idim::tui::view::ASCII
        } else {
            idim::tui::view::UNICODE
        };
        for (mark, words) in [
            (g.changed, "moved by the last change"),
            (g.warning, "a method with warnings"),
            (g.outside, "an autocorrelation outside the"),
            (g.bound, "bound of the autocorrelation bars"),
            (g.selected, "the selected knob"),
        ] {
            assert!(
                seen.lines().any(|l| {
                    let border = if ascii { '|' } else { '│' };
                    l.contains(&format!("{border}{mark:<8}")) && l.contains(words)
                }),
                "ascii {ascii}: no legend of `{mark}`"
            );
        }
        assert!(!ascii || seen.is_ascii());
    }
}

/// With five parameters (asymmetric friction) or four (offset), at the smallest and the
/// largest sizes: the iteration strip shows every parameter whole, and the θ-per-iteration
/// table every value of every row whole (its digits shrink to fit, never its numbers).
#[test]
fn every_parameter_is_whole_with_more_parameters_at_every_size() {
    use idim::settings::RawSettings;
    let models = [
        RawSettings {
            friction: Some(idim::model::Friction::Asymmetric),
            ..Default::default()
        },
        RawSettings {
            offset: Some(true),
            ..Default::default()
        },
    ];
    for raw in models {
        for (w, h) in [(60u16, 20u16), (80, 24), (160, 48)] {
            let (data, app) = app_with(TuiArgs {
                settings: raw.clone(),
                ..Default::default()
            });
            let mut s = Headless::new(data, app, w, h);
            let screen = s.screen();
            let aiv = s.app.result(Method::Aiv).unwrap().clone();
            let theta = &aiv.history.last().unwrap().estimate.theta;
            assert_strip_shows_theta_whole(&screen, &aiv, (w, h));
            // The verdict (which estimate to report) keeps its row.
            assert!(
                pane_lines(&screen, "Estimates")
                    .iter()
                    .any(|l| l.starts_with("report ")),
                "{w}x{h}: no verdict:\n{screen}"
            );
            s.line("toggle_history").unwrap();
            let screen = s.screen();
            let table = pane_lines(&screen, "θ per iteration");
            for rec in &aiv.history {
                let row = table
                    .iter()
                    .find(|l| {
                        l.trim_start_matches('▶').split_whitespace().next()
                            == Some(&rec.iteration.to_string())
                    })
                    .unwrap_or_else(|| panic!("{w}x{h}: no row {}:\n{screen}", rec.iteration));
                let values: Vec<f64> = row
                    .trim_start_matches('▶')
                    .split_whitespace()
                    .skip(1)
                    .skip_while(|t| t.parse::<f64>().is_err())
                    .take(theta.len())
                    .map(|t| t.parse().unwrap_or(f64::NAN))
                    .collect();
                assert_eq!(values.len(), theta.len(), "{w}x{h}: {row}");
                for (shown, t) in values.iter().zip(&rec.estimate.theta) {
                    assert!(
                        (shown - t).abs() <= 5e-4 * t.abs(),
                        "{w}x{h}: {shown} for {t} in `{row}`"
                    );
                }
            }
        }
    }
}

/// The hints of each screen name keys the key map has, and the bottom line shows them there.
#[test]
fn each_screen_hints_its_own_keys() {
    use idim::tui::action::{SCREEN_HINTS, action_for_key, parse_key};
    for (screen, hints) in SCREEN_HINTS {
        for (keys, _, word) in *hints {
            let names: Vec<&str> = match *keys {
                "←→" => vec!["Left", "Right"],
                "↑↓" => vec!["Up", "Down"],
                other => other.split(' ').collect(),
            };
            for name in names {
                let key = parse_key(name).unwrap_or_else(|| panic!("{screen:?}: key {name}"));
                assert!(action_for_key(key).is_some(), "{screen:?}: {name} ({word})");
            }
        }
    }
    let mut h = headless(100, 30, false);
    h.line("toggle_history").unwrap();
    let bottom = h.screen().lines().last().unwrap().to_string();
    assert!(bottom.starts_with("←→ browse  m method"), "{bottom}");
    h.line("cancel").unwrap();
    h.line("toggle_monte_carlo").unwrap();
    let bottom = h.screen().lines().last().unwrap().to_string();
    assert!(bottom.starts_with("←→ run count  g start"), "{bottom}");
}

/// Issue 18's crash: friction asymmetric and back, `t`, then `u` drew the θ-per-iteration
/// screen with the names of the undone settings (five) over results of three parameters
/// before their answer came. The screen is drawn between each key and its result.
#[test]
fn undoing_a_model_change_on_the_history_screen_draws_before_its_result() {
    let (data, mut app) = app_with(TuiArgs::default());
    let worker = idim::tui::engine::Worker::start(data);
    worker.send(app.start());
    settle(&mut app, &worker);
    worker.send(app.update(Action::SelectKnob(
        idim::tui::knobs::Knob::by_name("friction").unwrap(),
    )));
    for k in ['l', 'h', 't', 'u'] {
        let commands = app.key(key(k));
        for size in [(60, 20), (100, 30), (160, 48)] {
            draw_at(&app, size);
        }
        worker.send(commands);
        if k != 'u' {
            settle(&mut app, &worker);
        }
    }
    assert_eq!(app.screen(), Screen::History);
    settle(&mut app, &worker);
    draw_at(&app, (100, 30));
    assert_eq!(app.result(Method::Aiv).unwrap().names.len(), 5);
}

/// Issue 18: asymmetric friction turned the offset off with no word, switching back left it
/// off, and the refusal of an offset named command-line flags.
#[test]
fn a_setting_carried_along_by_a_knob_is_said_and_put_back() {
    let mut h = headless(100, 30, false);
    h.line("set offset on").unwrap();
    assert!(h.app.settings.model().has_offset());
    h.line("set friction asymmetric").unwrap();
    assert!(!h.app.settings.model().has_offset());
    let (status, _) = h.app.status.clone().expect("a message");
    assert!(
        status.contains("offset off") && status.contains("restores"),
        "{status}"
    );
    let refused = h.line("set offset on").unwrap_err();
    assert!(!refused.contains("--"), "{refused}");
    h.line("set friction symmetric").unwrap();
    assert!(h.app.settings.model().has_offset(), "the offset came back");
    let (status, _) = h.app.status.clone().expect("a message");
    assert!(status.contains("offset on back as before"), "{status}");
    // One that the user set again in between is left as set.
    h.line("set friction asymmetric").unwrap();
    h.line("set friction symmetric").unwrap();
    assert!(h.app.settings.model().has_offset());
}

/// Typing a value: the field starts from the value in force in full and shows what is
/// typed; the panel's rounded value typed back keeps the value in force (a gain of the
/// data file is 35.150652…, shown 35.1507).
#[test]
fn typing_starts_from_the_value_in_force_shows_what_is_typed_and_a_shown_value_keeps_it() {
    let mut h = headless(100, 30, false);
    h.line("select knob gtau").unwrap();
    let knob = idim::tui::knobs::Knob::by_name("gtau").unwrap();
    let exact = knob.exact_value(&h.app.settings, &h.app.raw);
    let shown = knob.value(&h.app.settings, &h.app.raw);
    assert_ne!(exact, shown, "the file's gain is rounded on the panel");
    h.line("key Enter").unwrap();
    assert_eq!(h.app.editing.as_deref(), Some(exact.as_str()));
    h.line("key C-u").unwrap();
    for c in shown.chars() {
        h.line(&format!("key {c}")).unwrap();
    }
    let last = h.screen().lines().last().unwrap().to_string();
    assert!(last.starts_with(&format!("gtau = {shown}_")), "{last}");
    let settings = h.app.settings.clone();
    h.line("key Enter").unwrap();
    assert_eq!(h.app.settings, settings, "the numbers do not move");
    assert!(h.app.raw.gtau.is_none());
    let (message, _) = h.app.status.clone().unwrap();
    assert!(
        message.contains(&format!("gtau stays {exact}")),
        "{message}"
    );
    // Enter alone applies the full value: nothing changes either.
    h.line("key Enter").unwrap();
    h.line("key Enter").unwrap();
    assert_eq!(h.app.settings, settings);
}

/// A message answers one key: the next key clears it (or replaces it); `u` and `R` say
/// which knobs they moved.
#[test]
fn a_message_lasts_one_key_and_undo_and_reset_all_say_what_they_moved() {
    let mut h = headless(100, 30, false);
    h.line("key u").unwrap();
    assert_eq!(h.app.status.as_ref().unwrap().0, "nothing to undo");
    h.line("key j").unwrap();
    assert!(h.app.status.is_none(), "{:?}", h.app.status);
    h.line("select knob fq").unwrap();
    h.line("key l").unwrap();
    h.line("key l").unwrap();
    h.line("key u").unwrap();
    let (message, _) = h.app.status.clone().unwrap();
    assert!(message.starts_with("undone: fq "), "{message}");
    assert!(message.contains('→'), "{message}");
    h.line("key R").unwrap();
    let (message, _) = h.app.status.clone().unwrap();
    assert!(
        message.starts_with("every knob back to its start: fq "),
        "{message}"
    );
    h.line("key R").unwrap();
    assert_eq!(
        h.app.status.as_ref().unwrap().0,
        "every knob is at its start already"
    );
}

/// `:` shows the command line of the settings in force; run as shown, it prints the numbers
/// of the interface. `V` validates the estimates on another file, as `idim validate` does.
#[test]
fn the_command_line_shown_gives_the_interfaces_numbers_and_v_validates_on_another_file() {
    let mut h = headless(160, 48, false);
    h.line("set nd 6").unwrap();
    h.line("set friction asymmetric").unwrap();
    h.line("key :").unwrap();
    let screen = h.screen();
    let line = screen
        .lines()
        .find_map(|l| {
            let at = l.find("idim identify ")?;
            Some(l[at..].split('│').next()?.trim_end().to_string())
        })
        .unwrap_or_else(|| panic!("no command line in:\n{screen}"));
    assert_eq!(
        line,
        "idim identify data/emps_synthetic.csv --nd 6 --no-offset --friction asymmetric"
    );
    let words: Vec<&str> = line.split_whitespace().skip(1).collect();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(&words)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (i, r) in json["results"].as_array().unwrap().iter().enumerate() {
        let m = idim::method::Method::ALL[i];
        let shown = h.app.result(m).unwrap();
        for (j, name) in shown.names.iter().enumerate() {
            assert_eq!(
                r["parameters"][&**name]["value"].as_f64().unwrap(),
                shown.estimate.theta[j],
                "{m:?} {name}"
            );
        }
    }
    h.line("key Esc").unwrap();
    let other = concat!(env!("CARGO_MANIFEST_DIR"), "/data/emps_synthetic.csv");
    h.line("key V").unwrap();
    for c in other.chars() {
        h.line(&format!("key {c}")).unwrap();
    }
    h.line("key Enter").unwrap();
    let v = h.app.validation.clone().expect("validated");
    assert_eq!(v.results.len(), 3);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["validate", "data/emps_synthetic.csv", "--with", other])
        .args(["--nd", "6", "--friction", "asymmetric", "--format", "json"])
        .output()
        .unwrap();
    let batch: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (r, b) in v.results.iter().zip(batch["results"].as_array().unwrap()) {
        assert_eq!(
            r.position_rel_error_pct,
            b["position_rel_error_pct"].as_f64().unwrap()
        );
    }
    assert!(h.screen().contains("Validation"), "{}", h.screen());
    // A file that is not there: one clear line, nothing else changes.
    h.line("key V").unwrap();
    h.line("key C-u").unwrap();
    for c in "nothere.csv".chars() {
        h.line(&format!("key {c}")).unwrap();
    }
    h.line("key Enter").unwrap();
    let (message, kind) = h.app.status.clone().unwrap();
    assert_eq!(kind, StatusKind::Error);
    assert!(
        message.contains("nothere.csv: cannot read the file"),
        "{message}"
    );
}

/// Nothing is hidden without a mark: the `a` view names every method's column and count at
/// every size, the knob list and the lags say which of them are shown when not all are.
#[test]
fn hidden_rows_and_columns_carry_a_mark_at_every_size() {
    let knobs = idim::tui::knobs::Knob::all().len();
    for (w, h_) in [(60, 20), (80, 24), (100, 30), (160, 48)] {
        let mut h = headless(w, h_, false);
        let screen = h.screen();
        let shown_knobs = idim::tui::knobs::Knob::all()
            .iter()
            .filter(|k| screen.contains(k.label()))
            .count();
        if shown_knobs < knobs {
            assert!(
                screen.contains(&format!("-{shown_knobs} of {knobs} ↓")),
                "{w}x{h_}: {shown_knobs} knobs shown, no mark:\n{screen}"
            );
        }
        assert!(screen.contains("lags 1-"), "{w}x{h_}:\n{screen}");
        h.line("key a").unwrap();
        let screen = h.screen();
        let bars: Vec<&str> = screen
            .lines()
            .skip_while(|l| !l.contains("LS|IV|AIV") && !l.contains("LS | IV | AIV"))
            .take(3)
            .collect();
        assert!(bars.len() == 3, "{w}x{h_}: no bars pane:\n{screen}");
        assert!(bars[1].contains("aiv"), "{w}x{h_}: {}", bars[1]);
        for name in ["LS", "IV", "AIV"] {
            assert!(bars[2].contains(name), "{w}x{h_}: {}", bars[2]);
        }
    }
}

/// Pinned, then the model changed: a parameter is compared with the pinned one of the same
/// name only (Fv+ is not the pinned Fv), and every value keeps its σ.
#[test]
fn after_a_model_change_the_pinned_comparison_is_by_name_and_keeps_the_sigmas() {
    let mut h = headless(100, 30, false);
    h.line("pin").unwrap();
    h.line("set friction asymmetric").unwrap();
    let screen = h.screen();
    let row = |label: &str| -> String {
        let lines: Vec<&str> = screen.lines().collect();
        let at = lines
            .iter()
            .position(|l| l.contains(&format!("││{label} ")))
            .unwrap_or_else(|| panic!("no row {label}:\n{screen}"));
        lines[at + 1].to_string()
    };
    assert_eq!(row("Fv+").matches("new").count(), 3, "{screen}");
    assert_eq!(row("Fc-").matches("new").count(), 3, "{screen}");
    assert_eq!(row("M").matches('%').count(), 3, "{screen}");
    let fv = screen.lines().find(|l| l.contains("││Fv+ ")).unwrap();
    assert_eq!(fv.matches("%)").count(), 3, "σ beside each value: {fv}");
}

/// `/` in the help searches it: only the lines that hold the words are shown (typed `q`
/// is a letter of the search, not a close); Esc clears the search, a second Esc closes.
#[test]
fn the_help_is_searched_with_slash() {
    let mut h = headless(100, 30, false);
    h.line("key ?").unwrap();
    h.line("key /").unwrap();
    for c in "quit".chars() {
        h.line(&format!("key {c}")).unwrap();
    }
    let screen = h.screen();
    assert!(
        h.app.overlay().is_some(),
        "q typed into the search closed the help"
    );
    assert!(screen.contains("Help: /quit"), "{screen}");
    assert!(
        screen.contains("quit (the terminal is restored)"),
        "{screen}"
    );
    assert!(!screen.contains("take one more iteration"), "{screen}");
    h.line("key Enter").unwrap();
    assert_eq!(h.app.help_search, "quit");
    h.line("key /").unwrap();
    h.line("key C-u").unwrap();
    for c in "zzz".chars() {
        h.line(&format!("key {c}")).unwrap();
    }
    assert!(h.screen().contains("nothing in the help matches `zzz`"));
    h.line("key Esc").unwrap();
    assert!(h.app.help_search.is_empty() && h.app.overlay().is_some());
    assert!(h.screen().contains("take one more iteration"));
    h.line("key Esc").unwrap();
    assert!(h.app.overlay().is_none());
}

/// Pinned at the smallest size, the Estimates title is whole (a shorter one, never cut by
/// the border).
#[test]
fn the_pinned_title_is_whole_at_60x20() {
    let mut h = headless(60, 20, false);
    h.line("pin").unwrap();
    let screen = h.screen();
    let title = screen.lines().nth(1).unwrap();
    assert!(title.contains("┐┌ Estimates, pinned ─"), "{screen}");
}

/// A model with long parameter names (ripple_sin1, …) keeps every estimate in its column:
/// the label column widens, and a value too long for a narrow column loses digits, never
/// its separation from the next (at 60×20 the values ran together and were cut).
#[test]
fn long_parameter_names_keep_the_columns_apart() {
    for (w, h) in [(60, 20), (80, 24), (160, 48)] {
        let (data, app) =
            app_with_model("inertia + viscous + coulomb + ripple(period = 2.5e-3, harmonics = 2)");
        let screen = Headless::new(data, app, w, h).screen();
        let rows: Vec<&str> = screen.lines().filter(|l| l.contains("ripple_")).collect();
        assert!(
            rows.len() >= 4,
            "{w}x{h}: the ripple rows are shown\n{screen}"
        );
        for row in rows.iter().filter(|l| l.contains("││ripple_")) {
            let pane = row.split("││").nth(1).unwrap();
            let cells: Vec<&str> = pane.trim_end_matches('│').split_whitespace().collect();
            // The name, then one value per method (each possibly with its σ).
            let values = cells.iter().filter(|c| !c.starts_with('(')).count();
            assert_eq!(values, 4, "{w}x{h}: `{pane}`");
        }
    }
}

/// A headless interface running every method (DIDIM included) at `width`×`height`.
fn headless_every(width: u16, height: u16) -> Headless {
    let (data, app) = app_with(TuiArgs {
        theme: Some("dark".into()),
        methods: Method::EVERY.to_vec(),
        ..Default::default()
    });
    Headless::new(data, app, width, height)
}

/// The numbers of a parameter's row of the estimates pane.
fn estimate_row(text: &str, name: &str) -> Vec<f64> {
    let line = text
        .lines()
        .find(|l| l.contains(&format!("││{name} ")))
        .unwrap_or_else(|| panic!("no {name} row:\n{text}"));
    let cells = line.split("││").nth(1).unwrap().trim_end_matches('│');
    cells[name.len()..]
        .split_whitespace()
        .filter_map(cell_value)
        .collect()
}

/// The value of a table cell: `95.18`, `95.18Δ`, or with its σ run on, `95.18(0.12%)`
/// (a σ alone, `(0.12%)`, is not a value).
fn cell_value(cell: &str) -> Option<f64> {
    let cell = cell.trim_end_matches(['!', 'Δ']);
    match cell.split_once('(') {
        None => cell.parse().ok(),
        Some((value, sigma)) => {
            let sigma_ok = sigma
                .strip_suffix("%)")
                .is_some_and(|s| s.parse::<f64>().is_ok());
            value.parse().ok().filter(|_| sigma_ok)
        }
    }
}

#[test]
fn d_adds_didim_beside_the_others_and_it_matches_the_batch_result() {
    let (data, mut app, worker) = started(TuiArgs::default());
    assert!(
        app.result(Method::Didim).is_none(),
        "DIDIM is not run by default"
    );
    let before = app.result(Method::Aiv).unwrap().estimate.theta.clone();
    worker.send(app.key(key('d')));
    settle(&mut app, &worker);
    assert_eq!(app.methods(), &Method::EVERY);
    let batch = identify(&data, &app.settings, &[Method::Didim]).unwrap();
    let shown = app.result(Method::Didim).expect("DIDIM's result");
    assert_eq!(shown.estimate.theta, batch.results[0].estimate.theta);
    assert_eq!(shown.estimate.std, batch.results[0].estimate.std);
    // The others were kept, not recomputed differently.
    assert_eq!(app.result(Method::Aiv).unwrap().estimate.theta, before);
    // m cycles through the four; d again removes DIDIM and its column.
    let mut seen = vec![];
    for _ in 0..4 {
        app.key(key('m'));
        seen.push(app.method());
    }
    assert_eq!(seen, [Method::Didim, Method::Ls, Method::Iv, Method::Aiv]);
    worker.send(app.key(key('d')));
    settle(&mut app, &worker);
    assert_eq!(app.methods(), &Method::ALL);
    assert!(app.result(Method::Didim).is_none());
}

#[test]
fn four_methods_side_by_side_where_there_is_room_and_a_window_where_not() {
    for (w, h) in [(60, 20), (70, 22), (80, 24), (100, 30), (160, 48)] {
        let mut ui = headless_every(w, h);
        let text = ui.screen();
        let header = text
            .lines()
            .find(|l| l.contains("AIV"))
            .unwrap()
            .to_string();
        let shown = estimate_row(&text, "M").len();
        assert!(shown == 3 || shown == 4, "{w}x{h}: {shown} values\n{text}");
        if shown == 3 {
            // The hidden method is named, on its side, and selecting it brings it in.
            assert!(header.contains("◀LS"), "{w}x{h}: {header}");
            ui.line("select method ls").unwrap();
            let text = ui.screen();
            let header = text.lines().find(|l| l.contains("IV")).unwrap();
            assert!(header.contains("DIDIM▶"), "{w}x{h}: {header}");
            assert_eq!(estimate_row(&text, "M").len(), 3, "{w}x{h}\n{text}");
        } else {
            for title in ["LS", "IV", "AIV", "DIDIM"] {
                assert!(
                    header
                        .split_whitespace()
                        .any(|t| t.trim_start_matches("IDIM-").trim_end_matches('!') == title),
                    "{w}x{h}: `{title}` runs into its neighbour: {header}"
                );
            }
        }
        assert!(w < 100 || shown == 4, "{w}x{h}: room for four\n{text}");
    }
}

#[test]
fn didim_steps_like_iv_and_aiv() {
    let mut ui = headless_every(100, 30);
    ui.line("select method didim").unwrap();
    ui.line("reset didim").unwrap();
    let text = ui.screen();
    assert!(text.contains("θ⁰"), "a reset DIDIM stands at θ⁰:\n{text}");
    ui.line("step didim").unwrap();
    let text = ui.screen();
    assert!(text.contains("Iterations — DIDIM"), "{text}");
    assert!(text.contains("1 running"), "{text}");
    ui.line("run didim").unwrap();
    let text = ui.screen();
    assert!(text.contains("conv."), "{text}");
}

/// Values with σ of every width (a ripple the data do not have: σ of hundreds of %) at
/// every width from 60 to 160: each cell is a number or its `(σ%)`, never two run together,
/// and nothing passes the pane's border.
#[test]
fn cells_never_run_together_at_any_width() {
    let (data, app) = app_with_model(
        "inertia + viscous(directions = 2) + coulomb(directions = 2) + ripple(period = 2.5e-3, harmonics = 3)",
    );
    let mut ui = Headless::new(data, app, 60, 48);
    for w in (60..=160).step_by(4) {
        ui.line(&format!("resize {w} 48")).unwrap();
        let screen = ui.screen();
        for row in screen
            .lines()
            .filter(|l| l.contains("││ripple_") || l.contains("││F"))
        {
            assert_eq!(row.chars().count(), w as usize, "{w}: `{row}`");
            let pane = row.split("││").nth(1).unwrap().trim_end_matches('│');
            // The label column is the longest name and a space (`ripple_cos3 `).
            let values: String = pane.chars().skip("ripple_cos3 ".len()).collect();
            for cell in values.split_whitespace() {
                let cell = cell.trim_end_matches(['!', 'Δ']);
                let sigma = cell.starts_with('(') && cell.ends_with("%)");
                assert!(
                    sigma || cell_value(cell).is_some(),
                    "{w}: `{cell}` in `{pane}`"
                );
            }
        }
    }
}

/// `f` on the signals screen plots the residual against position (with the spatial
/// periodogram's peak, the same as the JSON's) and velocity, then time again, at every size,
/// in Unicode and ASCII.
#[test]
fn f_plots_the_residual_against_position_and_velocity() {
    for (w, h, ascii) in [
        (60, 20, false),
        (100, 30, false),
        (160, 48, false),
        (80, 24, true),
    ] {
        let mut ui = headless(w, h, ascii);
        ui.line("toggle_signals").unwrap();
        ui.line("residual_against").unwrap();
        let text = ui.screen();
        let peak = ui
            .app
            .signals()
            .unwrap()
            .residual_map
            .as_ref()
            .unwrap()
            .spatial_peak;
        let period = format!("{:.3} mm", peak.unwrap().period_m * 1e3);
        assert!(text.contains(&period), "{w}x{h}: {period}\n{text}");
        // The legend, where the chart has room for it.
        assert!(
            w < 100 || text.contains("binned me"),
            "{w}x{h}: the binned means\n{text}"
        );
        ui.line("residual_against").unwrap();
        let text = ui.screen();
        assert!(text.contains("velocity"), "{w}x{h}\n{text}");
        ui.line("residual_against").unwrap();
        let text = ui.screen();
        assert!(
            text.contains("Residual y − Wθ (N)") || text.contains("Residual y - W"),
            "{w}x{h}\n{text}"
        );
    }
}

/// Types `text` into the entry the last key opened (after clearing it) and applies it.
fn type_and_enter(app: &mut App, text: &str) -> Vec<Command> {
    app.key(ctrl_u());
    for c in text.chars() {
        app.key(key(c));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE))
}

#[test]
fn the_model_editor_adds_edits_and_removes_terms_and_sets_the_controller() {
    let (data, mut app, worker) = started(TuiArgs::default());
    worker.send(app.key(key('M')));
    assert_eq!(app.screen(), Screen::Model);
    let ripple = app
        .model_rows()
        .iter()
        .position(|r| r.name == "ripple")
        .unwrap();
    for _ in 0..ripple {
        app.key(KeyEvent::new(KeyCode::Down, KeyModifiers::NONE));
    }
    // Enter opens the term's example; typed numbers replace it.
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    assert_eq!(
        app.editing.as_deref(),
        Some("ripple(period = 2.5e-3, harmonics = 1)")
    );
    worker.send(type_and_enter(
        &mut app,
        "ripple(period = 3e-3, harmonics = 2)",
    ));
    settle(&mut app, &worker);
    let declared = "inertia + viscous + coulomb + ripple(period = 0.003, harmonics = 2)";
    assert_eq!(app.settings.model().text(), declared);
    assert_shows_the_batch_result(&app, &data);
    assert!(
        app.result(Method::Aiv)
            .unwrap()
            .names
            .contains(&"ripple_cos2".to_string())
    );
    // A mistake is refused with its reason, and the model stays.
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    let refused = type_and_enter(&mut app, "ripple(period = -1)");
    assert!(refused.is_empty());
    let (message, kind) = app.status.clone().unwrap();
    assert_eq!(kind, StatusKind::Error, "{message}");
    assert!(message.contains("ripple"), "{message}");
    assert_eq!(app.settings.model().text(), declared);
    // The controller's row takes a law.
    let controller = app.model_rows().len() - 1;
    for _ in ripple..controller {
        app.key(KeyEvent::new(KeyCode::Down, KeyModifiers::NONE));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    worker.send(type_and_enter(&mut app, "pd(velocity = one-step)"));
    settle(&mut app, &worker);
    assert_eq!(
        idim::simulation::law_text(&app.settings.controller().law),
        "pd(velocity = one-step)"
    );
    assert_shows_the_batch_result(&app, &data);
    // An empty text removes the term; undo puts the last change back.
    for _ in 0..(controller - ripple) {
        app.key(KeyEvent::new(KeyCode::Up, KeyModifiers::NONE));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    worker.send(type_and_enter(&mut app, ""));
    settle(&mut app, &worker);
    assert_eq!(app.settings.model().text(), "inertia + viscous + coulomb");
    worker.send(app.key(key('u')));
    settle(&mut app, &worker);
    assert_eq!(app.settings.model().text(), declared);
    assert_shows_the_batch_result(&app, &data);
}

#[test]
fn the_model_editor_fits_every_size() {
    for (w, h, ascii) in [(60, 20, false), (80, 24, true), (160, 48, false)] {
        let mut ui = headless(w, h, ascii);
        ui.line("model").unwrap();
        let text = ui.screen();
        for name in ["inertia", "stribeck", "quadratic_viscous", "controller"] {
            assert!(text.contains(name), "{w}x{h}: {name}\n{text}");
        }
        assert!(text.contains("pd(velocity = two-step)"), "{w}x{h}\n{text}");
        for line in text.lines() {
            assert!(line.chars().count() <= w as usize, "{w}x{h}: `{line}`");
        }
        let hints = text.lines().last().unwrap();
        assert!(hints.contains("Enter"), "{w}x{h}: {hints}");
        // The title is whole: it ends with its border's corner, not a cut word.
        let title = text.lines().nth(1).unwrap();
        assert!(
            title.contains(" M back ") || title.contains(" Model "),
            "{w}x{h}: {title}"
        );
    }
}

/// The advice of the warnings names what the interface has: the knobs for their flags, and
/// the model screen and its key for `--model` and `--controller`, which it sets (they were
/// shown as flags, which the interface has no field for).
#[test]
fn warnings_name_the_model_screen_where_they_name_model_or_controller_flags() {
    use idim::tui::app::in_knob_words;
    let ripple = in_knob_words(
        "a force the model lacks (screw, cogging); try --model \"inertia + viscous + coulomb + ripple(period = 2.501e-3)\"",
    );
    assert!(
        ripple.ends_with(
            "try the model screen (M): \"inertia + viscous + coulomb + ripple(period = 2.501e-3)\""
        ),
        "{ripple}"
    );
    let law = in_knob_words("set --controller \"pd(velocity = one-step)\" --delay 1");
    assert!(!law.contains("--"), "{law}");
    assert!(
        law.contains("the controller on the model screen (M): "),
        "{law}"
    );
    let offset = in_knob_words("an offset of -3.23 N would take 77 %: turn --offset on");
    assert!(offset.ends_with("turn offset on"), "{offset}");
    // A flag that begins with another's name (`--low-speed-margin`, `--low-speed`) is its own
    // knob, not the shorter one's with a tail.
    let margin = in_knob_words("lower --low-speed to 0.01 and set --low-speed-margin 3");
    assert_eq!(margin, "lower low_speed to 0.01 and set low_speed_margin 3");
}

/// Shell and editor habits over SSH: Ctrl or Alt with a letter is not the letter. Ctrl-W
/// wrote `idim.toml`, Ctrl-E the report files, Ctrl-U undid, Ctrl-S stepped, Ctrl-R reset,
/// Ctrl-X restarted and Ctrl-P pinned; now each does nothing, and Ctrl-C still quits.
#[test]
fn ctrl_and_alt_letters_do_not_do_the_plain_keys_action() {
    let (_, mut app) = app_with(TuiArgs::default());
    app.update(Action::Increase);
    let settings = app.settings.clone();
    let raw = app.raw.clone();
    let status = app.status.clone();
    for c in "weusrxpPRXjklhvmdn[]".chars() {
        for held in [KeyModifiers::CONTROL, KeyModifiers::ALT] {
            let commands = app.key(KeyEvent::new(KeyCode::Char(c), held));
            assert!(commands.is_empty(), "{held:?} + {c}: {commands:?}");
            assert_eq!(
                app.settings, settings,
                "{held:?} + {c} changed the settings"
            );
            assert_eq!(app.raw, raw, "{held:?} + {c} changed a knob");
            assert_eq!(app.status, status, "{held:?} + {c} said something");
            assert!(
                app.overlay().is_none(),
                "{held:?} + {c} opened {:?}",
                app.overlay()
            );
        }
    }
    assert!(!app.quit);
    app.key(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
    assert!(app.quit, "Ctrl-C quits");
}

/// A paste is one edit (the terminal's bracketed paste): a megabyte pasted into a field
/// is cut to the field's length at once (it was a redraw per character, minutes), its line
/// ends left out; a paste while not typing does nothing (pasted text never acts as keys).
#[test]
fn a_paste_is_one_edit_cut_to_the_field_and_never_keys() {
    use idim::tui::app::MAX_TYPED_CHARS;
    let (_, mut app) = app_with(TuiArgs::default());
    let settings = app.settings.clone();
    app.paste("wqRXS\n");
    assert_eq!(app.settings, settings);
    assert!(!app.quit && app.editing.is_none());
    let (message, _) = app.status.clone().unwrap();
    assert!(message.starts_with("paste ignored"), "{message}");
    app.update(Action::Edit);
    app.key(ctrl_u());
    app.paste("6\r\n5");
    assert_eq!(app.editing.as_deref(), Some("65"));
    app.paste(&"9".repeat(1 << 20));
    assert_eq!(
        app.editing.as_ref().unwrap().chars().count(),
        MAX_TYPED_CHARS
    );
    let (message, _) = app.status.clone().unwrap();
    assert!(message.contains("paste cut"), "{message}");
    app.key(key('9'));
    assert_eq!(
        app.editing.as_ref().unwrap().chars().count(),
        MAX_TYPED_CHARS
    );
}

/// `V` offers the last validation file again: Enter validates on it, the first character
/// typed replaces it (typing appended to it before), Backspace edits it.
#[test]
fn the_offered_validation_file_is_replaced_by_typing() {
    let (_, mut app) = app_with(TuiArgs::default());
    app.update(Action::Validate);
    assert_eq!(app.editing.as_deref(), Some(""));
    for c in "old.csv".chars() {
        app.key(key(c));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    app.update(Action::Validate);
    assert_eq!(app.editing.as_deref(), Some("old.csv"));
    for c in "new.csv".chars() {
        app.key(key(c));
    }
    assert_eq!(app.editing.as_deref(), Some("new.csv"));
    app.key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE));
    app.update(Action::Validate);
    app.key(KeyEvent::new(KeyCode::Backspace, KeyModifiers::NONE));
    app.key(key('x'));
    assert_eq!(app.editing.as_deref(), Some("old.csx"));
}

/// The help is found by the words a user tries, not only by its own: `/plot` finds the
/// signals and `/compare` the pin (both found nothing); every word of a search must match.
#[test]
fn help_search_finds_equivalent_words() {
    for (search, found) in [
        ("plot", "signals: the residual against time"),
        ("compare", "pin the current estimates"),
        ("save", "write the settings to the --config file"),
        (
            "monte carlo start",
            "start a Monte Carlo of the current settings",
        ),
    ] {
        let mut h = headless(160, 48, false);
        h.line("key ?").unwrap();
        h.line("key /").unwrap();
        for c in search.chars() {
            let name = if c == ' ' {
                "Space".to_string()
            } else {
                c.to_string()
            };
            h.line(&format!("key {name}")).unwrap();
        }
        let screen = h.screen();
        assert!(screen.contains(found), "/{search}:\n{screen}");
        assert!(
            !screen.contains("nothing in the help matches"),
            "/{search}:\n{screen}"
        );
    }
}

/// Undo and reset-all name every value they move, the model's terms and the law among
/// them: undoing an added ripple said "no value in force changed" while it came back, and
/// `R` named only the delay.
#[test]
fn undo_and_reset_name_the_model_and_the_law() {
    let (_, mut app) = app_with(TuiArgs::default());
    let start = app.settings.model().text();
    app.key(key('M'));
    let row = |app: &App, name: &str| {
        app.model_rows()
            .iter()
            .position(|r| r.name == name)
            .unwrap()
    };
    for _ in 0..row(&app, "ripple") {
        app.key(KeyEvent::new(KeyCode::Down, KeyModifiers::NONE));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    type_and_enter(&mut app, "ripple(period = 3e-3)");
    assert!(app.settings.model().text().contains("ripple"));
    app.key(key('u'));
    let (message, _) = app.status.clone().unwrap();
    assert!(
        message.starts_with("undone: model `inertia + viscous + coulomb + ripple"),
        "{message}"
    );
    assert!(message.ends_with(&format!("→ `{start}`")), "{message}");
    for _ in row(&app, "ripple")..row(&app, "controller") {
        app.key(KeyEvent::new(KeyCode::Down, KeyModifiers::NONE));
    }
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    type_and_enter(&mut app, "pd(velocity = one-step, delay = 2)");
    app.key(key('M'));
    app.key(key('R'));
    let (message, _) = app.status.clone().unwrap();
    assert!(message.contains("delay 2 → 0"), "{message}");
    assert!(
        message.contains("controller `pd(velocity = one-step, delay = 2)` →"),
        "{message}"
    );
}

/// The signals screen zooms into a window of the record and moves it (+ - < >), its
/// samples picked before they are thinned; the titles say which window; elsewhere the keys
/// move nothing unseen.
#[test]
fn the_signals_zoom_into_a_window_and_pan_within_the_record() {
    let mut h = headless(100, 30, false);
    h.line("key +").unwrap();
    assert_eq!(
        h.app.time_window().magnification(),
        1,
        "not on the signals screen"
    );
    let (message, _) = h.app.status.clone().unwrap();
    assert!(message.contains("act on the signals screen"), "{message}");
    h.line("key v").unwrap();
    let whole = h.screen();
    assert!(!whole.contains("(×"), "{whole}");
    h.line("key +").unwrap();
    h.line("key =").unwrap();
    let zoomed = h.screen();
    assert!(zoomed.contains("· t 9.384–15.64 s (×4)"), "{zoomed}");
    assert!(
        zoomed.contains("Force (N) · t 9.384–15.64 s (×4)"),
        "{zoomed}"
    );
    for _ in 0..5 {
        h.line("key >").unwrap();
    }
    assert_eq!(h.app.time_window().range(), (0.75, 1.0));
    let (message, _) = h.app.status.clone().unwrap();
    assert!(message.contains("at the end of the record"), "{message}");
    h.line("key <").unwrap();
    assert_eq!(h.app.time_window().range(), (0.625, 0.875));
    for _ in 0..2 {
        h.line("key -").unwrap();
    }
    assert_eq!(h.app.time_window().magnification(), 1);
    assert_eq!(
        h.screen(),
        whole,
        "zoomed out, the screen is the whole record's again"
    );
}

/// Tab completes the path typed for `V`, as a shell does: the one match in full (a folder
/// with its `/`), several to their common start with the matches shown after the field.
#[test]
fn tab_completes_the_validation_path() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["run_a.csv", "run_b.csv", "other.mat"] {
        std::fs::write(dir.path().join(name), "").unwrap();
    }
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let root = format!("{}/", dir.path().display());
    let mut h = headless(100, 30, false);
    h.line("key V").unwrap();
    let typed = |h: &mut Headless, text: &str| {
        h.line("key C-u").unwrap();
        h.app.paste(text);
    };
    typed(&mut h, &format!("{root}ot"));
    h.line("key Tab").unwrap();
    assert_eq!(h.app.editing.clone().unwrap(), format!("{root}other.mat"));
    typed(&mut h, &format!("{root}r"));
    h.line("key Tab").unwrap();
    assert_eq!(h.app.editing.clone().unwrap(), format!("{root}run_"));
    let last = h.screen().lines().last().unwrap().to_string();
    assert!(last.contains("(2 match: run_a.csv  run_b.csv)"), "{last}");
    h.line("key a").unwrap();
    assert!(
        !h.screen().lines().last().unwrap().contains("match"),
        "the matches go with the next key"
    );
    typed(&mut h, &format!("{root}s"));
    h.line("key Tab").unwrap();
    assert_eq!(h.app.editing.clone().unwrap(), format!("{root}sub/"));
}

/// The command lines can be shown plain (`p` in the `:` window): no frame, from the left
/// edge, the words around them as `#` comments, so that a mouse selection copies only
/// what a shell runs (the window's box was copied with the command).
#[test]
fn the_command_lines_show_plain_for_copying() {
    let mut h = headless(100, 30, false);
    h.line("key :").unwrap();
    let framed = h.screen();
    assert!(framed.contains("p shows these lines plain"), "{framed}");
    h.line("key p").unwrap();
    let plain = h.screen();
    let lines: Vec<&str> = plain.lines().collect();
    assert!(lines[1].starts_with("# these numbers in batch"), "{plain}");
    let command = lines
        .iter()
        .find(|l| l.starts_with("idim identify "))
        .unwrap_or_else(|| panic!("{plain}"));
    assert!(
        !command.contains('│') && !command.contains('┐'),
        "{command}"
    );
    for l in &lines[1..lines.len() - 1] {
        assert!(!l.contains('│'), "a frame in the plain view: `{l}`");
    }
    h.line("key p").unwrap();
    assert_eq!(h.screen(), framed);
    h.line("key Esc").unwrap();
    assert!(h.app.overlay().is_none());
}
