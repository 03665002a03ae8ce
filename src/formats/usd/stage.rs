//! The walk over a stage: which prims are read (traversal order, `--prim`, visibility, purpose) and by which reader.

use super::arcs;
use super::curves::{UsdCurves, UsdMesh};
use super::error::UsdError;
use super::layers::CappedResolver;
use super::mesh::read_mesh;
use super::prim::read_prim;
use super::values::{Any, When};
use crate::formats::{READ_LIMIT, UsdOptions};
use openusd::schemas::geom::{Imageable, Purpose, Visibility};
use openusd::usd::{PrimPredicate, Stage};
use std::path::Path;

/// Reads every drawable curve prim of the stage at `path` (see the module's documentation); its
/// `Mesh` prims are not read (a bad one is no error here). All its layers together may be at
/// most [`READ_LIMIT`] bytes.
pub fn read(path: &Path, options: &UsdOptions) -> Result<Vec<UsdCurves>, UsdError> {
    Ok(read_within(path, options, READ_LIMIT, false)?.0)
}

/// [`read`], and the stage's drawable `Mesh` prims (the same traversal, `--prim`, visibility and
/// purpose rules) as [`UsdMesh`]es.
pub fn read_with_meshes(
    path: &Path,
    options: &UsdOptions,
) -> Result<(Vec<UsdCurves>, Vec<UsdMesh>), UsdError> {
    read_within(path, options, READ_LIMIT, true)
}

/// [`read`] (or, where `meshes_too`, [`read_with_meshes`]) with a read budget of `budget` bytes
/// for all the stage's layers together.
pub(crate) fn read_within(
    path: &Path,
    options: &UsdOptions,
    budget: u64,
    meshes_too: bool,
) -> Result<(Vec<UsdCurves>, Vec<UsdMesh>), UsdError> {
    let stage = open(path, budget)?;
    let read = read_prims(&stage, options, meshes_too);
    arcs::check(arcs::unread_arcs(&stage), options)?;
    read
}

/// Opens the stage at `path` with every layer read through [`CappedResolver`]: regular files
/// only, `budget` bytes for all of them, `.usdz` entries stored and within their declared sizes.
fn open(path: &Path, budget: u64) -> Result<Stage, UsdError> {
    let name = path.to_str().ok_or(UsdError::PathNotUtf8)?;
    Stage::builder()
        .resolver(CappedResolver::new(budget))
        .open(name)
        .map_err(UsdError::Open)
}

/// [`read_with_meshes`] on an open stage. A composition arc that openusd could not follow is an
/// error, or a warning per arc, as [`UsdOptions::missing_arcs`] says (the stage's own resolver
/// read its layers: the budget and refusals of [`read`] apply only where matspline opened it).
pub fn read_stage(
    stage: &Stage,
    options: &UsdOptions,
) -> Result<(Vec<UsdCurves>, Vec<UsdMesh>), UsdError> {
    let read = read_prims(stage, options, true);
    arcs::check(arcs::unread_arcs(stage), options)?;
    read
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
    if let Some(root) = &options.prim {
        prim_path(root)?;
    }
    let within = |p: &str| match options.prim.as_deref() {
        None | Some("/") => true,
        Some(root) => p == root || p.starts_with(&format!("{root}/")),
    };
    let mut paths = Vec::new();
    stage
        .traverse(PrimPredicate::DEFAULT_PROXIES, |p| {
            if within(p.as_str()) {
                paths.push(p.clone())
            }
        })
        .map_err(UsdError::Open)?;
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

/// Checks that `--prim` is an absolute prim path: `/`, or `/` and identifiers (a letter or `_`,
/// then letters, digits and `_`) joined by `/`, with no empty element and no trailing `/`. Any
/// other text would select no prim or, as `//` and the empty path once did, the whole stage.
fn prim_path(path: &str) -> Result<(), UsdError> {
    let bad = |why: &str| {
        Err(UsdError::Prim {
            at: "--prim".into(),
            problem: format!(
                "`{}` is not an absolute prim path such as /World/groom: {why}",
                path.escape_debug()
            ),
        })
    };
    if path == "/" {
        return Ok(());
    }
    let Some(rest) = path.strip_prefix('/') else {
        return bad("it does not start with /");
    };
    for name in rest.split('/') {
        let mut chars = name.chars();
        match chars.next() {
            None => return bad("it has an empty name (`//`, or a trailing `/`)"),
            Some(c) if !(c.is_ascii_alphabetic() || c == '_') => {
                return bad("a name starts with a letter or `_`");
            }
            _ if !chars.all(|c| c.is_ascii_alphanumeric() || c == '_') => {
                return bad("a name holds only letters, digits and `_`");
            }
            _ => {}
        }
    }
    Ok(())
}
