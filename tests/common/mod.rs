//! What the GPU test files share: one device and one tessellator for the whole test binary, and
//! the golden-image comparison.
//!
//! Golden images live in `assets/golden/`. They are compared with NVIDIA's FLIP (`nv-flip`, as wgpu
//! and Vello do): the mean error over the image must stay below [`FLIP_MEAN`], never bit-exact,
//! because rasterisation changes a little between Mesa releases and GPUs. On failure the test writes
//! `NAME-actual.png` and `NAME-difference.png` and names them. `MATSPLINE_BLESS=1` rewrites the
//! references.
#![allow(dead_code)]

#[cfg(feature = "gpu")]
use matspline::Tessellator;
#[cfg(feature = "gpu")]
use matspline::gpu::headless::{self, Headless};
use matspline::{Basis, Curve, Ends, MSplineParams};
use std::path::{Path, PathBuf};
#[cfg(feature = "gpu")]
use std::sync::OnceLock;

pub mod inputs;

/// A long open curve of `segments` segments through a deterministic 3D helix (the benchmark's
/// shape: a radius that wanders, a slow climb), for tests that need millions of vertices.
pub fn workload(basis: &Basis, segments: u64) -> Curve {
    let knots = (0..segments + 3)
        .map(|k| {
            let a = k as f64 * 0.05;
            let r = 2.0 + (a * 0.1).sin();
            glam::DVec4::new(a.cos() * r, a.sin() * 2.0, a * 0.1, 1.0)
        })
        .collect();
    Curve::new(knots, *basis, Ends::Open)
}

/// Mean FLIP error allowed against a golden image. A picture whose curves moved by one pixel scores
/// about 0.02 here; lavapipe run to run scores 0.
#[cfg(feature = "render")]
pub const FLIP_MEAN: f32 = 0.005;

/// A device and the pipelines built on it.
#[cfg(feature = "gpu")]
pub struct Gpu {
    /// The headless device.
    pub headless: Headless,
    /// The tessellator on it.
    pub tessellator: Tessellator,
}

/// The shared GPU, or `None` when `MATSPLINE_SKIP_GPU_TESTS=1`. Without that variable a missing
/// adapter fails the test: CI must never pass by skipping the GPU.
#[cfg(feature = "gpu")]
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
        3 => Basis::tense_bspline(p[0]).unwrap(),
        4 => Basis::cardinal(p[0]).unwrap(),
        5 => Basis::catmull_rom(),
        6 => Basis::ease(),
        7 => Basis::skew_left(),
        8 => Basis::skew_right(),
        9 => Basis::left(),
        10 => Basis::right(),
        11 => Basis::tspline(p[0], p[1]).unwrap(),
        12 => Basis::dspline(p[0], p[1]).unwrap(),
        13 => Basis::mspline(MSplineParams {
            i: p[0],
            s: p[1],
            g: 0.1 + 0.8 * p[2],
            t: 4.0 * p[3],
            d: p[4],
        })
        .unwrap(),
        14 => Basis::bezier(),
        _ => Basis::cardinal_one(),
    }
}
#[cfg(feature = "render")]
/// `target/tmp/golden/`, where failed comparisons leave their pictures.
pub fn out_dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[cfg(feature = "render")]
fn rgb(img: &image::RgbaImage) -> nv_flip::FlipImageRgb8 {
    let rgb = image::DynamicImage::ImageRgba8(img.clone()).to_rgb8();
    nv_flip::FlipImageRgb8::with_data(img.width(), img.height(), rgb.as_raw())
}

#[cfg(feature = "render")]
/// Compares `actual` with `assets/golden/NAME.png` (or, with `MATSPLINE_BLESS=1`, replaces it).
pub fn golden(name: &str, actual: &image::RgbaImage) {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("assets/golden")
        .join(format!("{name}.png"));
    if std::env::var("MATSPLINE_BLESS").as_deref() == Ok("1") {
        std::fs::create_dir_all(reference.parent().unwrap()).unwrap();
        actual.save(&reference).unwrap();
        eprintln!("blessed {}", reference.display());
        return;
    }
    let expected = image::open(&reference)
        .unwrap_or_else(|e| {
            panic!(
                "{}: {e}; run with MATSPLINE_BLESS=1 to create it",
                reference.display()
            )
        })
        .to_rgba8();
    let actual_path = out_dir().join(format!("{name}-actual.png"));
    assert_eq!(
        expected.dimensions(),
        actual.dimensions(),
        "{name}: size differs from {}",
        reference.display()
    );
    let error = flip(&expected, actual);
    let mean = nv_flip::FlipPool::from_image(&error).mean();
    if mean > FLIP_MEAN {
        actual.save(&actual_path).unwrap();
        let diff_path = out_dir().join(format!("{name}-difference.png"));
        let diff = error.apply_color_lut(&nv_flip::magma_lut());
        image::RgbImage::from_raw(diff.width(), diff.height(), diff.to_vec())
            .unwrap()
            .save(&diff_path)
            .unwrap();
        panic!(
            "{name}: mean FLIP error {mean:.4} > {FLIP_MEAN} against {}; see {} and {}",
            reference.display(),
            actual_path.display(),
            diff_path.display()
        );
    }
}

#[cfg(feature = "render")]
fn flip(a: &image::RgbaImage, b: &image::RgbaImage) -> nv_flip::FlipImageFloat {
    nv_flip::flip(rgb(a), rgb(b), nv_flip::DEFAULT_PIXELS_PER_DEGREE)
}

#[cfg(feature = "render")]
/// The mean FLIP error between two pictures of the same size.
pub fn flip_mean(a: &image::RgbaImage, b: &image::RgbaImage) -> f32 {
    nv_flip::FlipPool::from_image(&flip(a, b)).mean()
}

/// A fresh-enough scratch folder `target/tmp/GROUP/NAME` for one test.
pub fn scratch(group: &str, name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// How far a GPU position of `c` may be from the f64 reference: `1e-5 · (1 + max |P|) · max(1, max |M|)`
/// over its control points `P` (the knots, and a pinned curve's phantom knots); a derivative may be
/// 3× that far.
///
/// The `f32` evaluation sums products of matrix entries and control points, so its rounding error
/// grows with both; a basis with large entries (a Beta-spline of high tension, an M-spline with
/// large `t`) amplifies it past what the knots alone would say, and so does a phantom knot far out
/// (pinning divides by the basis's weight of the phantom, which can be small). A derivative's power row `[3t² 2t 1 0]`
/// weighs the matrix up to 1.5× more than `[t³ t² t 1]`, and the `f32` rounding of `t` itself
/// moves it by `|S''| · δt`.
pub fn gpu_tolerance(c: &Curve) -> f64 {
    let scale = c
        .control_points()
        .unwrap_or_else(|_| c.knots.clone())
        .iter()
        .map(|k| k.abs().max_element())
        .fold(0.0, f64::max);
    let magnitude = c
        .segment_bases()
        .map(|b| b.iter().map(|b| b.magnitude()).fold(0.0, f64::max))
        .unwrap_or(c.basis.magnitude());
    1e-5 * (1.0 + scale) * magnitude.max(1.0)
}

/// `curve` with parameters that vary along it, where `how` is 1 or 2 (0: `curve` as it is):
/// 1 gives knot `k` the M-spline conditions of family `which` (as [`family`] numbers them) at the
/// parameters `p[5k .. 5k + 5]`, through the M-spline parameters of its matrix (a family that is
/// not an M-spline, Bézier, stays uniform); 2 gives every knot its own Kochanek–Bartels key
/// (tension −0.5 … 1, continuity and bias −0.8 … 0.8).
pub fn vary(curve: Curve, which: usize, how: usize, p: &[f64]) -> Curve {
    use matspline::spline::per_knot::KnotConditions;
    let m = curve.knots.len();
    let at = |k: usize| &p[(5 * k) % p.len()..][..5];
    let conditions: Option<Vec<KnotConditions>> = match how {
        1 => (0..m)
            .map(|k| {
                matspline::spline::analysis::m_spline(&family(which, at(k)))
                    .ok()
                    .map(KnotConditions::mspline)
            })
            .collect(),
        2 => Some(
            (0..m)
                .map(|k| {
                    let q = at(k);
                    KnotConditions::kochanek_bartels(
                        -0.5 + 1.5 * q[0],
                        -0.8 + 1.6 * q[1],
                        -0.8 + 1.6 * q[2],
                    )
                })
                .collect(),
        ),
        _ => None,
    };
    match conditions {
        Some(cs) if curve.basis.step() == 1 => {
            Curve::per_knot(curve.knots.clone(), cs, curve.ends).unwrap_or(curve)
        }
        _ => curve,
    }
}

/// The first four of `points` as a segment's window (the reference's evaluators take exactly four).
pub fn win(points: &[glam::DVec4]) -> &[glam::DVec4; 4] {
    points
        .first_chunk()
        .expect("a window of four control points")
}

/// A curve's vertex range as the `usize` range that indexes a `Vec` of its vertices.
pub fn range(r: Option<std::ops::Range<u32>>) -> std::ops::Range<usize> {
    let r = r.expect("the curve is in the batch");
    r.start as usize..r.end as usize
}

/// A valid knot count near `m` (at least 4, or 3 for a closed step-3 curve) for `basis` and `ends`:
/// `3n + 1` knots for an open or pinned step-3 basis, `3n` for a closed one, anything from 4 else.
pub fn valid_count(m: usize, basis: &Basis, ends: Ends) -> usize {
    let step = basis.step();
    match (step, ends) {
        (1, _) => m.max(4),
        (_, Ends::Closed) => (m / step).max(1) * step,
        _ => ((m.max(4) - 4) / step) * step + 4,
    }
}

/// The first `bytes` bytes of `buffer` (a `COPY_SRC` buffer), copied back. Blocks.
#[cfg(feature = "gpu")]
pub fn read_buffer(
    device: &matspline::wgpu::Device,
    queue: &matspline::wgpu::Queue,
    buffer: &matspline::wgpu::Buffer,
    bytes: u64,
) -> Vec<u8> {
    use matspline::wgpu;
    let staging = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test read-back"),
        size: bytes.max(4).next_multiple_of(4),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    encoder.copy_buffer_to_buffer(buffer, 0, &staging, 0, bytes.max(4).next_multiple_of(4));
    queue.submit([encoder.finish()]);
    let slice = staging.slice(..);
    slice.map_async(wgpu::MapMode::Read, |r| r.expect("maps"));
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the device finishes");
    let out = slice.get_mapped_range().expect("mapped")[..bytes as usize].to_vec();
    staging.unmap();
    out
}
