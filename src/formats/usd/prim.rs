//! One `BasisCurves` or `HermiteCurves` prim read as the crate's curves: its type, basis and wrap, points and counts, checked against USD's rules.

use super::build::Channels;
use super::build::build;
use super::curves::UsdCurves;
use super::error::{UsdError, fault, fault_of};
use super::primvar::{Along, Primvar, Shape, along, map_along, primvar};
use super::record;
use super::space::Space;
use super::values::{When, kind, numbers, token, vectors};
use crate::formats::tokens::{UsdBasis, UsdWrap};
use crate::formats::{Colour, NO_COLOUR};
use crate::spline::{Basis, Ends};
use glam::DVec3;
use openusd::sdf;
use openusd::usd::Prim;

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

/// What a curve prim's `type`, `basis` and `wrap` (or its schema) make of its points.
#[derive(Clone, Copy)]
struct Kind {
    /// `HermiteCurves`: windows `Pᵢ Tᵢ Pᵢ₊₁ Tᵢ₊₁`.
    hermite: bool,
    /// `type` `linear`: straight between the points, drawn as exact Bézier segments.
    linear: bool,
    basis: Basis,
    ends: Ends,
}

/// Reads one curve prim.
pub(super) fn read_prim(
    prim: &Prim,
    at: &str,
    schema: &'static str,
    when: &When,
) -> Result<UsdCurves, UsdError> {
    let kind = if schema == "HermiteCurves" {
        Kind {
            hermite: true,
            linear: false,
            basis: hermite_basis(),
            ends: Ends::Open,
        }
    } else {
        curve_kind(prim, at, when)?
    };
    let record = match kind.hermite {
        true => None,
        false => record::read(prim, at, when)?,
    };
    let points = read_vectors(prim, at, "points", when)?;
    let counts = read_counts(prim, at, when, points.len())?;
    finite(at, "points", &points)?;
    let tangents = if kind.hermite {
        let t = read_vectors(prim, at, "tangents", when)?;
        if t.len() != points.len() {
            return Err(fault(
                at,
                "tangents",
                format!(
                    "{} tangents, one per point ({}) is needed",
                    t.len(),
                    points.len()
                ),
            ));
        }
        finite(at, "tangents", &t)?;
        t
    } else {
        Vec::new()
    };
    check_counts(at, &counts, kind)?;
    let shape = Shape {
        counts: &counts,
        hermite: kind.hermite,
        linear: kind.linear,
        basis: kind.basis,
        ends: kind.ends,
    };
    let widths = primvar(prim, at, "widths", &shape, when, numbers)?;
    if let Some(w) = &widths {
        if let Some(i) = w.values.iter().position(|x| !x.is_finite()) {
            return Err(fault(at, "widths", format!("[{i}] is not finite")));
        }
        if let Some(i) = w.values.iter().position(|&x| x < 0.0) {
            return Err(fault(at, "widths", format!("[{i}] is negative")));
        }
    }
    let normals = primvar(prim, at, "normals", &shape, when, vectors)?;
    if let Some(n) = &normals {
        finite(at, "normals", &n.values)?;
    }
    let (colours, opacities) = display(prim, at, &shape, when)?;
    let space = Space::of(prim, at, when)?;
    let vertex = Vertex {
        points: &points,
        tangents: &tangents,
        widths: widths.as_ref(),
        normals: normals.as_ref(),
        colours: colours.as_ref(),
        opacities: opacities.as_ref(),
    };
    let built = curves(at, &shape, kind, &vertex, &space)?;
    let ordinary = UsdCurves {
        path: at.to_string(),
        schema,
        curves: built.curves,
        empty: built.empty,
        normals: built.normals,
        colours: built.colours,
        families: Vec::new(),
    };
    match record {
        None => Ok(ordinary),
        Some(r) => recorded(prim, at, when, kind, r, ordinary),
    }
}

/// A prim's curves from matspline's record ([`record`]), once its own Bézier is checked to be
/// exactly what the record makes, taken to world space (knots by the transform, widths by its
/// scale: exact where the transform is the identity). `ordinary` is the prim read as any USD
/// reader reads it: its colours go with the recorded curves where they are one per curve and the
/// Bézier has a curve for each recorded one; colours along the curves belong to the Bézier's
/// control points, so such a prim is read as its Bézier, `ordinary` itself (the same shape and
/// colours, without the family).
fn recorded(
    prim: &Prim,
    at: &str,
    when: &When,
    kind: Kind,
    r: record::Recorded,
    ordinary: UsdCurves,
) -> Result<UsdCurves, UsdError> {
    let name = at.rsplit('/').next().unwrap_or(at);
    let want = super::write::bezier_geometry(name, &r.curves)
        .map_err(|e| fault(at, "matspline:knots", e.to_string()))?;
    let stale = |what: &str| {
        fault(
            at,
            what,
            "not the exact Bézier of matspline's record (edited since matspline wrote it? \
             remove the matspline: attributes to read the curves as drawn)",
        )
    };
    if kind.linear || kind.basis != Basis::bezier() || kind.ends != Ends::Open {
        return Err(stale("type"));
    }
    let points = read_vectors(prim, at, "points", when)?;
    let counts = read_counts(prim, at, when, points.len())?;
    if !counts
        .iter()
        .map(|&n| n as i64)
        .eq(want.counts().iter().map(|&n| n as i64))
    {
        return Err(stale("curveVertexCounts"));
    }
    let exact =
        |v: &DVec3, p: &openusd::gf::Vec3f| *v == DVec3::new(p.x as f64, p.y as f64, p.z as f64);
    if points.len() != want.points().len()
        || !points.iter().zip(want.points()).all(|(v, p)| exact(v, p))
    {
        return Err(stale("points"));
    }
    let widths = match when
        .value(&prim.attribute("widths"))
        .map_err(fault_of(at, "widths"))?
    {
        Some(v) => numbers(v).map_err(fault_of(at, "widths"))?,
        None => Vec::new(),
    };
    if !widths
        .iter()
        .copied()
        .eq(want.widths().iter().map(|&w| w as f64))
    {
        return Err(stale("widths"));
    }
    let normals = when
        .value(&prim.attribute("normals"))
        .map_err(fault_of(at, "normals"))?;
    if normals.is_some() {
        return Err(fault(at, "normals", "matspline's record holds no normals"));
    }
    let per_curve = |cs: &[Colour]| {
        cs.len() == r.curves.len() && cs.iter().all(|c| matches!(c, Colour::Curve(_)))
    };
    let colours = match ordinary.colours {
        None => None,
        Some(ref cs) if per_curve(cs) => ordinary.colours.clone(),
        Some(_) => return Ok(ordinary),
    };
    let space = Space::of(prim, at, when)?;
    let mut curves = r.curves;
    if space.world != glam::DMat4::IDENTITY {
        for k in curves.iter_mut().flat_map(|c| c.knots.iter_mut()) {
            *k = space
                .world
                .transform_point3(k.truncate())
                .extend(k.w * space.scale);
        }
    }
    Ok(UsdCurves {
        path: at.to_string(),
        schema: "BasisCurves",
        curves,
        empty: Vec::new(),
        normals: None,
        families: r.families,
        colours,
    })
}

/// A cubic or linear `BasisCurves` prim's `type`, `basis` and `wrap`, through the token table
/// (a pinned Bézier or linear curve is nonperiodic, as USD defines it).
fn curve_kind(prim: &Prim, at: &str, when: &When) -> Result<Kind, UsdError> {
    let ty = token(prim, "type", "cubic", when).map_err(fault_of(at, "type"))?;
    let basis =
        token(prim, "basis", UsdBasis::FALLBACK.token(), when).map_err(fault_of(at, "basis"))?;
    let wrap =
        token(prim, "wrap", UsdWrap::FALLBACK.token(), when).map_err(fault_of(at, "wrap"))?;
    let linear = match ty.as_str() {
        "cubic" => false,
        "linear" => true,
        other => {
            return Err(fault(
                at,
                "type",
                format!("unknown type \"{other}\" (cubic or linear)"),
            ));
        }
    };
    let usd_basis = UsdBasis::from_token(&basis).ok_or_else(|| {
        fault(
            at,
            "basis",
            format!("unknown basis \"{basis}\" ({})", UsdBasis::expected()),
        )
    })?;
    let usd_wrap = UsdWrap::from_token(&wrap).ok_or_else(|| {
        fault(
            at,
            "wrap",
            format!("unknown wrap \"{wrap}\" ({})", UsdWrap::expected()),
        )
    })?;
    Ok(Kind {
        hermite: false,
        linear,
        // A linear curve's segments become exact Béziers, whatever its `basis` says.
        basis: if linear {
            Basis::bezier()
        } else {
            usd_basis.basis()
        },
        ends: usd_wrap.ends((!linear).then_some(usd_basis)),
    })
}

/// Attribute `name` as three-component vectors (none where it is not authored).
fn read_vectors(prim: &Prim, at: &str, name: &str, when: &When) -> Result<Vec<DVec3>, UsdError> {
    Ok(
        match when
            .value(&prim.attribute(name))
            .map_err(fault_of(at, name))?
        {
            Some(v) => vectors(v).map_err(fault_of(at, name))?,
            None => Vec::new(),
        },
    )
}

/// An error naming the first vector of attribute `name` that is not finite.
fn finite(at: &str, name: &str, values: &[DVec3]) -> Result<(), UsdError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(fault(at, name, format!("[{i}] is not finite"))),
        None => Ok(()),
    }
}

/// `curveVertexCounts`: counts that add up to the prim's `points` points.
fn read_counts(prim: &Prim, at: &str, when: &When, points: usize) -> Result<Vec<usize>, UsdError> {
    const NAME: &str = "curveVertexCounts";
    let counts: Vec<usize> = match when
        .value(&prim.attribute(NAME))
        .map_err(fault_of(at, NAME))?
    {
        Some(sdf::Value::IntVec(v)) => {
            let mut out = Vec::with_capacity(v.len());
            for (i, &n) in v.iter().enumerate() {
                out.push(
                    usize::try_from(n)
                        .map_err(|_| fault(at, NAME, format!("[{i}] is {n}, not a count")))?,
                );
            }
            out
        }
        Some(other) => {
            return Err(fault(
                at,
                NAME,
                format!("expected integers, found {}", kind(&other)),
            ));
        }
        None => Vec::new(),
    };
    let total = counts
        .iter()
        .try_fold(0usize, |s, &n| s.checked_add(n))
        .ok_or_else(|| fault(at, NAME, "the counts overflow"))?;
    if total != points {
        return Err(fault(
            at,
            NAME,
            format!("the counts add up to {total} points, the prim has {points}"),
        ));
    }
    Ok(counts)
}

/// Every curve must be one our bases can draw: the same rules as USD's.
fn check_counts(at: &str, counts: &[usize], kind: Kind) -> Result<(), UsdError> {
    for (c, &m) in counts.iter().enumerate() {
        let problem = match (kind.hermite, kind.linear, kind.basis.step(), kind.ends) {
            (true, ..) if m < 2 => Some("a Hermite curve needs at least 2 points".to_string()),
            (false, true, ..) if m < 2 => Some("a linear curve needs at least 2 points".into()),
            (false, false, 3, Ends::Open) if m < 4 || (m - 1) % 3 != 0 => Some(format!(
                "{m} points: a nonperiodic Bézier curve needs 3n + 1 (4, 7, 10, …)"
            )),
            (false, false, 3, Ends::Closed) if m < 3 || m % 3 != 0 => Some(format!(
                "{m} points: a periodic Bézier curve needs 3n (3, 6, 9, …)"
            )),
            // USD counts no segments in these, and draws nothing: left out of the curves.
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
            return Err(fault(at, "curveVertexCounts", format!("curve {c}: {p}")));
        }
    }
    Ok(())
}

/// A prim's per-point data, as read and checked.
struct Vertex<'a> {
    points: &'a [DVec3],
    tangents: &'a [DVec3],
    widths: Option<&'a Primvar<f64>>,
    normals: Option<&'a Primvar<DVec3>>,
    colours: Option<&'a Primvar<DVec3>>,
    opacities: Option<&'a Primvar<f64>>,
}

/// A prim's curves in world space, their normals' curves where the prim has normals, their
/// colours where it has `displayColor` or `displayOpacity`, and the curves left out (USD counts no
/// segments in them).
struct Built {
    curves: Vec<crate::spline::Curve>,
    normals: Option<Vec<crate::spline::Curve>>,
    colours: Option<Vec<Colour>>,
    empty: Vec<usize>,
}

/// A prim's `displayColor` and `displayOpacity`, where authored.
type Display = (Option<Primvar<DVec3>>, Option<Primvar<f64>>);

/// `primvars:displayColor` (RGB) and `primvars:displayOpacity`, each by its own interpolation,
/// every value finite (any finite value: a picture clamps to `[0, 1]` where it draws, see
/// [`Colour`]).
fn display(prim: &Prim, at: &str, shape: &Shape, when: &When) -> Result<Display, UsdError> {
    const COLOUR: &str = "primvars:displayColor";
    const OPACITY: &str = "primvars:displayOpacity";
    let colours = primvar(prim, at, COLOUR, shape, when, vectors)?;
    if let Some(c) = &colours {
        finite(at, COLOUR, &c.values)?;
    }
    let opacities = primvar(prim, at, OPACITY, shape, when, numbers)?;
    if let Some(o) = &opacities
        && let Some(i) = o.values.iter().position(|x| !x.is_finite())
    {
        return Err(fault(at, OPACITY, format!("[{i}] is not finite")));
    }
    Ok((colours, opacities))
}

/// Each `curveVertexCounts` entry as a curve in world space ([`build`]).
fn curves(
    at: &str,
    shape: &Shape,
    kind: Kind,
    v: &Vertex,
    space: &Space,
) -> Result<Built, UsdError> {
    let counts = shape.counts;
    let mut curves = Vec::with_capacity(counts.len());
    let mut normal_curves = v.normals.map(|_| Vec::with_capacity(counts.len()));
    let to_world = v.normals.map(|_| space.normals(at)).transpose()?;
    let coloured = v.colours.is_some() || v.opacities.is_some();
    let mut colours = coloured.then(|| Vec::with_capacity(counts.len()));
    let (mut first, mut first_varying) = (0usize, 0usize);
    let mut empty = Vec::new();
    for (c, &m) in counts.iter().enumerate() {
        let n_varying = shape.varying(m).unwrap_or(0);
        let range = first..first + m;
        first += m;
        first_varying += n_varying;
        let start_varying = first_varying - n_varying;
        if !kind.linear
            && !kind.hermite
            && kind.basis.step() == 1
            && kind.ends == Ends::Open
            && m < 4
        {
            empty.push(c);
            continue;
        }
        let pts: Vec<DVec3> = v.points[range.clone()]
            .iter()
            .map(|&p| space.world.transform_point3(p))
            .collect();
        let width = v.widths.map_or(Along::Constant(1.0), |w| {
            along(w, c, range.start, m, start_varying, n_varying)
        });
        let width = map_along(width, |w| w * space.scale);
        let normal = v.normals.zip(to_world).map(|(n, to)| {
            let a = along(n, c, range.start, m, start_varying, n_varying);
            map_along(a, |x| to.apply(x))
        });
        let colour = coloured.then(|| Channels {
            xyz: v
                .colours
                .map_or(Along::Constant(NO_COLOUR.truncate()), |x| {
                    along(x, c, range.start, m, start_varying, n_varying)
                }),
            w: v.opacities.map_or(Along::Constant(1.0), |x| {
                along(x, c, range.start, m, start_varying, n_varying)
            }),
        });
        // Constant along the curve: one colour for it, whatever its knots.
        let one = colour.as_ref().and_then(|ch| match (&ch.xyz, &ch.w) {
            (Along::Constant(rgb), Along::Constant(a)) => Some(rgb.extend(*a)),
            _ => None,
        });
        let tans: Vec<DVec3> = if kind.hermite {
            v.tangents[range]
                .iter()
                .map(|&t| space.linear * t)
                .collect()
        } else {
            Vec::new()
        };
        let built = build(
            &pts,
            &tans,
            width,
            normal,
            colour,
            kind.linear,
            kind.basis,
            kind.ends,
        )
        .map_err(|problem| fault(at, "", format!("curve {c}: {problem}")))?;
        curves.push(built.curve);
        if let (Some(list), Some(nc)) = (normal_curves.as_mut(), built.normals) {
            list.push(nc);
        }
        if let (Some(list), Some(cc)) = (colours.as_mut(), built.colour) {
            list.push(match one {
                Some(rgba) => Colour::Curve(rgba),
                None => Colour::Knots(cc.knots),
            });
        }
    }
    Ok(Built {
        curves,
        normals: normal_curves,
        colours,
        empty,
    })
}
