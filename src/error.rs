//! The one error every stage returns: its input (or an option) is bad, or the algorithm could not
//! finish on valid input. The binaries turn the first into exit code 2 and the second into exit
//! code 1; the message is one line, without the file name (the caller knows which file it read).
//!
//! Parts that are not stages keep their own error types where callers match on their structured
//! data (the solver's [`SolverError`], the triangulator's `CdtError`); a stage converts them at its
//! entry point.

use crate::solver::SolverError;
use std::fmt;

/// Which side of the contract broke.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The input or an option is wrong (a missing array, a file of the wrong stage, a value out of
    /// range): the user has to change something.
    BadInput,
    /// The input was valid but the algorithm could not finish on it.
    Failed,
}

/// Why a stage refused its input or failed: one line, no panic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StageError {
    pub kind: ErrorKind,
    pub message: String,
}

impl StageError {
    /// The input or an option is wrong.
    pub fn bad_input(message: impl Into<String>) -> StageError {
        StageError { kind: ErrorKind::BadInput, message: message.into() }
    }

    /// The algorithm failed on valid input.
    pub fn failed(message: impl Into<String>) -> StageError {
        StageError { kind: ErrorKind::Failed, message: message.into() }
    }

    pub fn is_bad_input(&self) -> bool {
        self.kind == ErrorKind::BadInput
    }
}

impl fmt::Display for StageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for StageError {}

/// A stage builds the solver's problem from input it has already checked, so whatever the solver
/// refuses afterwards (a degenerate rest shape, a failed factorisation, the positivity guarantee)
/// is the algorithm failing.
impl From<SolverError> for StageError {
    fn from(error: SolverError) -> StageError {
        StageError::failed(error.to_string())
    }
}
