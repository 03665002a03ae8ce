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
//!   and `pinned` are our [`Ends::Open`], [`Ends::Closed`] and [`Ends::Pinned`] (whose phantom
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
//! Every value is checked: counts must add up to the points, arrays must have the length their
//! interpolation asks for, tokens must be known, numbers finite. Errors name the prim and the
//! attribute (`/World/groom.widths: 3 values, uniform data needs one per curve (2)`).
//! `NurbsCurves` are not uniform matrix splines: they are refused by name.

use crate::spline::{Basis, Curve, Ends, bezier};
use glam::{DMat3, DMat4, DVec3, DVec4};
use openusd::schemas::geom::{Imageable, Purpose, Visibility, Xformable};
use openusd::sdf;
use openusd::usd::{self, Prim, PrimPredicate, SchemaBase, SchemaKind, Stage, TimeCode};
use std::path::Path;

pub use super::UsdOptions;
pub use write::{NO_USDC, PrimOut, bezier_prim, linear_prim, stage_usda};

pub mod write;

/// The curves of one USD prim, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct UsdCurves {
    /// The prim's path, such as `/World/groom/strands`.
    pub path: String,
    /// `BasisCurves` or `HermiteCurves`.
    pub schema: &'static str,
    /// One curve per `curveVertexCounts` entry (but those in [`UsdCurves::empty`]), the width in
    /// each knot's `w`.
    pub curves: Vec<Curve>,
    /// The curves USD counts no segments in (a nonperiodic `bspline` or `catmullRom` curve of
    /// fewer than 4 points): USD draws nothing of them, and they are left out of `curves`.
    pub empty: Vec<usize>,
    /// Where the prim has `normals`: curves of the same knot counts, bases and ends as
    /// [`UsdCurves::curves`], whose knots carry the world-space normals (`w` 0).
    pub normals: Option<Vec<Curve>>,
}

/// A stage that cannot be read, or a prim in it that is not what USD defines.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum UsdError {
    /// The file is not a USD stage that composes (unreadable, corrupt, not USD).
    #[error("cannot open it as a USD stage: {0}")]
    Open(String),
    /// A prim or attribute is wrong: `at` is `/World/groom` or `/World/groom.widths`.
    #[error("{at}: {problem}")]
    Prim {
        /// The prim path, with `.attribute` where one attribute is at fault.
        at: String,
        /// What is wrong.
        problem: String,
    },
}

/// A `Mesh` prim as triangles in world space (each polygon a fan from its first vertex), for
/// drawing what hides a groom, such as its head.
#[derive(Clone, Debug, PartialEq)]
pub struct UsdMesh {
    /// The prim's path.
    pub path: String,
    /// The points, in world space.
    pub points: Vec<DVec3>,
    /// The triangles, as indices into `points`.
    pub triangles: Vec<[u32; 3]>,
}

/// Reads every drawable curve prim of the stage at `path` (see the module's documentation); its
/// `Mesh` prims are not read (a bad one is no error here).
pub fn read(path: &Path, options: &UsdOptions) -> Result<Vec<UsdCurves>, UsdError> {
    Ok(read_prims(&open(path)?, options, false)?.0)
}

/// [`read`], and the stage's drawable `Mesh` prims (the same traversal, `--prim`, visibility and
/// purpose rules) as [`UsdMesh`]es.
pub fn read_with_meshes(
    path: &Path,
    options: &UsdOptions,
) -> Result<(Vec<UsdCurves>, Vec<UsdMesh>), UsdError> {
    read_stage(&open(path)?, options)
}

fn open(path: &Path) -> Result<Stage, UsdError> {
    let name = path
        .to_str()
        .ok_or_else(|| UsdError::Open("the path is not UTF-8".into()))?;
    Stage::open(name).map_err(|e| UsdError::Open(format!("{e:#}")))
}

/// [`read_with_meshes`] on an open stage.
pub fn read_stage(
    stage: &Stage,
    options: &UsdOptions,
) -> Result<(Vec<UsdCurves>, Vec<UsdMesh>), UsdError> {
    read_prims(stage, options, true)
}

/// The curve prims, and where `meshes` the `Mesh` prims, of an open stage.
fn read_prims(
    stage: &Stage,
    options: &UsdOptions,
    meshes_too: bool,
) -> Result<(Vec<UsdCurves>, Vec<UsdMesh>), UsdError> {
    if let Some(t) = options.time {
        if !t.is_finite() {
            return Err(UsdError::Prim {
                at: "--time".into(),
                problem: format!("{t} is not a finite time code"),
            });
        }
    }
    let within = |p: &str| match &options.prim {
        None => true,
        Some(root) => {
            let root = root.trim_end_matches('/');
            root.is_empty() || p == root || p.starts_with(&format!("{root}/"))
        }
    };
    let mut paths = Vec::new();
    stage
        .traverse(PrimPredicate::DEFAULT_PROXIES, |p| {
            if within(p.as_str()) {
                paths.push(p.clone())
            }
        })
        .map_err(|e| UsdError::Open(format!("{e:#}")))?;
    let when = When {
        time: options.time,
        start: stage.start_time_code(),
    };
    let mut out = Vec::new();
    let mut meshes = Vec::new();
    for p in paths {
        let prim = stage.prim(p.clone());
        let at = p.as_str().to_string();
        let fail = |e: anyhow::Error| UsdError::Prim {
            at: at.clone(),
            problem: format!("{e:#}"),
        };
        let schema = match prim.type_name().map_err(fail)? {
            Some(t) if t.as_str() == "BasisCurves" => "BasisCurves",
            Some(t) if t.as_str() == "HermiteCurves" => "HermiteCurves",
            Some(t) if meshes_too && t.as_str() == "Mesh" => "Mesh",
            Some(t) if t.as_str() == "NurbsCurves" => {
                return Err(UsdError::Prim {
                    at,
                    problem: "NurbsCurves are not uniform matrix splines, and matspline does \
                              not read them (convert them to BasisCurves)"
                        .into(),
                });
            }
            _ => continue,
        };
        let view = Any(prim.clone());
        if view.compute_visibility().map_err(fail)? == Visibility::Invisible
            || matches!(
                view.compute_purpose().map_err(fail)?,
                Purpose::Guide | Purpose::Proxy
            )
        {
            continue;
        }
        if schema == "Mesh" {
            meshes.push(read_mesh(&prim, &at, &when)?);
        } else {
            out.push(read_prim(&prim, &at, schema, &when)?);
        }
    }
    Ok((out, meshes))
}

/// Reads one `Mesh` prim: `points`, `faceVertexCounts` and `faceVertexIndices`, checked, in world
/// space.
fn read_mesh(prim: &Prim, at: &str, when: &When) -> Result<UsdMesh, UsdError> {
    let fail = |attr: &str, problem: String| UsdError::Prim {
        at: format!("{at}.{attr}"),
        problem,
    };
    let ints = |name: &'static str| -> Result<Vec<i32>, UsdError> {
        match when
            .value(&prim.attribute(name))
            .map_err(|e| fail(name, format!("{e:#}")))?
        {
            Some(sdf::Value::IntVec(v)) => Ok(v),
            None => Ok(Vec::new()),
            Some(other) => Err(fail(
                name,
                format!("expected integers, found {}", kind(&other)),
            )),
        }
    };
    let points = match when
        .value(&prim.attribute("points"))
        .map_err(|e| fail("points", format!("{e:#}")))?
    {
        Some(v) => vectors(v).map_err(|e| fail("points", format!("{e:#}")))?,
        None => Vec::new(),
    };
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        return Err(fail("points", format!("[{i}] is not finite")));
    }
    let counts = ints("faceVertexCounts")?;
    let indices = ints("faceVertexIndices")?;
    let mut triangles = Vec::new();
    let mut at_index = 0usize;
    for (f, &n) in counts.iter().enumerate() {
        let n = usize::try_from(n)
            .map_err(|_| fail("faceVertexCounts", format!("[{f}] is {n}, not a count")))?;
        let face = indices.get(at_index..at_index + n).ok_or_else(|| {
            fail(
                "faceVertexIndices",
                format!(
                    "face {f} needs indices {at_index}..{}, there are {}",
                    at_index + n,
                    indices.len()
                ),
            )
        })?;
        let mut corner = Vec::with_capacity(n);
        for &i in face {
            match u32::try_from(i) {
                Ok(i) if (i as usize) < points.len() => corner.push(i),
                _ => {
                    return Err(fail(
                        "faceVertexIndices",
                        format!("face {f}: index {i} of {} points", points.len()),
                    ));
                }
            }
        }
        for k in 1..n.saturating_sub(1) {
            triangles.push([corner[0], corner[k], corner[k + 1]]);
        }
        at_index += n;
    }
    if at_index != indices.len() {
        return Err(fail(
            "faceVertexCounts",
            format!(
                "the faces take {at_index} indices, there are {}",
                indices.len()
            ),
        ));
    }
    let world = local_to_world(prim, when.transforms())
        .map_err(|e| fail("xformOpOrder", format!("{e:#}")))?;
    if !world.is_finite() {
        return Err(fail("xformOpOrder", "the transform is not finite".into()));
    }
    Ok(UsdMesh {
        path: at.to_string(),
        points: points
            .into_iter()
            .map(|p| world.transform_point3(p))
            .collect(),
        triangles,
    })
}

/// Any prim, seen as transformable: its `xformOp`s (identity where it has none).
struct Any(Prim);

impl SchemaBase for Any {
    const KIND: SchemaKind = SchemaKind::ConcreteTyped;
    fn prim(&self) -> &Prim {
        &self.0
    }
}
impl Imageable for Any {}
impl Xformable for Any {}

/// When values are read.
struct When {
    time: Option<f64>,
    start: f64,
}

impl When {
    /// The attribute's value: at the time, or its default, or (only time samples) at the start.
    fn value(&self, attr: &usd::Attribute) -> anyhow::Result<Option<sdf::Value>> {
        match self.time {
            Some(t) => attr.get_at(Some(TimeCode::new(t))),
            None => match attr.get_at(None)? {
                Some(v) => Ok(Some(v)),
                None if attr.num_time_samples()? > 0 => {
                    attr.get_at(Some(TimeCode::new(self.start)))
                }
                None => Ok(None),
            },
        }
    }

    /// The time transforms are evaluated at.
    fn transforms(&self) -> f64 {
        self.time.unwrap_or(self.start)
    }
}

/// The prim's local-to-world transform (column vectors), from its own ops and its ancestors'.
fn local_to_world(prim: &Prim, time: f64) -> anyhow::Result<DMat4> {
    let mut world = DMat4::IDENTITY;
    let mut at = Some(prim.clone());
    while let Some(p) = at {
        if p.path() == &sdf::Path::abs_root() {
            break;
        }
        let x = Any(p.clone());
        // USD's matrices act on row vectors (p' = p·M, row-major): glam's column-major reading
        // of the same sixteen numbers is the transpose, which acts on column vectors.
        let local = DMat4::from_cols_array(&x.local_to_parent_transform(TimeCode::new(time))?.0);
        world = local * world;
        if x.resets_xform_stack()? {
            break;
        }
        at = p.path().parent().map(|parent| p.stage().prim(parent));
    }
    Ok(world)
}

/// The fallback-aware token of `name`.
fn token(prim: &Prim, name: &str, fallback: &str, when: &When) -> anyhow::Result<String> {
    Ok(match when.value(&prim.attribute(name))? {
        Some(sdf::Value::Token(t)) => t.as_str().to_string(),
        Some(sdf::Value::String(s)) => s,
        Some(other) => anyhow::bail!("expected a token, found {}", kind(&other)),
        None => fallback.to_string(),
    })
}

fn kind(v: &sdf::Value) -> String {
    let s = format!("{v:?}");
    s.split(['(', ' ', '{'])
        .next()
        .unwrap_or("a value")
        .to_string()
}

/// Three-component vectors of any precision.
fn vectors(v: sdf::Value) -> anyhow::Result<Vec<DVec3>> {
    Ok(match v {
        sdf::Value::Vec3fVec(v) => v
            .iter()
            .map(|p| DVec3::new(p.x as f64, p.y as f64, p.z as f64))
            .collect(),
        sdf::Value::Vec3dVec(v) => v.iter().map(|p| DVec3::new(p.x, p.y, p.z)).collect(),
        sdf::Value::Vec3hVec(v) => v
            .iter()
            .map(|p| DVec3::new(p.x.to_f64(), p.y.to_f64(), p.z.to_f64()))
            .collect(),
        other => anyhow::bail!("expected three numbers each, found {}", kind(&other)),
    })
}

/// Numbers of any precision.
fn numbers(v: sdf::Value) -> anyhow::Result<Vec<f64>> {
    Ok(match v {
        sdf::Value::FloatVec(v) => v.iter().map(|&x| x as f64).collect(),
        sdf::Value::DoubleVec(v) => v,
        sdf::Value::HalfVec(v) => v.iter().map(|x| x.to_f64()).collect(),
        sdf::Value::Float(x) => vec![x as f64],
        sdf::Value::Double(x) => vec![x],
        other => anyhow::bail!("expected numbers, found {}", kind(&other)),
    })
}

/// How a primvar's values map to a prim's curves.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Interpolation {
    Constant,
    Uniform,
    Varying,
    Vertex,
}

/// A primvar read and checked: its values and interpolation.
struct Primvar<T> {
    values: Vec<T>,
    interpolation: Interpolation,
}

/// The curves' own shape: what every primvar's length is checked against.
struct Shape<'a> {
    counts: &'a [usize],
    /// `HermiteCurves`: a segment between each two points, so varying data is per point.
    hermite: bool,
    linear: bool,
    basis: Basis,
    ends: Ends,
}

impl Shape<'_> {
    /// Pixar's `ComputeVaryingDataSize` for curve `c` of `m` points, or why it has none.
    fn varying(&self, m: usize) -> Result<usize, String> {
        let step = self.basis.step();
        if self.hermite {
            return Ok(m);
        }
        Ok(match (self.linear, self.ends) {
            (true, Ends::Closed) => m + 1,
            (true, _) => m,
            (false, Ends::Closed) => m / step,
            (false, _) if m < 4 => {
                return Err(format!(
                    "varying data on a cubic curve of {m} points is not defined (USD sizes it as \
                     for a nonperiodic curve, which needs at least 4)"
                ));
            }
            (false, _) => (m - 4) / step + 2,
        })
    }

    /// How many values `interpolation` needs.
    fn expected(&self, interpolation: Interpolation) -> Result<usize, String> {
        Ok(match interpolation {
            Interpolation::Constant => 1,
            Interpolation::Uniform => self.counts.len(),
            Interpolation::Vertex => self.counts.iter().sum(),
            Interpolation::Varying => {
                let mut n = 0usize;
                for &m in self.counts {
                    n = n.checked_add(self.varying(m)?).ok_or("too many values")?;
                }
                n
            }
        })
    }
}

/// Reads primvar `name` (with `interpolation` metadata, `vertex` where it has none) and checks its
/// length; `None` where it is not authored.
fn primvar<T>(
    prim: &Prim,
    at: &str,
    name: &str,
    shape: &Shape,
    when: &When,
    convert: impl Fn(sdf::Value) -> anyhow::Result<Vec<T>>,
) -> Result<Option<Primvar<T>>, UsdError> {
    let here = format!("{at}.{name}");
    let fail = |problem: String| UsdError::Prim {
        at: here.clone(),
        problem,
    };
    let attr = prim.attribute(name);
    let Some(value) = when.value(&attr).map_err(|e| fail(format!("{e:#}")))? else {
        return Ok(None);
    };
    let values = convert(value).map_err(|e| fail(format!("{e:#}")))?;
    let interpolation = match attr
        .get_metadata::<sdf::Value>("interpolation")
        .map_err(|e| fail(format!("{e:#}")))?
    {
        None => Interpolation::Vertex,
        Some(sdf::Value::Token(t)) => match t.as_str() {
            "constant" => Interpolation::Constant,
            "uniform" => Interpolation::Uniform,
            // On curves, faceVarying is varying.
            "varying" | "faceVarying" => Interpolation::Varying,
            "vertex" => Interpolation::Vertex,
            other => return Err(fail(format!("unknown interpolation \"{other}\""))),
        },
        Some(other) => return Err(fail(format!("interpolation is {}", kind(&other)))),
    };
    let expected = shape.expected(interpolation).map_err(fail)?;
    if values.len() != expected {
        let (name, per) = match interpolation {
            Interpolation::Constant => ("constant", "one value".to_string()),
            Interpolation::Uniform => ("uniform", format!("one per curve ({expected})")),
            Interpolation::Vertex => ("vertex", format!("one per point ({expected})")),
            Interpolation::Varying => (
                "varying",
                format!("one per segment end, as USD counts them ({expected})"),
            ),
        };
        return Err(fail(format!(
            "{} values, {name} data needs {per}",
            values.len()
        )));
    }
    Ok(Some(Primvar {
        values,
        interpolation,
    }))
}

/// Per curve, per point or per segment end: the values of curve `c`, whose points start at
/// `first` and whose varying values start at `first_varying`.
enum Along<T> {
    /// The same at every knot.
    Constant(T),
    /// One per point.
    Points(Vec<T>),
    /// One per segment end of USD's count (see [`Shape::varying`]).
    Ends(Vec<T>),
}

fn along<T: Copy>(
    p: &Primvar<T>,
    c: usize,
    first: usize,
    m: usize,
    first_varying: usize,
    n_varying: usize,
) -> Along<T> {
    match p.interpolation {
        Interpolation::Constant => Along::Constant(p.values[0]),
        Interpolation::Uniform => Along::Constant(p.values[c]),
        Interpolation::Vertex => Along::Points(p.values[first..first + m].to_vec()),
        Interpolation::Varying => {
            Along::Ends(p.values[first_varying..first_varying + n_varying].to_vec())
        }
    }
}

/// The Hermite matrix on the window `P₀ T₀ P₁ T₁` (rows t³ t² t 1), step 2.
fn hermite_basis() -> Basis {
    Basis::from_matrix(
        [
            [2.0, 1.0, -2.0, 1.0],
            [-3.0, -2.0, 3.0, -1.0],
            [0.0, 1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0],
        ],
        2,
    )
    .expect("a finite matrix of step 2")
}

/// Reads one curve prim.
fn read_prim(
    prim: &Prim,
    at: &str,
    schema: &'static str,
    when: &When,
) -> Result<UsdCurves, UsdError> {
    let fail_at = |attr: &str, problem: String| UsdError::Prim {
        at: if attr.is_empty() {
            at.to_string()
        } else {
            format!("{at}.{attr}")
        },
        problem,
    };
    let anyhow_at = |attr: &'static str| move |e: anyhow::Error| fail_at(attr, format!("{e:#}"));
    let hermite = schema == "HermiteCurves";
    // The shape: type, basis, wrap.
    let (linear, basis, ends) = if hermite {
        (false, hermite_basis(), Ends::Open)
    } else {
        let ty = token(prim, "type", "cubic", when).map_err(anyhow_at("type"))?;
        let basis = token(prim, "basis", "bezier", when).map_err(anyhow_at("basis"))?;
        let wrap = token(prim, "wrap", "nonperiodic", when).map_err(anyhow_at("wrap"))?;
        let linear = match ty.as_str() {
            "cubic" => false,
            "linear" => true,
            other => {
                return Err(fail_at(
                    "type",
                    format!("unknown type \"{other}\" (cubic or linear)"),
                ));
            }
        };
        let b = match basis.as_str() {
            "bezier" => Basis::bezier(),
            "bspline" => Basis::bspline(),
            "catmullRom" => Basis::catmull_rom(),
            other => {
                return Err(fail_at(
                    "basis",
                    format!("unknown basis \"{other}\" (bezier, bspline or catmullRom)"),
                ));
            }
        };
        let ends = match wrap.as_str() {
            "nonperiodic" => Ends::Open,
            "periodic" => Ends::Closed,
            // Pinned Bézier curves are nonperiodic ones: they already end on their points.
            "pinned" if linear || basis == "bezier" => Ends::Open,
            "pinned" => Ends::Pinned,
            other => {
                return Err(fail_at(
                    "wrap",
                    format!("unknown wrap \"{other}\" (nonperiodic, periodic or pinned)"),
                ));
            }
        };
        (linear, if linear { Basis::bezier() } else { b }, ends)
    };
    // The points and how they divide into curves.
    let points = match when
        .value(&prim.attribute("points"))
        .map_err(anyhow_at("points"))?
    {
        Some(v) => vectors(v).map_err(anyhow_at("points"))?,
        None => Vec::new(),
    };
    let counts: Vec<usize> = match when
        .value(&prim.attribute("curveVertexCounts"))
        .map_err(anyhow_at("curveVertexCounts"))?
    {
        Some(sdf::Value::IntVec(v)) => {
            let mut out = Vec::with_capacity(v.len());
            for (i, &n) in v.iter().enumerate() {
                out.push(usize::try_from(n).map_err(|_| {
                    fail_at("curveVertexCounts", format!("[{i}] is {n}, not a count"))
                })?);
            }
            out
        }
        Some(other) => {
            return Err(fail_at(
                "curveVertexCounts",
                format!("expected integers, found {}", kind(&other)),
            ));
        }
        None => Vec::new(),
    };
    let total = counts
        .iter()
        .try_fold(0usize, |s, &n| s.checked_add(n))
        .ok_or_else(|| fail_at("curveVertexCounts", "the counts overflow".into()))?;
    if total != points.len() {
        return Err(fail_at(
            "curveVertexCounts",
            format!(
                "the counts add up to {total} points, the prim has {}",
                points.len()
            ),
        ));
    }
    for (i, p) in points.iter().enumerate() {
        if !p.is_finite() {
            return Err(fail_at("points", format!("[{i}] is not finite")));
        }
    }
    let tangents = if hermite {
        let t = match when
            .value(&prim.attribute("tangents"))
            .map_err(anyhow_at("tangents"))?
        {
            Some(v) => vectors(v).map_err(anyhow_at("tangents"))?,
            None => Vec::new(),
        };
        if t.len() != points.len() {
            return Err(fail_at(
                "tangents",
                format!(
                    "{} tangents, one per point ({}) is needed",
                    t.len(),
                    points.len()
                ),
            ));
        }
        if let Some(i) = t.iter().position(|v| !v.is_finite()) {
            return Err(fail_at("tangents", format!("[{i}] is not finite")));
        }
        t
    } else {
        Vec::new()
    };
    // Every curve must be one our bases can draw: the same rules as USD's.
    for (c, &m) in counts.iter().enumerate() {
        let problem = match (hermite, linear, basis.step(), ends) {
            (true, ..) if m < 2 => Some("a Hermite curve needs at least 2 points".to_string()),
            (false, true, ..) if m < 2 => Some("a linear curve needs at least 2 points".into()),
            (false, false, 3, Ends::Open) if m < 4 || (m - 1) % 3 != 0 => Some(format!(
                "{m} points: a nonperiodic Bézier curve needs 3n + 1 (4, 7, 10, …)"
            )),
            (false, false, 3, Ends::Closed) if m < 3 || m % 3 != 0 => Some(format!(
                "{m} points: a periodic Bézier curve needs 3n (3, 6, 9, …)"
            )),
            // USD counts no segments in these, and draws nothing: left out below.
            (false, false, 1, Ends::Open) if m < 4 => None,
            (false, false, 1, Ends::Closed) if m < 3 => Some(format!(
                "{m} points: a periodic cubic curve needs at least 3"
            )),
            (false, false, 1, Ends::Pinned) if m < 2 => {
                Some(format!("{m} points: a pinned cubic curve needs at least 2"))
            }
            _ => None,
        };
        if let Some(p) = problem {
            return Err(fail_at("curveVertexCounts", format!("curve {c}: {p}")));
        }
    }
    let shape = Shape {
        counts: &counts,
        hermite,
        linear,
        basis,
        ends,
    };
    let finite = |what: &'static str| {
        move |v: &[f64]| -> Result<(), UsdError> {
            match v.iter().position(|x| !x.is_finite()) {
                Some(i) => Err(fail_at(what, format!("[{i}] is not finite"))),
                None => Ok(()),
            }
        }
    };
    let widths = primvar(prim, at, "widths", &shape, when, numbers)?;
    if let Some(w) = &widths {
        finite("widths")(&w.values)?;
        if let Some(i) = w.values.iter().position(|&x| x < 0.0) {
            return Err(fail_at("widths", format!("[{i}] is negative")));
        }
    }
    let normals = primvar(prim, at, "normals", &shape, when, vectors)?;
    if let Some(n) = &normals {
        if let Some(i) = n.values.iter().position(|v| !v.is_finite()) {
            return Err(fail_at("normals", format!("[{i}] is not finite")));
        }
    }
    // World space.
    let world = local_to_world(prim, when.transforms()).map_err(anyhow_at(""))?;
    if !world.is_finite() {
        return Err(fail_at(
            "",
            "its local-to-world transform is not finite".into(),
        ));
    }
    let linear_part = DMat3::from_mat4(world);
    let normal_matrix = linear_part.inverse().transpose();
    let scale = linear_part.determinant().abs().cbrt();
    let to_world = |p: DVec3| world.transform_point3(p);
    let mut curves = Vec::with_capacity(counts.len());
    let mut normal_curves = normals.as_ref().map(|_| Vec::with_capacity(counts.len()));
    let (mut first, mut first_varying) = (0usize, 0usize);
    let mut empty = Vec::new();
    for (c, &m) in counts.iter().enumerate() {
        let n_varying = shape.varying(m).unwrap_or(0);
        if !linear && !hermite && basis.step() == 1 && ends == Ends::Open && m < 4 {
            empty.push(c);
            first += m;
            first_varying += n_varying;
            continue;
        }
        let pts: Vec<DVec3> = points[first..first + m]
            .iter()
            .map(|&p| to_world(p))
            .collect();
        let width = widths.as_ref().map_or(Along::Constant(1.0), |w| {
            along(w, c, first, m, first_varying, n_varying)
        });
        let width = map_along(width, |w| w * scale);
        let normal = normals.as_ref().map(|n| {
            let a = along(n, c, first, m, first_varying, n_varying);
            map_along(a, |v| normal_matrix * v)
        });
        let tans: Vec<DVec3> = if hermite {
            tangents[first..first + m]
                .iter()
                .map(|&t| linear_part * t)
                .collect()
        } else {
            Vec::new()
        };
        let (curve, normal_curve) = build(&pts, &tans, width, normal, linear, basis, ends)
            .map_err(|problem| fail_at("", format!("curve {c}: {problem}")))?;
        curves.push(curve);
        if let (Some(list), Some(nc)) = (normal_curves.as_mut(), normal_curve) {
            list.push(nc);
        }
        first += m;
        first_varying += n_varying;
    }
    Ok(UsdCurves {
        path: at.to_string(),
        schema,
        curves,
        empty,
        normals: normal_curves,
    })
}

fn map_along<T: Copy, U>(a: Along<T>, f: impl Fn(T) -> U) -> Along<U> {
    match a {
        Along::Constant(v) => Along::Constant(f(v)),
        Along::Points(v) => Along::Points(v.into_iter().map(&f).collect()),
        Along::Ends(v) => Along::Ends(v.into_iter().map(&f).collect()),
    }
}

/// A scalar or vector value at knot `k` of `m` (constant or per point).
fn at_knot<T: Copy>(a: &Along<T>, k: usize) -> Option<T> {
    match a {
        Along::Constant(v) => Some(*v),
        Along::Points(v) => v.get(k).copied(),
        Along::Ends(_) => None,
    }
}

/// Where a Hermite curve's tangent knots come from.
#[derive(Clone, Copy)]
enum Slopes {
    /// The file's `tangents` (the points' own curve).
    File,
    /// Central differences of the values (a normal's curve of the same shape).
    Central,
}

/// One curve and its normals' curve from world-space points (and Hermite tangents).
fn build(
    points: &[DVec3],
    tangents: &[DVec3],
    width: Along<f64>,
    normal: Option<Along<DVec3>>,
    linear: bool,
    basis: Basis,
    ends: Ends,
) -> Result<(Curve, Option<Curve>), String> {
    let m = points.len();
    // The knots, with a channel per knot (w: width; a second curve: the normal). A Hermite
    // curve's are P₀ T₀ P₁ T₁ …: the points' tangents are the file's, and any other value's
    // slope at a point (the width's, the normal's) is its central difference.
    let knots_of = |value: &dyn Fn(usize) -> (DVec3, f64), slopes: Slopes| -> Vec<DVec4> {
        if !tangents.is_empty() {
            let mut out = Vec::with_capacity(2 * m);
            for (k, tangent) in tangents.iter().enumerate() {
                let (p, w) = value(k);
                let (pb, before) = value(k.saturating_sub(1));
                let (pa, after) = value((k + 1).min(m - 1));
                let span = (((k + 1).min(m - 1) - k.saturating_sub(1)) as f64).max(1.0);
                let slope = match slopes {
                    Slopes::File => *tangent,
                    Slopes::Central => (pa - pb) / span,
                };
                out.push(p.extend(w));
                out.push(slope.extend((after - before) / span));
            }
            out
        } else {
            (0..m)
                .map(|k| {
                    let (p, w) = value(k);
                    p.extend(w)
                })
                .collect()
        }
    };
    let varying = matches!(width, Along::Ends(_)) || matches!(normal, Some(Along::Ends(_)));
    if !linear && !varying {
        let w = |k| (points[k], at_knot(&width, k).unwrap_or(1.0));
        let curve = Curve::new(knots_of(&w, Slopes::File), basis, ends);
        let normals = normal.map(|n| {
            let v = |k| (at_knot(&n, k).unwrap_or(DVec3::ZERO), 0.0);
            let knots: Vec<DVec4> = knots_of(&v, Slopes::Central)
                .into_iter()
                .map(|k| k.truncate().extend(0.0))
                .collect();
            Curve::new(knots, basis, ends)
        });
        return Ok((curve, normals));
    }
    // The exact Bézier form, segment by segment; values per segment end are then linear across
    // each segment, and values per point go through the curve's own basis.
    let segments = |value: &dyn Fn(usize) -> (DVec3, f64),
                    slopes: Slopes|
     -> Result<Vec<[DVec4; 4]>, String> {
        if linear {
            let n = if ends == Ends::Closed { m } else { m - 1 };
            Ok((0..n)
                .map(|i| {
                    let (a, wa) = value(i);
                    let (b, wb) = value((i + 1) % m);
                    let (a, b) = (a.extend(wa), b.extend(wb));
                    [a, a + (b - a) / 3.0, a + (b - a) * (2.0 / 3.0), b]
                })
                .collect())
        } else {
            bezier::curve_to_beziers(&Curve::new(knots_of(value, slopes), basis, ends))
                .map_err(|e| e.to_string())
        }
    };
    let ends_values = |n_segments: usize, v: &[f64]| -> Result<Vec<(f64, f64)>, String> {
        // (start, end) per segment from USD's varying values (see `Shape::varying`).
        let pinned_cubic = !linear && ends == Ends::Pinned;
        let closed_cubic = !linear && ends == Ends::Closed;
        let pair = |i: usize| -> Option<(f64, f64)> {
            if closed_cubic {
                Some((*v.get(i)?, *v.get((i + 1) % v.len())?))
            } else if pinned_cubic {
                // The pinned end segments hold the first and last value.
                if i == 0 {
                    Some((v[0], v[0]))
                } else if i + 1 == n_segments {
                    let last = *v.last()?;
                    Some((last, last))
                } else {
                    Some((*v.get(i - 1)?, *v.get(i)?))
                }
            } else {
                Some((*v.get(i)?, *v.get(i + 1)?))
            }
        };
        (0..n_segments)
            .map(|i| {
                pair(i).ok_or_else(|| "the varying values do not cover its segments".to_string())
            })
            .collect()
    };
    let mut bez = segments(
        &|k| (points[k], at_knot(&width, k).unwrap_or(1.0)),
        Slopes::File,
    )?;
    if let Along::Ends(v) = &width {
        let pairs = ends_values(bez.len(), v)?;
        for (seg, (a, b)) in bez.iter_mut().zip(pairs) {
            for (j, p) in seg.iter_mut().enumerate() {
                p.w = a + (b - a) * j as f64 / 3.0;
            }
        }
    }
    let knots = bezier::join(&bez);
    let normals = match normal {
        None => None,
        Some(n) => {
            let mut nb = segments(
                &|k| (at_knot(&n, k).unwrap_or(DVec3::ZERO), 0.0),
                Slopes::Central,
            )?;
            if let Along::Ends(v) = &n {
                for axis in 0..3 {
                    let comp: Vec<f64> = v.iter().map(|d| d[axis]).collect();
                    let pairs = ends_values(nb.len(), &comp)?;
                    for (seg, (a, b)) in nb.iter_mut().zip(pairs) {
                        for (j, p) in seg.iter_mut().enumerate() {
                            p[axis] = a + (b - a) * j as f64 / 3.0;
                        }
                    }
                }
            }
            for seg in nb.iter_mut() {
                for p in seg.iter_mut() {
                    p.w = 0.0;
                }
            }
            Some(Curve::new(bezier::join(&nb), Basis::bezier(), Ends::Open))
        }
    };
    Ok((Curve::new(knots, Basis::bezier(), Ends::Open), normals))
}
