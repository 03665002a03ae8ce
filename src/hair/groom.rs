//! Hair strands: a procedural groom grown from a scalp, and strand files (the crate's knot files or a USD-like layout).
//!
//! A [`Groom`] is a batch's worth of strands: curves whose knots carry the strand's width in `w`
//! (interpolated by the spline like the position: `docs/conventions.md`), each with its own basis
//! and ends (`pinned`, the usual choice for hair, so that a strand starts exactly at its root), and
//! optionally one normal per knot for ribbons oriented by them ([`crate::gpu::ribbons`]).
//!
//! [`procedural`] grows one from a seed. [`load`] reads a strand file in either of two layouts:
//!
//! - The crate's JSON or CSV knot files, `{"curves": [{"knots": …, "widths": …, "basis": …,
//!   "ends": …}]}` ([`crate::formats::knot_file`]).
//! - A USD-like layout (the arrays of USD's `BasisCurves` schema, as JSON):
//!   `{"curveVertexCounts": [n₀, n₁, …], "points": [[x, y, z], …], "widths": …}` with the optional
//!   keys `normals` (one `[x, y, z]` per point), `basis` (a spec string, or USD's `bspline`,
//!   `catmullRom`, `bezier`) and `wrap` (USD's `nonperiodic`, `pinned`, `periodic`, our `open`,
//!   `pinned`, `closed`). `widths` is a single number or one-element array (USD's `constant`),
//!   one number per curve (`uniform`) or one per point (`vertex`); without it every width is 1, as in
//!   knot files. Points are consumed curve after curve, so the counts must add up to the points.

use crate::formats::Triangles;
use crate::formats::knot_file::{
    self, FileCurve, Format, KnotFileError, Problem, field, json_number,
};
use crate::spline::per_knot::KnotConditions;
use crate::spline::spec::Parsed;
use crate::spline::{Basis, MSplineParams};
use crate::spline::{Curve, Ends};
use glam::DVec3;
use serde_json::{Map, Value};
use std::path::Path;

/// Strands ready to batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Groom {
    /// The strands; each knot's `w` is the strand's width there.
    pub strands: Vec<Curve>,
    /// One normal per knot, as curves of the same knot counts, bases and ends as the strands
    /// (normal in `x, y, z`, `w = 0`): tessellated like them, they give the spline-interpolated
    /// normal at every vertex (the spline is linear in its knots).
    pub normals: Option<Vec<Curve>>,
    /// The head the strands grow from, `(centre, radius)`, if there is one to draw.
    pub head: Option<(DVec3, f64)>,
    /// Meshes that hide strands behind them (a USD stage's `Mesh` prims, such as a head), drawn
    /// opaque and simply shaded.
    pub meshes: Vec<Triangles>,
}

/// How [`procedural`] grows a groom. Lengths are in units of the head's radius.
#[derive(Clone, Debug, PartialEq)]
pub struct GroomOptions {
    /// How many strands.
    pub strands: usize,
    /// The seed: the same seed gives the same groom, strand for strand.
    pub seed: u64,
    /// Knots per strand, clamped to 4..=64 and raised, where the basis's step needs it, to the
    /// next count that tiles (13 for a pinned Bézier).
    pub knots: usize,
    /// The head's radius (it sits at the origin).
    pub radius: f64,
    /// A strand's length before gravity bends it.
    pub length: f64,
    /// The amplitude of the curl.
    pub curl: f64,
    /// The width at the root.
    pub root_width: f64,
    /// The width at the tip, as a fraction of the root's.
    pub tip_taper: f64,
    /// The strands' basis.
    pub basis: Basis,
    /// The strands' ends (`pinned`: every strand starts exactly at its root).
    pub ends: Ends,
    /// Tension from root to tip, 0 to 1 (clamped there; NaN is 0): knot `k` of `K` has Kochanek–Bartels tension
    /// `root_stiffness · (1 − k/(K − 1))²` on the basis's own conditions (its tangents scaled by
    /// `1 −` that), so a strand is stiff at the root, following its knots tightly, and loose at the
    /// tip. 0 (the default) is the uniform basis; a basis that is not an M-spline
    /// (Bézier, an arbitrary matrix) cannot vary, and its strands stay uniform.
    pub root_stiffness: f64,
}

impl Default for GroomOptions {
    fn default() -> Self {
        GroomOptions {
            strands: 10_000,
            seed: 1,
            knots: 12,
            radius: 1.0,
            length: 2.6,
            curl: 0.05,
            root_width: 0.0035,
            tip_taper: 0.15,
            basis: Basis::catmull_rom(),
            ends: Ends::Pinned,
            root_stiffness: 0.0,
        }
    }
}

/// The knot conditions of a strand of `k` knots stiff at its root ([`GroomOptions::root_stiffness`]),
/// `None` where there is no stiffness or the basis has no M-spline parameters to vary.
fn stiffness(o: &GroomOptions, k: usize) -> Option<Vec<KnotConditions>> {
    // 0 to 1, as documented: NaN is none, and beyond 1 the tangents would turn back.
    let stiffness = if o.root_stiffness.is_nan() {
        0.0
    } else {
        o.root_stiffness.clamp(0.0, 1.0)
    };
    if stiffness == 0.0 {
        return None;
    }
    let p = crate::spline::analysis::m_spline(&o.basis).ok()?;
    Some(
        (0..k)
            .map(|i| {
                let s = i as f64 / (k - 1) as f64;
                let tension = stiffness * (1.0 - s) * (1.0 - s);
                KnotConditions::mspline(MSplineParams {
                    t: p.t * (1.0 - tension),
                    ..p
                })
            })
            .collect(),
    )
}

/// SplitMix64 (Steele, Lea and Flood 2014): tiny, fast, and good enough to place hair. One
/// generator per strand, seeded from the groom's seed and the strand's index, so that each strand
/// depends only on those two and not on the order strands are made in.
#[derive(Clone, Debug)]
struct Rng(u64);

impl Rng {
    fn new(seed: u64, stream: u64) -> Rng {
        let mut r = Rng(seed ^ stream.wrapping_mul(0xD1B5_4A32_D192_ED03));
        r.next();
        r
    }

    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, from the top 53 bits.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform on the unit sphere (Marsaglia's rejection from the cube's inscribed ball).
    fn direction(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
                self.range(-1.0, 1.0),
            );
            let l2 = v.length_squared();
            if l2 > 1e-6 && l2 <= 1.0 {
                return v / l2.sqrt();
            }
        }
    }

    /// A root direction on the scalp.
    fn scalp(&mut self) -> DVec3 {
        loop {
            let d = self.direction();
            if on_scalp(d) {
                return d;
            }
        }
    }
}

/// The scalp: the head above the ears, less a face at the front (`+z`), `y` up.
fn on_scalp(d: DVec3) -> bool {
    d.y > -0.15 && !(d.z > 0.3 && d.y < 0.45)
}

/// A unit vector perpendicular to `t` (unit).
fn perpendicular(t: DVec3) -> DVec3 {
    let a = if t.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    t.cross(a).normalize()
}

/// One guide strand: every strand follows its nearest guide, so that hair falls in clumps.
struct Guide {
    root: DVec3,
    path: Vec<DVec3>,
}

/// The way hair is combed: down and back, so that the tangent of this on the scalp runs back over
/// the top from the hairline, down the sides and straight down at the back.
const COMB: DVec3 = DVec3::new(0.0, -1.0, -1.2);

/// Pushes `p` out of the head (radius `r` plus a clearance) where it went in.
fn collide(p: DVec3, min: f64) -> DVec3 {
    let d = p.length();
    if d < min { p * (min / d.max(1e-12)) } else { p }
}

/// Grows a guide from `root` (on the unit scalp): out from the scalp, bending under gravity,
/// sliding over the head where it meets it, with noise and a helical curl.
fn grow(root: DVec3, rng: &mut Rng, o: &GroomOptions, k: usize) -> Guide {
    let r = o.radius;
    let length = o.length * r * rng.range(0.8, 1.15);
    let step = length / (k - 1) as f64;
    // How far the guide floats above the scalp: layers of hair give the groom its volume.
    let lift = rng.range(0.015, 0.12) * r;
    // Combed down and back over the scalp (the tangent of `COMB` there), leaving it a little.
    let comb = (COMB - root * COMB.dot(root)).normalize_or(-DVec3::Y);
    let mut dir = (comb + root * rng.range(0.2, 0.5)).normalize();
    let mut p = root * r;
    let mut path = vec![p];
    for i in 1..k {
        let noise = rng.direction() * 0.1;
        dir = (dir + DVec3::new(0.0, -0.3, 0.0) + noise).normalize();
        let clearance = r + lift * (i as f64 / 2.0).min(1.0);
        let q = collide(p + dir * step, clearance);
        dir = (q - p).normalize_or(dir);
        p = q;
        path.push(p);
    }
    // A helical curl around the path, in a parallel-transported frame so it never flips; it
    // grows from nothing at the root.
    let amplitude = o.curl * r * rng.range(0.4, 1.6);
    let turn = rng.range(0.9, 1.6);
    let phase = rng.range(0.0, std::f64::consts::TAU);
    let mut e1 = perpendicular((path[1] - path[0]).normalize_or(DVec3::Y));
    let base = path.clone();
    for i in 1..k {
        let t = (base[(i + 1).min(k - 1)] - base[i - 1]).normalize_or(DVec3::Y);
        e1 = (e1 - t * e1.dot(t)).normalize_or(perpendicular(t));
        let e2 = t.cross(e1);
        let s = i as f64 / (k - 1) as f64;
        let a = turn * i as f64 + phase;
        let curl = amplitude * s.sqrt() * (a.cos() * e1 + a.sin() * e2);
        path[i] = collide(base[i] + curl, r * 1.01);
    }
    Guide { root, path }
}

/// The point at fraction `s` of a guide's polyline.
fn along(path: &[DVec3], s: f64) -> DVec3 {
    let x = s.clamp(0.0, 1.0) * (path.len() - 1) as f64;
    let i = (x.floor() as usize).min(path.len() - 2);
    path[i].lerp(path[i + 1], x - i as f64)
}

/// Grows a groom: `o.strands` strands rooted on the scalp of a head of radius `o.radius` at the
/// origin (`y` up, the face towards `+z`), each following the nearest of a few hundred guide
/// strands (clumps), with its own length, noise and a taper from `root_width` to
/// `root_width · tip_taper`, with `o.ends` (pinned by default, so every strand starts exactly at its
/// root). The same options give the same groom.
pub fn procedural(o: &GroomOptions) -> Groom {
    let k = o.knots.clamp(4, 64);
    let k = (k..k + 4)
        .find(|&k| {
            Curve::new(vec![Default::default(); k], o.basis, o.ends)
                .segment_count()
                .is_ok()
        })
        .unwrap_or(k);
    // About one guide per 60 strands, so clumps are visible but not stringy.
    let guide_count = (o.strands / 60).clamp(8, 600);
    let guides: Vec<Guide> = (0..guide_count)
        .map(|g| {
            let mut rng = Rng::new(o.seed, (1 << 40) + g as u64);
            let root = rng.scalp();
            grow(root, &mut rng, o, k)
        })
        .collect();
    let r = o.radius;
    let stiff = stiffness(o, k);
    let strands = (0..o.strands)
        .map(|n| {
            let mut rng = Rng::new(o.seed, n as u64);
            let root = rng.scalp();
            let guide = guides
                .iter()
                .max_by(|a, b| root.dot(a.root).total_cmp(&root.dot(b.root)))
                .expect("at least 8 guides");
            let offset = root * r - guide.path[0];
            let clump = rng.range(0.2, 0.75);
            let reach = rng.range(0.8, 1.0);
            let frizz = rng.range(0.0, 0.04) * r;
            let knots = (0..k)
                .map(|i| {
                    let s = i as f64 / (k - 1) as f64;
                    let width = o.root_width * (1.0 - (1.0 - o.tip_taper) * s * s);
                    if i == 0 {
                        return (root * r).extend(width);
                    }
                    let p = along(&guide.path, s * reach)
                        + offset * (1.0 - clump * s)
                        + rng.direction() * frizz * s;
                    collide(p, r * 1.01).extend(width)
                })
                .collect();
            match &stiff {
                Some(cs) => Curve::per_knot(knots, cs.clone(), o.ends)
                    .expect("finite conditions, one per knot"),
                None => Curve::new(knots, o.basis, o.ends),
            }
        })
        .collect();
    Groom {
        strands,
        normals: None,
        head: Some((DVec3::ZERO, r)),
        meshes: Vec::new(),
    }
}

/// A strand file as read: curves as knot files give them, and the normals where the file has them.
#[derive(Clone, Debug, PartialEq)]
pub struct StrandFile {
    /// The curves, with whatever basis and ends the file names.
    pub curves: Vec<FileCurve>,
    /// One normal per knot of each curve (USD-like files only).
    pub normals: Option<Vec<Vec<DVec3>>>,
    /// Meshes that hide the strands (USD stages' `Mesh` prims).
    pub meshes: Vec<Triangles>,
}

/// Reads a strand file: a USD stage (`.usd`, `.usda`, `.usdc`, `.usdz`, with the `usd` feature:
/// its curves in world space, [`crate::formats::usd`]), Cem Yuksel's `.hair`
/// ([`crate::formats::hair_file`]: a curve through each strand's points, its thickness as the
/// width), the USD-like JSON layout where the object has `curveVertexCounts`, else a knot file
/// ([`knot_file::parse`]); at most [`crate::formats::READ_LIMIT`] bytes.
pub fn load(path: &Path) -> Result<StrandFile, KnotFileError> {
    load_limited(path, crate::formats::READ_LIMIT)
}

/// [`load`], reading at most `limit` bytes.
pub fn load_limited(path: &Path, limit: u64) -> Result<StrandFile, KnotFileError> {
    load_with(path, limit, &crate::formats::UsdOptions::default())
}

/// [`load_limited`], and for a USD stage the prims and time of `usd`.
pub fn load_with(
    path: &Path,
    limit: u64,
    usd: &crate::formats::UsdOptions,
) -> Result<StrandFile, KnotFileError> {
    let fail = |problem| KnotFileError {
        path: path.display().to_string(),
        problem,
    };
    if crate::formats::is_usd(path) {
        let file = knot_file::usd_curves(path, limit, usd).map_err(fail)?;
        return Ok(StrandFile {
            curves: file.curves,
            normals: file.normals,
            meshes: file.meshes,
        });
    }
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("hair"))
    {
        let file = crate::formats::hair_file::load_limited(path, limit)
            .map_err(|e| fail(Problem::Hair(e.to_string())))?;
        let curves = file
            .strands
            .iter()
            .enumerate()
            .map(|(i, s)| FileCurve {
                knots: s.knots(),
                basis: None,
                ends: None,
                origin: format!("strand {i}"),
                ..FileCurve::default()
            })
            .collect();
        return Ok(StrandFile {
            curves,
            normals: None,
            meshes: Vec::new(),
        });
    }
    let text = crate::formats::read_text(path, limit).map_err(fail)?;
    parse(&text, Format::guess(path, &text)).map_err(fail)
}

/// Parses the text of a strand file (see [`load`]).
pub fn parse(text: &str, format: Format) -> Result<StrandFile, Problem> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    if format == Format::Json
        && let Value::Object(top) = knot_file::strict_json(text)?
        && top.contains_key("curveVertexCounts")
    {
        return parse_usd(&top);
    }
    Ok(StrandFile {
        curves: knot_file::parse(text, format)?,
        normals: None,
        meshes: Vec::new(),
    })
}

const USD_KEYS: [&str; 6] = [
    "curveVertexCounts",
    "points",
    "widths",
    "normals",
    "basis",
    "wrap",
];

/// An array of exactly three finite numbers at `at`.
fn vec3(v: &Value, at: &str) -> Result<DVec3, Problem> {
    let Value::Array(xs) = v else {
        return Err(field(
            at,
            "expected a point, an array of 3 numbers (x, y, z)",
        ));
    };
    if xs.len() != 3 {
        return Err(field(
            at,
            format!("a point has 3 numbers (x, y, z), found {}", xs.len()),
        ));
    }
    let mut p = [0.0; 3];
    for (k, x) in xs.iter().enumerate() {
        p[k] = json_number(x, &format!("{at}[{k}]"))?;
    }
    Ok(DVec3::from_array(p))
}

fn array<'a>(top: &'a Map<String, Value>, key: &str) -> Result<Option<&'a Vec<Value>>, Problem> {
    match top.get(key) {
        None => Ok(None),
        Some(Value::Array(a)) => Ok(Some(a)),
        Some(_) => Err(field(key, "expected an array")),
    }
}

/// A width at `at`: finite and not negative.
fn width(v: &Value, at: &str) -> Result<f64, Problem> {
    let w = json_number(v, at)?;
    if w < 0.0 {
        return Err(field(at, format!("a width cannot be negative, found {w}")));
    }
    Ok(w)
}

fn parse_usd(top: &Map<String, Value>) -> Result<StrandFile, Problem> {
    if let Some(k) = top.keys().find(|k| !USD_KEYS.contains(&k.as_str())) {
        return Err(field(
            k.as_str(),
            format!(
                "unknown key; a USD-style strand file has {}",
                USD_KEYS.join(", ")
            ),
        ));
    }
    let counts = array(top, "curveVertexCounts")?
        .expect("the caller saw the key")
        .iter()
        .enumerate()
        .map(|(n, c)| match c.as_u64() {
            Some(c) if c >= 1 => Ok(c),
            _ => Err(field(
                format!("curveVertexCounts[{n}]"),
                format!("expected a whole number of points, at least 1, found {c}"),
            )),
        })
        .collect::<Result<Vec<u64>, _>>()?;
    let points = array(top, "points")?
        .ok_or_else(|| field("points", "missing; a USD-style strand file needs `points`"))?
        .iter()
        .enumerate()
        .map(|(n, p)| vec3(p, &format!("points[{n}]")))
        .collect::<Result<Vec<DVec3>, _>>()?;
    // Counts come from the file: summed with checks, so that a count near u64::MAX is an error
    // that says so, not a wrapped sum.
    let total = counts.iter().try_fold(0u64, |sum, &c| sum.checked_add(c));
    if total != Some(points.len() as u64) {
        let said = total.map_or("more than 18446744073709551615".into(), |t| t.to_string());
        return Err(field(
            "curveVertexCounts",
            format!(
                "the counts add up to {said} points, but `points` has {}",
                points.len()
            ),
        ));
    }
    // One width per point (USD's `vertex`), per curve (`uniform`) or for all (`constant`).
    let per_point: Vec<f64> = match top.get("widths") {
        None => vec![1.0; points.len()],
        Some(Value::Array(ws)) => {
            let ws = ws
                .iter()
                .enumerate()
                .map(|(n, w)| width(w, &format!("widths[{n}]")))
                .collect::<Result<Vec<f64>, _>>()?;
            if ws.len() == points.len() {
                ws
            } else if ws.len() == 1 {
                vec![ws[0]; points.len()]
            } else if ws.len() == counts.len() {
                counts
                    .iter()
                    .zip(&ws)
                    .flat_map(|(&c, &w)| std::iter::repeat_n(w, c as usize))
                    .collect()
            } else {
                return Err(field(
                    "widths",
                    format!(
                        "{} widths for {} curves of {} points; give one per point, one per curve or one for all",
                        ws.len(),
                        counts.len(),
                        points.len()
                    ),
                ));
            }
        }
        Some(v @ Value::Number(_)) => vec![width(v, "widths")?; points.len()],
        Some(_) => {
            return Err(field("widths", "expected a number or an array of numbers"));
        }
    };
    let normals = array(top, "normals")?
        .map(|ns| {
            if ns.len() != points.len() {
                return Err(field(
                    "normals",
                    format!(
                        "{} normals for {} points; give one per point",
                        ns.len(),
                        points.len()
                    ),
                ));
            }
            ns.iter()
                .enumerate()
                .map(|(n, v)| vec3(v, &format!("normals[{n}]")))
                .collect::<Result<Vec<DVec3>, _>>()
        })
        .transpose()?;
    let text = |key: &str| -> Result<Option<&str>, Problem> {
        match top.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(_) => Err(field(key, "expected a string")),
        }
    };
    let basis = text("basis")?
        .map(|s| {
            // USD's basis tokens, and our spec strings.
            let spec = match s {
                "catmullRom" => "catmull-rom",
                other => other,
            };
            spec.parse::<Basis>()
                .map_err(|e| field("basis", e.to_string()))
        })
        .transpose()?;
    let ends = text("wrap")?
        .map(|s| match s {
            "nonperiodic" | "open" => Ok(Ends::Open),
            "pinned" => Ok(Ends::Pinned),
            "periodic" | "closed" => Ok(Ends::Closed),
            other => Err(field(
                "wrap",
                format!(
                    "unknown wrap `{other}`: expected nonperiodic, pinned or periodic (or open, pinned, closed)"
                ),
            )),
        })
        .transpose()?;
    if points.is_empty() {
        return Err(Problem::Empty);
    }
    let mut curves = Vec::with_capacity(counts.len());
    let mut curve_normals = normals.as_ref().map(|_| Vec::with_capacity(counts.len()));
    let mut first = 0;
    for (n, &c) in counts.iter().enumerate() {
        let range = first..first + c as usize;
        first = range.end;
        curves.push(FileCurve {
            knots: points[range.clone()]
                .iter()
                .zip(&per_point[range.clone()])
                .map(|(p, &w)| p.extend(w))
                .collect(),
            basis,
            ends,
            origin: format!("curveVertexCounts[{n}]"),
            ..FileCurve::default()
        });
        if let (Some(out), Some(ns)) = (&mut curve_normals, &normals) {
            out.push(ns[range].to_vec());
        }
    }
    Ok(StrandFile {
        curves,
        normals: curve_normals,
        meshes: Vec::new(),
    })
}

impl StrandFile {
    /// The groom: every curve gets its own basis and ends or else `basis` (a parsed spec, whose
    /// family per-knot parameters vary: [`FileCurve::into_curve`]) and `ends`; a curve without
    /// segments is an error naming it (`curves[3]`, `curveVertexCounts[3]`).
    pub fn into_groom(self, basis: &Parsed, ends: Ends) -> Result<Groom, Problem> {
        let mut strands = Vec::with_capacity(self.curves.len());
        for fc in self.curves {
            let origin = fc.origin.clone();
            let curve = fc.into_curve(Some(basis), ends)?;
            curve
                .segment_count()
                .map_err(|e| field(origin.as_str(), e.to_string()))?;
            strands.push(curve);
        }
        let normals = self.normals.map(|ns| {
            strands
                .iter()
                .zip(ns)
                .map(|(c, n)| Curve {
                    knots: n.into_iter().map(|v| v.extend(0.0)).collect(),
                    basis: c.basis,
                    ends: c.ends,
                    conditions: c.conditions.clone(),
                })
                .collect()
        });
        Ok(Groom {
            strands,
            normals,
            head: None,
            meshes: self.meshes,
        })
    }
}

impl Groom {
    /// All knots' bounding box, `(min, max)`; the head's too where there is one.
    pub fn bounds(&self) -> (DVec3, DVec3) {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for k in self.strands.iter().flat_map(|c| &c.knots) {
            lo = lo.min(k.truncate());
            hi = hi.max(k.truncate());
        }
        if let Some((c, r)) = self.head {
            lo = lo.min(c - r);
            hi = hi.max(c + r);
        }
        if !lo.is_finite() {
            (lo, hi) = (DVec3::ZERO, DVec3::ONE);
        }
        (lo, hi)
    }

    /// The total number of knots.
    pub fn knot_count(&self) -> usize {
        self.strands.iter().map(|c| c.knots.len()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `root_stiffness` gives each strand Kochanek–Bartels tension from the stiffness at the root
    /// to 0 at the tip on the basis's own conditions: the root knot's tangent weights are scaled
    /// by `1 − stiffness`, the tip's not at all; 0 leaves the strands uniform.
    #[test]
    fn root_stiffness_varies_tension_from_root_to_tip() {
        use crate::spline::per_knot::KnotConditions;
        let o = GroomOptions {
            strands: 20,
            root_stiffness: 0.8,
            ..Default::default()
        };
        let groom = procedural(&o);
        let cr = KnotConditions::mspline(MSplineParams::default());
        for s in &groom.strands {
            let cs = s
                .conditions
                .as_ref()
                .expect("stiff strands carry conditions");
            assert_eq!(cs.len(), s.knots.len());
            let root = cs[0].leaving[0] / cr.leaving[0];
            let tip = cs[cs.len() - 1].leaving[0] / cr.leaving[0];
            assert!(
                (root - 0.2).abs() < 1e-12 && (tip - 1.0).abs() < 1e-12,
                "{root} {tip}"
            );
            // Tension falls along the strand; the knots are the uniform groom's.
            assert!(cs.windows(2).all(|w| w[0].leaving[0] <= w[1].leaving[0]));
            assert!(s.segment_count().is_ok());
        }
        let uniform = procedural(&GroomOptions {
            strands: 20,
            ..Default::default()
        });
        assert!(uniform.strands.iter().all(|s| s.conditions.is_none()));
        assert_eq!(uniform.strands[3].knots, groom.strands[3].knots);
        // A basis with no M-spline parameters cannot vary: its strands stay uniform.
        let bezier = procedural(&GroomOptions {
            strands: 4,
            basis: Basis::bezier(),
            root_stiffness: 0.5,
            ..Default::default()
        });
        assert!(bezier.strands.iter().all(|s| s.conditions.is_none()));
    }
    use glam::DVec4;

    fn small() -> GroomOptions {
        GroomOptions {
            strands: 300,
            ..Default::default()
        }
    }

    #[test]
    fn same_seed_same_groom_other_seed_other_groom() {
        let a = procedural(&small());
        assert_eq!(a, procedural(&small()));
        let b = procedural(&GroomOptions { seed: 2, ..small() });
        assert_ne!(a.strands[0].knots, b.strands[0].knots);
        // A strand depends on its index and the seed only, not on how many strands there are.
        let more = procedural(&GroomOptions {
            strands: 301,
            ..small()
        });
        assert_eq!(a.strands[10].knots[0], more.strands[10].knots[0]);
    }

    #[test]
    fn strands_root_on_the_scalp_stay_out_of_the_head_and_taper() {
        let o = small();
        let g = procedural(&o);
        assert_eq!(g.strands.len(), 300);
        for c in &g.strands {
            assert_eq!(c.knots.len(), 12);
            assert_eq!(c.ends, Ends::Pinned);
            let root = c.knots[0].truncate();
            assert!((root.length() - 1.0).abs() < 1e-12);
            assert!(on_scalp(root));
            for k in &c.knots[1..] {
                assert!(k.truncate().length() >= 1.0 - 1e-9, "{k} inside the head");
            }
            assert_eq!(c.knots[0].w, o.root_width);
            let tip = c.knots.last().unwrap().w;
            assert!((tip - o.root_width * o.tip_taper).abs() < 1e-12);
            assert!(c.knots.windows(2).all(|w| w[1].w <= w[0].w));
        }
    }

    #[test]
    fn usd_layout_with_widths_per_point_curve_or_constant() {
        let text = r#"{"curveVertexCounts": [2, 3], "points": [[0,0,0],[0,1,0],[1,0,0],[1,1,0],[1,2,0]],
            "widths": [0.5, 0.25], "basis": "catmullRom", "wrap": "pinned"}"#;
        let f = parse(text, Format::Json).unwrap();
        assert_eq!(f.curves.len(), 2);
        assert_eq!(f.curves[1].knots[2], DVec4::new(1.0, 2.0, 0.0, 0.25));
        assert_eq!(f.curves[0].knots[1].w, 0.5);
        assert_eq!(f.curves[0].basis, Some(Basis::catmull_rom()));
        assert_eq!(f.curves[0].ends, Some(Ends::Pinned));
        let constant = r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,0]], "widths": 0.1}"#;
        assert!(
            parse(constant, Format::Json).unwrap().curves[0]
                .knots
                .iter()
                .all(|k| k.w == 0.1)
        );
        let vertex = r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,0]], "widths": [3, 4],
            "normals": [[0,0,1],[0,0,1]]}"#;
        let f = parse(vertex, Format::Json).unwrap();
        assert_eq!(f.curves[0].knots[1].w, 4.0);
        assert_eq!(f.normals.unwrap()[0][1], DVec3::Z);
        let g = parse(vertex, Format::Json)
            .unwrap()
            .into_groom(
                &crate::spline::spec::parse_family("bspline").unwrap(),
                Ends::Pinned,
            )
            .unwrap();
        assert_eq!(
            g.normals.unwrap()[0].knots[0],
            DVec4::new(0.0, 0.0, 1.0, 0.0)
        );
    }

    #[test]
    fn knot_files_are_strand_files_too() {
        let f = parse(
            r#"{"curves": [{"knots": [[0,0,0],[1,1,1]], "widths": [2, 1]}]}"#,
            Format::Json,
        )
        .unwrap();
        assert_eq!(f.curves[0].knots[0].w, 2.0);
        assert!(f.normals.is_none());
        assert_eq!(
            parse("0,0,0,1\n1,1,1,0.5\n", Format::Csv).unwrap().curves[0].knots[1].w,
            0.5
        );
    }

    #[test]
    fn usd_errors_name_the_field_and_index() {
        let bad = |t: &str| parse(t, Format::Json).unwrap_err().to_string();
        let p2 = r#""points": [[0,0,0],[0,1,0]]"#;
        assert!(
            bad(&format!(r#"{{"curveVertexCounts": [2, 1], {p2}}}"#))
                .contains("curveVertexCounts: the counts add up to 3 points, but `points` has 2")
        );
        assert!(
            bad(&format!(r#"{{"curveVertexCounts": [2.5], {p2}}}"#))
                .starts_with("curveVertexCounts[0]: expected a whole number")
        );
        assert!(bad(&format!(r#"{{"curveVertexCounts": [-2], {p2}}}"#)).contains("[0]"));
        assert!(
            bad(r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1]]}"#)
                .starts_with("points[1]: a point has 3 numbers")
        );
        assert!(
            bad(r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,"y",0]]}"#)
                .starts_with("points[1][1]: expected a number")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "widths": [1, 2, 3]}}"#
            ))
            .starts_with("widths: 3 widths for 1 curves of 2 points")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "widths": [1, -2]}}"#
            ))
            .starts_with("widths[1]: a width cannot be negative")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "normals": [[0,0,1]]}}"#
            ))
            .starts_with("normals: 1 normals for 2 points")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "wrap": "loop"}}"#
            ))
            .starts_with("wrap: unknown wrap `loop`")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "basis": "nurbs"}}"#
            ))
            .starts_with("basis:")
        );
        assert!(
            bad(&format!(
                r#"{{"curveVertexCounts": [2], {p2}, "type": "cubic"}}"#
            ))
            .starts_with("type: unknown key")
        );
        assert!(bad(r#"{"curveVertexCounts": [2]}"#).starts_with("points: missing"));
        assert!(
            bad(r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,1e999]]}"#)
                .contains("line 1")
        );
        let twice = bad(&format!(
            r#"{{"curveVertexCounts": [2], {p2}, "widths": 1, "widths": 2}}"#
        ));
        assert!(twice.contains("`widths` appears twice"), "{twice}");
        assert!(matches!(
            parse(r#"{"curveVertexCounts": [], "points": []}"#, Format::Json),
            Err(Problem::Empty)
        ));
        // A curve too short for its ends is named by its index.
        let short = parse(
            r#"{"curveVertexCounts": [2, 1], "points": [[0,0,0],[0,1,0],[1,1,1]]}"#,
            Format::Json,
        )
        .unwrap()
        .into_groom(
            &crate::spline::spec::parse_family("catmull-rom").unwrap(),
            Ends::Pinned,
        )
        .unwrap_err()
        .to_string();
        assert!(
            short.starts_with("curveVertexCounts[1]: pinned curves need at least 2 knots"),
            "{short}"
        );
    }
}
