//! Pictures of curves: panels of styled curves, knots, polygons and text, tessellated on the GPU and drawn into your render pass or to PNG.

pub(crate) mod offscreen;
pub mod picture;
pub(crate) mod renderer;
pub mod scene;
pub(crate) mod text;

pub use picture::{LineStyle, Panel, Picture, PlotCurve};
pub use renderer::{Prepared, Renderer};
