//! Scripted, headless runs: one action per line, applied to the real app on a
//! `TestBackend` of a given size, each line waiting for its computation (deterministic).
//!
//! ```text
//! # comments start with #
//! set max_ar 3          # a knob by its name, with a value
//! select method aiv     # or: select knob fq
//! step                  # any action name of the help screen (step, run, next_method, …)
//! step iv               # step / run / reset take an optional method
//! key j                 # a key, as the key map reads it
//! click 3 5             # a left click at column 3, row 5 (0-based), as with --mouse
//! resize 80 24          # the terminal resized (width, height)
//! mc_runs 20            # runs of a Monte Carlo started next (start_monte_carlo)
//! snapshot after-step   # the screen as text to after-step.txt
//! ```

use std::path::{Path, PathBuf};
use std::sync::Arc;

use ratatui::Terminal;
use ratatui::backend::TestBackend;

use super::TuiError;
use super::action::{Action, parse_key};
use super::app::{App, Command};
use super::engine::Engine;
use super::view::{render, screen_text};
use crate::dataset::Dataset;
use crate::result::Method;

/// A script line that cannot be run.
#[derive(Debug, thiserror::Error)]
#[error("script {file}{}: {message}", if *line > 0 { format!(", line {line}") } else { String::new() })]
pub struct ScriptError {
    pub file: String,
    pub line: usize,
    pub message: String,
}

/// A headless session: the app, its engine and a virtual screen.
pub struct Headless {
    pub app: App,
    pub engine: Engine,
    pub terminal: Terminal<TestBackend>,
}

impl Headless {
    /// Starts a session and waits for the first results.
    pub fn new(data: Arc<Dataset>, mut app: App, width: u16, height: u16) -> Self {
        let mut engine = Engine::new(data);
        let first = app.start();
        // The first recompute writes nothing, so it cannot fail to write.
        let _ = run_commands(&mut app, &mut engine, first);
        app.set_terminal_size(width, height);
        let terminal =
            Terminal::new(TestBackend::new(width, height)).expect("a test backend never fails");
        Headless {
            app,
            engine,
            terminal,
        }
    }

    /// Applies one script line.
    pub fn line(&mut self, text: &str) -> Result<Option<String>, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        let commands = match words.as_slice() {
            [] => return Ok(None),
            ["snapshot", name] => return snapshot_name(name).map(Some),
            ["set", knob, value @ ..] if !value.is_empty() => {
                self.app.set_knob(knob, &value.join(" "))?
            }
            ["select", "method", m] => self.app.select_method(parse_method(m)?),
            ["select", "knob", k] => {
                let knob =
                    super::knobs::Knob::by_name(k).ok_or_else(|| format!("unknown knob `{k}`"))?;
                self.app.update(Action::SelectKnob(knob))
            }
            ["resize", width, height] => {
                let (w, h) = parse_size(&format!("{width}x{height}")).map_err(|_| {
                    format!("resize: `{width} {height}` is not a size (e.g. resize 80 24)")
                })?;
                self.resize(w, h);
                vec![]
            }
            ["mc_runs", n] => {
                let max = super::app::MC_RUNS_MAX;
                let runs = n
                    .parse()
                    .ok()
                    .filter(|n| (1..=max).contains(n))
                    .ok_or_else(|| {
                        format!(
                            "mc_runs: `{n}` is not a run count from 1 to {max} \
                             (idim montecarlo --runs takes more)"
                        )
                    })?;
                self.app.update(Action::SetMonteCarloRuns(runs))
            }
            ["click", column, row] => {
                let at = |t: &str| {
                    t.parse::<u16>()
                        .map_err(|_| format!("click: `{t}` is not a column or row number"))
                };
                let size = self.terminal.size().expect("a test backend has a size");
                let area = ratatui::layout::Rect::new(0, 0, size.width, size.height);
                match super::view::click(&self.app, area, at(column)?, at(row)?) {
                    Some(action) => self.app.update(action),
                    None => vec![],
                }
            }
            ["key", k] => self
                .app
                .key(parse_key(k).ok_or_else(|| format!("unknown key `{k}`"))?),
            [verb @ ("step" | "run" | "reset"), rest @ ..] => {
                if let [m] = rest {
                    let select = self.app.update(Action::SelectMethod(parse_method(m)?));
                    run_commands(&mut self.app, &mut self.engine, select)?;
                }
                let action = match *verb {
                    "step" => Action::Step,
                    "run" => Action::Run,
                    _ => Action::ResetIterations,
                };
                self.app.update(action)
            }
            [name] => match Action::by_name(name) {
                Some(a) => self.app.update(a),
                None => {
                    return Err(format!(
                        "unknown action `{name}` (see the help screen, ?, for names)"
                    ));
                }
            },
            _ => return Err(format!("cannot read `{text}`")),
        };
        run_commands(&mut self.app, &mut self.engine, commands)?;
        Ok(None)
    }

    /// The terminal resized to `width`×`height`, as a terminal window is: the next screen
    /// is drawn at that size.
    pub fn resize(&mut self, width: u16, height: u16) {
        self.app.set_terminal_size(width, height);
        self.terminal =
            Terminal::new(TestBackend::new(width, height)).expect("a test backend never fails");
    }

    /// The screen as text.
    pub fn screen(&mut self) -> String {
        let app = &self.app;
        self.terminal
            .draw(|f| render(app, f))
            .expect("a test backend never fails");
        screen_text(self.terminal.backend().buffer())
    }
}

/// A snapshot's name: a file name in the `--screen-out` folder, never a path out of it.
pub(crate) fn snapshot_name(name: &str) -> Result<String, String> {
    let plain = name
        .chars()
        .all(|c| c.is_alphanumeric() || matches!(c, '-' | '_' | '.'))
        && !name.starts_with('.');
    if plain {
        Ok(name.to_string())
    } else {
        Err(format!(
            "snapshot name `{name}`: expected a plain file name (letters, digits, - _ .), \
             written as NAME.txt beside the --screen-out file"
        ))
    }
}

fn parse_method(name: &str) -> Result<Method, String> {
    match <Method as crate::choice::Choice>::from_name(name) {
        Some(m) => Ok(m),
        None => Err(format!(
            "unknown method `{name}`; expected {}",
            Method::EVERY.map(Method::key).join(", ")
        )),
    }
}

/// Runs commands and every command their replies cause, synchronously (a Monte Carlo runs
/// all its runs before the next line). A file asked for and not written is an error: a
/// script that saves or exports must not succeed without its file.
pub fn run_commands(
    app: &mut App,
    engine: &mut Engine,
    commands: Vec<Command>,
) -> Result<(), String> {
    let mut failure = None;
    let mut queue = std::collections::VecDeque::from(commands);
    while let Some(c) = queue.pop_front() {
        match c {
            Command::StartMonteCarlo { id, config, runs } => {
                for seed in 1..=runs as u64 {
                    let record = Box::new(config.run_one(seed));
                    queue.extend(app.receive(super::app::Reply::McRun { id, record }));
                }
                queue.extend(app.receive(super::app::Reply::McEnded {
                    id,
                    cancelled: false,
                }));
            }
            Command::CancelMonteCarlo => {}
            other => {
                let reply = engine.handle(other);
                if let super::app::Reply::NotWritten(message) = &reply {
                    failure = Some(message.clone());
                }
                queue.extend(app.receive(reply));
            }
        }
    }
    failure.map_or(Ok(()), Err)
}

/// Writes a screen to `out`, which must not be one of the run's inputs.
pub(crate) fn write_output(out: &Path, screen: &str, inputs: &[&Path]) -> Result<(), String> {
    crate::output::write_output(out, screen.as_bytes(), inputs)
        .map_err(|e| format!("cannot write {}: {e}", out.display()))
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(size: &str) -> Result<(u16, u16), TuiError> {
    let bad = || TuiError::Size(size.to_string());
    let (w, h) = size.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h) = (
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    );
    if w == 0 || h == 0 || w > 1000 || h > 1000 {
        return Err(bad());
    }
    Ok((w, h))
}

/// A script's name as messages give it, and its text.
pub(crate) fn read_script(path: &Path) -> Result<(String, String), ScriptError> {
    let file = path.display().to_string();
    let text = crate::input::read_stream_text(path, crate::input::MAX_TEXT_BYTES).map_err(|e| {
        ScriptError {
            file: file.clone(),
            line: 0,
            message: format!("cannot read: {e}"),
        }
    })?;
    Ok((file, text))
}

/// Where a script's snapshots go: beside `screen_out`, or in the current folder.
pub(crate) fn snapshot_dir(screen_out: Option<&Path>) -> PathBuf {
    screen_out
        .and_then(Path::parent)
        .filter(|p| !p.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Runs a script file; snapshots go beside `screen_out` (or to the current folder), the
/// final screen to `screen_out` (or standard output).
pub fn run_file(
    path: &Path,
    size: &str,
    screen_out: Option<&Path>,
    data: Arc<Dataset>,
    app: App,
) -> Result<(), TuiError> {
    let config = app.config_path.clone();
    let protected: Vec<PathBuf> = app.inputs.iter().cloned().chain([config]).collect();
    let mut inputs: Vec<&Path> = protected.iter().map(PathBuf::as_path).collect();
    inputs.push(path);
    let (w, h) = parse_size(size)?;
    let (file, text) = read_script(path)?;
    let mut session = Headless::new(data, app, w, h);
    let dir = snapshot_dir(screen_out);
    let lines: Vec<&str> = text
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .collect();
    for (i, line) in lines.iter().enumerate() {
        let err = |message: String| ScriptError {
            file: file.clone(),
            line: i + 1,
            message,
        };
        if let Some(name) = session.line(line).map_err(err)? {
            let out = dir.join(format!("{name}.txt"));
            write_output(&out, &session.screen(), &inputs).map_err(err)?;
        }
        if session.app.quit {
            let rest = lines[i + 1..].iter().filter(|l| !l.is_empty()).count();
            if rest > 0 {
                return Err(err(format!(
                    "this line quits the interface, and the {rest} lines after it would not run"
                ))
                .into());
            }
            break;
        }
    }
    let screen = session.screen();
    match screen_out {
        Some(p) => write_output(p, &screen, &inputs).map_err(|message| ScriptError {
            file,
            line: 0,
            message,
        })?,
        None => {
            use std::io::Write as _;
            std::io::stdout()
                .lock()
                .write_all(screen.as_bytes())
                .map_err(TuiError::Output)?;
        }
    }
    Ok(())
}
