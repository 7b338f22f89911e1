//! The engine behind the robot interface: a [`RobotSession`] that executes commands and
//! answers with snapshots. A robot's iteration is a closed-loop simulation of every joint
//! (about a second on UR5), so the methods asked to run are stepped one iteration at a time,
//! in turn, with a snapshot after each: the screen shows a run as it goes, and a command
//! that arrives meanwhile is taken before the next iteration (a new tuning drops the run
//! in progress). Scripts and tests drive the engine directly; the interactive interface
//! runs it on a worker thread.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use crate::method::Method;
use crate::robot::base_parameters::BaseParameters;
use crate::robot::data::RobotData;
use crate::robot::description::RobotDescription;
use crate::robot::options::RobotOptions;
use crate::robot::session::{RobotSession, RobotSnapshot, RobotTuning};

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
}

impl RobotEngine {
    pub fn new(inputs: RobotInputs) -> Self {
        RobotEngine {
            inputs,
            session: None,
            generation: 0,
            running: Vec::new(),
        }
    }

    /// Whether methods are running on ([`RobotEngine::work`] has iterations to take).
    pub fn busy(&self) -> bool {
        !self.running.is_empty()
    }

    /// Runs one command; the answer, if it has one at once.
    pub fn handle(&mut self, command: RobotCommand) -> Option<RobotReply> {
        match command {
            RobotCommand::Recompute { generation, tuning } => {
                Some(self.recompute(generation, &tuning))
            }
            RobotCommand::Step(m) => {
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
                self.running.retain(|r| *r != m);
                Some(self.on_session(m, |s| s.reset(m)))
            }
        }
    }

    fn recompute(&mut self, generation: u64, tuning: &RobotTuning) -> RobotReply {
        self.generation = generation;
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

/// The engine on its own thread.
pub struct RobotWorker {
    jobs: Option<Sender<RobotCommand>>,
    pub replies: Receiver<RobotReply>,
    handle: Option<JoinHandle<()>>,
}

impl RobotWorker {
    pub fn start(inputs: RobotInputs) -> Self {
        let (jobs, inbox) = channel::<RobotCommand>();
        let (outbox, replies) = channel::<RobotReply>();
        let handle = std::thread::spawn(move || serve(RobotEngine::new(inputs), &inbox, &outbox));
        RobotWorker {
            jobs: Some(jobs),
            replies,
            handle: Some(handle),
        }
    }

    pub fn send(&self, commands: Vec<RobotCommand>) {
        if let Some(jobs) = &self.jobs {
            for c in commands {
                let _ = jobs.send(c);
            }
        }
    }
}

/// The worker's loop: take what is queued (only the newest recompute and what follows it
/// count), then one iteration of the running methods, until the app hangs up.
fn serve(mut engine: RobotEngine, inbox: &Receiver<RobotCommand>, outbox: &Sender<RobotReply>) {
    loop {
        let mut batch: Vec<RobotCommand> = if engine.busy() {
            inbox.try_iter().collect()
        } else {
            match inbox.recv() {
                Ok(first) => std::iter::once(first).chain(inbox.try_iter()).collect(),
                Err(_) => return,
            }
        };
        if let Some(last) = batch
            .iter()
            .rposition(|c| matches!(c, RobotCommand::Recompute { .. }))
        {
            batch.drain(..last);
        }
        for command in batch {
            if let Some(reply) = engine.handle(command)
                && outbox.send(reply).is_err()
            {
                return;
            }
        }
        if let Some(reply) = engine.work()
            && outbox.send(reply).is_err()
        {
            return;
        }
    }
}

impl Drop for RobotWorker {
    /// Closes the channel and lets the thread go: it ends after its current iteration.
    fn drop(&mut self) {
        self.jobs = None;
        drop(self.handle.take());
    }
}
