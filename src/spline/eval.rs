//! One segment evaluated exactly: its window of four control points and `S(t)`, `S'(t)`, `S''(t)` in `f64`.
//!
//! Segment `i` of a curve is `S_i(t) = [t³ t² t 1] · M · [K_i … K_{i+3}]ᵀ`: the basis's weight rows
//! at `t` ([`Basis::weights`] and its derivatives) applied to the segment's window of control
//! points ([`Curve::control_points`](crate::Curve::control_points)). The reference evaluator
//! ([`super::reference`]), the exact Bézier conversion ([`super::bezier`]) and the adaptive bound
//! ([`super::flatten`]) are all built on these few lines.
//!
//! ```
//! use matspline::Basis;
//! use matspline::spline::eval::{eval, eval_d1};
//! use glam::DVec4;
//!
//! // A uniform B-spline segment starts at (K₀ + 4K₁ + K₂)/6 with slope (K₂ − K₀)/2.
//! let window = [(0.0, 0.0), (1.0, 0.0), (2.0, 2.0), (3.0, 0.0)]
//!     .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0));
//! let b = Basis::bspline();
//! assert!((eval(&b, &window, 0.0) - DVec4::new(1.0, 1.0 / 3.0, 0.0, 1.0)).length() < 1e-14);
//! assert!((eval_d1(&b, &window, 0.0) - DVec4::new(1.0, 1.0, 0.0, 0.0)).length() < 1e-14);
//! ```

use super::basis::{Basis, Weights};
use glam::DVec4;

/// A segment's window: the four control points its weights apply to.
pub type Window = [DVec4; 4];

/// The window of four control points from `first`, `None` where `points` ends before it does:
/// segment `i` of a curve is `window(&curve.control_points()?, i · step)`.
pub fn window(points: &[DVec4], first: usize) -> Option<&Window> {
    points.get(first..)?.first_chunk()
}

/// `Σ w_k · K_k` over a window.
pub fn apply(w: Weights, window: &Window) -> DVec4 {
    w[0] * window[0] + w[1] * window[1] + w[2] * window[2] + w[3] * window[3]
}

/// `S(t)` of one segment.
pub fn eval(basis: &Basis, window: &Window, t: f64) -> DVec4 {
    apply(basis.weights(t), window)
}

/// `S'(t)` of one segment, the analytic derivative.
pub fn eval_d1(basis: &Basis, window: &Window, t: f64) -> DVec4 {
    apply(basis.d1_weights(t), window)
}

/// `S''(t)` of one segment.
pub fn eval_d2(basis: &Basis, window: &Window, t: f64) -> DVec4 {
    apply(basis.d2_weights(t), window)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bspline_by_hand() {
        // One B-spline segment over (0,0) (1,0) (2,2) (3,0): S(0) = (K0 + 4K1 + K2)/6 = (1, 1/3),
        // S(1) = (K1 + 4K2 + K3)/6 = (2, 4/3), S'(0) = (K2 − K0)/2 = (1, 1), S'(1) = (K3 − K1)/2 = (1, 0),
        // S(1/2) = (K0 + 23K1 + 23K2 + K3)/48 = (1.5, 46/48).
        let k = [(0.0, 0.0), (1.0, 0.0), (2.0, 2.0), (3.0, 0.0)]
            .map(|(x, y)| DVec4::new(x, y, 0.0, 1.0));
        let b = Basis::bspline();
        let near = |a: DVec4, x: f64, y: f64| (a.x - x).abs() < 1e-14 && (a.y - y).abs() < 1e-14;
        assert!(near(eval(&b, &k, 0.0), 1.0, 1.0 / 3.0));
        assert!(near(eval(&b, &k, 1.0), 2.0, 4.0 / 3.0));
        assert!(near(eval(&b, &k, 0.5), 1.5, 46.0 / 48.0));
        assert!(near(eval_d1(&b, &k, 0.0), 1.0, 1.0));
        assert!(near(eval_d1(&b, &k, 1.0), 1.0, 0.0));
        // S'' = (K0 − 2K1 + K2)(1 − t) + (K1 − 2K2 + K3) t: (0, 2) at 0, (0, −4) at 1.
        assert!(near(eval_d2(&b, &k, 0.0), 0.0, 2.0));
        assert!(near(eval_d2(&b, &k, 1.0), 0.0, -4.0));
        assert!((eval(&b, &k, 0.3).w - 1.0).abs() < 1e-15);
    }
}
