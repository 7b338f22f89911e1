//! What the app asks of the engine ([`Command`]) and what comes back ([`Reply`]). The app
//! never computes: it turns actions into commands, and replies into view state.

use std::path::PathBuf;

use crate::method::{Method, PerMethod};
use crate::montecarlo::{McConfig, RunRecord};
use crate::result::MethodResult;
use crate::session::Signals;
use crate::settings::{RawSettings, Settings};

/// Work for the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Rebuild everything for new settings (supersedes older recomputes).
    Recompute(Settings),
    /// New settings that affect AIV alone (by the settings table's `affects`): keep the
    /// regressions, LS and IV, and run AIV again (supersedes older recomputes).
    RecomputeAiv(Settings),
    Step(Method),
    Run(Method),
    Reset(Method),
    /// Signals of a method at an iteration (None = latest).
    Signals(Method, Option<usize>),
    /// Write the raw settings to the config file.
    Save(PathBuf, RawSettings),
    /// Start a Monte Carlo (supersedes one running).
    StartMonteCarlo {
        id: u64,
        config: Box<McConfig>,
        runs: usize,
    },
    /// Stop the running Monte Carlo.
    CancelMonteCarlo,
}

/// What the engine sends back.
#[derive(Debug, Clone)]
pub enum Reply {
    Results {
        generation: u64,
        settings: Box<Settings>,
        results: Box<PerMethod<Option<MethodResult>>>,
    },
    Signals {
        generation: u64,
        signals: Box<Option<Signals>>,
    },
    Saved(PathBuf),
    /// A queued command dropped because a newer recompute replaced it.
    Superseded,
    /// One Monte Carlo run finished.
    McRun {
        id: u64,
        record: Box<RunRecord>,
    },
    /// The Monte Carlo ended (all runs done, or cancelled).
    McEnded {
        id: u64,
        cancelled: bool,
    },
    Failed {
        generation: u64,
        message: String,
    },
}
