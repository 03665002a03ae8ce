//! Structured fuzzers, one per parser: basis specification strings, JSON and CSV knot files, scene
//! files and strand files. Each generates inputs near the format (its keys, numbers at the edges of
//! `f64` and `f32`, wrong types, truncations, stray bytes) as well as arbitrary text, and checks
//! that parsing never panics and that what parses is usable: every matrix, knot and value finite,
//! every downstream step (the CPU reference, the SVG, the GPU where a test has one) either an
//! error or a finite answer that agrees with the reference.
//!
//! `cargo test` runs a bounded number of cases per target ([`CASES`]); `MATSPLINE_FUZZ_CASES=N`
//! runs `N` of each, as a longer run would.

mod common;

use glam::DVec4;
use matspline::formats::knot_file::{self, FileCurve, Format};
use matspline::spline::{bezier, reference, spec};
use matspline::{Basis, Curve, Ends};
use proptest::prelude::*;

use common::inputs::*;

// ---------------------------------------------------------------------------------------------
// What every parsed result must be.

/// A parsed basis is finite, has a step in 1..=4, and its matrix written out as a `matrix(…)`
/// specification (shortest round-trip decimals) parses back to it exactly.
fn check_basis(b: &Basis, from: &str) -> Result<(), TestCaseError> {
    let m = b.matrix();
    prop_assert!(
        m.iter().flatten().all(|x| x.is_finite()),
        "`{from}` parsed to a non-finite matrix {m:?}"
    );
    prop_assert!((1..=4).contains(&b.step()), "`{from}`: step {}", b.step());
    let entries: Vec<String> = m.iter().flatten().map(|x| format!("{x:?}")).collect();
    let written = format!("matrix({}, step={})", entries.join(", "), b.step());
    let again = spec::parse(&written);
    prop_assert!(
        again.is_ok(),
        "`{written}` (from `{from}`) does not parse: {again:?}"
    );
    prop_assert_eq!(again.unwrap().matrix(), m, "`{}` from `{}`", written, from);
    Ok(())
}

/// Every step downstream of a parsed knot file: each curve is an error or evaluates to finite
/// vertices in the reference, and the SVG is an error or finite. Returns the curves that are
/// valid, for the GPU.
fn check_curves(file: &[FileCurve], from: &str) -> Result<Vec<Curve>, TestCaseError> {
    let mut curves = Vec::new();
    for fc in file {
        prop_assert!(
            fc.knots.iter().all(|k| k.is_finite()),
            "{from}: {} has a non-finite knot",
            fc.origin
        );
        if let Some(b) = &fc.basis {
            check_basis(b, &fc.origin)?;
        }
        // As the command line makes it: per-knot parameters resolved against the curve's family.
        let default = spec::parse_family("bspline").expect("a family");
        let Ok(c) = fc.clone().into_curve(Some(&default), Ends::Pinned) else {
            continue;
        };
        if c.segment_count().is_err() {
            continue;
        }
        match reference::uniform(&c, 3) {
            Err(_) => continue,
            Ok(vertices) => {
                for v in vertices {
                    prop_assert!(
                        v.position.is_finite() && v.tangent.is_finite() && v.u.is_finite(),
                        "{from}: {}: a non-finite reference vertex {v:?}",
                        fc.origin
                    );
                }
            }
        }
        curves.push(c);
    }
    if let Ok(svg) = bezier::to_svg(&curves) {
        let lower = svg.to_lowercase();
        prop_assert!(
            !lower.contains("nan") && !lower.contains("inf"),
            "{from}: {svg}"
        );
    }
    Ok(curves)
}

/// On the GPU (where the test has one), a batch of `curves` is refused or agrees with the f64
/// reference vertex for vertex.
fn check_on_gpu(curves: &[Curve]) -> Result<(), TestCaseError> {
    #[cfg(feature = "gpu")]
    {
        let Some(gpu) = common::gpu() else {
            return Ok(());
        };
        if curves.is_empty() {
            return Ok(());
        }
        let Ok(batch) = matspline::Batch::uniform(curves, 3) else {
            return Ok(());
        };
        let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
        let out = gpu.tessellator.tessellate(device, queue, &batch);
        prop_assert!(out.is_ok(), "{out:?}");
        let out = out.unwrap();
        for (i, c) in curves.iter().enumerate() {
            let r = common::range(batch.curve_vertices(i));
            let want: Vec<_> = reference::uniform(c, 3).unwrap().collect();
            prop_assert_eq!(r.len(), want.len());
            let tol = common::gpu_tolerance(c);
            for (v, w) in out[r].iter().zip(&want) {
                let p = glam::Vec4::from_array(v.position).as_dvec4();
                prop_assert!(
                    (p - w.position).abs().max_element() <= tol,
                    "curve {i}: GPU {p} against {} (tolerance {tol:e})",
                    w.position
                );
            }
        }
    }
    #[cfg(not(feature = "gpu"))]
    let _ = curves;
    Ok(())
}

// ---------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    /// Specification strings: an error, or a finite basis that prints and parses back to itself.
    #[test]
    fn spec_strings(text in specs()) {
        if let Ok(b) = spec::parse(&text) {
            check_basis(&b, &text)?;
            // Its analysis and a curve through it are finite or errors, never a panic.
            let _ = matspline::spline::analysis::analyze(&b);
            let knots: Vec<DVec4> = (0..7).map(|k| DVec4::new(k as f64, (k % 3) as f64, 0.0, 1.0)).collect();
            let fc = FileCurve { knots, basis: Some(b), ends: Some(Ends::Open), origin: text.clone(), ..FileCurve::default() };
            check_curves(&[fc], &text)?;
        }
    }

    /// CSV knot files.
    #[test]
    fn csv_knot_files(text in csv_text()) {
        if let Ok(file) = knot_file::parse(&text, Format::Csv) {
            let curves = check_curves(&file, "csv")?;
            check_on_gpu(&curves)?;
        }
    }

    /// JSON knot files.
    #[test]
    fn json_knot_files(text in json_text()) {
        if let Ok(file) = knot_file::parse(&text, Format::Json) {
            let curves = check_curves(&file, "json")?;
            check_on_gpu(&curves)?;
        }
    }
}

#[cfg(feature = "render")]
proptest! {
    #![proptest_config(config())]

    /// Scene files (knot files beside them: one that exists, others that do not or must not be
    /// echoed). What parses has finite curves, and each panel's view is finite or an error.
    #[test]
    fn scene_files(text in scene_text()) {
        let dir = scene_dir();
        if let Ok(picture) = matspline::render::scene::parse_limited(&text, &dir, 1 << 20) {
            prop_assert!(picture.width > 0 && picture.height > 0);
            for panel in &picture.panels {
                let file: Vec<FileCurve> = panel
                    .curves
                    .iter()
                    .map(|pc| FileCurve {
                        knots: pc.curve.knots.clone(),
                        basis: Some(pc.curve.basis),
                        ends: Some(pc.curve.ends),
                        origin: "scene".into(),
                        ..FileCurve::default()
                    })
                    .collect();
                check_curves(&file, &text)?;
                if let Ok(view) = panel.view() {
                    prop_assert!(view.scale.is_finite() && view.offset.is_finite(), "{view:?}");
                }
            }
            render_small(picture)?;
        }
    }
}

/// Renders `picture` on the GPU (where the test has one) at a small size: its planning (panels,
/// text, dashes, line vertices) runs on whatever the scene holds, and ends in an image or an
/// error.
#[cfg(feature = "render")]
fn render_small(mut picture: matspline::render::Picture) -> Result<(), TestCaseError> {
    let Some(gpu) = common::gpu() else {
        return Ok(());
    };
    static RENDERER: std::sync::OnceLock<matspline::render::Renderer> = std::sync::OnceLock::new();
    let renderer = RENDERER.get_or_init(|| {
        let options = matspline::render::RendererOptions::png();
        matspline::render::Renderer::new(&gpu.headless.device, &gpu.tessellator, options).unwrap()
    });
    picture.width = picture.width.min(160);
    picture.height = picture.height.min(120);
    picture.samples = picture.samples.min(16);
    let (w, h) = (picture.width, picture.height);
    match renderer.render_image(&gpu.headless.device, &gpu.headless.queue, &picture) {
        Ok(image) => prop_assert_eq!(image.dimensions(), (w, h)),
        // A validation error is the renderer's fault: what a scene cannot be is an input error.
        Err(e) => prop_assert!(
            !matches!(
                e,
                matspline::render::RenderError::Gpu(matspline::GpuError::Validation(_))
            ),
            "{e}"
        ),
    }
    Ok(())
}

#[cfg(feature = "render")]
fn scene_dir() -> std::path::PathBuf {
    static DIR: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let d = common::scratch("fuzz", "scene");
        std::fs::write(d.join("k.csv"), "0,0\n1,2\n3,2\n4,0\n").unwrap();
        d
    })
    .clone()
}

/// Renders `groom` as `matspline hair` would, at a small size (where the test has a GPU): an
/// image or an error.
#[cfg(feature = "hair")]
fn render_groom(groom: &matspline::hair::Groom) -> Result<(), TestCaseError> {
    use matspline::hair::{HairRenderer, HairScene};
    let Some(gpu) = common::gpu() else {
        return Ok(());
    };
    static RENDERER: std::sync::OnceLock<HairRenderer> = std::sync::OnceLock::new();
    let renderer = RENDERER.get_or_init(|| {
        HairRenderer::new(
            &gpu.headless.device,
            &gpu.tessellator,
            HairRenderer::png_options(),
        )
        .unwrap()
    });
    let scene = HairScene::framing(groom, 96, 64, 4);
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    match renderer.render_image(device, queue, groom, &scene) {
        Ok(image) => prop_assert_eq!(image.dimensions(), (96, 64)),
        Err(e) => prop_assert!(
            !matches!(
                e,
                matspline::hair::HairError::Gpu(matspline::GpuError::Validation(_))
            ),
            "{e}"
        ),
    }
    Ok(())
}

#[cfg(feature = "hair")]
proptest! {
    #![proptest_config(config())]

    /// Strand files: what parses becomes a groom, or an error; its strands are finite and their
    /// knots are the file's.
    #[test]
    fn strand_files(text in strand_text()) {
        if let Ok(file) = matspline::hair::parse(&text, Format::Json) {
            let points: usize = file.curves.iter().map(|c| c.knots.len()).sum();
            if let Some(normals) = &file.normals {
                prop_assert_eq!(normals.len(), file.curves.len());
            }
            check_curves(&file.curves, &text)?;
            if let Ok(groom) = file.into_groom(&spec::parse_family("bspline").unwrap(), Ends::Pinned) {
                prop_assert_eq!(groom.knot_count(), points);
                for s in &groom.strands {
                    prop_assert!(s.knots.iter().all(|k| k.is_finite()));
                }
                render_groom(&groom)?;
            }
        }
    }
}
/// The fuzzers reach past the parsers: a fuzzer whose every input is refused would pass while
/// checking nothing downstream. At least a fifth of the inputs of each parse and go on (for knot
/// and strand files, to a batch the GPU accepts or a groom).
#[test]
fn the_fuzzers_reach_past_the_parsers() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    let mut r = TestRunner::deterministic();
    let n = 300;
    let mut draw = |s: &dyn Fn(&mut TestRunner) -> String| s(&mut r);
    let mut deep = [0; 5];
    let usable = |c: Result<Vec<Curve>, TestCaseError>| {
        #[cfg(feature = "gpu")]
        return c.is_ok_and(|c| !c.is_empty() && matspline::Batch::uniform(&c, 3).is_ok());
        #[cfg(not(feature = "gpu"))]
        return c.is_ok_and(|c| !c.is_empty());
    };
    for _ in 0..n {
        let t = draw(&|r| specs().new_tree(r).unwrap().current());
        deep[0] += spec::parse(&t).is_ok() as u32;
        let t = draw(&|r| csv_text().new_tree(r).unwrap().current());
        if let Ok(f) = knot_file::parse(&t, Format::Csv) {
            deep[1] += usable(check_curves(&f, "")) as u32;
        }
        let t = draw(&|r| json_text().new_tree(r).unwrap().current());
        if let Ok(f) = knot_file::parse(&t, Format::Json) {
            deep[2] += usable(check_curves(&f, "")) as u32;
        }
        #[cfg(feature = "render")]
        {
            let t = draw(&|r| scene_text().new_tree(r).unwrap().current());
            if let Ok(p) = matspline::render::scene::parse_limited(&t, &scene_dir(), 1 << 20) {
                deep[3] += p.panels.iter().any(|p| !p.curves.is_empty()) as u32;
            }
        }
        #[cfg(not(feature = "render"))]
        {
            deep[3] = n;
        }
        #[cfg(feature = "hair")]
        {
            let t = draw(&|r| strand_text().new_tree(r).unwrap().current());
            if let Ok(f) = matspline::hair::parse(&t, Format::Json) {
                deep[4] += f
                    .into_groom(&spec::parse_family("bspline").unwrap(), Ends::Pinned)
                    .is_ok() as u32;
            }
        }
        #[cfg(not(feature = "hair"))]
        {
            deep[4] = n;
        }
    }
    for (what, d) in ["spec", "csv", "json", "scene", "strand"].iter().zip(deep) {
        assert!(d * 5 >= n, "{what}: {d} of {n} inputs go past the parser");
    }
}
