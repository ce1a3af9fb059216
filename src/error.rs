//! Errors that reach the user, each with the exit code the contract gives it.
//!
//! Exit codes (contract §3): 2 bad input, 3 no solution at some sample. Every error that comes from
//! an input file carries the position `file:line:col` of the offending text.

use std::fmt;
use std::path::{Path, PathBuf};

/// A position in an input file, 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourcePos {
    /// The file.
    pub file: PathBuf,
    /// Line, from 1.
    pub line: u32,
    /// Column in characters (not bytes), from 1.
    pub col: u32,
}

impl SourcePos {
    /// A position from its parts.
    pub fn new(file: impl AsRef<Path>, line: u32, col: u32) -> Self {
        Self {
            file: file.as_ref().to_path_buf(),
            line,
            col,
        }
    }

    /// Position of a byte offset in `text`.
    pub fn from_offset(file: impl AsRef<Path>, text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = &text[..offset];
        let line = before.matches('\n').count() as u32 + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) as u32 + 1;
        Self::new(file, line, col)
    }
}

impl fmt::Display for SourcePos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file.display(), self.line, self.col)
    }
}

/// Everything that can go wrong, as the user sees it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input: a file that cannot be read or parsed, or a model or scenario that makes no sense.
    #[error("{}", fmt_input(.pos, .message))]
    Input {
        /// Where in which file, if the input came from a file.
        pos: Option<SourcePos>,
        /// What is wrong, and how to fix it where that is known.
        message: String,
    },
    /// A sample of the trajectory has no solution: no assembly, self-locking, singular position.
    #[error("{message}")]
    NoSolution {
        /// Index of the failing sample, from 0 (the report's `index`).
        sample: usize,
        /// Why, naming the sample.
        message: String,
    },
    /// Writing the output failed (exit code 2).
    #[error("{0}")]
    Io(String),
}

fn fmt_input(pos: &Option<SourcePos>, message: &str) -> String {
    match pos {
        Some(p) => format!("{p}: {message}"),
        None => message.to_string(),
    }
}

impl Error {
    /// Bad input at a known position.
    pub fn input_at(pos: SourcePos, message: impl Into<String>) -> Self {
        Error::Input {
            pos: Some(pos),
            message: message.into(),
        }
    }

    /// Bad input without a position in a file (a command-line flag, say).
    pub fn input(message: impl Into<String>) -> Self {
        Error::Input {
            pos: None,
            message: message.into(),
        }
    }

    /// The exit code of contract §3.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Input { .. } => 2,
            Error::NoSolution { .. } => 3,
            Error::Io(_) => 2,
        }
    }
}

/// The crate's result type: errors are [`Error`] unless said otherwise.
pub type Result<T, E = Error> = std::result::Result<T, E>;
