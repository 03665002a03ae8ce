//! One `Mesh` prim read as triangles in world space (each polygon a fan from its first vertex), checked.

use super::curves::UsdMesh;
use super::error::UsdError;
use super::values::{When, kind, local_to_world, vectors};
use glam::DVec3;
use openusd::sdf;
use openusd::usd::Prim;

/// Reads one `Mesh` prim: `points`, `faceVertexCounts` and `faceVertexIndices`, checked, in world
/// space.
pub(super) fn read_mesh(prim: &Prim, at: &str, when: &When) -> Result<UsdMesh, UsdError> {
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
    in_f32(&points).map_err(|problem| fail("points", problem))?;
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
    let points: Vec<DVec3> = points
        .into_iter()
        .map(|p| world.transform_point3(p))
        .collect();
    in_f32(&points).map_err(|problem| fail("points", format!("in world space, {problem}")))?;
    Ok(UsdMesh {
        path: at.to_string(),
        points,
        triangles,
    })
}

/// Every point finite and within `f32`'s range, as the GPU draws it (a `point3d` or `double3`
/// array may hold more); else which is not.
fn in_f32(points: &[DVec3]) -> Result<(), String> {
    for (i, p) in points.iter().enumerate() {
        if !p.is_finite() {
            return Err(format!("[{i}] is not finite"));
        }
        if p.abs().max_element() > f32::MAX as f64 {
            return Err(format!(
                "[{i}] is ({}, {}, {}), beyond the range of f32 (±{:e})",
                p.x,
                p.y,
                p.z,
                f32::MAX
            ));
        }
    }
    Ok(())
}
