//! A USD stage as the crate's loaders see it ([`UsdFile`]): its curves as [`FileCurve`]s, their normals and the meshes that hide them.

use super::error::Problem;
use super::file_curve::FileCurve;
use super::options::UsdOptions;
#[cfg(feature = "usd")]
use super::usd;
use std::path::Path;

/// A triangle mesh in world space: what hides a groom where a file has one (a USD stage's `Mesh`
/// prims, such as the head the hair grows on).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triangles {
    /// The points.
    pub points: Vec<glam::DVec3>,
    /// The triangles, as indices into `points`.
    pub triangles: Vec<[u32; 3]>,
}

/// What a USD stage gives the crate's loaders ([`usd_curves`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UsdFile {
    /// The curves in world space, each with its basis and ends (and, from matspline's round-trip
    /// record, its family and per-knot conditions) and its prim; its origin is its prim and
    /// curve, `/World/groom, curve 3`.
    pub curves: Vec<FileCurve>,
    /// Where every curve prim has normals, the normal at each knot of each curve.
    pub normals: Option<Vec<Vec<glam::DVec3>>>,
    /// The stage's drawable `Mesh` prims, as triangles in world space.
    pub meshes: Vec<Triangles>,
}

/// A USD stage's curves and meshes ([`UsdFile`]). The stage's layers (the root, its sublayers,
/// references and payloads) may be at most `limit` bytes all together; a composition arc that
/// cannot be read is an error (or a warning, [`UsdOptions::missing_arcs`]).
pub fn usd_curves(path: &Path, limit: u64, options: &UsdOptions) -> Result<UsdFile, Problem> {
    usd_file(path, limit, options, true)
}

/// [`usd_curves`], with the meshes only where `meshes` (a bad mesh is then no error).
#[cfg(feature = "usd")]
pub(crate) fn usd_file(
    path: &Path,
    limit: u64,
    options: &UsdOptions,
    meshes: bool,
) -> Result<UsdFile, Problem> {
    let size = std::fs::metadata(path)?.len();
    if size > limit {
        return Err(Problem::TooLarge { limit });
    }
    // The root's size is checked here, before openusd opens anything; every layer, the root
    // included, is then read within `limit` bytes for all of them together.
    let (prims, meshes) = usd::read_within(path, options, limit, meshes)?;
    let every_normal = !prims.is_empty() && prims.iter().all(|p| p.normals.is_some());
    let mut curves = Vec::new();
    let mut normals = every_normal.then(Vec::new);
    for p in prims {
        if let (Some(all), Some(ns)) = (normals.as_mut(), &p.normals) {
            all.extend(
                ns.iter()
                    .map(|n| n.knots.iter().map(|k| k.truncate()).collect()),
            );
        }
        // Curves are named by their `curveVertexCounts` entry: those USD draws nothing of are
        // left out of `p.curves`, not out of the numbering.
        // A prim with matspline's record numbers the curves as they were written.
        let mut entries = (0..).filter(|e| p.empty.binary_search(e).is_err());
        let mut colours = p.colours.map(Vec::into_iter);
        for (k, c) in p.curves.into_iter().enumerate() {
            let i = entries.next().expect("an entry for every curve");
            let family = p.families.get(k).cloned().flatten();
            curves.push(FileCurve {
                knots: c.knots,
                basis: Some(c.basis),
                ends: Some(c.ends),
                origin: format!("{}, curve {i}", p.path),
                family: family.and_then(|f| crate::spline::spec::parse_family(&f).ok()),
                conditions: c.conditions,
                prim: Some(p.path.clone()),
                colour: colours.as_mut().and_then(Iterator::next),
                ..FileCurve::default()
            });
        }
    }
    if curves.is_empty() {
        return Err(Problem::NoCurves {
            prim: options.prim.clone(),
        });
    }
    let meshes = meshes
        .into_iter()
        .map(|m| Triangles {
            points: m.points,
            triangles: m.triangles,
        })
        .collect();
    Ok(UsdFile {
        curves,
        normals,
        meshes,
    })
}

/// Without the `usd` feature: an error that says so.
#[cfg(not(feature = "usd"))]
pub(crate) fn usd_file(
    _path: &Path,
    _limit: u64,
    _options: &UsdOptions,
    _meshes: bool,
) -> Result<UsdFile, Problem> {
    Err(Problem::NoUsd)
}
