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
#[error("script {file}, line {line}: {message}")]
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
        run_commands(&mut app, &mut engine, first);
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
            ["snapshot", name] => return Ok(Some(name.to_string())),
            ["set", knob, value @ ..] if !value.is_empty() => {
                self.app.set_knob(knob, &value.join(" "))?
            }
            ["select", "method", m] => self.app.select_method(parse_method(m)?),
            ["select", "knob", k] => {
                let knob =
                    super::knobs::Knob::by_name(k).ok_or_else(|| format!("unknown knob `{k}`"))?;
                self.app.update(Action::SelectKnob(knob))
            }
            ["mc_runs", n] => {
                let runs = n
                    .parse()
                    .ok()
                    .filter(|n| *n > 0)
                    .ok_or_else(|| format!("mc_runs: `{n}` is not a positive number"))?;
                self.app.update(Action::SetMonteCarloRuns(runs))
            }
            ["key", k] => self
                .app
                .key(parse_key(k).ok_or_else(|| format!("unknown key `{k}`"))?),
            [verb @ ("step" | "run" | "reset"), rest @ ..] => {
                if let [m] = rest {
                    let select = self.app.update(Action::SelectMethod(parse_method(m)?));
                    run_commands(&mut self.app, &mut self.engine, select);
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
        run_commands(&mut self.app, &mut self.engine, commands);
        Ok(None)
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

fn parse_method(name: &str) -> Result<Method, String> {
    match <Method as crate::choice::Choice>::from_name(name) {
        Some(m) => Ok(m),
        None => Err(format!("unknown method `{name}`; expected ls, iv or aiv")),
    }
}

/// Runs commands and every command their replies cause, synchronously (a Monte Carlo runs
/// all its runs before the next line).
pub fn run_commands(app: &mut App, engine: &mut Engine, commands: Vec<Command>) {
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
                queue.extend(app.receive(reply));
            }
        }
    }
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

/// Runs a script file; snapshots go beside `screen_out` (or to the current folder), the
/// final screen to `screen_out` (or standard output).
pub fn run_file(
    path: &Path,
    size: &str,
    screen_out: Option<&Path>,
    data: Arc<Dataset>,
    app: App,
) -> Result<(), TuiError> {
    let (w, h) = parse_size(size)?;
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ScriptError {
        file: file.clone(),
        line: 0,
        message: format!("cannot read: {e}"),
    })?;
    let mut session = Headless::new(data, app, w, h);
    let dir: PathBuf = screen_out
        .and_then(|p| p.parent())
        .filter(|p| !p.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    for (i, raw_line) in text.lines().enumerate() {
        let line = raw_line.split('#').next().unwrap_or("").trim();
        let err = |message: String| ScriptError {
            file: file.clone(),
            line: i + 1,
            message,
        };
        if let Some(name) = session.line(line).map_err(err)? {
            let out = dir.join(format!("{name}.txt"));
            std::fs::write(&out, session.screen())
                .map_err(|e| err(format!("cannot write {}: {e}", out.display())))?;
        }
        if session.app.quit {
            break;
        }
    }
    let screen = session.screen();
    match screen_out {
        Some(p) => std::fs::write(p, screen).map_err(|e| ScriptError {
            file,
            line: 0,
            message: format!("cannot write {}: {e}", p.display()),
        })?,
        None => {
            use std::io::Write as _;
            let mut out = std::io::stdout().lock();
            match out.write_all(screen.as_bytes()) {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                    return Err(TuiError::Terminal(e));
                }
                _ => {}
            }
        }
    }
    Ok(())
}
