//! USD curves, read with a real USD implementation (the `openusd` crate): `BasisCurves` and `HermiteCurves` prims as the crate's curves, in world space.
//!
//! A stage (`.usda`, `.usdc` or `.usdz`, with its references, payloads, sublayers, variants and
//! instances composed) is walked in USD's default traversal order, instance proxies included; a
//! prim that is `invisible` (itself or an ancestor) or whose computed purpose is `guide` or
//! `proxy` is skipped, as a renderer skips it. Each curve prim becomes one [`UsdCurves`]: its
//! curves in `curveVertexCounts` order, with USD's meaning of every attribute:
//!
//! - `type` `cubic` (the fallback) with `basis` `bezier` (the fallback), `bspline` or
//!   `catmullRom` is our basis of the same name; `wrap` `nonperiodic` (the fallback), `periodic`
//!   and `pinned` are our [`Ends::Open`](crate::Ends::Open), [`Ends::Closed`](crate::Ends::Closed) and [`Ends::Pinned`](crate::Ends::Pinned) (whose phantom
//!   knots `2P₀ − P₁` are USD's; pinned Bézier is nonperiodic). So the segment counts are USD's
//!   (`UsdGeomBasisCurves::ComputeSegmentCounts`): open `(m − 4)/step + 1`, periodic `m/step`,
//!   pinned `m − 1`.
//! - `type` `linear` runs straight between its own points (a periodic one back to the first): it
//!   becomes an exact cubic Bézier, each segment's inner control points a third of the way along.
//! - `HermiteCurves` (`points` and `tangents`) are a step-2 matrix spline in Duff's notation: the
//!   knots `P₀ T₀ P₁ T₁ …`, the Hermite matrix on each window `Pᵢ Tᵢ Pᵢ₊₁ Tᵢ₊₁`.
//! - `widths` (the knots' `w`), by their `interpolation`: `constant` (one), `uniform` (one per
//!   curve), `vertex` (the fallback: one per point, through the curve's basis) or `varying` (one
//!   per segment end, linear across each segment: the curve becomes its exact Bézier form so that
//!   its width can be). Varying data is as long as Pixar's `ComputeVaryingDataSize` says: for
//!   `pinned` cubic curves that is the nonperiodic count, and the two pinned end segments hold the
//!   first and last value; for `linear` `periodic` curves it is one more than the points, the last
//!   value closing the loop. Without `widths` every width is 1.
//! - `normals`, likewise, into [`UsdCurves::normals`]: curves of the same shape whose knots carry
//!   the normals (the hair ribbons face along them).
//! - `primvars:displayColor` and `primvars:displayOpacity`, each by its own interpolation (the
//!   lengths are the widths'), into [`UsdCurves::colours`]: one
//!   [`Colour`](crate::formats::Colour) per curve where both are `constant` or `uniform`, else one
//!   per knot (`varying` makes the curve its exact Bézier form, as for widths). Any finite values
//!   (pictures clamp to `[0, 1]`); grey without `displayColor`, opaque without `displayOpacity`.
//! - `Mesh` points ([`read_with_meshes`]) must be finite and within `f32`'s range, in the file
//!   and in world space.
//! - Space: each point is taken to world space by its prim's local-to-world transform (every
//!   `xformOp` of the prim and its ancestors, `!resetXformStack!` honoured); tangents by its
//!   linear part, normals by the inverse transpose; widths are scaled by the cube root of |det| of
//!   the linear part (the scale, where it is uniform).
//! - Time: [`UsdOptions::time`] evaluates time-sampled values at that time (linearly between
//!   samples, held before the first and after the last). Without it, each attribute's default
//!   value, or, for one that has only time samples, its value at the stage's start time code;
//!   transforms are evaluated at the start time code (an op with only a default has it at every
//!   time).
//!
//! - matspline's own stages: a `BasisCurves` prim that holds matspline's round-trip record (the
//!   `matspline:` custom attributes of [`record`]) is read from the record, once its exact Bézier
//!   is checked to be what the record makes: the curves come back as they were written (basis,
//!   family, knots, ends, per-knot conditions), not as their Bézier form. A record that does not
//!   hold together is an error naming the attribute.
//!
//! Every value is checked: counts must add up to the points, arrays must have the length their
//! interpolation asks for, tokens must be known, numbers finite. Errors name the prim and the
//! attribute (`/World/groom.widths: 3 values, uniform data needs one per curve (2)`).
//! `NurbsCurves` are not uniform matrix splines: they are refused by name.

//!
//! ```
//! use matspline::formats::{UsdOptions, usd};
//! use matspline::spline::{bezier, reference};
//! use matspline::{Basis, Curve, Ends};
//! use glam::DVec4;
//!
//! // A Catmull-Rom curve written as an exact Bézier prim, then read back from the file: through
//! // matspline's record, the very same curve; as the Bézier alone, the same curve to f32.
//! let knots: Vec<DVec4> = [(0.0, 0.0), (1.0, 2.0), (3.0, 2.0), (4.0, 0.0), (5.0, 1.0)]
//!     .map(|(x, y)| DVec4::new(x, y, 0.0, 0.5))
//!     .to_vec();
//! let curve = Curve::new(knots, Basis::catmull_rom(), Ends::Open);
//! let prim = usd::bezier_prim("strokes", &[curve.clone()])?;
//! let path = std::env::temp_dir().join(format!("matspline-doc-{}.usda", std::process::id()));
//! std::fs::write(&path, usd::stage_usda(&[prim.clone()])?)?;
//! let prims = usd::read(&path, &UsdOptions::default())?;
//! assert_eq!(prims[0].path, "/World/strokes");
//! assert_eq!(prims[0].curves, [curve.clone()]);
//! std::fs::write(&path, usd::stage_usda(&[prim.without_record()])?)?;
//! let prims = usd::read(&path, &UsdOptions::default())?;
//! std::fs::remove_file(&path)?;
//! let back = &prims[0].curves[0];
//! assert_eq!((back.basis, back.ends), (Basis::bezier(), Ends::Open));
//! // The same curve, to f32 precision: compare the two at the start of their last segment.
//! let want = reference::eval(&curve.basis, reference::window(&curve.knots, 1).unwrap(), 0.0);
//! let got = bezier::curve_to_beziers(back)?[1][0];
//! assert!((got - want).length() < 1e-5);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod arcs;
mod build;
mod curves;
mod error;
mod layers;
mod mesh;
mod prim;
mod primvar;
pub mod record;
mod space;
mod stage;
mod stage_write;
mod values;

pub mod write;

pub use super::UsdOptions;
pub use curves::{UsdCurves, UsdMesh};
pub use error::UsdError;
pub(crate) use stage::read_within;
pub use stage::{read, read_stage, read_with_meshes};
pub use stage_write::{StageFormat, StageOptions, UpAxis, stage, stage_usda};
pub use write::{PrimOut, bezier_prim, bezier_prim_with, linear_prim};
