//! Primvars (`widths`, `normals`): their interpolation, the length USD gives each, and the values of one curve.

use super::error::UsdError;
use super::values::{When, kind};
use crate::spline::{Basis, Ends};
use openusd::sdf;
use openusd::usd::Prim;

/// How a primvar's values map to a prim's curves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Interpolation {
    Constant,
    Uniform,
    Varying,
    Vertex,
}

/// A primvar read and checked: its values and interpolation.
pub(super) struct Primvar<T> {
    pub(super) values: Vec<T>,
    pub(super) interpolation: Interpolation,
}

/// The curves' own shape: what every primvar's length is checked against.
pub(super) struct Shape<'a> {
    pub(super) counts: &'a [usize],
    /// `HermiteCurves`: a segment between each two points, so varying data is per point.
    pub(super) hermite: bool,
    pub(super) linear: bool,
    pub(super) basis: Basis,
    pub(super) ends: Ends,
}

impl Shape<'_> {
    /// Pixar's `ComputeVaryingDataSize` for curve `c` of `m` points, or why it has none.
    pub(super) fn varying(&self, m: usize) -> Result<usize, String> {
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
    pub(super) fn expected(&self, interpolation: Interpolation) -> Result<usize, String> {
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
pub(super) fn primvar<T>(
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
pub(super) enum Along<T> {
    /// The same at every knot.
    Constant(T),
    /// One per point.
    Points(Vec<T>),
    /// One per segment end of USD's count (see [`Shape::varying`]).
    Ends(Vec<T>),
}

pub(super) fn along<T: Copy>(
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

pub(super) fn map_along<T: Copy, U>(a: Along<T>, f: impl Fn(T) -> U) -> Along<U> {
    match a {
        Along::Constant(v) => Along::Constant(f(v)),
        Along::Points(v) => Along::Points(v.into_iter().map(&f).collect()),
        Along::Ends(v) => Along::Ends(v.into_iter().map(&f).collect()),
    }
}

/// A scalar or vector value at knot `k` of `m` (constant or per point).
pub(super) fn at_knot<T: Copy>(a: &Along<T>, k: usize) -> Option<T> {
    match a {
        Along::Constant(v) => Some(*v),
        Along::Points(v) => v.get(k).copied(),
        Along::Ends(_) => None,
    }
}
