//! The library's one error type.
//!
//! Every variant names where the trouble is: a file with its line and column, a
//! parameter, or a scene field. The CLI prints it as `error: ...` and exits non-zero.

use std::path::{Path, PathBuf};

/// Result alias used across the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in triax, each case naming its location.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{path}: {cause}")]
    Io {
        /// The file at fault.
        path: PathBuf,
        /// The underlying I/O error (shown in the message, not chained again).
        cause: std::io::Error,
    },

    /// Malformed content in an input file, with the 1-based line and column where known.
    #[error("{path}{}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default(), column.map(|c| format!(":{c}")).unwrap_or_default())]
    Parse {
        /// The file at fault.
        path: PathBuf,
        /// 1-based line number, if known.
        line: Option<usize>,
        /// 1-based column number, if known.
        column: Option<usize>,
        /// What is wrong.
        message: String,
    },

    /// A file that holds no table at all (empty, binary, prose): an error when the file is
    /// named, skipped with a warning when it sits in a folder of records.
    #[error("{path}{}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default(), column.map(|c| format!(":{c}")).unwrap_or_default())]
    NotATable {
        /// The file at fault.
        path: PathBuf,
        /// 1-based line number, if known.
        line: Option<usize>,
        /// 1-based column number, if known.
        column: Option<usize>,
        /// Why it is not a table.
        message: String,
    },

    /// A unit or quantity string that cannot be understood.
    #[error("unit: {message}")]
    Unit {
        /// What is wrong, quoting the offending text.
        message: String,
    },

    /// A parameter (command-line flag, config or scene field) with an invalid value.
    #[error("parameter `{name}`: {message}")]
    Parameter {
        /// The parameter's name as the user wrote it (e.g. `--diameter`, `materials.hydrostone.kn`).
        name: String,
        /// What is wrong with its value.
        message: String,
    },

    /// The data are valid but cannot give the requested result (e.g. an envelope from one test).
    #[error("{context}: {message}")]
    Analysis {
        /// What was being computed, and from which source.
        context: String,
        /// Why it cannot be computed.
        message: String,
    },

    /// Numerical trouble detected in a simulation (unstable timestep, diverging servo, NaN).
    #[error("simulation: {message}")]
    Numerical {
        /// What went wrong, naming the offending particles, walls or steps.
        message: String,
    },
}

impl Error {
    /// A TOML error in `text` (read from `path`) as an [`Error::Parse`] at its 1-based line
    /// and column (counted in characters); the one place TOML errors are located.
    pub fn toml(path: &Path, text: &str, e: &toml::de::Error) -> Self {
        let (line, column) = match e.span() {
            Some(span) => {
                let before = &text[..span.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                (Some(line), Some(column))
            }
            None => (None, None),
        };
        Error::parse(path, line, column, e.message().trim().to_string())
    }

    /// Shorthand for a [`Error::Parameter`].
    pub fn parameter(name: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Parameter {
            name: name.into(),
            message: message.into(),
        }
    }

    /// Shorthand for a [`Error::Analysis`].
    pub fn analysis(context: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Analysis {
            context: context.into(),
            message: message.into(),
        }
    }

    /// Shorthand for a [`Error::Parse`] at a line (and optionally a column) of a file.
    pub fn parse(
        path: impl Into<PathBuf>,
        line: Option<usize>,
        column: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        Error::Parse {
            path: path.into(),
            line,
            column,
            message: message.into(),
        }
    }

    /// Shorthand for an [`Error::NotATable`].
    pub fn not_a_table(
        path: impl Into<PathBuf>,
        line: Option<usize>,
        column: Option<usize>,
        message: impl Into<String>,
    ) -> Self {
        Error::NotATable {
            path: path.into(),
            line,
            column,
            message: message.into(),
        }
    }

    /// Shorthand for an [`Error::Io`] on a path.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause,
        }
    }
}
