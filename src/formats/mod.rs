//! Input files: knot files in JSON and CSV, `.hair` files and USD stages, read into curves with errors that name the place at fault.
//!
//! Every file is hostile until checked: it is read up to a limit ([`read_text`]), a UTF-8 byte
//! order mark is skipped, and an error quotes at most a short, printable excerpt of the file
//! ([`excerpt`]), since a file may be someone else's and need not be a knot file at all.
//!
//! The layer's error is [`Problem`], with the file named by [`KnotFileError`]; the `.hair` reader
//! ([`hair_file::HairFileError`]) and the USD reader (`usd::UsdError`) have their own, which
//! [`Problem`] wraps.
//!
//! | file | holds |
//! | --- | --- |
//! | [`knot_file`] | the loaders and [`knot_file::Format`]; the JSON and CSV readers are `json.rs` and `csv.rs` |
//! | `file_curve.rs` | [`FileCurve`], one curve as a file gives it |
//! | `colour.rs` | [`Colour`], a curve's colour as a file gives it |
//! | `error.rs` | [`Problem`] and [`KnotFileError`] |
//! | `read.rs`, `options.rs` | [`read_text`], [`excerpt`], [`is_usd`]; [`READ_LIMIT`], [`UsdOptions`] and [`MissingArcs`] |
//! | `stage.rs` | what a USD stage gives the loaders ([`UsdFile`], [`Triangles`]) |
//! | [`hair_file`] | Cem Yuksel's `.hair` |
//! | [`tokens`] | USD's `basis` and `wrap` tokens, both ways |
//! | `usd` | USD stages, read and written with `openusd` (feature `usd`) |

mod colour;
mod csv;
pub(crate) mod error;
mod file_curve;
pub(crate) mod json;
mod options;
mod read;
mod stage;

pub mod hair_file;
pub mod knot_file;
pub mod tokens;
#[cfg(feature = "usd")]
pub mod usd;

pub use colour::{Colour, NO_COLOUR};
pub use error::{KnotFileError, Problem};
pub use file_curve::{FileCurve, KnotParams};
pub use options::{ArcWarnings, MissingArcs, READ_LIMIT, UsdOptions};
pub use read::{excerpt, is_usd, read_text};
pub use stage::{Triangles, UsdFile};
