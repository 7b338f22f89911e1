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
    /// Compute everything for new settings (supersedes older recomputes). The app numbers
    /// its recomputes; the replies carry the number back, so a result that a newer turn has
    /// made stale is known as such. Where the new settings differ from those computed only
    /// in what AIV alone reads, the engine keeps the regressions, LS and IV.
    Recompute {
        generation: u64,
        settings: Settings,
        /// The methods to run (LS always).
        methods: Vec<Method>,
    },
    Step(Method),
    Run(Method),
    Reset(Method),
    /// Signals of a method at an iteration (None = latest).
    Signals(Method, Option<usize>),
    /// Write the raw settings to the config file, unless it is one of `inputs`.
    Save {
        path: PathBuf,
        raw: RawSettings,
        inputs: Vec<PathBuf>,
    },
    /// Write the current results as `STEM.json` (identify's report) and `STEM.csv`, unless
    /// either is one of `inputs` (the data file, the theme, the script, the settings file).
    Export {
        stem: PathBuf,
        inputs: Vec<PathBuf>,
    },
    /// Validate the results computed on the data file at `path` (as `idim validate`).
    Validate {
        path: PathBuf,
    },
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
    /// A file the user asked for (settings, export) was not written: why.
    NotWritten(String),
    /// The results validated on another data file, or why they could not be.
    Validated(Result<Box<crate::validate::Validation>, String>),
}
