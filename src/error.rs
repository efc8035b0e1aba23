//! The error every stage returns: bad input or options (exit 2) or an algorithm that could not
//! finish on valid input (exit 1).

/// Why a front stage refused its input or failed: one line, no panic.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FrontError {
    pub message: String,
    /// True when the input was valid but the algorithm could not finish (no valid initial
    /// height); false for bad input or options.
    pub failed: bool,
}

impl FrontError {
    /// Bad input or options.
    pub fn new(message: impl Into<String>) -> FrontError {
        FrontError { message: message.into(), failed: false }
    }
    /// The algorithm failed on valid input.
    pub fn failed(message: impl Into<String>) -> FrontError {
        FrontError { message: message.into(), failed: true }
    }
}

impl std::fmt::Display for FrontError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FrontError {}
