//! The engine behind the robot interface: a [`RobotSession`] that executes commands and
//! answers with snapshots. A robot's iteration is a closed-loop simulation of every joint
//! (about a third of a second on UR5), so the methods asked to run go one piece of work
//! at a time (a start or an iteration), with a snapshot after each: the screen shows a run
//! as it goes. Scripts and tests drive the engine directly, the methods taking turns
//! ([`RobotEngine::settle`]: deterministic). The interactive interface runs it on a worker
//! thread, every running method's piece on a thread of its own ([`RobotEngine::launch`]),
//! so that the methods use the cores as `identify` does and each is shown as its piece
//! ends; a new tuning abandons the pieces in progress at once (their simulations look at
//! a flag) instead of waiting for them.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use crate::error::Error;
use crate::method::Method;
use crate::robot::base_parameters::BaseParameters;
use crate::robot::data::RobotData;
use crate::robot::description::RobotDescription;
use crate::robot::options::RobotOptions;
use crate::robot::session::{RobotPiece, RobotSession, RobotSnapshot, RobotTuning};
use crate::robot::stepper::RobotStepper;

/// What the app asks of the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotCommand {
    /// A new session at this tuning; every method then runs to its stop.
    Recompute {
        generation: u64,
        tuning: RobotTuning,
    },
    /// One iteration of the method (and it no longer runs on by itself).
    Step(Method),
    /// The method runs to its stop.
    Run(Method),
    /// The method back at LS's estimate, not running.
    Reset(Method),
}

/// What the engine answers.
#[derive(Debug, Clone, PartialEq)]
pub enum RobotReply {
    Snapshot {
        generation: u64,
        snapshot: Box<RobotSnapshot>,
        /// Methods still running after this snapshot.
        running: Vec<Method>,
    },
    Failed {
        generation: u64,
        message: String,
        /// Methods still running (the others go on when one fails).
        running: Vec<Method>,
    },
    /// A command that had nothing to do, and why (nothing changed).
    Said {
        generation: u64,
        message: String,
        running: Vec<Method>,
    },
}

/// What every session of one interface shares.
#[derive(Clone)]
pub struct RobotInputs {
    pub robot: Arc<RobotDescription>,
    pub base: Arc<BaseParameters>,
    pub data: Arc<RobotData>,
    pub options: RobotOptions,
    /// LS and the iterative methods asked for.
    pub methods: Vec<Method>,
}

/// Executes commands on a robot session.
pub struct RobotEngine {
    inputs: RobotInputs,
    session: Option<RobotSession>,
    generation: u64,
    /// The methods running on, in turn.
    running: Vec<Method>,
    /// The pieces of work launched and not yet taken back.
    in_flight: Vec<InFlight>,
    /// The number of the next piece launched.
    next_job: u64,
}

/// A piece of a method's work running on a thread of its own.
struct InFlight {
    method: Method,
    job: u64,
    abandon: Arc<AtomicBool>,
}

/// A piece of work to run away from the engine: [`RobotJob::run`] on a thread, its
/// result given back to [`RobotEngine::finished`] with its number.
pub struct RobotJob {
    pub job: u64,
    piece: RobotPiece,
    abandon: Arc<AtomicBool>,
}

impl RobotJob {
    /// The piece's stepper ([`Error::Abandoned`] when the engine gave it up meanwhile).
    pub fn run(self) -> crate::error::Result<RobotStepper> {
        self.piece.run(&self.abandon)
    }
}

impl RobotEngine {
    pub fn new(inputs: RobotInputs) -> Self {
        RobotEngine {
            inputs,
            session: None,
            generation: 0,
            running: Vec::new(),
            in_flight: Vec::new(),
            next_job: 0,
        }
    }

    /// A piece for every running method that has none in flight (a method that has
    /// stopped leaves the running ones).
    pub fn launch(&mut self) -> Vec<RobotJob> {
        let Some(session) = &self.session else {
            return Vec::new();
        };
        self.running.retain(|&m| !session.stopped(m));
        let mut jobs = Vec::new();
        for &method in &self.running {
            if self.in_flight.iter().any(|f| f.method == method) {
                continue;
            }
            let Ok(piece) = session.piece(method) else {
                continue;
            };
            let abandon = Arc::new(AtomicBool::new(false));
            self.next_job += 1;
            self.in_flight.push(InFlight {
                method,
                job: self.next_job,
                abandon: abandon.clone(),
            });
            jobs.push(RobotJob {
                job: self.next_job,
                piece,
                abandon,
            });
        }
        jobs
    }

    /// A launched piece's result taken back: the snapshot after it, or its failure; None
    /// for a piece the engine gave up (a newer tuning, a step or reset of its method).
    pub fn finished(
        &mut self,
        job: u64,
        result: crate::error::Result<RobotStepper>,
    ) -> Option<RobotReply> {
        let at = self.in_flight.iter().position(|f| f.job == job)?;
        let method = self.in_flight.remove(at).method;
        let session = self.session.as_mut()?;
        let outcome = result.and_then(|stepper| {
            let stopped = stepper.stopped();
            session.put(method, stepper).map(|()| stopped)
        });
        match outcome {
            Ok(stopped) => {
                if stopped {
                    self.running.retain(|&m| m != method);
                }
                Some(self.snapshot())
            }
            Err(Error::Abandoned) => None,
            Err(e) => {
                self.running.retain(|&m| m != method);
                Some(RobotReply::Failed {
                    generation: self.generation,
                    message: format!("{} stopped: {e}", method.title()),
                    running: self.running.clone(),
                })
            }
        }
    }

    /// Gives up the pieces in flight of `method` (every method's when None).
    fn abandon(&mut self, method: Option<Method>) {
        self.in_flight.retain(|f| {
            let mine = method.is_none_or(|m| m == f.method);
            if mine {
                f.abandon.store(true, Ordering::Relaxed);
            }
            !mine
        });
    }

    /// Runs one command; the answer, if it has one at once.
    pub fn handle(&mut self, command: RobotCommand) -> Option<RobotReply> {
        match command {
            RobotCommand::Recompute { generation, tuning } => {
                Some(self.recompute(generation, &tuning))
            }
            RobotCommand::Step(m) => {
                self.abandon(Some(m));
                self.running.retain(|r| *r != m);
                if let Some(said) = self.stopped_already(m) {
                    return Some(said);
                }
                Some(self.on_session(m, |s| s.step(m)))
            }
            RobotCommand::Run(m) => {
                if self.session.is_none() {
                    return Some(self.no_session());
                }
                // A stopped method has nothing to run: the answer says so at once (the
                // interface waited for it for ever).
                if let Some(said) = self.stopped_already(m) {
                    return Some(said);
                }
                if !self.running.contains(&m) {
                    self.running.push(m);
                }
                None
            }
            RobotCommand::Reset(m) => {
                self.abandon(Some(m));
                self.running.retain(|r| *r != m);
                Some(self.on_session(m, |s| s.reset(m)))
            }
        }
    }

    fn recompute(&mut self, generation: u64, tuning: &RobotTuning) -> RobotReply {
        self.generation = generation;
        self.abandon(None);
        self.running.clear();
        let i = &self.inputs;
        match RobotSession::new(
            &i.robot,
            i.base.clone(),
            i.data.clone(),
            &i.options,
            tuning,
            &i.methods,
        ) {
            Ok(session) => {
                self.running = session.methods();
                self.session = Some(session);
                self.snapshot()
            }
            Err(e) => {
                self.session = None;
                RobotReply::Failed {
                    generation,
                    message: format!("recompute failed: {e}"),
                    running: Vec::new(),
                }
            }
        }
    }

    /// The answer to a step or a run of a method that has stopped, as the axis gives it.
    fn stopped_already(&self, method: Method) -> Option<RobotReply> {
        let (reason, iterations) = self.session.as_ref()?.stop_of(method)?;
        Some(RobotReply::Said {
            generation: self.generation,
            message: format!(
                "{} has stopped ({}) after {iterations} iterations; x restarts it from LS",
                method.title(),
                reason.name()
            ),
            running: self.running.clone(),
        })
    }

    fn no_session(&self) -> RobotReply {
        RobotReply::Failed {
            generation: self.generation,
            message: "no results to iterate on yet: the recompute has not ended, or failed".into(),
            running: self.running.clone(),
        }
    }

    fn on_session(
        &mut self,
        method: Method,
        act: impl FnOnce(&mut RobotSession) -> crate::error::Result<()>,
    ) -> RobotReply {
        let Some(session) = self.session.as_mut() else {
            return self.no_session();
        };
        match act(session) {
            Ok(()) => self.snapshot(),
            Err(e) => {
                self.running.retain(|r| *r != method);
                RobotReply::Failed {
                    generation: self.generation,
                    message: format!("{} stopped: {e}", method.title()),
                    running: self.running.clone(),
                }
            }
        }
    }

    fn snapshot(&self) -> RobotReply {
        match &self.session {
            Some(session) => RobotReply::Snapshot {
                generation: self.generation,
                snapshot: Box::new(session.snapshot()),
                running: self.running.clone(),
            },
            None => self.no_session(),
        }
    }

    /// One iteration of the next running method (they take turns), and the snapshot
    /// after it; None when nothing runs.
    pub fn work(&mut self) -> Option<RobotReply> {
        loop {
            let &method = self.running.first()?;
            let session = self.session.as_ref()?;
            if session.stopped(method) {
                self.running.remove(0);
                if self.running.is_empty() {
                    return Some(self.snapshot());
                }
                continue;
            }
            self.running.rotate_left(1);
            // Worked on here, a piece of the method's launched before is out of date.
            self.abandon(Some(method));
            // A method's start is a piece of work of its own (AIV smooths every joint).
            return Some(self.on_session(method, |s| {
                if !s.prepare(method)? {
                    s.step(method)?;
                }
                Ok(())
            }));
        }
    }

    /// Handles `command`, then works until nothing runs: every answer, in order (scripts
    /// and tests: deterministic).
    pub fn settle(&mut self, command: RobotCommand) -> Vec<RobotReply> {
        let mut replies: Vec<RobotReply> = self.handle(command).into_iter().collect();
        while let Some(reply) = self.work() {
            replies.push(reply);
        }
        replies
    }
}

/// What the worker thread takes in: the app's commands and its pieces' results.
enum Inbox {
    Command(RobotCommand),
    Done {
        job: u64,
        result: Box<crate::error::Result<RobotStepper>>,
    },
    /// The app has gone.
    HangUp,
}

/// The engine on its own thread.
pub struct RobotWorker {
    jobs: Sender<Inbox>,
    pub replies: Receiver<RobotReply>,
    handle: Option<JoinHandle<()>>,
}

impl RobotWorker {
    pub fn start(inputs: RobotInputs) -> Self {
        let (jobs, inbox) = channel::<Inbox>();
        let (outbox, replies) = channel::<RobotReply>();
        let to_self = jobs.clone();
        let handle = std::thread::spawn(move || {
            serve(RobotEngine::new(inputs), &inbox, &to_self, &outbox);
        });
        RobotWorker {
            jobs,
            replies,
            handle: Some(handle),
        }
    }

    pub fn send(&self, commands: Vec<RobotCommand>) {
        for c in commands {
            let _ = self.jobs.send(Inbox::Command(c));
        }
    }
}

/// The worker's loop: every running method's next piece launched on a thread of its own,
/// then what arrived taken (only the newest recompute and what follows it count), until
/// the app hangs up.
fn serve(
    mut engine: RobotEngine,
    inbox: &Receiver<Inbox>,
    to_self: &Sender<Inbox>,
    outbox: &Sender<RobotReply>,
) {
    loop {
        for job in engine.launch() {
            let back = to_self.clone();
            std::thread::spawn(move || {
                let number = job.job;
                let _ = back.send(Inbox::Done {
                    job: number,
                    result: Box::new(job.run()),
                });
            });
        }
        let Ok(first) = inbox.recv() else { return };
        let mut batch: Vec<Inbox> = std::iter::once(first).chain(inbox.try_iter()).collect();
        if batch.iter().any(|m| matches!(m, Inbox::HangUp)) {
            engine.abandon(None);
            return;
        }
        if let Some(last) = batch
            .iter()
            .rposition(|m| matches!(m, Inbox::Command(RobotCommand::Recompute { .. })))
        {
            batch.drain(..last);
        }
        for message in batch {
            let reply = match message {
                Inbox::Command(command) => engine.handle(command),
                Inbox::Done { job, result } => engine.finished(job, *result),
                Inbox::HangUp => None,
            };
            if let Some(reply) = reply
                && outbox.send(reply).is_err()
            {
                engine.abandon(None);
                return;
            }
        }
    }
}

impl Drop for RobotWorker {
    /// Tells the thread the app has gone and lets it go: it abandons the pieces in flight.
    fn drop(&mut self) {
        let _ = self.jobs.send(Inbox::HangUp);
        drop(self.handle.take());
    }
}
