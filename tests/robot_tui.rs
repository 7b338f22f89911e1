//! The robot interface as a person uses it: every screen size from 60×20 to 160×48, the
//! step-through of the iterations against the batch runs, keys that must not pass through
//! the help or the too-small notice, and a storm of keys with the screen drawn between a
//! key and its result and the results delivered at random moments.
#![cfg(feature = "tui")]

mod common;

use std::path::{Path, PathBuf};

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use idim::method::Method;
use idim::robot::RobotDescription;
use idim::robot::base_parameters::BaseParameters;
use idim::robot::excitation::{FourierExcitation, fourier_reference};
use idim::robot::identify::RobotSettings;
use idim::robot::instrumental::{RobotIteration, identify_robot_didim, identify_robot_iv};
use idim::robot::simulate::{Stepping, simulate_experiment};
use idim::robot::stepper::StepperState;
use idim::tui::robot::app::RobotApp;
use idim::tui::robot::app::RobotKnob;
use idim::tui::robot::engine::{
    RobotCommand, RobotEngine, RobotInputs, RobotJob, RobotReply, RobotWorker,
};
use idim::tui::robot::{RobotHeadless, RobotTuiOptions, launch, view};
use ratatui::Terminal;
use ratatui::backend::TestBackend;

const EVERY: [Method; 4] = [Method::Ls, Method::Iv, Method::Aiv, Method::Didim];

/// The planar arm's 8 s experiment with an AR(1) torque disturbance, written as a data
/// file in `dir`.
fn planar_data(dir: &Path) -> (PathBuf, PathBuf) {
    let robot_path = common::repo_file("data/robots/planar_2r.toml");
    let robot = RobotDescription::load(&robot_path).unwrap();
    let ts = Stepping::default().ts;
    let reference = fourier_reference(
        &robot.model.chain,
        &FourierExcitation::default(),
        ts,
        (8.0 / ts) as usize,
    );
    let data = simulate_experiment(
        &robot,
        reference,
        Stepping::default(),
        &"encoder=5e-8,ar1=0.2@0.95".parse().unwrap(),
        5,
        "planar".into(),
    )
    .unwrap();
    let path = dir.join("planar.csv");
    std::fs::write(&path, data.to_csv(&robot.model.chain.joint_names(), &[])).unwrap();
    (path, robot_path)
}

/// The record at `data` written again beside it as `log.csv` without its references (a
/// measured log); its path.
fn without_references(data: &Path, robot: &Path) -> PathBuf {
    let robot = RobotDescription::load(robot).unwrap();
    let mut record = idim::robot::data::RobotData::load(data, &robot).unwrap();
    record.qg = None;
    let path = data.with_file_name("log.csv");
    std::fs::write(&path, record.to_csv(&robot.model.chain.joint_names(), &[])).unwrap();
    path
}

fn options(data: &Path, robot: &Path) -> RobotTuiOptions {
    RobotTuiOptions {
        data: data.to_path_buf(),
        robot: robot.to_path_buf(),
        options: Default::default(),
        methods: EVERY.to_vec(),
        theme: None,
        config: None,
        ascii: false,
        script: None,
        size: "100x30".into(),
        screen_out: None,
    }
}

fn key(c: char) -> KeyEvent {
    KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE)
}

fn headless(data: &Path, robot: &Path, width: u16, height: u16) -> RobotHeadless {
    let (app, inputs) = launch(&options(data, robot)).unwrap();
    RobotHeadless::new(app, inputs, width, height)
}

fn press(h: &mut RobotHeadless, keys: &str) {
    for k in keys.split_whitespace() {
        h.line(&format!("key {k}")).unwrap();
    }
}

/// At every size the title, the knobs, the table (with a mark for the methods it has no
/// room for), each lower pane, the verdict and the keys are drawn, and no line is wider
/// than the screen.
#[test]
fn every_pane_fits_from_60x20_to_160x48() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    for (w, h) in [(60, 20), (80, 24), (100, 30), (160, 48)] {
        let mut session = headless(&data, &robot, w, h);
        for pane in 0..4 {
            let screen = session.screen();
            let lines: Vec<&str> = screen.lines().collect();
            assert_eq!(lines.len(), h as usize, "{w}x{h}: {screen}");
            for line in &lines {
                assert!(line.chars().count() <= w as usize, "{w}x{h}: `{line}`");
            }
            assert!(screen.contains(" of 11"), "{w}x{h}:\n{screen}");
            assert!(screen.contains("kv.shoulder"), "{w}x{h}:\n{screen}");
            assert!(screen.contains("mxR.shoulder"), "{w}x{h}:\n{screen}");
            assert!(screen.contains("report "), "{w}x{h}:\n{screen}");
            let title = [
                "residual autocorrelation",
                "efforts",
                "iterations",
                "residual · ",
            ][pane];
            assert!(screen.contains(title), "{w}x{h} pane {pane}:\n{screen}");
            if pane == 0 {
                // A scale and a zero line: the bars read without the title.
                assert!(screen.contains("│ 0    ──"), "{w}x{h}:\n{screen}");
                assert!(
                    screen.contains("│+0.") && screen.contains("│-0."),
                    "{w}x{h}:\n{screen}"
                );
            }
            if w < 100 {
                assert!(screen.contains("methods (m)"), "{w}x{h}:\n{screen}");
            }
            press(&mut session, "v");
        }
    }
}

/// Restarting IV puts it at LS's estimate; one step takes one iteration; running it to its
/// stop ends on exactly the batch IV. DIDIM likewise.
#[test]
fn stepping_through_iv_and_didim_ends_on_the_batch_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (data_path, robot_path) = planar_data(dir.path());
    let robot = RobotDescription::load(&robot_path).unwrap();
    let data = idim::robot::data::RobotData::load(&data_path, &robot).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let (rs, ri) = (RobotSettings::default(), RobotIteration::default());
    let batch_iv = identify_robot_iv(&robot, &base, &data, &rs, &ri).unwrap();
    let batch_didim = identify_robot_didim(&robot, &base, &data, &rs, &ri).unwrap();
    let mut h = headless(&data_path, &robot_path, 100, 30);
    assert_eq!(h.app.method, Method::Iv);
    let iv = |h: &RobotHeadless| h.app.method_snapshot(Method::Iv).unwrap().clone();
    assert_eq!(
        iv(&h).estimate.theta,
        batch_iv.iv.theta,
        "the start runs IV to its stop"
    );
    press(&mut h, "x");
    assert_eq!(iv(&h).history.len(), 1);
    assert_eq!(iv(&h).estimate.theta, batch_iv.ls.theta);
    press(&mut h, "v v s");
    assert_eq!(iv(&h).history.len(), 2);
    assert_eq!(iv(&h).history[1], batch_iv.history[1]);
    let screen = h.screen();
    assert!(
        screen.contains("iterations · IV · 1 taken · paused"),
        "{screen}"
    );
    press(&mut h, "S");
    assert_eq!(iv(&h).estimate.theta, batch_iv.iv.theta);
    assert_eq!(
        iv(&h).state,
        Some(StepperState::Stopped(batch_iv.stop.clone()))
    );
    press(&mut h, "m m x S");
    assert_eq!(h.app.method, Method::Didim);
    let didim = h.app.method_snapshot(Method::Didim).unwrap();
    assert_eq!(didim.estimate.theta, batch_didim.didim.theta);
    assert_eq!(didim.history, batch_didim.history);
}

/// With the help open, or the screen too small, keys do nothing but close or quit; Esc
/// never quits; q does.
#[test]
fn keys_do_not_pass_through_the_help_or_a_small_screen() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let (mut app, _) = launch(&options(&data, &robot)).unwrap();
    app.size = (100, 30);
    let _ = app.start();
    let fq = app.tuning.fq;
    assert!(app.key(key('?')).is_empty());
    assert!(app.help.is_some());
    for c in ['l', 'h', 's', 'S', 'x', ']', 'R', ':', 'q'] {
        assert!(app.key(key(c)).is_empty(), "`{c}` passed through the help");
    }
    assert!(!app.quit, "q closes the help, it does not quit");
    assert!(app.help.is_none());
    assert_eq!(app.tuning.fq, fq);
    app.size = (40, 12);
    assert!(app.key(key('l')).is_empty());
    assert_eq!(app.tuning.fq, fq);
    app.size = (100, 30);
    assert!(
        app.key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE))
            .is_empty()
    );
    assert!(!app.quit, "Esc quits nothing");
    assert_eq!(app.key(key('l')).len(), 1, "l turns fq and recomputes");
    assert_eq!(app.tuning.fq, fq + 5.0);
    app.key(key('q'));
    assert!(app.quit);
}

/// A small deterministic generator (the storm must replay the same way on every machine).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, below: usize) -> usize {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) % below as u64) as usize
    }
}

/// 150 keys in bursts, the screen drawn after each, results delivered at random moments
/// (a command may wait several keys before the engine takes it, an iteration several keys
/// before its snapshot arrives) and the screen resized among the sizes people use. Nothing
/// panics, and once every knob is back at its start and every method restarted and run,
/// the table holds exactly the batch runs' numbers.
#[test]
fn a_key_storm_ends_on_the_batch_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let (data_path, robot_path) = planar_data(dir.path());
    let (mut app, inputs): (RobotApp, RobotInputs) =
        launch(&options(&data_path, &robot_path)).unwrap();
    let mut engine = RobotEngine::new(inputs);
    let mut queue: Vec<RobotCommand> = app.start();
    let sizes = [(60, 20), (80, 24), (100, 30), (160, 48)];
    let mut terminal = Terminal::new(TestBackend::new(100, 30)).unwrap();
    app.size = (100, 30);
    let keys = [
        "l", "h", "j", "k", "]", "[", "f", "PgDn", "PgUp", "m", "v", "s", "S", "x", "?", "Esc",
        ":", "c", "e", "X", "R", "Down", "Right", "Left", "!", "p", "P", "C-w", "C-s", "C-x",
        "C-r", "C-p",
    ];
    let tuned = robot_path.with_file_name("planar_2r.tuned.toml");
    let tuned_before = tuned.exists();
    let mut rng = Lcg(7);
    let mut pending: Vec<RobotJob> = Vec::new();
    for _ in 0..150 {
        let k = keys[rng.next(keys.len())];
        queue.extend(app.key(idim::tui::action::parse_key(k).unwrap()));
        // A paste now and then: no field is open, so it must act as no key at all.
        if rng.next(15) == 0 {
            app.paste("wqXS");
        }
        terminal.draw(|f| view::render(&app, f)).unwrap();
        if rng.next(10) == 0 {
            let (w, h) = sizes[rng.next(sizes.len())];
            app.size = (w, h);
            terminal = Terminal::new(TestBackend::new(w, h)).unwrap();
        }
        // The engine takes what is queued at random moments, the newest recompute first.
        if rng.next(3) == 0 {
            if let Some(last) = queue
                .iter()
                .rposition(|c| matches!(c, RobotCommand::Recompute { .. }))
            {
                queue.drain(..last);
            }
            for command in queue.drain(..) {
                if let Some(reply) = engine.handle(command) {
                    app.receive(reply);
                    terminal.draw(|f| view::render(&app, f)).unwrap();
                }
            }
        }
        for _ in 0..rng.next(3) {
            if let Some(reply) = engine.work() {
                app.receive(reply);
            }
        }
        // The live interface's way too: pieces launched, run and taken back in any order,
        // some after a newer tuning or a step of their method gave them up.
        if rng.next(4) == 0 {
            pending.extend(engine.launch());
        }
        if !pending.is_empty() && rng.next(2) == 0 {
            let job = pending.remove(rng.next(pending.len()));
            let number = job.job;
            if let Some(reply) = engine.finished(number, job.run()) {
                app.receive(reply);
            }
        }
        assert!(!app.quit);
    }
    for job in pending {
        let number = job.job;
        if let Some(reply) = engine.finished(number, job.run()) {
            app.receive(reply);
        }
    }
    assert_eq!(
        tuned.exists(),
        tuned_before,
        "a Ctrl key or a paste wrote {}",
        tuned.display()
    );
    // Close whatever is open, put every knob back, restart and run every method.
    let mut settle = |app: &mut RobotApp, commands: Vec<RobotCommand>| {
        for command in commands {
            for reply in engine.settle(command) {
                app.receive(reply);
            }
        }
    };
    settle(&mut app, std::mem::take(&mut queue));
    app.help = None;
    app.warnings = None;
    app.changes = None;
    let back = app.key(key('R'));
    settle(&mut app, back);
    for _ in 0..EVERY.len() {
        let commands: Vec<RobotCommand> = ["m", "x", "S"]
            .iter()
            .flat_map(|k| app.key(idim::tui::action::parse_key(k).unwrap()))
            .collect();
        settle(&mut app, commands);
    }
    terminal.draw(|f| view::render(&app, f)).unwrap();
    assert_eq!(app.tuning, app.start_tuning);
    assert!(!app.computing());
    let robot = RobotDescription::load(&robot_path).unwrap();
    let data = idim::robot::data::RobotData::load(&data_path, &robot).unwrap();
    let base = BaseParameters::of_model(&robot.model, 60, 1);
    let (rs, ri) = (RobotSettings::default(), RobotIteration::default());
    let iv = identify_robot_iv(&robot, &base, &data, &rs, &ri).unwrap();
    let aiv = idim::robot::automated::identify_robot_aiv(
        &robot,
        &base,
        &data,
        &rs,
        &ri,
        &Default::default(),
    )
    .unwrap();
    let didim = identify_robot_didim(&robot, &base, &data, &rs, &ri).unwrap();
    for (method, theta) in [
        (Method::Ls, &iv.ls.theta),
        (Method::Iv, &iv.iv.theta),
        (Method::Aiv, &aiv.aiv.theta),
        (Method::Didim, &didim.didim.theta),
    ] {
        let shown = &app.method_snapshot(method).unwrap().estimate.theta;
        assert_eq!(shown, theta, "{method:?}");
    }
}

/// The live interface's worker runs every running method's piece on a thread of its own:
/// a knob turned while the first tuning runs gives that run up (no answer of it comes
/// after the new tuning's first), and the worker ends on exactly the numbers the engine
/// settles on with the methods taking turns.
#[test]
fn the_worker_gives_up_a_superseded_run_and_ends_on_the_settled_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let (data_path, robot_path) = planar_data(dir.path());
    let (mut app, inputs): (RobotApp, RobotInputs) =
        launch(&options(&data_path, &robot_path)).unwrap();
    let worker = RobotWorker::start(inputs.clone());
    worker.send(app.start());
    let wait = std::time::Duration::from_secs(120);
    // The first tuning's LS, then its methods running.
    let first = worker.replies.recv_timeout(wait).unwrap();
    app.receive(first);
    let turned = app.key(key('l'));
    let RobotCommand::Recompute { generation, .. } = turned[0].clone() else {
        panic!("l recomputes: {turned:?}")
    };
    worker.send(turned.clone());
    let mut answered = false;
    let last = loop {
        let reply = worker.replies.recv_timeout(wait).unwrap();
        app.receive(reply.clone());
        let RobotReply::Snapshot {
            generation: g,
            snapshot,
            running,
        } = reply
        else {
            panic!("no method fails here: {reply:?}")
        };
        assert!(
            !(answered && g < generation),
            "an answer of the superseded tuning came after the new one's"
        );
        answered |= g == generation;
        if g == generation && running.is_empty() {
            break snapshot;
        }
    };
    let mut engine = RobotEngine::new(inputs);
    let settled = turned
        .into_iter()
        .flat_map(|command| engine.settle(command))
        .last()
        .unwrap();
    let RobotReply::Snapshot { snapshot, .. } = settled else {
        panic!("{settled:?}")
    };
    assert_eq!(last.methods.len(), EVERY.len());
    for (live, settled) in last.methods.iter().zip(&snapshot.methods) {
        assert_eq!(live.method, settled.method);
        assert_eq!(live.history, settled.history, "{:?}", live.method);
        assert_eq!(live.estimate, settled.estimate, "{:?}", live.method);
    }
}

/// The binary: a script on a robot data set writes the screen; `--robot` without a data
/// set is refused by name.
#[test]
fn the_binary_runs_a_robot_script_and_refuses_a_robot_without_data() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let script = dir.path().join("steps.txt");
    std::fs::write(&script, "key ]\nkey f\nkey v\nsnapshot elbow\n").unwrap();
    let out = dir.path().join("final.txt");
    let args = [
        "tui",
        data.to_str().unwrap(),
        "--robot",
        robot.to_str().unwrap(),
        "--script",
        script.to_str().unwrap(),
        "--size",
        "60x20",
        "--screen-out",
        out.to_str().unwrap(),
    ];
    common::idim_ok(&args);
    let elbow = std::fs::read_to_string(dir.path().join("elbow.txt")).unwrap();
    assert!(elbow.contains("joint 2/2 elbow"), "{elbow}");
    assert!(elbow.contains("efforts · elbow"), "{elbow}");
    let refused = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .args(["tui", "--robot", robot.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(message.contains("<FILE>"), "{message}");
}

/// Enter types a knob's value: every digit of the current one is offered, so Enter on it
/// changes nothing; a typed value applies once; a bad one is refused with what was
/// expected; keys other than the entry's (q among them) do nothing meanwhile; Esc cancels.
#[test]
fn a_typed_knob_value_applies_once_and_a_bad_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let (mut app, _) = launch(&options(&data, &robot)).unwrap();
    app.size = (100, 30);
    let _ = app.start();
    let enter = KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE);
    let backspace = KeyEvent::new(KeyCode::Backspace, KeyModifiers::NONE);
    // kp of the first joint, retyped as shown: nothing to recompute.
    for _ in 0..5 {
        app.key(key('j'));
    }
    let kp = app.tuning.gains[0].0;
    app.key(enter);
    assert!(
        app.key(enter).is_empty(),
        "the same gain again recomputes nothing"
    );
    assert_eq!(app.tuning.gains[0].0, kp);
    // fq typed.
    for _ in 0..5 {
        app.key(key('k'));
    }
    app.key(enter);
    assert!(app.key(key('q')).is_empty());
    assert!(
        !app.quit,
        "q is not part of a number: it does nothing while typing"
    );
    for _ in 0..10 {
        app.key(backspace);
    }
    for c in "65".chars() {
        app.key(key(c));
    }
    let commands = app.key(enter);
    assert_eq!(commands.len(), 1, "one recompute");
    assert_eq!(app.tuning.fq, 65.0);
    app.key(enter);
    for _ in 0..10 {
        app.key(backspace);
    }
    for c in "900".chars() {
        app.key(key(c));
    }
    assert!(app.key(enter).is_empty());
    assert_eq!(app.tuning.fq, 65.0);
    let (message, warning) = app.status.clone().unwrap();
    assert!(
        warning && message.contains("`900` is not a cut-off between 0 and 500 Hz"),
        "{message}"
    );
    app.key(enter);
    app.key(key('1'));
    app.key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE));
    assert!(app.editing.is_none());
    assert_eq!(app.tuning.fq, 65.0);
}

/// The selected joint's own position cut-off is a knob: turned, it starts from the shared
/// fq; typed empty, it is the shared one again.
#[test]
fn a_joints_own_cut_off_is_a_knob() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let (mut app, _) = launch(&options(&data, &robot)).unwrap();
    app.size = (100, 30);
    let _ = app.start();
    for _ in 0..8 {
        app.key(key('j'));
    }
    app.key(key(']'));
    assert_eq!(
        app.knob_label(idim::tui::robot::app::RobotKnob::JointFq),
        "fq.elbow"
    );
    assert_eq!(app.key(key('l')).len(), 1);
    assert_eq!(app.tuning.joint_fq, vec![None, Some(65.0)]);
    app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    for _ in 0..6 {
        app.key(KeyEvent::new(KeyCode::Backspace, KeyModifiers::NONE));
    }
    assert_eq!(
        app.key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE))
            .len(),
        1
    );
    assert_eq!(app.tuning.joint_fq, vec![None, None]);
    assert_eq!(app.tuning, app.start_tuning);
}

/// The last knob is the selected joint's own decimate cut-off: turned from the shared fp
/// (40 → 45 Hz) it decimates that joint by 9 and the status says so; `:` gives its line for
/// the description, and that description run in batch gives the screen's numbers exactly;
/// typed empty, the joint has the shared fp again.
#[test]
fn a_joints_own_decimate_cut_off_is_a_knob() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "j j j j j j j j j ] l");
    assert_eq!(h.app.tuning.joint_fp, vec![None, Some(45.0)]);
    let screen = h.screen();
    assert!(
        screen.contains("fp.elbow") && screen.contains("45 Hz"),
        "{screen}"
    );
    assert!(screen.contains("decimation by 10/9"), "{screen}");
    let lines = h.app.command_lines();
    assert_eq!(
        lines.last().unwrap(),
        "[joints.elbow] kp = 50, kv = 4, fp = 45",
        "{lines:?}"
    );
    let tuned = common::planar_variant(
        dir.path(),
        "tuned.toml",
        &[("kp = 50.0", "kp = 50.0\nfp = 45.0")],
    );
    let mut words: Vec<String> = lines[0]
        .split_whitespace()
        .skip(1)
        .map(str::to_string)
        .collect();
    let at = words.iter().position(|w| w == "--robot").unwrap() + 1;
    words[at] = tuned.display().to_string();
    words.extend(["--format".into(), "json".into()]);
    let words: Vec<&str> = words.iter().map(String::as_str).collect();
    let json: serde_json::Value = common::idim_json(&words);
    assert_eq!(batch_is_the_screen(&h, &json, false), 4);
    press(
        &mut h,
        "Enter Backspace Backspace Backspace Backspace Enter",
    );
    assert_eq!(h.app.tuning.joint_fp, vec![None, None]);
    assert!(h.screen().contains("= fp"), "{}", h.screen());
}

/// `w` writes the tuned joints into `NAME.tuned.toml` beside the description, the
/// description itself untouched; the command in its note, run, gives the screen's numbers
/// exactly; a file of that name idim did not write is not overwritten; with nothing tuned
/// nothing is written.
#[test]
fn w_writes_the_tuned_description_beside_the_original() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = planar_data(dir.path());
    let robot = common::planar_variant(dir.path(), "arm.toml", &[]);
    let original = std::fs::read(&robot).unwrap();
    let tuned = dir.path().join("arm.tuned.toml");
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "w");
    let status = |h: &RobotHeadless| h.app.status.clone().unwrap_or_default();
    assert!(
        status(&h).0.contains("nothing to write"),
        "{:?}",
        status(&h)
    );
    assert!(!tuned.exists());
    press(&mut h, "] j j j j j j l j j j l w");
    assert!(status(&h).0.starts_with("wrote "), "{:?}", status(&h));
    assert_eq!(
        std::fs::read(&robot).unwrap(),
        original,
        "the description is untouched"
    );
    let text = std::fs::read_to_string(&tuned).unwrap();
    // A stepped gain is written as typed, not as its binary rounding (55.00000000000001).
    assert!(
        !text.contains("0000000") && !text.contains("9999999"),
        "{text}"
    );
    let written = RobotDescription::load(&tuned).unwrap();
    let (kp, kv) = h.app.tuning.gains[1];
    assert_eq!(
        (written.joints[1].kp, written.joints[1].kv),
        (Some(kp), Some(kv))
    );
    assert_eq!(written.joints[1].fp, Some(45.0));
    assert_eq!(
        written.joints[0],
        RobotDescription::load(&robot).unwrap().joints[0]
    );
    let command = text
        .lines()
        .find_map(|l| l.strip_prefix("# idim: this screen: idim "))
        .expect("the command in the notes");
    let mut words: Vec<&str> = command.split_whitespace().collect();
    words.extend(["--format", "json"]);
    let json: serde_json::Value = common::idim_json(&words);
    assert_eq!(batch_is_the_screen(&h, &json, true), 4);
    std::fs::write(&tuned, "urdf = \"mine.urdf\"\n").unwrap();
    press(&mut h, "w");
    let (message, warning) = status(&h);
    assert!(
        warning && message.contains("idim did not write it"),
        "{message}"
    );
    assert_eq!(
        std::fs::read_to_string(&tuned).unwrap(),
        "urdf = \"mine.urdf\"\n"
    );
}

/// Issue 34: `q` quit with a tuning not written, without a word. In the live interface it
/// says so once and quits on a second `q`; after `w` it quits at once; a script's `q` quits
/// at once.
#[test]
fn q_with_a_tuning_not_written_asks_once_in_the_live_interface() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = planar_data(dir.path());
    let robot = common::planar_variant(dir.path(), "arm.toml", &[]);
    let mut h = headless(&data, &robot, 100, 30);
    h.app.ask_before_quit = true;
    press(&mut h, "q");
    assert!(h.app.quit, "nothing turned: q quits");
    let mut h = headless(&data, &robot, 100, 30);
    h.app.ask_before_quit = true;
    press(&mut h, "] j j j j j j l q");
    assert!(!h.app.quit);
    let message = h.app.status.clone().unwrap_or_default().0;
    assert!(
        message.contains("not written") && message.contains("q again"),
        "{message}"
    );
    press(&mut h, "j q");
    assert!(!h.app.quit, "a key in between asks again");
    press(&mut h, "q");
    assert!(h.app.quit, "q q quits");
    let mut h = headless(&data, &robot, 100, 30);
    h.app.ask_before_quit = true;
    press(&mut h, "] j j j j j j l w q");
    assert!(h.app.quit, "written: q quits");
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "] j j j j j j l q");
    assert!(h.app.quit, "a script's q quits at once");
}

/// A file written while a turn is computed (`l` then `w`, a burst): the answer of that
/// turn clears its own "recomputing" line, not the "wrote" line said since, which was lost
/// before (found in tmux, 2026-12-22).
#[test]
fn a_status_said_while_recomputing_outlives_the_answer() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = planar_data(dir.path());
    let robot = common::planar_variant(dir.path(), "arm.toml", &[]);
    let (mut app, inputs): (RobotApp, RobotInputs) = launch(&options(&data, &robot)).unwrap();
    let mut engine = RobotEngine::new(inputs);
    let mut queue = app.start();
    let key = |k: &str| idim::tui::action::parse_key(k).unwrap();
    for k in ["j", "j", "j", "j", "j", "j", "l"] {
        queue.extend(app.key(key(k)));
    }
    assert!(app.status.as_ref().unwrap().0.ends_with("recomputing"));
    queue.extend(app.key(key("w")));
    let wrote = app.status.clone().unwrap();
    assert!(wrote.0.starts_with("wrote "), "{wrote:?}");
    for command in queue.drain(..) {
        if let Some(reply) = engine.handle(command) {
            app.receive(reply);
        }
    }
    while let Some(reply) = engine.work() {
        app.receive(reply);
    }
    assert!(!app.computing());
    assert_eq!(app.status, Some(wrote));
    // A turn's own line is still cleared by its answer.
    let turned = app.key(key("l"));
    assert!(app.status.as_ref().unwrap().0.ends_with("recomputing"));
    for command in turned {
        if let Some(reply) = engine.handle(command) {
            app.receive(reply);
        }
    }
    assert_eq!(app.status, None);
}

/// `:` shows the batch command of the screen; run, it gives the screen's numbers exactly
/// (fq turned to 65 Hz here), and a tuned gain is given as the description's line.
#[test]
fn the_shown_command_line_computes_the_screens_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "l :");
    let screen = h.screen();
    assert!(
        screen.contains("the batch command of this screen"),
        "{screen}"
    );
    let lines = h.app.command_lines();
    assert_eq!(lines.len(), 1, "{lines:?}");
    let words: Vec<&str> = lines[0].split_whitespace().skip(1).collect();
    let mut args = words.clone();
    args.extend(["--format", "json"]);
    let json: serde_json::Value = common::idim_json(&args);
    assert_eq!(batch_is_the_screen(&h, &json, false), 4);
    press(&mut h, ": j j j j j j l");
    let lines = h.app.command_lines();
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(
        lines[2].starts_with("[joints.shoulder] kp = 44"),
        "{lines:?}"
    );
}

/// Started with settings no knob turns (`--alignment zoh4 --covariance white`, a robot's
/// default σ being the lag window's), `:` names them, and the command run gives the
/// screen's estimates and σ exactly.
#[test]
fn the_shown_command_line_keeps_the_settings_no_knob_turns() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut args = options(&data, &robot);
    args.options.settings.alignment = idim::smoothing::SlopeAlignment::Zoh4;
    args.options.settings.covariance = idim::estimation::CovarianceForm::White;
    args.methods = vec![Method::Ls, Method::Iv];
    let (app, inputs) = launch(&args).unwrap();
    let mut h = RobotHeadless::new(app, inputs, 100, 30);
    press(&mut h, ":");
    let lines = h.app.command_lines();
    assert!(
        lines[0].ends_with("--alignment zoh4 --covariance white"),
        "{lines:?}"
    );
    let mut words: Vec<&str> = lines[0].split_whitespace().skip(1).collect();
    words.extend(["--format", "json"]);
    let json: serde_json::Value = common::idim_json(&words);
    assert_eq!(batch_is_the_screen(&h, &json, true), 2);
}

/// Every method of a batch report (`--format json`) has the screen's base parameters
/// exactly, and their σ too when `with_std`; the number of methods compared.
fn batch_is_the_screen(h: &RobotHeadless, json: &serde_json::Value, with_std: bool) -> usize {
    let results = json["results"].as_array().unwrap();
    for m in results {
        let method = Method::EVERY
            .into_iter()
            .find(|k| k.key() == m["method"].as_str().unwrap())
            .unwrap();
        let column = |key: &str| -> Vec<f64> {
            m["base_parameters"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p[key].as_f64().unwrap())
                .collect()
        };
        let shown = &h.app.method_snapshot(method).unwrap().estimate;
        assert_eq!(column("value"), shown.theta, "{method:?}");
        if with_std {
            assert_eq!(column("std"), shown.std, "{method:?}");
        }
    }
    results.len()
}

/// A start that cannot compute is refused before the terminal is touched, naming the
/// setting: a cut-off above the Nyquist frequency.
#[test]
fn a_cut_off_above_nyquist_is_refused_at_launch() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut args = options(&data, &robot);
    args.options.settings.fq = 900.0;
    let message = launch(&args).err().unwrap().to_string();
    assert!(
        message.contains("`fq`") && message.contains("between 0 and 500 Hz"),
        "{message}"
    );
}

/// The warnings window (`!`, its count on the keys line): the data's warnings and each
/// stopped method's; on this experiment, with the white σ (`--covariance white`), LS, IV and
/// DIDIM take the coloured residual for white on both joints (`not_white`), AIV does not.
/// Keys do not pass through it (`l` does not turn fq), and `!` closes it. With a robot's
/// default lag-window σ no method takes the residual for white, and none is warned.
#[test]
fn the_warnings_window_lists_each_stopped_methods_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut default = headless(&data, &robot, 100, 30);
    press(&mut default, "S m S m S m S !");
    assert!(
        !default.screen().contains("not_white"),
        "{}",
        default.screen()
    );
    let mut args = options(&data, &robot);
    args.options.settings.covariance = idim::estimation::CovarianceForm::White;
    let (app, inputs) = launch(&args).unwrap();
    let mut session = RobotHeadless::new(app, inputs, 100, 30);
    press(&mut session, "S m S m S m S");
    let main = session.screen();
    assert!(main.contains("! 6 warnings"), "{main}");
    press(&mut session, "!");
    let window = session.screen();
    for (method, joint) in [
        ("IDIM-LS", "shoulder"),
        ("IDIM-LS", "elbow"),
        ("IDIM-IV", "shoulder"),
        ("DIDIM", "elbow"),
    ] {
        let line = format!("not_white: {method}, joint `{joint}`");
        assert!(window.contains(&line), "{line}:\n{window}");
    }
    assert!(!window.contains("IDIM-AIV, joint"), "{window}");
    press(&mut session, "l !");
    let closed = session.screen();
    assert!(!closed.contains("not_white:"), "{closed}");
    assert!(closed.contains("fq                  60 Hz"), "{closed}");
}

/// Pin and compare: `p` keeps the stopped methods' estimates and the knobs; after a knob
/// turn, `P` shows the knob's move and every method's base parameters, pinned → now, by
/// their change in the pinned σ; keys do not pass through the window, `P` closes it.
#[test]
fn pinning_the_table_shows_what_a_knob_turn_moved() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut session = headless(&data, &robot, 100, 30);
    press(&mut session, "P");
    assert!(
        session
            .screen()
            .contains("nothing pinned: p pins the table")
    );
    press(&mut session, "P S m S m S m S p");
    assert!(
        session
            .screen()
            .contains("pinned IDIM-LS, IDIM-IV, IDIM-AIV, DIDIM")
    );
    press(&mut session, "l S m S m S m S P");
    let window = session.screen();
    assert!(window.contains("since the pin: fq 60 → 65"), "{window}");
    assert!(
        window.contains("IDIM-LS (pinned → now, change in the pinned σ):"),
        "{window}"
    );
    assert!(window.contains("IDIM-IV (pinned → now"), "{window}");
    assert!(window.contains(" σ "), "{window}");
    press(&mut session, "l P");
    let closed = session.screen();
    assert!(!closed.contains("since the pin"), "{closed}");
    assert!(closed.contains("fq                  65 Hz"), "{closed}");
}

/// Issue 34: `w` on a FIFO named `NAME.tuned.toml` read it for ever (the check for idim's
/// mark used an unbounded read). It is refused at once, as a file idim did not write.
#[cfg(unix)]
#[test]
fn w_refuses_a_fifo_at_the_tuned_name_without_reading_it() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = planar_data(dir.path());
    let robot = common::planar_variant(dir.path(), "arm.toml", &[]);
    let fifo = dir.path().join("arm.tuned.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        return;
    }
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut h = headless(&data, &robot, 100, 30);
        press(&mut h, "] j j j j j j l j j j l w");
        let _ = tx.send(h.app.status.clone().unwrap_or_default());
    });
    let (message, warning) = rx
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("`w` returned within 20 s");
    assert!(warning && message.contains("not overwritten"), "{message}");
}

/// Shell and editor habits over SSH: Ctrl-W, Ctrl-S, Ctrl-R, Ctrl-X, Ctrl-P and Alt-w after
/// a knob turn neither write the tuned description nor step, reset or pin; the plain keys
/// still do.
#[test]
fn ctrl_and_alt_letters_do_not_do_the_plain_keys_action() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = planar_data(dir.path());
    let robot = common::planar_variant(dir.path(), "arm.toml", &[]);
    let tuned = dir.path().join("arm.tuned.toml");
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "] j j j j j j l");
    let turned = h.app.tuning.clone();
    let before = h.screen();
    for c in ['w', 's', 'r', 'x', 'p', 'R', 'X', 'l', 'j'] {
        for held in [KeyModifiers::CONTROL, KeyModifiers::ALT] {
            for command in h.app.key(KeyEvent::new(KeyCode::Char(c), held)) {
                for reply in h.engine.settle(command) {
                    h.app.receive(reply);
                }
            }
        }
    }
    assert!(!tuned.exists(), "a held key wrote the tuned description");
    assert_eq!(h.app.tuning, turned, "a held key turned a knob");
    assert_eq!(h.screen(), before, "a held key changed the screen");
    press(&mut h, "w");
    assert!(tuned.exists(), "w itself writes");
}

/// A script whose `w` writes nothing fails on that line, as the axis's refused save does:
/// nothing tuned, or a file of the tuned name that idim did not write (it exited 0).
#[test]
fn a_scripts_refused_w_fails_the_script_on_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let (data, _) = planar_data(dir.path());
    let robot = common::planar_variant(dir.path(), "arm.toml", &[]);
    let run = |script: &str| {
        let path = dir.path().join("w.txt");
        std::fs::write(&path, script).unwrap();
        std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
            .current_dir(dir.path())
            .args(["tui", data.to_str().unwrap(), "--robot", "arm.toml"])
            .args(["--script", "w.txt", "--screen-out", "final.txt"])
            .output()
            .unwrap()
    };
    let nothing = run("key j\nkey w\n");
    let err = String::from_utf8_lossy(&nothing.stderr);
    assert!(!nothing.status.success(), "{err}");
    assert!(
        err.contains("w.txt") && err.contains("line 2") && err.contains("nothing to write"),
        "{err}"
    );
    std::fs::write(dir.path().join("arm.tuned.toml"), "urdf = \"mine.urdf\"\n").unwrap();
    let tune_kp = "key ]\nkey j\nkey j\nkey j\nkey j\nkey j\nkey j\nkey l\nkey w\n";
    let foreign = run(tune_kp);
    let err = String::from_utf8_lossy(&foreign.stderr);
    assert!(!foreign.status.success(), "{err}");
    assert!(
        err.contains("line 9") && err.contains("idim did not write it"),
        "{err}"
    );
    std::fs::remove_file(dir.path().join("arm.tuned.toml")).unwrap();
    let written = run(tune_kp);
    assert!(
        written.status.success(),
        "{}",
        String::from_utf8_lossy(&written.stderr)
    );
    assert!(dir.path().join("arm.tuned.toml").exists());
    let _ = robot;
}

/// A paste is one edit: into a knob's value only a number's characters go, up to the
/// field's length; outside typing it does nothing (pasted `wq` never writes or quits).
#[test]
fn a_paste_is_one_edit_and_never_keys() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    let tuning = h.app.tuning.clone();
    h.app.paste("wqX");
    assert!(!h.app.quit && h.app.editing.is_none());
    assert_eq!(h.app.tuning, tuning);
    press(
        &mut h,
        "Enter Backspace Backspace Backspace Backspace Backspace Backspace",
    );
    let typed = h.app.editing.clone().unwrap();
    h.app.paste(&format!("1\n2x{}", "3".repeat(1 << 20)));
    let text = h.app.editing.clone().unwrap();
    assert!(text.starts_with(&format!("{typed}12")), "{text}");
    assert_eq!(text.len(), 24, "{text}");
}

/// A message answers one key, as on the axis: the next key clears it (it stayed for ever,
/// so an old "wrote …" read as the answer of a later key).
#[test]
fn a_message_lasts_one_key() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "w");
    assert!(h.app.status.is_some());
    press(&mut h, "j");
    assert_eq!(h.app.status, None);
    press(&mut h, "j j j j j l");
    press(&mut h, "k");
    assert_eq!(
        h.app.status, None,
        "the recompute's answer cleared its line"
    );
}

/// The table shows the method the verdict reports beside the selected one, whichever is
/// selected, wherever two methods fit (UR5 at 100×30 hid it behind "+1 methods (m)").
#[test]
fn the_reported_method_is_in_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    for (w, h) in [(80, 24), (100, 30)] {
        let mut session = headless(&data, &robot, w, h);
        let reported = session
            .app
            .snapshot
            .as_ref()
            .and_then(|s| s.verdict.as_ref())
            .map(|v| v.method)
            .expect("a verdict");
        for _ in 0..EVERY.len() {
            let screen = session.screen();
            let header = screen
                .lines()
                .find(|l| l.contains("parameter "))
                .expect("the table's header");
            let key = reported.key().to_uppercase();
            assert!(
                header.split_whitespace().any(|w| w == key),
                "{w}x{h}, {:?} selected: {key} not in `{header}`",
                session.app.method
            );
            press(&mut session, "m");
        }
    }
}

/// The efforts and residual panes zoom into a window of the record and move it (+ - < >),
/// as the axis's signals screen; on the other panes the keys move nothing unseen.
#[test]
fn the_effort_and_residual_panes_zoom_and_pan() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    press(&mut h, "+");
    assert_eq!(h.app.time_window.magnification(), 1);
    assert!(
        h.app
            .status
            .as_ref()
            .is_some_and(|(m, _)| m.contains("v shows them")),
        "{:?}",
        h.app.status
    );
    press(&mut h, "v");
    let whole = h.screen();
    press(&mut h, "+ = >");
    assert_eq!(h.app.time_window.range(), (0.5, 0.75));
    let screen = h.screen();
    assert!(
        screen.contains("efforts · shoulder · t 4.0000–6.0000 s (×4)"),
        "{screen}"
    );
    press(&mut h, "v v");
    assert!(
        h.screen()
            .contains("residual · shoulder · t 4.0000–6.0000 s (×4)")
    );
    press(&mut h, "v v - -");
    assert_eq!(
        h.screen(),
        whole,
        "zoomed out, the pane is the whole record's again"
    );
}

/// `S` or `s` on a method that has stopped says so and leaves the screen idle: it used to
/// mark the method running for ever ("computing", "no verdict while AIV run") since the
/// engine has nothing to run and never answered.
#[test]
fn running_a_stopped_method_says_so_and_stays_idle() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    let before = h.screen();
    for keys in ["m S", "s"] {
        press(&mut h, keys);
        assert!(!h.app.computing(), "{keys}: still computing");
        let screen = h.screen();
        assert!(!screen.contains("computing"), "{keys}:\n{screen}");
        assert!(
            screen.contains("has stopped (converged) after"),
            "{keys}:\n{screen}"
        );
        assert!(
            screen.contains("x restarts it from LS"),
            "{keys}:\n{screen}"
        );
    }
    press(&mut h, "m m m");
    let lines = |s: &str| s.lines().skip(1).take(15).collect::<Vec<_>>().join("\n");
    assert_eq!(lines(&h.screen()), lines(&before), "the table moved");
}

/// `--nd` reaches the screen as it reaches `identify` (the interface's tuning dropped it and
/// decimated by fp's factor), the nd knob turns it, turning fp lets go of it, and each
/// time the shown command computes the screen's estimates and σ exactly.
#[test]
fn a_given_nd_reaches_the_screen_and_the_nd_knob_turns_it() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut args = options(&data, &robot);
    args.options.nd = Some(5);
    args.methods = vec![Method::Ls, Method::Iv];
    let (app, inputs) = launch(&args).unwrap();
    let mut h = RobotHeadless::new(app, inputs, 100, 30);
    let check = |h: &RobotHeadless, nd: usize, flag: &str| {
        assert_eq!(h.app.snapshot.as_ref().unwrap().nd, vec![nd, nd]);
        let lines = h.app.command_lines();
        assert!(lines[0].contains(flag), "{lines:?}");
        let mut words: Vec<&str> = lines[0].split_whitespace().skip(1).collect();
        words.extend(["--format", "json"]);
        let json: serde_json::Value = common::idim_json(&words);
        assert_eq!(batch_is_the_screen(h, &json, true), 2);
    };
    check(&h, 5, " --nd 5 ");
    assert!(h.screen().contains("decimation by 5"));
    press(&mut h, "j j l");
    assert_eq!(h.app.tuning.nd, Some(6));
    check(&h, 6, " --nd 6 ");
    // fp steps from the cut-off nd gives (0.8·500/6 = 66.7 Hz, down to 65) and decides again.
    press(&mut h, "k h");
    assert_eq!(h.app.tuning.nd, None);
    check(&h, 6, " --fp 65 ");
    let screen = std::process::Command::new(env!("CARGO_BIN_EXE_idim"))
        .args([
            "tui",
            data.to_str().unwrap(),
            "--robot",
            robot.to_str().unwrap(),
        ])
        .args(["--nd", "4", "--script", "/dev/null", "--size", "100x30"])
        .output()
        .unwrap();
    let screen = String::from_utf8_lossy(&screen.stdout);
    assert!(screen.contains("decimation by 4"), "{screen}");
}

/// On a short screen the knob list scrolls to the selected knob (at 60×20 the last of ten
/// knobs, a joint's own fp, was selected out of sight).
#[test]
fn the_selected_knob_is_in_sight_on_a_short_screen() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 60, 20);
    for k in 0..RobotKnob::ALL.len() {
        let label = h.app.knob_label(RobotKnob::ALL[k]);
        let screen = h.screen();
        assert!(
            screen.lines().any(|l| l.contains(&format!("▶{label} "))),
            "knob {k} ({label}) is not in sight:\n{screen}"
        );
        press(&mut h, "j");
    }
}

/// A record without references opens on LS alone and says why (IV, AIV and DIDIM simulate
/// the loop on the references); stepping says LS has no iterations and nothing hangs.
#[test]
fn a_record_without_references_opens_on_ls_alone() {
    let dir = tempfile::tempdir().unwrap();
    let (data_path, robot_path) = planar_data(dir.path());
    let robot = RobotDescription::load(&robot_path).unwrap();
    let mut data = idim::robot::data::RobotData::load(&data_path, &robot).unwrap();
    data.qg = None;
    let log = dir.path().join("log.csv");
    std::fs::write(&log, data.to_csv(&robot.model.chain.joint_names(), &[])).unwrap();
    let mut h = headless(&log, &robot_path, 100, 30);
    assert_eq!(h.app.methods, vec![Method::Ls]);
    let screen = h.screen();
    assert!(
        screen.contains("has no references (qg_<joint> columns): LS only"),
        "{screen}"
    );
    press(&mut h, "m S s x");
    assert!(!h.app.computing());
    assert!(h.app.method_snapshot(Method::Ls).is_some());
}

/// The keys the robot screen shares with the axis's (issue 32): `:` shows the batch command,
/// `R` puts every knob back; the robot's old `c`, `X` and `e` do nothing but say where their
/// action went.
#[test]
fn the_batch_command_and_reset_keys_are_the_axis_ones() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut h = headless(&data, &robot, 100, 30);
    let start = h.app.tuning.clone();
    press(&mut h, "l");
    assert_ne!(h.app.tuning, start);
    for (k, said) in [("c", "`:` now"), ("X", "`R` now"), ("e", "Enter types")] {
        press(&mut h, k);
        let status = h.app.status.clone().unwrap_or_default().0;
        assert!(status.contains(said), "{k}: {status}");
        assert!(
            !h.app.command && h.app.editing.is_none(),
            "{k} did its old action"
        );
    }
    assert_ne!(h.app.tuning, start, "X reset the knobs");
    press(&mut h, ":");
    assert!(h.app.command);
    assert!(
        h.screen()
            .contains("the batch command of this screen · : closes")
    );
    press(&mut h, ": R");
    assert!(!h.app.command);
    assert_eq!(h.app.tuning, start);
}

/// What was done to read a logger's record (repeated rows dropped, resampled) is on the
/// status line once the first results are in (a plain message was taken for the
/// recompute's own and cleared by its answer).
#[test]
fn the_notes_of_a_resampled_record_outlive_the_first_recompute() {
    let dir = tempfile::tempdir().unwrap();
    let (data_path, _) = planar_data(dir.path());
    let robot = common::planar_variant(
        dir.path(),
        "log.toml",
        &[("[defaults]", "[record]\ntime = \"resample\"\n\n[defaults]")],
    );
    let text = std::fs::read_to_string(&data_path).unwrap();
    let mut lines = text.lines();
    let mut log = format!("{}\n", lines.next().unwrap());
    for (k, line) in lines.enumerate().filter(|(k, _)| k % 3 != 1) {
        log += &format!("{line}\n");
        if k % 50 == 0 {
            let (t, rest) = line.split_once(',').unwrap();
            log += &format!("{},{rest}\n", t.parse::<f64>().unwrap() + 4e-4);
        }
    }
    let path = dir.path().join("log.csv");
    std::fs::write(&path, log).unwrap();
    let mut h = headless(&path, &robot, 100, 30);
    assert!(!h.app.computing());
    let screen = h.screen();
    assert!(
        screen.contains("repeat the previous row's values"),
        "{screen}"
    );
}

/// On a record without references (a measured log, LS alone), with no filters chosen, the
/// knobs start at the band of the record's motion, as the batch command's: the screen's LS
/// is `identify --format json`'s, and the fq knob shows the band's. With references, the
/// fixed filters stay.
#[test]
fn the_knobs_start_at_the_records_band() {
    let dir = tempfile::tempdir().unwrap();
    let (with_references, robot_path) = planar_data(dir.path());
    let data_path = without_references(&with_references, &robot_path);
    let (app, _) = launch(&options(&with_references, &robot_path)).unwrap();
    assert_eq!(
        app.tuning.fq, 60.0,
        "a closed-loop record keeps the fixed filters"
    );
    let (app, inputs) = launch(&options(&data_path, &robot_path)).unwrap();
    let h = RobotHeadless::new(app, inputs, 100, 30);
    let json: serde_json::Value = common::idim_json(&[
        "identify",
        data_path.to_str().unwrap(),
        "--robot",
        robot_path.to_str().unwrap(),
        "--method",
        "ls",
        "--format",
        "json",
    ]);
    let band = &json["filters_from_motion"];
    assert!(band["band_hz"].as_f64().unwrap() > 0.0, "{json}");
    assert_eq!(h.app.tuning.fq, band["fq"].as_f64().unwrap());
    let shown = &h.app.method_snapshot(Method::Ls).unwrap().estimate.theta;
    let batch: Vec<f64> = json["results"][0]["base_parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    assert_eq!(shown.as_slice(), batch.as_slice());
}

/// A measured log without references, described without controllers (the TX40's case: no
/// gains, no drive gains), opens on LS as the batch command runs it; it was refused for a
/// missing `kp`.
#[test]
fn a_log_without_controllers_opens_on_ls() {
    let dir = tempfile::tempdir().unwrap();
    let (with_references, robot_path) = planar_data(dir.path());
    let data_path = without_references(&with_references, &robot_path);
    std::fs::copy(
        common::repo_file("data/robots/planar_2r.urdf"),
        dir.path().join("planar_2r.urdf"),
    )
    .unwrap();
    let bare = dir.path().join("bare.toml");
    std::fs::write(
        &bare,
        "urdf = \"planar_2r.urdf\"\n[defaults]\nterms = \"armature + viscous + coulomb\"\n",
    )
    .unwrap();
    let (app, inputs) = launch(&options(&data_path, &bare)).unwrap();
    let mut h = RobotHeadless::new(app, inputs, 100, 30);
    assert!(h.app.method_snapshot(Method::Ls).is_some());
    let screen = h.screen();
    assert!(screen.contains("LS only"), "{screen}");
}

/// While methods run, the status line counts every method's iterations so far; the
/// times (since the turn, about how long is left) are the live interface's alone, so a
/// script's screens stay the same on every machine.
#[test]
fn a_run_in_progress_counts_its_iterations() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let (mut app, inputs): (RobotApp, RobotInputs) = launch(&options(&data, &robot)).unwrap();
    let mut engine = RobotEngine::new(inputs);
    let mut terminal = Terminal::new(TestBackend::new(120, 30)).unwrap();
    app.size = (120, 30);
    for command in app.start() {
        if let Some(reply) = engine.handle(command) {
            app.receive(reply);
        }
    }
    let mut seen = Vec::new();
    while let Some(reply) = engine.work() {
        app.receive(reply);
        terminal.draw(|f| view::render(&app, f)).unwrap();
        let screen = format!("{}", terminal.backend());
        if let Some(line) = screen.lines().find(|l| l.contains("no verdict while")) {
            seen.push(line.trim_matches(|c| c == '"' || c == ' ').to_string());
        }
    }
    assert!(seen.len() > 3, "{seen:?}");
    assert!(seen[0].ends_with("run · 0 iterations"), "{seen:?}");
    let counts: Vec<usize> = seen
        .iter()
        .map(|l| {
            let words: Vec<&str> = l.split_whitespace().collect();
            words[words.len() - 2].parse().unwrap()
        })
        .collect();
    assert!(counts.windows(2).all(|w| w[1] >= w[0]), "{seen:?}");
    assert!(counts.last() > Some(&2), "{seen:?}");
    assert!(seen.iter().all(|l| !l.contains(" s")), "{seen:?}");
}

/// The warnings window opens on each stopped method's distance to the nearest physical
/// robot (the `inconsistent` warning's measure, shown whatever it is), the batch report's
/// numbers.
#[test]
fn the_warnings_window_gives_each_methods_distance_to_a_physical_robot() {
    let dir = tempfile::tempdir().unwrap();
    let (data, robot) = planar_data(dir.path());
    let mut session = headless(&data, &robot, 160, 48);
    press(&mut session, "!");
    let window = session.screen();
    let line = window
        .lines()
        .find(|l| l.contains("nearest physical robot: "))
        .unwrap_or_else(|| panic!("{window}"));
    let report: serde_json::Value = common::idim_json(&[
        "identify",
        data.to_str().unwrap(),
        "--robot",
        robot.to_str().unwrap(),
        "--method",
        "every",
        "--format",
        "json",
    ]);
    for result in report["results"].as_array().unwrap() {
        let method = result["method"].as_str().unwrap().to_uppercase();
        let sigmas = result["physical"]["distance_sigmas"].as_f64().unwrap();
        let shown = format!("{method} {sigmas:.2} σ");
        assert!(line.contains(&shown), "{shown} not in `{line}`");
    }
}
