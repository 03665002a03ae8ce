//! Colour out: an exact Bézier prim's `primvars:displayColor` and `primvars:displayOpacity` from its curves' colours, `constant`, `uniform` or `vertex`.
//!
//! One colour for every curve is `constant`; one per curve, `uniform` (a curve that
//! [`bezier_prim`](super::bezier_prim) splits where its basis is not C0 gives each of its USD curves
//! its colour); a colour per knot makes every curve's colour a curve of its shape
//! ([`Colour::curve_like`]) converted to its exact Bézier form like the points and widths, so
//! `vertex` data on the Bézier prim is exactly the colour the knots interpolate (its control
//! values may leave `[0, 1]` where the family overshoots; readers clamp for display). A curve
//! without a colour among coloured ones is [`NO_COLOUR`]. `displayOpacity` is written where any
//! opacity is not 1 (USD's reading of an unauthored opacity).

use super::{PrimOut, f3};
use crate::formats::usd::UsdError;
use crate::formats::{Colour, NO_COLOUR};
use crate::spline::{Curve, bezier};
use glam::DVec4;
use openusd::gf;
use openusd::sdf::Value;

/// The colour primvars of one prim, as written.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ColoursOut {
    interpolation: &'static str,
    rgb: Vec<gf::Vec3f>,
    opacity: Option<Vec<f32>>,
}

const COLOUR: &str = "primvars:displayColor";
const OPACITY: &str = "primvars:displayOpacity";

impl ColoursOut {
    /// The properties it adds to the prim.
    pub(super) fn properties(&self) -> Vec<&'static str> {
        match self.opacity {
            Some(_) => vec![COLOUR, OPACITY],
            None => vec![COLOUR],
        }
    }

    /// Each attribute: name, type, value and interpolation.
    pub(super) fn attributes(&self) -> Vec<(&'static str, &'static str, Value, &'static str)> {
        let mut out = vec![(
            COLOUR,
            "color3f[]",
            Value::Vec3fVec(self.rgb.clone()),
            self.interpolation,
        )];
        if let Some(o) = &self.opacity {
            out.push((
                OPACITY,
                "float[]",
                Value::FloatVec(o.clone()),
                self.interpolation,
            ));
        }
        out
    }
}

impl PrimOut {
    /// The prim [`bezier_prim`](super::bezier_prim) made of `curves`, with their colours
    /// (`colours[i]` is curve `i`'s, `None` for none) as `primvars:displayColor` and, where
    /// any opacity is not 1, `primvars:displayOpacity` (see the module's documentation). Without
    /// any colour, the prim as it is. Errors name the curve whose colour does not fit it.
    pub fn with_colours(
        mut self,
        curves: &[Curve],
        colours: &[Option<Colour>],
    ) -> Result<PrimOut, UsdError> {
        if colours.iter().all(Option::is_none) {
            return Ok(self);
        }
        let at = |what: &str| format!("/World/{}.{what}", self.name);
        let fail = |curve: usize, problem: String| UsdError::Prim {
            at: at(COLOUR),
            problem: format!("curve {curve}: {problem}"),
        };
        if colours.len() != curves.len() {
            return Err(UsdError::Prim {
                at: at(COLOUR),
                problem: format!("{} colours for {} curves", colours.len(), curves.len()),
            });
        }
        let per_knot = colours.iter().any(|c| matches!(c, Some(Colour::Knots(_))));
        let mut values: Vec<DVec4> = Vec::new();
        for (i, (c, colour)) in curves.iter().zip(colours).enumerate() {
            let colour = colour.clone().unwrap_or(Colour::Curve(NO_COLOUR));
            let segments = bezier::curve_to_beziers(c).map_err(|e| fail(i, e.to_string()))?;
            let runs: Vec<usize> = bezier::c0_runs(&segments).iter().map(|r| r.len()).collect();
            match (&colour, per_knot) {
                (Colour::Curve(rgba), false) => values.extend(runs.iter().map(|_| *rgba)),
                _ => {
                    let cc = colour
                        .curve_like(c)
                        .ok_or_else(|| fail(i, "not one colour per knot".into()))?;
                    let cs = bezier::curve_to_beziers(&cc).map_err(|e| fail(i, e.to_string()))?;
                    let mut first = 0;
                    for n in runs {
                        let run = cs
                            .get(first..first + n)
                            .ok_or_else(|| fail(i, "its colour has other segments".into()))?;
                        values.extend(bezier::join(run));
                        first += n;
                    }
                }
            }
        }
        let expected = if per_knot {
            self.points.len()
        } else {
            self.counts.len()
        };
        if values.len() != expected {
            return Err(UsdError::Prim {
                at: at(COLOUR),
                problem: format!(
                    "{} colours for a prim that needs {expected}: not the prim of these curves",
                    values.len()
                ),
            });
        }
        if let Some(k) = values.iter().position(|v| !v.as_vec4().is_finite()) {
            return Err(UsdError::Prim {
                at: at(COLOUR),
                problem: format!("[{k}] is not a finite f32"),
            });
        }
        let constant = !per_knot && values.windows(2).all(|w| w[0] == w[1]);
        if constant {
            values.truncate(1);
        }
        let interpolation = match (per_knot, constant) {
            (true, _) => "vertex",
            (false, true) => "constant",
            (false, false) => "uniform",
        };
        let opacity = values
            .iter()
            .any(|v| v.w != 1.0)
            .then(|| values.iter().map(|v| v.w as f32).collect());
        self.colours = Some(ColoursOut {
            interpolation,
            rgb: values.iter().map(|v| f3(v.truncate())).collect(),
            opacity,
        });
        Ok(self)
    }
}
