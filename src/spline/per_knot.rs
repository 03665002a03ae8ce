//! Parameters that vary along a curve: each knot's own M-spline conditions (and Kochanek–Bartels tension, continuity and bias), one matrix per segment.
//!
//! The memo's interpolating families are fixed by conditions at a segment's two inner knots
//! (equation (7)): its position and derivative at `t = 0` at knot `K₁` of its window `K₀ … K₃`, and at
//! `t = 1` at `K₂`. Here each knot carries its own [`KnotConditions`]; a segment takes its start
//! conditions from its first inner knot and its end conditions from its second, so the two segments
//! that meet at a knot use the same conditions there:
//!
//! ```text
//! S(0)  = lerp(K₁, lerp(K₀, K₂, s₁), i₁)          S(1)  = lerp(K₂, lerp(K₁, K₃, s₂), i₂)
//! S'(0) = a₁·(K₁ − K₀) + b₁·(K₂ − K₁)             S'(1) = c₂·(K₂ − K₁) + e₂·(K₃ − K₂)
//! ```
//!
//! where knot `k`'s `(a, b)` weigh the chords on either side of it for the segment leaving it, and
//! its `(c, e)` the same chords for the segment arriving at it. Both segments meeting at knot `k`
//! end and start at `lerp(K_k, lerp(K_{k−1}, K_{k+1}, s_k), i_k)`: the curve is C0 there for any
//! conditions. Where the arriving derivative is a multiple of the leaving one (`(c, e) = ρ·(a, b)`),
//! it is G1 there with ratio `ρ`, and C1 where `ρ = 1`.
//!
//! - **M-splines** ([`KnotConditions::mspline`]): `(a, b) = (1 − g)·t·(1 − d, d)` and
//!   `(c, e) = g·t·(1 − d, d)`, equation (7) with the knot's own `i, s, g, t, d`: G1 with the knot's
//!   own ratio `g/(1 − g)`. Uniform parameters give exactly [`Basis::mspline`](super::Basis::mspline)'s matrix.
//! - **Kochanek–Bartels** ([`KnotConditions::kochanek_bartels`]): interpolating (`i = 0`), with the
//!   1984 paper's source and destination tangents
//!   `DS = (1−t)(1+c)(1+b)/2·(K_k − K_{k−1}) + (1−t)(1−c)(1−b)/2·(K_{k+1} − K_k)` (leaving) and
//!   `DD = (1−t)(1−c)(1+b)/2·(K_k − K_{k−1}) + (1−t)(1+c)(1−b)/2·(K_{k+1} − K_k)` (arriving). With
//!   continuity `c ≠ 0` the two differ in direction: KB is not an M-spline as the memo prints them,
//!   but it is a member of this family, whose leaving and arriving weights are separate. All zero is
//!   Catmull-Rom. Keys at uneven times scale the tangents as the paper does
//!   ([`KnotConditions::kochanek_bartels_timed`]).
//!
//! Each segment's matrix is [`Basis::hermite`](super::Basis::hermite) of the four weight rows, in closed form from the
//! two knots' conditions ([`segment_basis`]). A [`Curve`] carries them with
//! [`Curve::per_knot`]: its end modes work as for any curve, its pinned phantom knots from the
//! first and last knots' conditions ([`Curve::end_basis`]), and [`joints`] says how it joins at
//! each knot.

use super::basis::Weights;
use super::curve::{Curve, CurveError, Ends};

// The conditions and the segment matrices they give live in `conditions`, which `Curve` builds
// on; this module adds what needs a whole curve (its joints), so the two do not import each other.
pub use super::conditions::{KnotConditions, record_f32, rows_f32, segment_basis};

/// How a curve joins at a knot ([`joints`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Joint {
    /// The knot, by its index in [`Curve::knots`].
    pub knot: usize,
    /// Whether the two segments meet there, whatever the knots are.
    pub c0: bool,
    /// Whether their derivatives are equal there.
    pub c1: bool,
    /// Where the arriving derivative is a positive multiple `ρ` of the leaving one (G1), `ρ`.
    pub g1: Option<f64>,
}

/// How `curve` joins where each two of its segments meet, from their matrices (the weights of the
/// knots in the one's `S(1)`, `S'(1)` and the other's `S(0)`, `S'(0)`, over the knots their windows
/// span), in order: segments `j` and `j + 1` meet at the knot of control point `j + 2` for a
/// step-1 basis (`(j + 1)·step` otherwise). An open curve's joints are at knots `2 … m − 3`, a
/// pinned curve's at `1 … m − 2` (where the basis has both phantoms), a closed curve's at every
/// knot. The properties hold for any knots, as [`analysis`](super::analysis)'s do for a basis.
pub fn joints(curve: &Curve) -> Result<Vec<Joint>, CurveError> {
    let bases = curve.segment_bases()?;
    let n = curve.segment_count()?;
    let step = curve.end_basis()?.step();
    let knot_of = curve.point_knots()?;
    let joins = match curve.ends {
        Ends::Closed => n,
        _ => n.saturating_sub(1),
    };
    Ok((0..joins)
        .map(|j| {
            let (a, b) = (bases.get(j), bases.get((j + 1) % n));
            // On the knots a's window and b's span (b's starts `step` later).
            let spread = |w: Weights, later: bool| {
                let mut out = vec![0.0; 4 + step];
                for (k, x) in w.iter().enumerate() {
                    out[k + if later { step } else { 0 }] = *x;
                }
                out
            };
            let (pa, pb) = (spread(a.weights(1.0), false), spread(b.weights(0.0), true));
            let (da, db) = (
                spread(a.d1_weights(1.0), false),
                spread(b.d1_weights(0.0), true),
            );
            // Tolerances of the values compared, plus what rounding in matrices of this
            // magnitude can leave (a tension of −1e12 makes entries of 1e12 whose sums cancel
            // to O(1): 1e-12 of the matrix's magnitude would exceed the weights themselves).
            let rounding = 64.0 * f64::EPSILON * a.magnitude().max(b.magnitude());
            let tol_of =
                |x: &[f64], y: &[f64]| 1e-12 * (1.0 + max_abs(x).max(max_abs(y))) + rounding;
            let (tp, td) = (tol_of(&pa, &pb), tol_of(&da, &db));
            let same =
                |x: &[f64], y: &[f64], tol: f64| x.iter().zip(y).all(|(u, v)| (u - v).abs() <= tol);
            let c1 = same(&da, &db, td);
            // G1 needs a tangent that is not (numerically) zero; C1 with one is G1 with ratio 1.
            // Otherwise S'(1) = ρ·S'(0) with ρ > 0: the least-squares ρ, then checked.
            let moving = max_abs(&db) > td && max_abs(&da) > td;
            let ratio = if !moving {
                None
            } else if c1 {
                Some(1.0)
            } else {
                Some(dot(&da, &db) / dot(&db, &db)).filter(|&r| {
                    r > 0.0
                        && r.is_finite()
                        && da
                            .iter()
                            .zip(&db)
                            .all(|(u, v)| (u - r * v).abs() <= td * (1.0 + r))
                })
            };
            let point = if step == 1 { j + 2 } else { (j + 1) * step };
            Joint {
                knot: knot_of(point),
                c0: same(&pa, &pb, tp),
                c1,
                g1: ratio,
            }
        })
        .collect())
}

/// The largest |x| of `v`.
fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The dot product of `a` and `b`.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spline::{Basis, MSplineParams, reference};
    use glam::DVec4;

    fn close(a: &Basis, b: &Basis) -> bool {
        a.step() == b.step()
            && a.matrix()
                .iter()
                .flatten()
                .zip(b.matrix().iter().flatten())
                .all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + x.abs()))
    }

    /// Uniform conditions are the memo's M-spline, for several parameter sets.
    #[test]
    fn uniform_conditions_are_the_m_spline() {
        for p in [
            MSplineParams::default(),
            MSplineParams {
                i: 0.2,
                s: 0.3,
                g: 0.4,
                t: 1.5,
                d: 0.7,
            },
            MSplineParams {
                i: 1.0 / 3.0,
                s: 0.5,
                g: 0.5,
                t: 1.0,
                d: 0.5,
            },
        ] {
            let k = KnotConditions::mspline(p);
            assert!(
                close(&segment_basis(&k, &k).unwrap(), &Basis::mspline(p).unwrap()),
                "{p:?}"
            );
        }
        let kb = KnotConditions::kochanek_bartels(0.0, 0.0, 0.0);
        assert!(close(
            &segment_basis(&kb, &kb).unwrap(),
            &Basis::catmull_rom()
        ));
    }

    /// The segment's ends and end derivatives are the knots' conditions, from the paper's own
    /// formulas evaluated on the points (not through a matrix), and swapping a knot's leaving and
    /// arriving weights changes the curve (so a swap in the code would fail this).
    #[test]
    fn kochanek_bartels_segments_meet_the_papers_tangents() {
        let p = [
            DVec4::new(0.0, 0.0, 0.0, 1.0),
            DVec4::new(1.0, 2.0, 0.5, 1.0),
            DVec4::new(3.0, 2.5, -0.5, 1.0),
            DVec4::new(4.0, 0.0, 1.0, 1.0),
        ];
        let (t1, c1, b1) = (0.3, -0.6, 0.2);
        let (t2, c2, b2) = (-0.2, 0.5, -0.4);
        let basis = segment_basis(
            &KnotConditions::kochanek_bartels(t1, c1, b1),
            &KnotConditions::kochanek_bartels(t2, c2, b2),
        )
        .unwrap();
        // The paper: DS at P1 (leaving), DD at P2 (arriving).
        let ds1 = (p[1] - p[0]) * ((1.0 - t1) * (1.0 + c1) * (1.0 + b1) / 2.0)
            + (p[2] - p[1]) * ((1.0 - t1) * (1.0 - c1) * (1.0 - b1) / 2.0);
        let dd2 = (p[2] - p[1]) * ((1.0 - t2) * (1.0 - c2) * (1.0 + b2) / 2.0)
            + (p[3] - p[2]) * ((1.0 - t2) * (1.0 + c2) * (1.0 - b2) / 2.0);
        let near = |a: DVec4, b: DVec4| (a - b).abs().max_element() < 1e-12;
        assert!(near(reference::eval(&basis, &p, 0.0), p[1]));
        assert!(near(reference::eval(&basis, &p, 1.0), p[2]));
        assert!(near(reference::eval_d1(&basis, &p, 0.0), ds1));
        assert!(near(reference::eval_d1(&basis, &p, 1.0), dd2));
        // With continuity the leaving and arriving tangents at a key differ.
        let mut swapped = KnotConditions::kochanek_bartels(t1, c1, b1);
        std::mem::swap(&mut swapped.leaving, &mut swapped.arriving);
        let other = segment_basis(&swapped, &KnotConditions::kochanek_bartels(t2, c2, b2)).unwrap();
        assert!(!near(reference::eval_d1(&other, &p, 0.0), ds1));
    }

    /// Two segments meeting at a knot share its point (C0), and its derivative up to the knot's
    /// ratio: an M-spline knot's `g/(1 − g)`; an off-by-one in which knot's conditions a segment
    /// takes would break both.
    #[test]
    fn segments_meet_at_a_knot_with_its_own_ratio() {
        let knots: Vec<DVec4> = (0..6)
            .map(|k| DVec4::new(k as f64, ((k * k) % 5) as f64, (k as f64).sin(), 1.0))
            .collect();
        let conditions: Vec<KnotConditions> = (0..6)
            .map(|k| {
                KnotConditions::mspline(MSplineParams {
                    i: 0.1 * k as f64,
                    s: 0.5,
                    g: 0.3 + 0.05 * k as f64,
                    t: 1.0 + 0.2 * k as f64,
                    d: 0.4,
                })
            })
            .collect();
        // Segment j has the window j … j+3 and the conditions of knots j+1 and j+2.
        let segment = |j: usize| segment_basis(&conditions[j + 1], &conditions[j + 2]).unwrap();
        for j in 0..2 {
            let (a, b) = (segment(j), segment(j + 1));
            let wa = reference::window(&knots, j).unwrap();
            let wb = reference::window(&knots, j + 1).unwrap();
            let end = reference::eval(&a, wa, 1.0);
            let start = reference::eval(&b, wb, 0.0);
            assert!(
                (end - start).abs().max_element() < 1e-12,
                "C0 at knot {}",
                j + 2
            );
            let g = conditions[j + 2].arriving[0]
                / (conditions[j + 2].arriving[0] + conditions[j + 2].leaving[0]);
            let (d_in, d_out) = (
                reference::eval_d1(&a, wa, 1.0),
                reference::eval_d1(&b, wb, 0.0),
            );
            assert!(
                (d_in - d_out * (g / (1.0 - g)))
                    .truncate()
                    .abs()
                    .max_element()
                    < 1e-12,
                "G1 with ratio g/(1 − g) at knot {}",
                j + 2
            );
        }
    }

    #[test]
    fn uneven_keys_scale_the_tangents_and_bad_numbers_are_errors() {
        let even = KnotConditions::kochanek_bartels_timed(0.1, 0.2, 0.3, 1.0, 1.0);
        assert_eq!(even, KnotConditions::kochanek_bartels(0.1, 0.2, 0.3));
        let k = KnotConditions::kochanek_bartels_timed(0.0, 0.0, 0.0, 1.0, 3.0);
        assert!(
            (k.leaving[0] - 0.5 * 1.5).abs() < 1e-15 && (k.arriving[0] - 0.5 * 0.5).abs() < 1e-15
        );
        let mut bad = KnotConditions::kochanek_bartels(0.0, 0.0, 0.0);
        bad.leaving[1] = f64::NAN;
        assert!(segment_basis(&bad, &bad).is_err());
    }
}

#[cfg(test)]
mod curve_tests {
    use super::*;
    use crate::spline::reference::{self, RefVertex};
    use crate::spline::{Basis, MSplineParams};
    use glam::DVec4;

    /// The control points and each segment's matrix.
    fn segments(c: &Curve) -> (Vec<DVec4>, Vec<Basis>) {
        let bases = c.segment_bases().unwrap();
        let n = c.segment_count().unwrap();
        (
            c.control_points().unwrap(),
            (0..n).map(|j| *bases.get(j)).collect(),
        )
    }

    fn knots() -> Vec<DVec4> {
        (0..7)
            .map(|k| {
                let a = k as f64 * 0.9;
                DVec4::new(a.cos() * 2.0, a.sin(), 0.2 * a, 0.1 + 0.01 * k as f64)
            })
            .collect()
    }

    /// The same conditions at every knot draw exactly today's curve of the uniform basis, at
    /// every end mode.
    #[test]
    fn uniform_conditions_draw_todays_curve() {
        let p = MSplineParams {
            i: 0.15,
            s: 0.4,
            g: 0.35,
            t: 1.6,
            d: 0.6,
        };
        for (conditions, basis) in [
            (KnotConditions::mspline(p), Basis::mspline(p).unwrap()),
            (
                KnotConditions::kochanek_bartels(0.0, 0.0, 0.0),
                Basis::catmull_rom(),
            ),
        ] {
            for ends in [Ends::Open, Ends::Pinned, Ends::Closed] {
                let k = knots();
                let per_knot = Curve::per_knot(k.clone(), vec![conditions; k.len()], ends).unwrap();
                let ours: Vec<RefVertex> = reference::uniform(&per_knot, 5).unwrap().collect();
                let today: Vec<RefVertex> = reference::uniform(&Curve::new(k, basis, ends), 5)
                    .unwrap()
                    .collect();
                assert_eq!(ours.len(), today.len(), "{ends:?}");
                for (a, b) in ours.iter().zip(&today) {
                    assert!(
                        (a.position - b.position).abs().max_element() < 1e-12,
                        "{ends:?}"
                    );
                    assert!(
                        (a.tangent - b.tangent).abs().max_element() < 1e-11,
                        "{ends:?}"
                    );
                }
            }
        }
    }

    /// Varying Kochanek–Bartels keys: a pinned curve passes through its first and last knots,
    /// every segment ends where the next begins, and a closed one closes.
    #[test]
    fn varying_keys_pin_join_and_close() {
        let k = knots();
        let conditions: Vec<KnotConditions> = (0..k.len())
            .map(|j| {
                KnotConditions::kochanek_bartels(
                    0.1 * j as f64,
                    0.3 - 0.1 * j as f64,
                    0.05 * j as f64,
                )
            })
            .collect();
        for ends in [Ends::Pinned, Ends::Closed, Ends::Open] {
            let c = Curve::per_knot(k.clone(), conditions.clone(), ends).unwrap();
            let v: Vec<RefVertex> = reference::uniform(&c, 4).unwrap().collect();
            let near = |a: DVec4, b: DVec4| (a - b).abs().max_element() < 1e-12;
            if ends == Ends::Pinned {
                assert!(near(v[0].position, k[0]) && near(v.last().unwrap().position, k[6]));
            }
            if ends == Ends::Closed {
                assert!(near(v[0].position, v.last().unwrap().position));
            }
            // Each segment starts at its first inner knot (KB interpolates).
            let (points, bases) = segments(&c);
            for (j, b) in bases.iter().enumerate() {
                let w = reference::window(&points, j).unwrap();
                assert!(
                    near(reference::eval(b, w, 0.0), w[1]),
                    "{ends:?} segment {j}"
                );
                assert!(
                    near(reference::eval(b, w, 1.0), w[2]),
                    "{ends:?} segment {j}"
                );
            }
        }
        // A pinned curve's segment j leaves knot j with that knot's own leaving tangent (the
        // paper's DS_j from its neighbours): the conditions are not off by the phantom.
        let pinned = Curve::per_knot(k.clone(), conditions.clone(), Ends::Pinned).unwrap();
        let (points, bases) = segments(&pinned);
        for j in 1..k.len() - 1 {
            let [a, b] = conditions[j].leaving;
            let ds = (k[j] - k[j - 1]) * a + (k[j + 1] - k[j]) * b;
            let w = reference::window(&points, j).unwrap();
            let got = reference::eval_d1(&bases[j], w, 0.0);
            assert!(
                (got - ds).abs().max_element() < 1e-12,
                "segment {j}: {got} against {ds}"
            );
        }
        assert!(matches!(
            Curve::per_knot(k.clone(), conditions[..3].to_vec(), Ends::Open),
            Err(CurveError::ConditionCount {
                knots: 7,
                conditions: 3
            })
        ));
        let mut nan = conditions.clone();
        nan[4].arriving[1] = f64::NAN;
        assert!(matches!(
            Curve::per_knot(k.clone(), nan, Ends::Open),
            Err(CurveError::ConditionNotFinite { knot: 4, .. })
        ));
        // An overflowing pair of conditions is an error naming the segment, not a NaN curve.
        let mut huge = conditions.clone();
        huge[3].leaving = [1e308, -1e308];
        let c = Curve::per_knot(k.clone(), huge, Ends::Open).unwrap();
        assert!(c.segment_bases().is_err() || c.segment_count().is_err());
    }
}

#[cfg(test)]
mod joint_tests {
    use super::*;
    use crate::spline::{MSplineParams, reference};
    use glam::DVec4;

    /// Per knot: M-spline knots are G1 with their own ratio g/(1 − g) (C1 where g = 0.5), a
    /// Kochanek–Bartels key with continuity is not G1 and one without is; compared with finite
    /// differences of the reference's vertices at the joints.
    #[test]
    fn joints_report_each_knots_continuity() {
        let knots: Vec<DVec4> = (0..7)
            .map(|k| DVec4::new(k as f64, ((3 * k) % 5) as f64, 0.3 * (k as f64).cos(), 1.0))
            .collect();
        let g = [0.5, 0.5, 0.3, 0.5, 0.7, 0.5, 0.5];
        let mut conditions: Vec<KnotConditions> = g
            .iter()
            .map(|&g| {
                KnotConditions::mspline(MSplineParams {
                    g,
                    ..Default::default()
                })
            })
            .collect();
        conditions[5] = KnotConditions::kochanek_bartels(0.0, 0.6, 0.0);
        let curve = Curve::per_knot(knots.clone(), conditions, Ends::Open).unwrap();
        let found = joints(&curve).unwrap();
        assert_eq!(
            found.iter().map(|j| j.knot).collect::<Vec<_>>(),
            vec![2, 3, 4]
        );
        let (points, bases) = (
            curve.control_points().unwrap(),
            curve.segment_bases().unwrap(),
        );
        for (n, joint) in found.iter().enumerate() {
            assert!(joint.c0, "{joint:?}");
            // Finite differences of the reference on either side of the joint.
            let h = 1e-6;
            let (a, b) = (bases.get(n), bases.get(n + 1));
            let (wa, wb) = (
                reference::window(&points, n).unwrap(),
                reference::window(&points, n + 1).unwrap(),
            );
            let d_in = (reference::eval(a, wa, 1.0) - reference::eval(a, wa, 1.0 - h)) / h;
            let d_out = (reference::eval(b, wb, h) - reference::eval(b, wb, 0.0)) / h;
            let rho = g[joint.knot] / (1.0 - g[joint.knot]);
            assert!(
                (d_in - d_out * rho).truncate().length() < 1e-4 * (1.0 + d_in.length()),
                "{joint:?}"
            );
            assert_eq!(joint.c1, (g[joint.knot] - 0.5).abs() < 1e-15, "{joint:?}");
            let r = joint.g1.expect("G1");
            assert!((r - rho).abs() < 1e-9, "{joint:?}");
        }
        // Knot 5 (continuity 0.6) joins segments 3 and 4 of a longer open curve: not G1 there.
        let mut longer = curve.clone();
        longer.knots.push(DVec4::new(8.0, 1.0, 0.0, 1.0));
        longer
            .conditions
            .as_mut()
            .unwrap()
            .push(KnotConditions::kochanek_bartels(0.0, 0.0, 0.0));
        let at5 = joints(&longer)
            .unwrap()
            .into_iter()
            .find(|j| j.knot == 5)
            .unwrap();
        assert!(at5.c0 && !at5.c1 && at5.g1.is_none(), "{at5:?}");
        let cr = Curve::per_knot(
            knots.clone(),
            vec![KnotConditions::kochanek_bartels(0.0, 0.0, 0.0); 7],
            Ends::Closed,
        )
        .unwrap();
        let all = joints(&cr).unwrap();
        assert_eq!(all.len(), 7);
        assert!(
            all.iter().all(|j| j.c0 && j.c1 && j.g1 == Some(1.0)),
            "{all:?}"
        );
    }
}
