//! What the GPU test files share: one device and one tessellator for the whole test binary.
#![allow(dead_code)]

use matspline::Tessellator;
use matspline::headless::{self, Headless};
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
