//! A procedural groom ([`procedural`]): strands grown from a scalp by a seeded generator, combed, kept out of the head and tapered.

use super::cores::on_every_core;
use super::groom::Groom;
use crate::spline::per_knot::KnotConditions;
use crate::spline::{Basis, Curve, Ends, MSplineParams};
use glam::DVec3;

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
///
/// ```
/// use matspline::hair::{GroomOptions, procedural};
/// use matspline::Ends;
///
/// let options = GroomOptions { strands: 40, seed: 3, ..Default::default() };
/// let groom = procedural(&options);
/// assert_eq!(groom.strands.len(), 40);
/// // Pinned by default: every strand starts exactly at its root, on the scalp.
/// assert!(groom.strands.iter().all(|s| s.ends == Ends::Pinned));
/// let (centre, radius) = groom.head.unwrap();
/// let root = groom.strands[0].knots[0].truncate();
/// assert!(((root - centre).length() - radius).abs() < 0.05 * radius);
/// ```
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
    // Each strand grows from its own random stream, so the strands are grown on every core and
    // are the same, in the same order, however many there are.
    let strands = on_every_core(o.strands, |n| {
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
            Some(cs) => {
                Curve::per_knot(knots, cs.clone(), o.ends).expect("finite conditions, one per knot")
            }
            None => Curve::new(knots, o.basis, o.ends),
        }
    });
    Groom {
        strands,
        normals: None,
        colours: None,
        head: Some((DVec3::ZERO, r)),
        meshes: Vec::new(),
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
}
