//! Reading USD values: an attribute at the time asked for ([`When`]), tokens, numbers and vectors of any precision, and a prim's local-to-world transform.

use glam::{DMat4, DVec3};
use openusd::schemas::geom::{Imageable, Xformable};
use openusd::sdf;
use openusd::usd::{self, Prim, SchemaBase, SchemaKind, TimeCode};

/// Any prim, seen as transformable: its `xformOp`s (identity where it has none).
pub(super) struct Any(pub(super) Prim);

impl SchemaBase for Any {
    const KIND: SchemaKind = SchemaKind::ConcreteTyped;
    fn prim(&self) -> &Prim {
        &self.0
    }
}
impl Imageable for Any {}
impl Xformable for Any {}

/// When values are read.
pub(super) struct When {
    /// [`crate::formats::UsdOptions::time`].
    pub(super) time: Option<f64>,
    /// The stage's start time code.
    pub(super) start: f64,
}

impl When {
    /// The attribute's value: at the time, or its default, or (only time samples) at the start.
    pub(super) fn value(&self, attr: &usd::Attribute) -> anyhow::Result<Option<sdf::Value>> {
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
    pub(super) fn transforms(&self) -> f64 {
        self.time.unwrap_or(self.start)
    }
}

/// The prim's local-to-world transform (column vectors), from its own ops and its ancestors'.
pub(super) fn local_to_world(prim: &Prim, time: f64) -> anyhow::Result<DMat4> {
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
pub(super) fn token(
    prim: &Prim,
    name: &str,
    fallback: &str,
    when: &When,
) -> anyhow::Result<String> {
    Ok(match when.value(&prim.attribute(name))? {
        Some(sdf::Value::Token(t)) => t.as_str().to_string(),
        Some(sdf::Value::String(s)) => s,
        Some(other) => anyhow::bail!("expected a token, found {}", kind(&other)),
        None => fallback.to_string(),
    })
}

pub(super) fn kind(v: &sdf::Value) -> String {
    let s = format!("{v:?}");
    s.split(['(', ' ', '{'])
        .next()
        .unwrap_or("a value")
        .to_string()
}

/// Three-component vectors of any precision.
pub(super) fn vectors(v: sdf::Value) -> anyhow::Result<Vec<DVec3>> {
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
pub(super) fn numbers(v: sdf::Value) -> anyhow::Result<Vec<f64>> {
    Ok(match v {
        sdf::Value::FloatVec(v) => v.iter().map(|&x| x as f64).collect(),
        sdf::Value::DoubleVec(v) => v,
        sdf::Value::HalfVec(v) => v.iter().map(|x| x.to_f64()).collect(),
        sdf::Value::Float(x) => vec![x as f64],
        sdf::Value::Double(x) => vec![x],
        other => anyhow::bail!("expected numbers, found {}", kind(&other)),
    })
}
