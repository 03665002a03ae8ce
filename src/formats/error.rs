//! What is wrong with an input file ([`Problem`]), and which file it is ([`KnotFileError`]).

use super::hair_file::HairFileError;
#[cfg(feature = "usd")]
use super::usd::UsdError;
use crate::spline;

/// A knot file that cannot be read, with the file and the place in it.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct KnotFileError {
    /// The file as named.
    pub path: String,
    /// What is wrong and where.
    pub problem: Problem,
}

/// What is wrong with a file: the `formats` layer's error, for knot files, strand files, scene
/// files, `.hair` files and USD stages alike (the reader's own typed error where it has one).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Problem {
    /// The file cannot be read.
    #[error("cannot read it: {0}")]
    Io(#[from] std::io::Error),
    /// Not valid JSON.
    #[error("line {line}, column {column}: {message}")]
    Json {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// serde_json's description.
        message: String,
    },
    /// Valid JSON, but not a knot file.
    #[error("{at}: {message}")]
    Field {
        /// The JSON path, such as `curves[1].knots[3]`.
        at: String,
        /// What is wrong.
        message: String,
    },
    /// A bad CSV line.
    #[error("line {line}: {message}")]
    Csv {
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// No knots at all.
    #[error("it holds no knots")]
    Empty,
    /// A curve the mathematics refuses (its basis, end mode or knots): `at` names the curve or
    /// knot, `curves[2].basis` or `the curve at line 14`.
    #[error("{at}: {source}")]
    Spline {
        /// Where in the file.
        at: String,
        /// What is wrong, as the `spline` layer says it.
        source: spline::Error,
    },
    /// A USD stage that cannot be read, or a prim in it that is wrong (the error names the prim
    /// and attribute).
    #[cfg(feature = "usd")]
    #[error(transparent)]
    Usd(#[from] UsdError),
    /// A USD stage with no curve prim to draw (at or below `prim`, where one is given).
    #[error("{}", match prim {
        Some(root) => format!("no BasisCurves or HermiteCurves prim to draw at or below {root}"),
        None => "it holds no BasisCurves or HermiteCurves prim to draw".to_string(),
    })]
    NoCurves {
        /// The `--prim` the stage was read below.
        prim: Option<String>,
    },
    /// A USD stage, in a build without the `usd` feature.
    #[error("this build of matspline reads no USD (build it with the `usd` feature)")]
    NoUsd,
    /// A `.hair` file that cannot be read (the error names the field).
    #[error(transparent)]
    Hair(#[from] HairFileError),
    /// The file is larger than the loader may read.
    #[error("it is larger than the {limit} bytes it may be (is it a knot file?)")]
    TooLarge {
        /// The most that was read.
        limit: u64,
    },
}

/// A [`Problem::Field`].
pub(crate) fn field(at: impl Into<String>, message: impl Into<String>) -> Problem {
    Problem::Field {
        at: at.into(),
        message: message.into(),
    }
}

/// A [`Problem::Spline`]: the `spline` layer's `error` about the curve at `at`.
pub(crate) fn refused(at: impl Into<String>, error: impl Into<spline::Error>) -> Problem {
    Problem::Spline {
        at: at.into(),
        source: error.into(),
    }
}
