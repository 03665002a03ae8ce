//! Which curves of a USD stage to read, and when ([`UsdOptions`]): kept apart from the reader so that a build without `usd` has them too.

/// Which curves of a USD stage to read, and when (read with the `usd` feature: [`usd`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UsdOptions {
    /// Evaluate time-sampled values at this time code; without one, each attribute's default
    /// value, or its value at the stage's start time code where it has only time samples.
    pub time: Option<f64>,
    /// Only prims at or below this path, such as `/World/groom`.
    pub prim: Option<String>,
}
