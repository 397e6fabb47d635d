//! The library's error type. Every error names what was wrong and where.

use thiserror::Error;

/// Errors raised by tractrix.
#[derive(Debug, Error)]
pub enum Error {
    /// A value that is out of range or inconsistent; `field` is its dotted path
    /// (`vehicle.width`, `road.segments[2].length`).
    #[error("{field}: {message}")]
    Invalid {
        /// Dotted path of the offending field.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A scenario file that is not valid TOML or does not match the schema.
    #[error("{file}: {message}")]
    Parse {
        /// The file (or `<builtin NAME>`).
        file: String,
        /// The parser's message (with line and column when known).
        message: String,
    },
    /// A file that could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The QP backend failed in a way the SQP cannot recover from.
    #[error("QP solver: {0}")]
    Solver(String),
}

impl Error {
    /// An `Invalid` error.
    pub fn invalid(field: impl Into<String>, message: impl Into<String>) -> Error {
        Error::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }

    /// An `Io` error for `path`.
    pub fn io(path: impl Into<String>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result with [`Error`](enum@Error).
pub type Result<T> = std::result::Result<T, Error>;

/// A number for messages: at most three decimals, or short scientific form when it is huge,
/// tiny or not finite (a 1e308 is not printed with 300 digits). Every number a user gave
/// that an error or warning repeats is printed with it.
pub fn short(x: f64) -> String {
    if x.is_finite() && (x == 0.0 || (1e-3..1e6).contains(&x.abs())) {
        format!("{}", (x * 1000.0).round() / 1000.0)
    } else if x.is_finite() {
        format!("{x:.3e}")
    } else {
        format!("{x}")
    }
}
