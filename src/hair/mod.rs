//! Hair: grooms (procedural, or read from strand files) and the perspective hair renderer.

mod groom;
mod renderer;

pub use groom::{Groom, GroomOptions, StrandFile, load, parse, procedural};
pub use renderer::{
    Camera, DEPTH_FORMAT, HairRenderer, HairScene, HairStyle, PreparedHair, back_to_front,
};
