//! What is wrong with a stage or a prim in it ([`UsdError`]), and the helpers that name the attribute at fault.

/// A stage that cannot be read, or a prim in it that is not what USD defines.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UsdError {
    /// The file is not a USD stage that composes (unreadable, corrupt, not USD): openusd's
    /// error, with its causes.
    #[error("cannot open it as a USD stage: {0:#}")]
    Open(anyhow::Error),
    /// The path is not UTF-8, which openusd needs.
    #[error("cannot open it as a USD stage: the path is not UTF-8")]
    PathNotUtf8,
    /// A stage that cannot be written ([`stage_usda`](super::stage_usda)): openusd's error, with its causes.
    #[error("cannot write the stage: {0:#}")]
    Write(anyhow::Error),
    /// A composition arc (sublayer, reference, payload) whose layer cannot be read: missing, a
    /// folder, a FIFO or device, beyond the stage's read budget, not USD. Its fields are escaped
    /// (no control characters).
    #[error("the {arc} in {layer} cannot be read: {why}{}", more_arcs(*more))]
    Arc {
        /// The arc and its asset path, `reference @./hair.usda@`.
        arc: String,
        /// The layer that authors it (`the prim /World/arc` where only the prim is known).
        layer: String,
        /// Why it cannot be read.
        why: String,
        /// How many more arcs of the stage cannot be read.
        more: usize,
    },
    /// A prim or attribute is wrong: `at` is `/World/groom` or `/World/groom.widths`.
    #[error("{at}: {problem}")]
    Prim {
        /// The prim path, with `.attribute` where one attribute is at fault.
        at: String,
        /// What is wrong.
        problem: String,
    },
}

/// A [`UsdError::Prim`] about `attr` of the prim at `prim` (the prim itself where `attr` is empty).
pub(super) fn fault(prim: &str, attr: &str, problem: impl Into<String>) -> UsdError {
    UsdError::Prim {
        at: if attr.is_empty() {
            prim.to_string()
        } else {
            format!("{prim}.{attr}")
        },
        problem: problem.into(),
    }
}

/// [`fault`] from openusd's error, with its causes.
pub(super) fn fault_of(prim: &str, attr: &str) -> impl Fn(anyhow::Error) -> UsdError {
    move |e| fault(prim, attr, format!("{e:#}"))
}

/// ` (and N more arcs that cannot be read)` where `more` is not 0.
fn more_arcs(more: usize) -> String {
    match more {
        0 => String::new(),
        1 => " (and 1 more arc that cannot be read)".into(),
        n => format!(" (and {n} more arcs that cannot be read)"),
    }
}
