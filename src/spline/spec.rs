//! Basis specification strings, `name` or `name(key=value, …)`, parsed into a [`Basis`].
//!
//! The names, keys and defaults are those of `docs/conventions.md`; every parameter has a default that gives the
//! family's best-known member, so `cardinal` is Catmull-Rom and `beta` the B-spline.
//!
//! ```
//! use matspline::spline::spec::{self, Parsed, SpecError};
//! use matspline::Basis;
//!
//! assert_eq!(spec::parse("cardinal")?, Basis::catmull_rom());
//! assert_eq!(spec::parse("beta(b1=1, b2=0)")?.step(), 1);
//! // A family and its values, to vary per knot: each knot's keys over the spec's.
//! let Parsed::Family(tcb) = spec::parse_family("tcb(bias=0.5)")? else { unreachable!() };
//! let knot = tcb.with("tension", 0.25)?.conditions()?;
//! assert!(knot.is_finite());
//! // Errors say what was expected, and where.
//! assert!(matches!(spec::parse("cardinal(c=)"), Err(SpecError::Syntax { .. })));
//! assert!(matches!(spec::parse("nurbs"), Err(SpecError::UnknownName { .. })));
//! # Ok::<(), SpecError>(())
//! ```

use super::analysis;
use super::basis::{Basis, BasisError, MSplineParams};
use super::conditions::KnotConditions;
use std::str::FromStr;

/// Why a specification string is not a basis.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpecError {
    /// Nothing but white space.
    #[error("empty basis specification (try `bspline` or `cardinal(c=0.5)`)")]
    Empty,
    /// The text does not have the form `name(key=value, …)`.
    #[error("bad basis specification `{spec}`: expected {expected} at column {column}")]
    Syntax {
        /// The whole specification.
        spec: String,
        /// 1-based column of the fault.
        column: usize,
        /// What would have been valid there.
        expected: &'static str,
    },
    /// A family name that is not in the table.
    #[error("unknown basis `{name}`; known bases: {}", NAMES.join(", "))]
    UnknownName {
        /// The name as given.
        name: String,
    },
    /// A key the family does not take.
    #[error("`{family}` has no parameter `{key}`; it takes {}", allowed(family))]
    UnknownKey {
        /// The family.
        family: &'static str,
        /// The key as given.
        key: String,
    },
    /// A key given twice.
    #[error("`{family}`: parameter `{key}` is given twice")]
    RepeatedKey {
        /// The family.
        family: &'static str,
        /// The repeated key.
        key: String,
    },
    /// A value without `key=` for a family whose parameters are named.
    #[error(
        "`{family}`: `{value}` needs a parameter name, as in `{family}({})`",
        example(family)
    )]
    Unnamed {
        /// The family.
        family: &'static str,
        /// The value as given.
        value: String,
    },
    /// A value that does not parse as a number.
    #[error("`{what}` = `{value}` is not a number")]
    NotANumber {
        /// The key, or the position of a matrix entry.
        what: String,
        /// The value as given.
        value: String,
    },
    /// A value that parses but is NaN or infinite.
    #[error("`{what}` = `{value}` is not a finite number")]
    NotFinite {
        /// The key, or the position of a matrix entry.
        what: String,
        /// The value as given.
        value: String,
    },
    /// `matrix(…)` without exactly 16 entries.
    #[error(
        "`matrix` takes 16 numbers, row-major (rows for t³ t² t 1), then optionally `step=N`; found {found} numbers"
    )]
    MatrixEntries {
        /// How many numbers were given.
        found: usize,
    },
    /// The parameters are valid numbers, but the family is undefined there.
    #[error("`{family}`: {source}")]
    Undefined {
        /// The family.
        family: &'static str,
        /// Why.
        source: BasisError,
    },
    /// Per-knot parameters for a family whose segments are not fixed by conditions at their
    /// inner knots (one that is not an M-spline, nor Kochanek–Bartels).
    #[error(
        "`{family}` cannot vary per knot: {why} (per-knot parameters are for the M-spline families and kochanek-bartels)"
    )]
    NotPerKnot {
        /// The family.
        family: String,
        /// Why.
        why: String,
    },
}

struct Family {
    name: &'static str,
    keys: &'static [(&'static str, f64)],
    build: fn(&[f64]) -> Result<Basis, BasisError>,
}

const FAMILIES: &[Family] = &[
    Family {
        name: "bspline",
        keys: &[],
        build: |_| Ok(Basis::bspline()),
    },
    Family {
        name: "beta",
        keys: &[("b1", 1.0), ("b2", 0.0)],
        build: |p| Basis::beta(p[0], p[1]),
    },
    Family {
        name: "beta-gamma",
        keys: &[("g1", -0.5), ("g2", 1.0)],
        build: |p| Basis::beta_gamma(p[0], p[1]),
    },
    Family {
        name: "tense-bspline",
        keys: &[("g2", 1.0)],
        build: |p| Basis::tense_bspline(p[0]),
    },
    Family {
        name: "cardinal",
        keys: &[("c", 0.5)],
        build: |p| Basis::cardinal(p[0]),
    },
    Family {
        name: "catmull-rom",
        keys: &[],
        build: |_| Ok(Basis::catmull_rom()),
    },
    Family {
        name: "ease",
        keys: &[],
        build: |_| Ok(Basis::ease()),
    },
    Family {
        name: "skew-left",
        keys: &[],
        build: |_| Ok(Basis::skew_left()),
    },
    Family {
        name: "skew-right",
        keys: &[],
        build: |_| Ok(Basis::skew_right()),
    },
    Family {
        name: "left",
        keys: &[],
        build: |_| Ok(Basis::left()),
    },
    Family {
        name: "right",
        keys: &[],
        build: |_| Ok(Basis::right()),
    },
    Family {
        name: "tspline",
        keys: &[("t1", 0.5), ("t2", 1.0)],
        build: |p| Basis::tspline(p[0], p[1]),
    },
    Family {
        name: "dspline",
        keys: &[("d1", 0.5), ("d2", 1.0)],
        build: |p| Basis::dspline(p[0], p[1]),
    },
    Family {
        name: "mspline",
        keys: &[("i", 0.0), ("s", 0.5), ("g", 0.5), ("t", 2.0), ("d", 0.5)],
        build: |p| {
            Basis::mspline(MSplineParams {
                i: p[0],
                s: p[1],
                g: p[2],
                t: p[3],
                d: p[4],
            })
        },
    },
    Family {
        name: "kochanek-bartels",
        keys: &[("tension", 0.0), ("continuity", 0.0), ("bias", 0.0)],
        build: |p| Basis::kochanek_bartels(p[0], p[1], p[2]),
    },
    Family {
        name: "bezier",
        keys: &[],
        build: |_| Ok(Basis::bezier()),
    },
];

/// Other names for families: `tcb` is Kochanek–Bartels, as animation packages call its keys.
const ALIASES: &[(&str, &str)] = &[("tcb", "kochanek-bartels")];

/// Every basis name the parser knows, in the order of `docs/conventions.md`.
pub const NAMES: &[&str] = &[
    "bspline",
    "beta",
    "beta-gamma",
    "tense-bspline",
    "cardinal",
    "catmull-rom",
    "ease",
    "skew-left",
    "skew-right",
    "left",
    "right",
    "tspline",
    "dspline",
    "mspline",
    "kochanek-bartels",
    "bezier",
    "matrix",
];

fn family(name: &str) -> Option<&'static Family> {
    let name = ALIASES
        .iter()
        .find(|(alias, _)| *alias == name)
        .map_or(name, |(_, real)| real);
    FAMILIES.iter().find(|f| f.name == name)
}

fn allowed(name: &str) -> String {
    match family(name) {
        Some(f) if !f.keys.is_empty() => f
            .keys
            .iter()
            .map(|(k, _)| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", "),
        Some(_) => "no parameters".into(),
        None => "16 numbers and an optional `step`".into(),
    }
}

fn example(name: &str) -> String {
    match family(name) {
        Some(f) => f
            .keys
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(", "),
        None => String::new(),
    }
}

/// One `key=value` or bare `value` inside the parentheses, with the value still as text.
struct Arg<'a> {
    key: Option<&'a str>,
    value: &'a str,
}

/// Splits `name(args)` into the name and its arguments, checking only the punctuation.
fn split(spec: &str) -> Result<(&str, Vec<Arg<'_>>), SpecError> {
    let syntax = |at: usize, expected| SpecError::Syntax {
        spec: spec.to_string(),
        column: at + 1,
        expected,
    };
    let name_end = spec
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == '_'))
        .unwrap_or(spec.len());
    let name = &spec[..name_end];
    if name.is_empty() {
        return Err(syntax(0, "a basis name"));
    }
    let rest = spec[name_end..].trim_start();
    let open = spec.len() - rest.len();
    if rest.is_empty() {
        return Ok((name, Vec::new()));
    }
    if !rest.starts_with('(') {
        return Err(syntax(open, "`(` or the end"));
    }
    let Some(close) = rest.rfind(')') else {
        return Err(syntax(spec.len(), "`)`"));
    };
    if !rest[close + 1..].trim().is_empty() {
        return Err(syntax(open + close + 1, "the end after `)`"));
    }
    let inner = &rest[1..close];
    let mut args = Vec::new();
    if inner.trim().is_empty() {
        return Ok((name, args));
    }
    let mut at = open + 1;
    for piece in inner.split(',') {
        let arg = match piece.split_once('=') {
            Some((k, v)) => {
                let k = k.trim();
                if k.is_empty() || !k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                    return Err(syntax(at, "a parameter name before `=`"));
                }
                Arg {
                    key: Some(k),
                    value: v.trim(),
                }
            }
            None => Arg {
                key: None,
                value: piece.trim(),
            },
        };
        if arg.value.is_empty() {
            return Err(syntax(at + piece.len(), "a number"));
        }
        if arg.value.contains(['(', ')']) {
            return Err(syntax(at, "a number, not parentheses"));
        }
        args.push(arg);
        at += piece.len() + 1;
    }
    Ok((name, args))
}

fn number(what: &str, value: &str) -> Result<f64, SpecError> {
    let x: f64 = value.parse().map_err(|_| SpecError::NotANumber {
        what: what.into(),
        value: value.into(),
    })?;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SpecError::NotFinite {
            what: what.into(),
            value: value.into(),
        })
    }
}

fn parse_matrix(args: &[Arg<'_>]) -> Result<Basis, SpecError> {
    let mut entries = Vec::with_capacity(16);
    let mut step = 1.0;
    for (n, arg) in args.iter().enumerate() {
        match arg.key {
            None => entries.push(number(&format!("m{}{}", n / 4, n % 4), arg.value)?),
            Some("step") if n + 1 == args.len() => step = number("step", arg.value)?,
            Some("step") => {
                return Err(SpecError::Syntax {
                    spec: String::from("matrix(…)"),
                    column: 0,
                    expected: "`step=N` only after the 16 numbers",
                });
            }
            Some(k) => {
                return Err(SpecError::UnknownKey {
                    family: "matrix",
                    key: k.into(),
                });
            }
        }
    }
    if entries.len() != 16 {
        return Err(SpecError::MatrixEntries {
            found: entries.len(),
        });
    }
    let undefined = |source| SpecError::Undefined {
        family: "matrix",
        source,
    };
    if step.fract() != 0.0 || !(1.0..=4.0).contains(&step) {
        return Err(undefined(BasisError::Step(step)));
    }
    let mut m = [[0.0; 4]; 4];
    for (n, x) in entries.into_iter().enumerate() {
        m[n / 4][n % 4] = x;
    }
    Basis::from_matrix(m, step as usize).map_err(undefined)
}

/// Parses a specification string such as `tspline(t1=0.25, t2=0.5)` into its basis.
pub fn parse(spec: &str) -> Result<Basis, SpecError> {
    parse_family(spec)?.basis()
}

/// A specification string parsed but not yet built: a family with its parameter values, or an
/// arbitrary matrix.
#[derive(Clone, Debug, PartialEq)]
pub enum Parsed {
    /// A named family.
    Family(FamilyValues),
    /// `matrix(…)`.
    Matrix(Basis),
}

impl Parsed {
    /// The basis: the family's at its values, or the matrix.
    pub fn basis(&self) -> Result<Basis, SpecError> {
        match self {
            Parsed::Family(f) => f.basis(),
            Parsed::Matrix(b) => Ok(*b),
        }
    }

    /// The spec string that parses back to these exact values: `name(key=value, …)` with every
    /// key (each value printed to round-trip), or the matrix as `matrix(…, step=N)`.
    pub fn to_spec(&self) -> String {
        match self {
            Parsed::Matrix(b) => b.to_string(),
            Parsed::Family(f) if f.values.is_empty() => f.name().to_string(),
            Parsed::Family(f) => {
                let keys: Vec<String> = f.values().map(|(k, v)| format!("{k}={v:?}")).collect();
                format!("{}({})", f.name(), keys.join(", "))
            }
        }
    }
}

/// A family of the table with one value for each of its parameters: what a per-knot parameter
/// set starts from and overrides ([`FamilyValues::with`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FamilyValues {
    family: &'static Family,
    values: Vec<f64>,
}

impl std::fmt::Debug for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

impl PartialEq for Family {
    fn eq(&self, other: &Family) -> bool {
        self.name == other.name
    }
}

impl FamilyValues {
    /// The family's name (an alias is given its family's).
    pub fn name(&self) -> &'static str {
        self.family.name
    }

    /// The parameters and their values, in the family's order.
    pub fn values(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.family
            .keys
            .iter()
            .zip(&self.values)
            .map(|(&(k, _), &v)| (k, v))
    }

    /// The basis of these values.
    pub fn basis(&self) -> Result<Basis, SpecError> {
        (self.family.build)(&self.values).map_err(|source| SpecError::Undefined {
            family: self.family.name,
            source,
        })
    }

    /// The same family with `key` set to `value`: an error where the family has no such key or
    /// the value is not finite.
    pub fn with(&self, key: &str, value: f64) -> Result<FamilyValues, SpecError> {
        let Some(slot) = self.family.keys.iter().position(|&(k, _)| k == key) else {
            return Err(SpecError::UnknownKey {
                family: self.family.name,
                key: key.into(),
            });
        };
        if !value.is_finite() {
            return Err(SpecError::NotFinite {
                what: key.into(),
                value: value.to_string(),
            });
        }
        let mut out = self.clone();
        out.values[slot] = value;
        Ok(out)
    }

    /// These values as one knot's conditions ([`crate::spline::per_knot`]), through the memo's
    /// substitutions into equation (7) for its M-spline families:
    ///
    /// | family | `i` | `s` | `g` | `t` | `d` |
    /// |---|---|---|---|---|---|
    /// | `cardinal(c)` | 0 | ½ | ½ | `4c` | ½ |
    /// | `tspline(t1, t2)` | 0 | ½ | `1 − t1` | `2·t2` | ½ |
    /// | `dspline(d1, d2)` | 0 | ½ | ½ | `2·d2` | `d1` |
    /// | `tense-bspline(g2)` | `g2/3` | ½ | ½ | `2·g2` | ½ |
    /// | `mspline(i, s, g, t, d)` | `i` | `s` | `g` | `t` | `d` |
    ///
    /// `kochanek-bartels` gives its key's conditions
    /// ([`KnotConditions::kochanek_bartels`]); any other family that is an M-spline (the
    /// Beta-splines, the parameterless ones) the parameters that `matrix --as-m` finds for its
    /// matrix ([`analysis::m_spline`]). A family that is neither (`bezier`) is an error.
    pub fn conditions(&self) -> Result<KnotConditions, SpecError> {
        let v = &self.values;
        let m = |i, s, g, t, d| KnotConditions::mspline(MSplineParams { i, s, g, t, d });
        Ok(match self.family.name {
            "cardinal" => m(0.0, 0.5, 0.5, 4.0 * v[0], 0.5),
            "tspline" => m(0.0, 0.5, 1.0 - v[0], 2.0 * v[1], 0.5),
            "dspline" => m(0.0, 0.5, 0.5, 2.0 * v[1], v[0]),
            "tense-bspline" => m(v[0] / 3.0, 0.5, 0.5, 2.0 * v[0], 0.5),
            "mspline" => m(v[0], v[1], v[2], v[3], v[4]),
            "kochanek-bartels" => KnotConditions::kochanek_bartels(v[0], v[1], v[2]),
            _ => {
                let p =
                    analysis::m_spline(&self.basis()?).map_err(|why| SpecError::NotPerKnot {
                        family: self.family.name.into(),
                        why: why.to_string(),
                    })?;
                KnotConditions::mspline(p)
            }
        })
    }
}

/// Parses a specification string into its family and values, or its matrix ([`Parsed`]); an
/// error where the name, a key or a value is wrong (the basis itself is not built, so a pole of
/// the family is not found here but by [`FamilyValues::basis`]).
pub fn parse_family(spec: &str) -> Result<Parsed, SpecError> {
    let spec = spec.trim();
    if spec.is_empty() {
        return Err(SpecError::Empty);
    }
    let (name, args) = split(spec)?;
    if name == "matrix" {
        return parse_matrix(&args).map(Parsed::Matrix);
    }
    let Some(fam) = family(name) else {
        return Err(SpecError::UnknownName { name: name.into() });
    };
    let mut values: Vec<f64> = fam.keys.iter().map(|&(_, v)| v).collect();
    let mut seen = vec![false; fam.keys.len()];
    for arg in &args {
        let Some(key) = arg.key else {
            return Err(SpecError::Unnamed {
                family: fam.name,
                value: arg.value.into(),
            });
        };
        let Some(slot) = fam.keys.iter().position(|&(k, _)| k == key) else {
            return Err(SpecError::UnknownKey {
                family: fam.name,
                key: key.into(),
            });
        };
        if std::mem::replace(&mut seen[slot], true) {
            return Err(SpecError::RepeatedKey {
                family: fam.name,
                key: key.into(),
            });
        }
        values[slot] = number(key, arg.value)?;
    }
    Ok(Parsed::Family(FamilyValues {
        family: fam,
        values,
    }))
}

impl FromStr for Basis {
    type Err = SpecError;

    /// Parses a specification string; see [`parse`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse(s)
    }
}

impl MSplineParams {
    /// The parameters as an `mspline(…)` specification string that parses back to the same basis.
    pub fn to_spec(&self) -> String {
        format!(
            "mspline(i={:?}, s={:?}, g={:?}, t={:?}, d={:?})",
            self.i, self.s, self.g, self.t, self.d
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_table_agree() {
        for f in FAMILIES {
            assert!(NAMES.contains(&f.name), "{}", f.name);
        }
        assert_eq!(NAMES.len(), FAMILIES.len() + 1); // + matrix
    }

    #[test]
    fn defaults_give_the_best_known_member() {
        let cr = Basis::catmull_rom();
        for s in [
            "catmull-rom",
            "cardinal",
            "tspline",
            "dspline",
            "mspline",
            " cardinal ( c = 0.5 ) ",
        ] {
            assert_eq!(parse(s).unwrap(), cr, "{s}");
        }
        let b = Basis::bspline();
        for s in ["bspline", "beta", "tense-bspline()", "beta(b1=1, b2=0)"] {
            assert_eq!(parse(s).unwrap(), b, "{s}");
        }
        let bg = parse("beta-gamma").unwrap().matrix();
        for (x, y) in bg.iter().flatten().zip(b.matrix().iter().flatten()) {
            assert!((x - y).abs() < 1e-15);
        }
    }

    #[test]
    fn every_error_says_which() {
        use SpecError::*;
        assert!(matches!(parse("  "), Err(Empty)));
        assert!(matches!(parse("nurbs"), Err(UnknownName { .. })));
        assert!(matches!(parse("cardinal(k=1)"), Err(UnknownKey { .. })));
        assert!(matches!(
            parse("cardinal(c=1, c=2)"),
            Err(RepeatedKey { .. })
        ));
        assert!(matches!(parse("cardinal(c=abc)"), Err(NotANumber { .. })));
        assert!(matches!(parse("cardinal(c=inf)"), Err(NotFinite { .. })));
        assert!(matches!(parse("cardinal(c=NaN)"), Err(NotFinite { .. })));
        assert!(matches!(parse("cardinal(0.3)"), Err(Unnamed { .. })));
        assert!(matches!(parse("cardinal(c=1"), Err(Syntax { .. })));
        assert!(matches!(parse("cardinal c=1"), Err(Syntax { .. })));
        assert!(matches!(parse("cardinal(c=)"), Err(Syntax { .. })));
        assert!(matches!(parse("beta-gamma(g1=-1)"), Err(Undefined { .. })));
        assert!(matches!(parse("beta(b1=1, b2=-12)"), Err(Undefined { .. })));
        assert!(matches!(
            parse("matrix(1, 2, 3)"),
            Err(MatrixEntries { found: 3 })
        ));
        let m16 = "1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1";
        assert!(matches!(
            parse(&format!("matrix({m16}, step=5)")),
            Err(Undefined { .. })
        ));
        assert!(matches!(
            parse(&format!("matrix({m16}, step=1.5)")),
            Err(Undefined { .. })
        ));
        assert!(matches!(
            parse(&format!("matrix({m16}, scale=1)")),
            Err(UnknownKey { .. })
        ));
        assert_eq!(parse(&format!("matrix({m16}, step=2)")).unwrap().step(), 2);
        let msg = parse("beta(b1=1, b2=-12)").unwrap_err().to_string();
        assert!(msg.contains("normaliser"), "{msg}");
    }

    /// Each family's per-knot conditions, the same at every knot, give exactly the family's own
    /// matrix: the memo's substitutions (and KB's tangents) are right for every family that can
    /// vary per knot, and those that cannot say so.
    #[test]
    fn per_knot_conditions_are_the_familys_matrix() {
        use crate::spline::conditions::segment_basis;
        for spec in [
            "cardinal(c=0.3)",
            "cardinal(c=-0.7)",
            "catmull-rom",
            "tspline(t1=0.3, t2=0.7)",
            "dspline(d1=0.2, d2=1.4)",
            "tense-bspline(g2=0.4)",
            "tense-bspline(g2=1)",
            "bspline",
            "mspline(i=0.2, s=0.3, g=0.4, t=1.5, d=0.7)",
            "kochanek-bartels(tension=0.3, continuity=-0.5, bias=0.2)",
            "tcb(continuity=0.4)",
            "beta(b1=2, b2=1)",
            "beta-gamma(g1=-0.3, g2=0.5)",
            "ease",
            "skew-left",
            "right",
        ] {
            let Parsed::Family(f) = parse_family(spec).unwrap() else {
                panic!("{spec} is a family")
            };
            let k = f.conditions().unwrap();
            let ours = segment_basis(&k, &k).unwrap().matrix();
            let theirs = f.basis().unwrap().matrix();
            for (x, y) in ours.iter().flatten().zip(theirs.iter().flatten()) {
                assert!(
                    (x - y).abs() < 1e-12 * (1.0 + y.abs()),
                    "{spec}: {ours:?} against {theirs:?}"
                );
            }
        }
        let Parsed::Family(b) = parse_family("bezier").unwrap() else {
            panic!()
        };
        assert!(matches!(b.conditions(), Err(SpecError::NotPerKnot { .. })));
        assert!(matches!(
            parse_family("matrix(1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1)"),
            Ok(Parsed::Matrix(_))
        ));
    }

    #[test]
    fn kochanek_bartels_by_name_alias_and_override() {
        assert_eq!(parse("tcb").unwrap(), parse("kochanek-bartels").unwrap());
        let cr = Basis::catmull_rom().matrix();
        let kb = parse("kochanek-bartels").unwrap().matrix();
        assert!(
            cr.iter()
                .flatten()
                .zip(kb.iter().flatten())
                .all(|(x, y)| (x - y).abs() < 1e-15)
        );
        let Parsed::Family(f) = parse_family("tcb(bias=0.5)").unwrap() else {
            panic!()
        };
        assert_eq!(f.name(), "kochanek-bartels");
        let g = f.with("tension", 0.25).unwrap();
        assert_eq!(
            g.values().collect::<Vec<_>>(),
            vec![("tension", 0.25), ("continuity", 0.0), ("bias", 0.5)]
        );
        assert!(matches!(
            f.with("tenson", 1.0),
            Err(SpecError::UnknownKey { .. })
        ));
        assert!(matches!(
            f.with("bias", f64::NAN),
            Err(SpecError::NotFinite { .. })
        ));
        assert!(matches!(
            parse("tcb(tension=inf)"),
            Err(SpecError::NotFinite { .. })
        ));
    }

    #[test]
    fn display_and_to_spec_round_trip() {
        let b = parse("tspline(t1=0.3, t2=0.7)").unwrap();
        assert_eq!(parse(&b.to_string()).unwrap(), b);
        let p = MSplineParams {
            i: 0.1,
            s: 0.2,
            g: 0.3,
            t: 0.4,
            d: 0.5,
        };
        assert_eq!(parse(&p.to_spec()).unwrap(), Basis::mspline(p).unwrap());
    }
}
