//! One curve as a file gives it ([`FileCurve`]): its knots and whatever the file says of its basis, ends and per-knot parameters.

use super::error::{Problem, field, refused};
use crate::spline::per_knot::KnotConditions;
use crate::spline::spec::Parsed;
use crate::spline::{Basis, Curve, Ends};
use glam::DVec4;

/// One knot's own parameters as a file gives them: keys of the curve's family and their values.
pub type KnotParams = Vec<(String, f64)>;

/// One curve as a file gives it: the knots and whatever the file says of its basis and ends.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FileCurve {
    /// The knots, `(x, y, z, w)`.
    pub knots: Vec<DVec4>,
    /// The curve's own basis, if the file names one.
    pub basis: Option<Basis>,
    /// The curve's own end mode, if the file names one.
    pub ends: Option<Ends>,
    /// Where the curve is in the file, for messages: `curves[2]` or `line 14`.
    pub origin: String,
    /// The family and values of the curve's own basis, where the file names it by a spec.
    pub family: Option<Parsed>,
    /// Each knot's own parameters, one set per knot, where the file gives them.
    pub params: Option<Vec<KnotParams>>,
    /// Where each knot's parameters are, for messages (`curves[0].params[3]`, `line 7`).
    pub param_origins: Vec<String>,
    /// Each knot's conditions themselves, where the file gives them so (the round-trip record of
    /// a stage matspline wrote): the curve is then [`Curve::per_knot`] of them, `params` unused.
    pub conditions: Option<Vec<KnotConditions>>,
    /// The USD prim the curve comes from (`/World/groom`), where it comes from a stage: what a
    /// USD output names its prims after (`origin` is for messages only).
    pub prim: Option<String>,
    /// The curve's colour, where the file gives one (a knot file's `color`, a USD stage's
    /// `displayColor` and `displayOpacity`).
    pub colour: Option<super::colour::Colour>,
}

impl FileCurve {
    /// The curve: its own basis and ends, or `default` (a parsed spec) and `ends`. Where its knots
    /// carry parameters, each knot's conditions are the family's (the curve's own, else
    /// `default`'s) with that knot's keys set, and a key the family does not have, a value that
    /// is not finite or a family that cannot vary per knot is an error naming the knot. The
    /// curve is not yet checked for segments ([`Curve::segment_count`]).
    pub fn into_curve(self, default: Option<&Parsed>, ends: Ends) -> Result<Curve, Problem> {
        let ends = self.ends.unwrap_or(ends);
        if let Some(conditions) = self.conditions {
            return Curve::per_knot(self.knots, conditions, ends)
                .map_err(|e| refused(&self.origin, e));
        }
        let family = self
            .family
            .as_ref()
            .or(if self.basis.is_some() { None } else { default });
        let Some(params) = self.params else {
            let basis = match (self.basis, default) {
                (Some(b), _) => b,
                (None, Some(d)) => d.basis().map_err(|e| refused(&self.origin, e))?,
                (None, None) => {
                    return Err(field(
                        &self.origin,
                        "names no basis and no default basis is given",
                    ));
                }
            };
            return Ok(Curve::new(self.knots, basis, ends));
        };
        let values = match family {
            Some(Parsed::Family(f)) => f,
            Some(Parsed::Matrix(_)) => {
                return Err(field(
                    &self.origin,
                    "its knots carry parameters, but a `matrix(…)` basis has none to vary",
                ));
            }
            None => {
                return Err(field(
                    &self.origin,
                    "its knots carry parameters, but no family names them: give it a basis such as `tcb` or `cardinal(c=0.5)`",
                ));
            }
        };
        let conditions = params
            .iter()
            .enumerate()
            .map(|(k, knot)| {
                let at = || {
                    self.param_origins
                        .get(k)
                        .cloned()
                        .unwrap_or_else(|| format!("{}, knot {k}", self.origin))
                };
                knot.iter()
                    .try_fold(values.clone(), |v, (key, x)| v.with(key, *x))
                    .and_then(|v| v.conditions())
                    .map_err(|e| refused(at(), e))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Curve::per_knot(self.knots, conditions, ends).map_err(|e| refused(&self.origin, e))
    }
}

/// `(x, y)`, `(x, y, z)` or `(x, y, z, w)` as a knot.
pub(crate) fn point(xs: &[f64]) -> Result<DVec4, String> {
    match *xs {
        [x, y] => Ok(DVec4::new(x, y, 0.0, 1.0)),
        [x, y, z] => Ok(DVec4::new(x, y, z, 1.0)),
        [x, y, z, w] => Ok(DVec4::new(x, y, z, w)),
        _ => Err(format!(
            "a point has 2, 3 or 4 numbers (x, y[, z[, w]]), found {}",
            xs.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_has_two_to_four_numbers() {
        assert_eq!(point(&[1.0, 2.0]), Ok(DVec4::new(1.0, 2.0, 0.0, 1.0)));
        assert_eq!(
            point(&[1.0, 2.0, 3.0, 4.0]),
            Ok(DVec4::new(1.0, 2.0, 3.0, 4.0))
        );
        assert!(point(&[1.0]).is_err());
        assert!(point(&[1.0; 5]).is_err());
    }

    #[test]
    fn a_refused_parameter_keeps_its_type_and_its_message() {
        let curve = FileCurve {
            knots: vec![DVec4::ZERO; 4],
            origin: "curves[0]".into(),
            params: Some(vec![vec![("tension".to_string(), 0.5)]; 4]),
            param_origins: (0..4).map(|k| format!("curves[0].params[{k}]")).collect(),
            ..FileCurve::default()
        };
        // Cardinal splines have `c`, not `tension`.
        let cardinal = crate::spline::spec::parse_family("cardinal").unwrap();
        let e = curve.into_curve(Some(&cardinal), Ends::Open).unwrap_err();
        let Problem::Spline { at, source } = &e else {
            panic!("{e:?}");
        };
        assert_eq!(at, "curves[0].params[0]");
        assert!(
            matches!(source, crate::spline::Error::Spec(_)),
            "{source:?}"
        );
        assert_eq!(e.to_string(), format!("curves[0].params[0]: {source}"));
        assert!(e.to_string().contains("no parameter `tension`"), "{e}");
    }
}
