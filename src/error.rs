//! Typed errors of the identification core.
//!
//! Every variant carries the evidence a user needs to fix the problem: the file, the
//! column and line, the setting and its value, the iteration and the condition number.

use std::path::PathBuf;

/// Result alias used across the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// `text` as a message may quote it on one line: each control character (a newline of a
/// corrupt file's name or header) written as its escape, `\n`.
pub fn control_escaped(text: &str) -> String {
    text.chars()
        .map(|c| match c.is_control() {
            true => c.escape_default().to_string(),
            false => c.to_string(),
        })
        .collect()
}

/// Everything that can go wrong in the core.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Work abandoned because its caller no longer wants it (the interface's run that a
    /// newer tuning superseded); never the answer to a request that still stands.
    #[error("abandoned: a newer request superseded it")]
    Abandoned,
    /// A data file could not be opened or read.
    /// (The I/O error is part of the message, not a source, so it is said once.)
    #[error("{path}: cannot read the file: {cause}")]
    Io {
        path: PathBuf,
        cause: std::io::Error,
    },
    /// A data file was read but its content is not what was expected.
    #[error("{path}: {what}")]
    Data { path: PathBuf, what: String },
    /// A setting is out of its valid range.
    #[error("invalid setting `{name}`: {what}")]
    Setting { name: &'static str, what: String },
    /// A signal is too short for the processing asked of it.
    #[error("signal too short for {stage}: {found} samples, need more than {needed}")]
    TooShort {
        stage: &'static str,
        found: usize,
        needed: usize,
    },
    /// A linear system of the estimators is singular or too badly conditioned to trust.
    #[error(
        "{method}: singular system at iteration {iteration} (reciprocal condition {rcond:.3e}): \
         the regressor's columns, or the instruments', are linearly dependent on these data; \
         the axis may not move in both directions or at several speeds for the model's terms \
         (settings offset, friction), or the controller gains (kp, kv) may not be the bench's"
    )]
    Singular {
        method: &'static str,
        iteration: usize,
        rcond: f64,
    },
    /// A robot's regression is singular, and these are the base parameters of its weakest
    /// direction: the combination the data do not excite.
    #[error(
        "{method}: the data do not tell apart {} (the regression's weakest direction; reciprocal \
         condition {rcond:.1e}): the motion does not excite them, or on it they act alike; record a \
         richer motion (every joint, both directions, several speeds) or leave one of them out of \
         the joint's terms",
        names.join(", ")
    )]
    Unexcited {
        method: &'static str,
        names: Vec<String>,
        rcond: f64,
    },
    /// A filter design failed its own check.
    #[error("filter design: {0}")]
    FilterDesign(String),
    /// An excitation cannot be designed as asked (a limit no motion can hold, say).
    #[error("excitation design: {0}")]
    Design(String),
    /// A numerical stage produced non-finite values.
    #[error("{stage}: non-finite values ({what})")]
    NonFinite { stage: &'static str, what: String },
}

impl Error {
    pub(crate) fn setting(name: &'static str, what: impl Into<String>) -> Self {
        Error::Setting {
            name,
            what: what.into(),
        }
    }
}
