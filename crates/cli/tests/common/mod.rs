//! What the command line's test files share: the binary, scratch folders, and whether to run the
//! commands that need a GPU.
#![allow(dead_code)]

use matspline::Tessellator;
use matspline::gpu::headless::{self, Headless};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Runs the `matspline` binary with `args`.
pub fn matspline(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_matspline"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A fresh-enough scratch folder `target/tmp/GROUP/NAME` for one test.
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// [`scratch`], emptied first: for a test whose files must not be there yet.
pub fn fresh_scratch(group: &str, name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    scratch(group, name)
}

/// A device and the pipelines built on it, for the tests that also call the library directly.
pub struct Gpu {
    /// The headless device.
    pub headless: Headless,
    /// The tessellator on it.
    pub tessellator: Tessellator,
}

/// The shared GPU, or `None` when `MATSPLINE_SKIP_GPU_TESTS=1` (the commands that need one are
/// then not run). Without that variable a missing adapter fails the test: CI must never pass by
/// skipping the GPU.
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

/// The `matspline` binary under test.
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_matspline")
}

/// The repository's root, where `tests/fixtures/`, `assets/` and `README.md` are.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}
