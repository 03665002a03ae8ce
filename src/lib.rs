//! Duff's local matrix splines, exact on the CPU and tessellated on the GPU.
//!
//! In 1983 Tom Duff showed that most local cubic splines are one 4×4 matrix acting on a sliding
//! window of four knots, `S_i(t) = [t³ t² t 1] · M · [K_i … K_{i+3}]ᵀ`, so that a family of splines
//! is a family of matrices and every continuity proof is a linear identity between matrix rows
//! ("Families of Local Matrix Splines", Lucasfilm Technical Memo 104). This crate builds every
//! family of the memo from its definition ([`Basis`]), proves their properties from the matrix
//! ([`analysis`]), evaluates curves exactly in `f64` ([`reference`](mod@reference)) and converts them exactly to
//! cubic Béziers ([`bezier`]).
//!
//! The data path runs one way: a specification string or constructor gives a [`Basis`]; a basis,
//! knots and an end mode make a [`Curve`]; curves are sampled into vertices in DESIGN.md's 32-byte
//! [`Vertex`] layout.
//!
//! ```
//! use matspline::{analysis, reference, Basis, Curve, Ends};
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

pub mod adaptive;
pub mod analysis;
pub mod basis;
pub mod batch;
pub mod bench;
#[cfg(feature = "peers")]
pub mod bench_peers;
pub mod bezier;
pub mod curve;
pub mod figure1;
pub mod flatten;
pub mod hair;
pub mod hair_render;
pub mod headless;
pub mod knot_file;
pub mod picture;
pub mod reference;
pub mod render;
pub mod ribbons;
pub mod scene;
pub mod spec;
pub mod tessellator;
pub mod text;
pub mod vertex;

pub use adaptive::GpuAdaptive;
pub use basis::{Basis, BasisError, MSplineParams, lerp};
pub use batch::{Batch, BatchError};
pub use curve::{Curve, CurveError, Ends};
pub use flatten::Tolerance;
pub use spec::SpecError;
pub use tessellator::{GpuBatch, GpuError, Tessellated, Tessellator};
pub use vertex::Vertex;

/// README's library example, compiled and run as a doctest.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
