//! The mathematics, on the CPU: every basis of the memo, curves, their exact `f64` evaluation and properties.
//!
//! This layer needs no GPU and no feature. A [`Basis`] is a 4×4 matrix and a step, built by a
//! family's constructor from its definition or parsed from a spec string ([`spec`]); a [`Curve`]
//! is knots, a basis and an end mode ([`Ends`]); [`reference`](mod@reference) evaluates it exactly, [`analysis`]
//! proves the basis's continuity and interpolation from its matrix, [`bezier`] converts it exactly
//! to cubic Bézier segments (and SVG), and [`flatten`] chooses adaptive sample counts that the GPU
//! reproduces exactly. [`Vertex`] is the 32-byte record both the reference and the GPU write.

mod basis;
mod conditions;
mod curve;
mod error;
mod vertex;

pub mod analysis;
pub mod bezier;
pub mod eval;
pub mod flatten;
pub mod per_knot;
pub mod reference;
pub mod spec;

pub use basis::{Basis, BasisError, MSplineParams, Matrix4, Weights, lerp};
pub use curve::{Curve, CurveError, Ends, Pins, SegmentBases, UnknownEnds};
pub use error::Error;
pub use flatten::Tolerance;
pub use spec::SpecError;
pub use vertex::Vertex;
