//! The program's failures and their exit codes.

/// A failure and its exit code: 2 for bad input, 1 for anything else.
pub enum Failure {
    /// Bad input (scenario, arguments): exit 2.
    Input(String),
    /// A failure while running or writing: exit 1.
    Runtime(String),
}

/// A failure while running or writing (exit 1).
pub fn runtime(e: String) -> Failure {
    Failure::Runtime(e)
}
