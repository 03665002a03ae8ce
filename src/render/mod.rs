//! Pictures of curves: panels of styled curves, knots, polygons and text, tessellated on the GPU and drawn into your render pass or to PNG.
//!
//! A [`Picture`] says what to draw (panels, [`PlotCurve`]s with a [`LineStyle`], titles and
//! legends), in pixels; [`scene`] reads one from a JSON scene file. A [`Renderer`] draws it:
//! `prepare` uploads, `encode` records the compute work into the app's encoder, `render` the draws
//! into the app's render pass; `render_image` is the PNG path.

mod error;
pub mod figure1;
mod offscreen;
mod picture;
pub(crate) mod records;
mod renderer;
pub mod scene;
mod text;

pub use error::RenderError;
// The PNG path in passes, which the hair renderer shares.
#[cfg(feature = "hair")]
pub(crate) use offscreen::{Target, render_offscreen_passes};
pub use picture::{LineStyle, Panel, Picture, PlotCurve, View};
pub use renderer::{Prepared, Renderer, RendererOptions};
pub use text::TextError;
