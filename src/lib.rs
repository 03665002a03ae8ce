//! Duff's local matrix splines, exact on the CPU and tessellated on the GPU.
//!
//! In 1983 Tom Duff showed that most local cubic splines are one 4×4 matrix acting on a sliding
//! window of four knots, `S_i(t) = [t³ t² t 1] · M · [K_i … K_{i+3}]ᵀ`, so that a family of splines
//! is a family of matrices and every continuity proof is a linear identity between matrix rows
//! ("Families of Local Matrix Splines", Lucasfilm Technical Memo 104). This crate builds every
//! family of the memo from its definition, proves their properties from the matrix, evaluates
//! curves exactly in `f64`, and tessellates millions of segments in a wgpu compute shader.
//!
//! # Module map
//!
//! The data path runs one way, and the modules are its layers, each building on the one before:
//!
//! | module | cargo feature | holds |
//! | --- | --- | --- |
//! | [`spline`] | (always) | the mathematics: [`Basis`] and every family of the memo, spec strings, [`Curve`]s and end modes, [`spline::analysis`] (properties proved from the matrix), the `f64` [`spline::reference`], exact [`spline::bezier`] conversion and SVG, adaptive sample counts ([`spline::flatten`]), the 32-byte [`Vertex`], and the layer's error [`spline::Error`] |
//! | [`formats`] | (always) | knot files (JSON and CSV), `.hair` files, USD stages (feature `usd`) and USD's tokens, with one error enum, [`formats::Problem`] |
//! | `gpu` | `gpu` | the tessellator on your `wgpu::Device`: batches, uniform and adaptive tessellation, ribbons, a headless device for tools |
//! | `render` | `render` | pictures of curves (panels, styles, text) drawn into your render pass or to PNG, and scene files |
//! | `hair` | `hair` | grooms (procedural, or strand files) and the perspective hair renderer |
//!
//! With `default-features = false` the crate is the CPU core alone (no wgpu, no image or text
//! stack). `gpu` adds the tessellator, `render` (which implies `gpu`) pictures and PNG, `hair`
//! (which implies `render`) hair; `usd` reads and writes USD stages. The default features are the
//! CPU core and `gpu`; the command line and the benchmark are crates of their own. With `gpu`
//! the crate re-exports the `wgpu` it is built with (`matspline::wgpu`), so that an app uses the
//! same version; `glam` likewise, always.
//!
//! The conventions (row order, end modes, which vertices exist, the vertex layout) are in the
//! repository's `docs/conventions.md`; file formats in `docs/file-formats.md`; the library's GPU
//! side (features, the device contract, recording into an app's frame) in `docs/library.md`; the
//! layers and files in `docs/architecture.md`.
//!
//! ```
//! use matspline::{Basis, Curve, Ends, spline::{analysis, reference}};
//! use glam::DVec4;
//!
//! // Catmull-Rom is the Cardinal spline with c = 0.5, and the memo's lerp of SkewLeft and SkewRight.
//! let cr: Basis = "cardinal(c=0.5)".parse()?;
//! let a = analysis::analyze(&cr);
//! assert!(a.interpolating && a.c1 && !a.c2);
//!
//! // Four knots, pinned ends: the curve starts on the first knot and ends on the last.
//! let knots = [(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (4.0, 0.0)]
//!     .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0));
//! let curve = Curve::new(knots.to_vec(), cr, Ends::Pinned);
//! let vertices: Vec<_> = reference::uniform(&curve, 8)?.collect();
//! assert_eq!(vertices.len(), 3 * 8 + 1); // 4 knots + 2 phantoms = 3 segments of 8 samples
//! assert!((vertices[0].position - knots[0]).length() < 1e-12);
//! assert!((vertices.last().unwrap().position - knots[3]).length() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod formats;
pub mod spline;

#[cfg(feature = "gpu")]
pub mod gpu;

#[cfg(feature = "render")]
pub mod render;

#[cfg(feature = "hair")]
pub mod hair;

#[cfg(feature = "gpu")]
pub(crate) mod shaders;

/// GPU internals for the benchmark (hidden: not a stable API).
#[cfg(feature = "gpu")]
#[doc(hidden)]
pub mod low_level;

pub use glam;
#[cfg(feature = "gpu")]
pub use wgpu;

pub use spline::{
    Basis, BasisError, Curve, CurveError, Ends, MSplineParams, SpecError, Tolerance, Vertex, lerp,
};

#[cfg(feature = "gpu")]
pub use gpu::{
    Batch, BatchError, GpuCurves, GpuError, Sampling, Tessellated, Tessellator, UploadOptions,
};

/// README's library example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(all(doctest, feature = "gpu"))]
pub struct ReadmeDoctests;

/// `docs/library.md`'s runnable examples.
#[doc = include_str!("../docs/library.md")]
#[cfg(all(doctest, feature = "gpu"))]
pub struct LibraryDoctests;

/// `docs/hair.md`'s runnable examples.
#[doc = include_str!("../docs/hair.md")]
#[cfg(all(doctest, feature = "hair"))]
pub struct HairDoctests;
