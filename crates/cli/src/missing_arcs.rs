//! `--missing-arcs`: what a USD composition arc (sublayer, reference, payload) whose layer cannot be read does: an error (status 2), or a warning per arc.

use matspline::formats::{ArcWarnings, MissingArcs};

/// `--missing-arcs`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum MissingArcsFlag {
    /// The command fails (status 2), naming the arc and the layer that holds it.
    #[default]
    Error,
    /// One warning line per arc on standard error; the stage is read without it.
    Warn,
}

impl MissingArcsFlag {
    /// The library's option: warnings go to standard error, escaped, one line per arc.
    pub fn options(self) -> MissingArcs {
        match self {
            MissingArcsFlag::Error => MissingArcs::Error,
            MissingArcsFlag::Warn => MissingArcs::Warn(ArcWarnings::new(|line| {
                crate::io::warn(&format!("matspline: {line}"));
            })),
        }
    }
}
