//! The benchmark's curve, shared by every row and the divan harness in `benches/`.

use matspline::glam::DVec4;
use matspline::{Basis, Curve, Ends};

/// The benchmark's curve: `segments` open segments through a deterministic helix.
pub fn workload(basis: &Basis, segments: u64) -> Curve {
    let knots = (0..segments + 3)
        .map(|k| {
            let a = k as f64 * 0.05;
            DVec4::new(
                a.cos() * (2.0 + (a * 0.1).sin()),
                a.sin() * 2.0,
                a * 0.1,
                1.0,
            )
        })
        .collect();
    Curve::new(knots, *basis, Ends::Open)
}
