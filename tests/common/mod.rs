//! What the GPU test files share: one device and one tessellator for the whole test binary.
#![allow(dead_code)]

use matspline::headless::{self, Headless};
use matspline::{Basis, MSplineParams, Tessellator};
use std::sync::OnceLock;

/// A device and the pipelines built on it.
pub struct Gpu {
    /// The headless device.
    pub headless: Headless,
    /// The tessellator on it.
    pub tessellator: Tessellator,
}

/// The shared GPU, or `None` when `MATSPLINE_SKIP_GPU_TESTS=1`. Without that variable a missing
/// adapter fails the test: CI must never pass by skipping the GPU.
pub fn gpu() -> Option<&'static Gpu> {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    if std::env::var("MATSPLINE_SKIP_GPU_TESTS").as_deref() == Ok("1") {
        eprintln!("MATSPLINE_SKIP_GPU_TESTS=1: skipping a GPU test");
        return None;
    }
    Some(GPU.get_or_init(|| {
        let headless = headless::device().unwrap_or_else(|e| {
            panic!("{e} (set MATSPLINE_SKIP_GPU_TESTS=1 to skip GPU tests deliberately)")
        });
        let tessellator =
            Tessellator::new(&headless.device).expect("the tessellation pipeline builds");
        Gpu {
            headless,
            tessellator,
        }
    }))
}

/// Every family of the memo (index modulo 16: the 15 families, Bézier and the c = 1 matrix), with
/// parameters drawn from `p` (five numbers in [0, 1]) mapped to sensible ranges.
pub fn family(which: usize, p: &[f64]) -> Basis {
    match which % 16 {
        0 => Basis::bspline(),
        1 => Basis::beta(0.2 + 2.8 * p[0], 10.0 * p[1]).unwrap(),
        2 => Basis::beta_gamma(-0.9 + 0.8 * p[0], 0.1 + 0.9 * p[1]).unwrap(),
        3 => Basis::tense_bspline(p[0]),
        4 => Basis::cardinal(p[0]),
        5 => Basis::catmull_rom(),
        6 => Basis::ease(),
        7 => Basis::skew_left(),
        8 => Basis::skew_right(),
        9 => Basis::left(),
        10 => Basis::right(),
        11 => Basis::tspline(p[0], p[1]),
        12 => Basis::dspline(p[0], p[1]),
        13 => Basis::mspline(MSplineParams {
            i: p[0],
            s: p[1],
            g: 0.1 + 0.8 * p[2],
            t: 4.0 * p[3],
            d: p[4],
        }),
        14 => Basis::bezier(),
        _ => Basis::cardinal_one(),
    }
}
