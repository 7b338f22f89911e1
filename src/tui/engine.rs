//! The engine behind the interface: a [`Session`] that executes [`Command`]s and answers
//! with [`Reply`]s. Scripts call it directly (deterministic); the interactive interface runs
//! it on a worker thread so the screen never freezes, and a newer recompute supersedes the
//! older ones still queued.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use super::app::{Command, Reply};
use crate::dataset::Dataset;
use crate::method::Method;
use crate::session::Session;
use crate::settings::Settings;

/// Executes commands on a session.
pub struct Engine {
    data: Arc<Dataset>,
    session: Option<Session>,
    generation: u64,
}

impl Engine {
    /// An engine for a data set, with no session yet.
    pub fn new(data: Arc<Dataset>) -> Self {
        Engine {
            data,
            session: None,
            generation: 0,
        }
    }

    /// A new session for `settings`, from the current one where it can reuse its work (see
    /// [`Session::recomputed`]).
    fn recompute(&mut self, generation: u64, settings: Settings, methods: &[Method]) -> Reply {
        self.generation = generation;
        let session = match &self.session {
            Some(old) if *old.settings() == settings => old.with_methods_of(methods),
            Some(old) => old.recomputed(&settings).and_then(|s| {
                if s.methods() == Session::methods_for(methods) {
                    Ok(s)
                } else {
                    s.with_methods_of(methods)
                }
            }),
            None => Session::with_methods(self.data.clone(), &settings, methods),
        };
        match session {
            Ok(session) => {
                let results = session.results();
                self.session = Some(session);
                Reply::Results {
                    generation,
                    settings: Box::new(settings),
                    results: Box::new(results),
                }
            }
            Err(e) => Reply::Failed {
                generation,
                message: format!("recompute failed: {e}"),
            },
        }
    }

    /// Runs one command.
    pub fn handle(&mut self, command: Command) -> Reply {
        let generation = self.generation;
        let failed = |message: String| Reply::Failed {
            generation,
            message,
        };
        match command {
            Command::Recompute {
                generation,
                settings,
                methods,
            } => self.recompute(generation, settings, &methods),
            Command::Step(m) | Command::Run(m) | Command::Reset(m) => {
                let Some(session) = self.session.as_mut() else {
                    return failed("nothing computed yet".into());
                };
                let outcome = match command {
                    Command::Step(_) => session.step(m).map(|moved| moved.then_some(()).is_some()),
                    Command::Run(_) => session.run(m).map(|_| true),
                    _ => {
                        session.reset(m);
                        Ok(true)
                    }
                };
                match outcome {
                    Ok(_) => Reply::Results {
                        generation,
                        settings: Box::new(session.settings().clone()),
                        results: Box::new(session.results()),
                    },
                    Err(e) => failed(format!("{}: {e}", m.title())),
                }
            }
            Command::Signals(m, iteration) => {
                match self.session.as_ref().map(|s| s.signals(m, iteration)) {
                    Some(Ok(signals)) => Reply::Signals {
                        generation,
                        signals: Box::new(signals),
                    },
                    Some(Err(e)) => failed(format!("signals: {e}")),
                    None => failed("nothing computed yet".into()),
                }
            }
            Command::Save { path, raw, inputs } => {
                let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
                match crate::output::check_not_an_input(&path, &inputs)
                    .map_err(|e| e.to_string())
                    .and_then(|()| {
                        crate::settings::file::save(&path, &raw).map_err(|e| e.to_string())
                    }) {
                    Ok(()) => Reply::Saved(path),
                    Err(e) => Reply::NotWritten(format!("settings not saved: {e}")),
                }
            }
            Command::Export { stem, inputs } => {
                match self.session.as_ref().map(|s| export(s, &stem, &inputs)) {
                    Some(Ok(path)) => Reply::Saved(path),
                    Some(Err(e)) => Reply::NotWritten(format!("not exported: {e}")),
                    None => failed("nothing computed yet".into()),
                }
            }
            Command::Validate { path } => Reply::Validated(match self.session.as_ref() {
                Some(session) => validate_on(session, &path).map(Box::new),
                None => Err("nothing computed yet".into()),
            }),
            Command::StartMonteCarlo { .. } | Command::CancelMonteCarlo => {
                failed("the Monte Carlo runs on its own worker, not on the engine".into())
            }
        }
    }
}

/// The session's results validated on the data file at `path`.
fn validate_on(session: &Session, path: &Path) -> Result<crate::validate::Validation, String> {
    let test = Dataset::load(path).map_err(|e| e.to_string())?;
    let id = session.identification();
    crate::validate::validate_results(id.data, &test, &id.settings, id.results)
        .map_err(|e| format!("validation on {}: {e}", path.display()))
}

/// Writes the session's results as `STEM.json` (the report of `identify`) and `STEM.csv`
/// (one row per method and parameter, with its unit); returns the JSON's path.
fn export(session: &Session, stem: &Path, inputs: &[PathBuf]) -> std::io::Result<PathBuf> {
    let id = session.identification();
    let json = stem.with_extension("json");
    let csv_path = stem.with_extension("csv");
    // Neither file is written if either is an input.
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    for out in [&json, &csv_path] {
        crate::output::check_not_an_input(out, &inputs)?;
    }
    crate::output::write_atomically(
        &json,
        format!("{}\n", crate::report::identify::json(&id)).as_bytes(),
    )?;
    let mut csv = String::from("method,parameter,unit,value,std,rel_std_pct\n");
    let units = id.settings.model().units();
    for r in &id.results {
        for (j, name) in r.names.iter().enumerate() {
            let e = &r.estimate;
            csv.push_str(&format!(
                "{},{name},{},{},{},{}\n",
                r.method.key(),
                units[j],
                e.theta[j],
                e.std[j],
                e.rel_std_pct[j]
            ));
        }
    }
    crate::output::write_atomically(&csv_path, csv.as_bytes())?;
    Ok(json)
}

/// The engine on its own thread.
pub struct Worker {
    jobs: Option<Sender<Command>>,
    pub replies: Receiver<Reply>,
    handle: Option<JoinHandle<()>>,
}

impl Worker {
    /// Starts the worker thread.
    pub fn start(data: Arc<Dataset>) -> Self {
        let (jobs, inbox) = channel::<Command>();
        let (outbox, replies) = channel::<Reply>();
        let handle = std::thread::spawn(move || {
            let mut engine = Engine::new(data);
            while let Ok(first) = inbox.recv() {
                // Take everything queued; only the newest recompute (and what follows it) counts.
                let mut batch = vec![first];
                batch.extend(inbox.try_iter());
                let skip_to = batch
                    .iter()
                    .rposition(|c| matches!(c, Command::Recompute { .. }))
                    .unwrap_or(0);
                for _ in &batch[..skip_to] {
                    // Answer superseded work so the app's count of pending jobs stays right.
                    let _ = outbox.send(Reply::Superseded);
                }
                for command in batch.into_iter().skip(skip_to) {
                    if outbox.send(engine.handle(command)).is_err() {
                        return;
                    }
                }
            }
        });
        Worker {
            jobs: Some(jobs),
            replies,
            handle: Some(handle),
        }
    }

    /// Queues commands.
    pub fn send(&self, commands: Vec<Command>) {
        if let Some(jobs) = &self.jobs {
            for c in commands {
                let _ = jobs.send(c);
            }
        }
    }
}

impl Drop for Worker {
    /// Closes the channel and lets the thread go: it ends after its current job, and
    /// leaving the interface never waits for a computation (not even one that would not end).
    fn drop(&mut self) {
        self.jobs = None;
        drop(self.handle.take());
    }
}
