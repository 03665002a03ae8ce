//! What the readers read: at most [`READ_LIMIT`] bytes of a file by default, and which curves of a USD stage, when ([`UsdOptions`]); kept apart from the readers, which all use them (and a build without `usd` has them too).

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
}
