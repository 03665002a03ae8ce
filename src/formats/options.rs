//! What the readers read: at most [`READ_LIMIT`] bytes of a file by default, and which curves of a USD stage, when, and what an arc that cannot be read does ([`UsdOptions`]); kept apart from the readers, which all use them (and a build without `usd` has them too).

/// The most a file is read by default: 1 GiB (a knot file of that size parses into several times
/// as much memory). Loaders with `_limited` take another limit.
pub const READ_LIMIT: u64 = 1 << 30;

/// Which curves of a USD stage to read, and when (read with the `usd` feature: `formats::usd`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UsdOptions {
    /// Evaluate time-sampled values at this time code; without one, each attribute's default
    /// value, or its value at the stage's start time code where it has only time samples.
    pub time: Option<f64>,
    /// Only prims at or below this path, such as `/World/groom`.
    pub prim: Option<String>,
    /// A composition arc whose layer cannot be read: an error (the default), or a warning per
    /// arc.
    pub missing_arcs: MissingArcs,
}

/// What a USD stage's composition arc (sublayer, reference, payload) whose layer cannot be read
/// does to the read ([`UsdOptions::missing_arcs`]): by default it is an error, so that a stage
/// never comes back silently missing the content of a layer that is missing, a folder, a FIFO or
/// device, too large, or not USD.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum MissingArcs {
    /// The read fails, naming the arc, the layer that holds it and why it cannot be read.
    #[default]
    Error,
    /// The stage is read without the arc's layer, and each arc that cannot be read is told to
    /// the [`ArcWarnings`], one line per arc.
    Warn(ArcWarnings),
}

/// Where [`MissingArcs::Warn`] tells each arc that could not be read: a function given one line
/// per arc (control characters from the file already escaped). Two are equal where they are the
/// same function (clones of one [`ArcWarnings`]).
#[derive(Clone)]
pub struct ArcWarnings(std::sync::Arc<dyn Fn(&str) + Send + Sync>);

impl ArcWarnings {
    /// Warnings given to `warn`, one line per arc.
    pub fn new(warn: impl Fn(&str) + Send + Sync + 'static) -> Self {
        Self(std::sync::Arc::new(warn))
    }

    /// Tells one line.
    pub fn warn(&self, line: &str) {
        (self.0)(line)
    }
}

impl std::fmt::Debug for ArcWarnings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ArcWarnings(..)")
    }
}

impl PartialEq for ArcWarnings {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}
