//! matspline's round-trip record of a prim's curves: custom `matspline:` attributes beside the exact Bézier, written by `Record::of` and read back, checked, by `read`.
//!
//! Other USD readers ignore custom attributes and draw the exact Bézier; matspline, reading a
//! prim that holds the record, takes its curves from it instead, so that a stage it wrote gives
//! back the curves it started from: the same basis, family, knots (`f64`), ends and per-knot
//! conditions. One entry per curve given to the writer (not per USD curve: a basis that is not C0
//! makes several USD curves of one), in order:
//!
//! | attribute | type | per | value |
//! |---|---|---|---|
//! | `matspline:basis` | `uniform string[]` | curve | the basis as `matrix(m00, …, m33, step=N)`, exact |
//! | `matspline:family` | `uniform string[]` | curve | the family's spec as knot files spell it (`tcb(tension=0.5, …)`), or `""` |
//! | `matspline:ends` | `uniform token[]` | curve | `open`, `pinned` or `closed` |
//! | `matspline:knotCounts` | `uniform int[]` | curve | its knots |
//! | `matspline:knots` | `double4[]` | knot | `(x, y, z, width)` |
//! | `matspline:conditionCounts` | `uniform int[]` | curve | 0, or its knot count where its knots carry their own conditions |
//! | `matspline:conditions` | `double[]` | knot with conditions | six each: `i, s, leaving₀, leaving₁, arriving₀, arriving₁` |
//!
//! A prim with none of these is read as any USD reader reads it. A prim with some is checked, and
//! any fault is an error naming the attribute, never a silent fallback: every one present, the
//! types above, one entry per curve, counts that add up (checked arithmetic), numbers finite,
//! specs that parse, conditions that make the recorded basis, and the prim's own exact Bézier
//! (`curveVertexCounts`, `points`, `widths`) exactly what the record makes (so a stage edited by
//! another tool after matspline wrote it is refused rather than read as the stale record: remove
//! the `matspline:` attributes to read the edited Bézier).

use super::error::{UsdError, fault};
use super::values::{When, kind};
use crate::spline::per_knot::KnotConditions;
use crate::spline::{Basis, Curve, Ends, spec};
use glam::DVec4;
use openusd::gf;
use openusd::sdf::Value;
use openusd::usd::Prim;

const BASIS: &str = "matspline:basis";
const FAMILY: &str = "matspline:family";
const ENDS: &str = "matspline:ends";
const KNOT_COUNTS: &str = "matspline:knotCounts";
const KNOTS: &str = "matspline:knots";
const CONDITION_COUNTS: &str = "matspline:conditionCounts";
const CONDITIONS: &str = "matspline:conditions";

/// The record's attributes, in the order they are written.
pub(super) const NAMES: [&str; 7] = [
    BASIS,
    FAMILY,
    ENDS,
    KNOT_COUNTS,
    KNOTS,
    CONDITION_COUNTS,
    CONDITIONS,
];

/// The record of one prim's curves, as written.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Record {
    basis: Vec<String>,
    family: Vec<String>,
    ends: Vec<String>,
    knot_counts: Vec<i32>,
    knots: Vec<gf::Vec4d>,
    condition_counts: Vec<i32>,
    conditions: Vec<f64>,
}

/// One record attribute to write: its name, USD type, value and whether it is `uniform`.
pub(super) type Attribute = (&'static str, &'static str, Value, bool);

fn int(n: usize, at: &str, what: &str) -> Result<i32, UsdError> {
    i32::try_from(n).map_err(|_| UsdError::Prim {
        at: format!("{at}.{what}"),
        problem: format!("{n} is more than USD counts (an int)"),
    })
}

impl Record {
    /// The record of `curves` (prim `at`), each with its family's spec where `families` gives one
    /// (`families` is empty or one per curve; a spec that does not parse is an error).
    pub(super) fn of(
        at: &str,
        curves: &[Curve],
        families: &[Option<String>],
    ) -> Result<Record, UsdError> {
        if !families.is_empty() && families.len() != curves.len() {
            return Err(UsdError::Prim {
                at: format!("{at}.{FAMILY}"),
                problem: format!("{} families for {} curves", families.len(), curves.len()),
            });
        }
        let mut r = Record {
            basis: Vec::with_capacity(curves.len()),
            family: Vec::with_capacity(curves.len()),
            ends: Vec::with_capacity(curves.len()),
            knot_counts: Vec::with_capacity(curves.len()),
            knots: Vec::new(),
            condition_counts: Vec::with_capacity(curves.len()),
            conditions: Vec::new(),
        };
        for (c, curve) in curves.iter().enumerate() {
            let family = families.get(c).cloned().flatten().unwrap_or_default();
            if !family.is_empty() {
                spec::parse_family(&family).map_err(|e| UsdError::Prim {
                    at: format!("{at}.{FAMILY}"),
                    problem: format!("curve {c}: `{family}`: {e}"),
                })?;
            }
            r.basis.push(curve.basis.to_string());
            r.family.push(family);
            r.ends.push(curve.ends.name().to_string());
            r.knot_counts
                .push(int(curve.knots.len(), at, "matspline:knotCounts")?);
            r.knots.extend(curve.knots.iter().map(|k| gf::Vec4d {
                x: k.x,
                y: k.y,
                z: k.z,
                w: k.w,
            }));
            let conditions = curve.conditions.as_deref().unwrap_or(&[]);
            r.condition_counts
                .push(int(conditions.len(), at, CONDITION_COUNTS)?);
            for k in conditions {
                r.conditions.extend([
                    k.i,
                    k.s,
                    k.leaving[0],
                    k.leaving[1],
                    k.arriving[0],
                    k.arriving[1],
                ]);
            }
        }
        Ok(r)
    }

    /// The attributes to write, in [`NAMES`] order.
    pub(super) fn attributes(&self) -> [Attribute; 7] {
        let strings = |v: &[String]| Value::StringVec(v.to_vec());
        [
            (BASIS, "string[]", strings(&self.basis), true),
            (FAMILY, "string[]", strings(&self.family), true),
            (
                ENDS,
                "token[]",
                Value::TokenVec(self.ends.iter().map(|e| e.as_str().into()).collect()),
                true,
            ),
            (
                KNOT_COUNTS,
                "int[]",
                Value::IntVec(self.knot_counts.clone()),
                true,
            ),
            (
                KNOTS,
                "double4[]",
                Value::Vec4dVec(self.knots.clone()),
                false,
            ),
            (
                CONDITION_COUNTS,
                "int[]",
                Value::IntVec(self.condition_counts.clone()),
                true,
            ),
            (
                CONDITIONS,
                "double[]",
                Value::DoubleVec(self.conditions.clone()),
                false,
            ),
        ]
    }
}

/// The curves of a prim's record, in the prim's own space, and each curve's family spec.
pub(super) struct Recorded {
    pub(super) curves: Vec<Curve>,
    pub(super) families: Vec<Option<String>>,
}

/// The record's raw values, each checked for its type.
struct Raw {
    basis: Vec<String>,
    family: Vec<String>,
    ends: Vec<String>,
    knot_counts: Vec<i32>,
    knots: Vec<gf::Vec4d>,
    condition_counts: Vec<i32>,
    conditions: Vec<f64>,
}

/// The prim's record, checked (see the module's documentation): `None` where it has none.
pub(super) fn read(prim: &Prim, at: &str, when: &When) -> Result<Option<Recorded>, UsdError> {
    let mut values = Vec::with_capacity(NAMES.len());
    for name in NAMES {
        let v = when
            .value(&prim.attribute(name))
            .map_err(|e| fault(at, name, format!("{e:#}")))?;
        values.push((name, v));
    }
    if values.iter().all(|(_, v)| v.is_none()) {
        return Ok(None);
    }
    let mut take = values.into_iter().map(|(name, v)| {
        v.ok_or_else(|| {
            fault(
                at,
                name,
                "missing: a prim with matspline's record needs all of its attributes",
            )
        })
        .map(|v| (name, v))
    });
    let mut next = || take.next().expect("one value per name");
    let raw = Raw {
        basis: strings(at, next()?)?,
        family: strings(at, next()?)?,
        ends: strings(at, next()?)?,
        knot_counts: ints(at, next()?)?,
        knots: match next()? {
            (_, Value::Vec4dVec(v)) => v,
            (name, other) => return Err(wrong(at, name, "double4[]", &other)),
        },
        condition_counts: ints(at, next()?)?,
        conditions: match next()? {
            (_, Value::DoubleVec(v)) => v,
            (name, other) => return Err(wrong(at, name, "double[]", &other)),
        },
    };
    raw.curves(at).map(Some)
}

fn wrong(at: &str, name: &str, want: &str, found: &Value) -> UsdError {
    fault(at, name, format!("expected {want}, found {}", kind(found)))
}

fn strings(at: &str, (name, v): (&'static str, Value)) -> Result<Vec<String>, UsdError> {
    match v {
        Value::StringVec(v) => Ok(v),
        Value::TokenVec(v) => Ok(v.iter().map(|t| t.as_str().to_string()).collect()),
        other => Err(wrong(at, name, "string[]", &other)),
    }
}

fn ints(at: &str, (name, v): (&'static str, Value)) -> Result<Vec<i32>, UsdError> {
    match v {
        Value::IntVec(v) => Ok(v),
        other => Err(wrong(at, name, "int[]", &other)),
    }
}

/// Counts as `usize`, each not negative, and their sum (checked).
fn counts(at: &str, name: &str, v: &[i32]) -> Result<(Vec<usize>, usize), UsdError> {
    let mut out = Vec::with_capacity(v.len());
    let mut total = 0usize;
    for (i, &n) in v.iter().enumerate() {
        let n = usize::try_from(n)
            .map_err(|_| fault(at, name, format!("[{i}] is {n}, not a count")))?;
        total = total
            .checked_add(n)
            .ok_or_else(|| fault(at, name, "the counts overflow"))?;
        out.push(n);
    }
    Ok((out, total))
}

impl Raw {
    /// The curves the record makes, every value checked.
    fn curves(self, at: &str) -> Result<Recorded, UsdError> {
        let n = self.knot_counts.len();
        for (name, len) in [
            (BASIS, self.basis.len()),
            (FAMILY, self.family.len()),
            (ENDS, self.ends.len()),
            (CONDITION_COUNTS, self.condition_counts.len()),
        ] {
            if len != n {
                return Err(fault(
                    at,
                    name,
                    format!("{len} entries, {KNOT_COUNTS} has {n} curves"),
                ));
            }
        }
        let (knot_counts, knots) = counts(at, KNOT_COUNTS, &self.knot_counts)?;
        if knots != self.knots.len() {
            return Err(fault(
                at,
                KNOT_COUNTS,
                format!(
                    "the counts add up to {knots} knots, {KNOTS} has {}",
                    self.knots.len()
                ),
            ));
        }
        let (condition_counts, with) = counts(at, CONDITION_COUNTS, &self.condition_counts)?;
        let numbers = with
            .checked_mul(6)
            .ok_or_else(|| fault(at, CONDITION_COUNTS, "the counts overflow"))?;
        if numbers != self.conditions.len() {
            return Err(fault(
                at,
                CONDITIONS,
                format!(
                    "{} numbers, six for each of the {with} knots with conditions is {numbers}",
                    self.conditions.len()
                ),
            ));
        }
        let knots: Vec<DVec4> = self
            .knots
            .iter()
            .map(|k| DVec4::new(k.x, k.y, k.z, k.w))
            .collect();
        if let Some(i) = knots.iter().position(|k| !k.is_finite()) {
            return Err(fault(at, KNOTS, format!("[{i}] is not finite")));
        }
        if let Some(i) = self.conditions.iter().position(|x| !x.is_finite()) {
            return Err(fault(at, CONDITIONS, format!("[{i}] is not finite")));
        }
        let (mut first, mut first_condition) = (0usize, 0usize);
        let mut curves = Vec::with_capacity(n);
        let mut families = Vec::with_capacity(n);
        for c in 0..n {
            let (m, k) = (knot_counts[c], condition_counts[c]);
            if k != 0 && k != m {
                return Err(fault(
                    at,
                    CONDITION_COUNTS,
                    format!("[{c}] is {k}: 0, or one per knot ({m})"),
                ));
            }
            let basis: Basis = self.basis[c]
                .parse()
                .map_err(|e| fault(at, BASIS, format!("[{c}] `{}`: {e}", self.basis[c])))?;
            let family = &self.family[c];
            if !family.is_empty() {
                spec::parse_family(family)
                    .map_err(|e| fault(at, FAMILY, format!("[{c}] `{family}`: {e}")))?;
            }
            let ends: Ends = self.ends[c]
                .parse()
                .map_err(|e| fault(at, ENDS, format!("[{c}]: {e}")))?;
            let own = knots[first..first + m].to_vec();
            first += m;
            let curve = if k == 0 {
                Curve::new(own, basis, ends)
            } else {
                let conditions = self.conditions[6 * first_condition..6 * (first_condition + k)]
                    .chunks_exact(6)
                    .map(|x| KnotConditions {
                        i: x[0],
                        s: x[1],
                        leaving: [x[2], x[3]],
                        arriving: [x[4], x[5]],
                    })
                    .collect();
                first_condition += k;
                let curve = Curve::per_knot(own, conditions, ends)
                    .map_err(|e| fault(at, CONDITIONS, format!("curve {c}: {e}")))?;
                if curve.basis != basis {
                    return Err(fault(
                        at,
                        BASIS,
                        format!("[{c}] is not the end basis its conditions make"),
                    ));
                }
                curve
            };
            curves.push(curve);
            families.push((!family.is_empty()).then(|| family.clone()));
        }
        Ok(Recorded { curves, families })
    }
}
