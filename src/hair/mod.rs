//! Hair: grooms (procedural, or read from strand files) and the perspective hair renderer.
//!
//! A [`Groom`] is strands ready to batch: [`procedural`] grows one from a seed, [`load`] reads a
//! strand file. A [`HairScene`] frames it (camera, light, colours, an optional pixel tolerance);
//! a [`HairRenderer`] draws it into the app's render pass, or to PNG.

mod cores;
mod error;
mod groom;
mod lines;
mod pipelines;
mod procedural;
pub(crate) mod records;
mod renderer;
mod scene;
mod strand_file;

pub use error::HairError;
pub use groom::Groom;
pub use procedural::{GroomOptions, procedural};
pub use renderer::{DEPTH_FORMAT, HairRenderer, PASS_INDICES, PreparedHair, back_to_front};
pub use scene::{Camera, HairScene, HairStyle};
pub use strand_file::{StrandFile, load, load_limited, load_with, parse};
