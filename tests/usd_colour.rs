//! Colour from USD stages and knot files to the hair pictures: `displayColor`/`displayOpacity` read at every interpolation as Pixar's library reads them (`tests/fixtures/usd/make_colour.py`), knot-file colours written as stages Pixar reads as meant, strands drawn in their colours, the hair camera framing meshes, and mesh points beyond `f32` refused.

mod common;

use glam::{DVec3, DVec4, Mat4};
use matspline::formats::usd::{self, UsdCurves};
use matspline::formats::{Colour, NO_COLOUR, UsdOptions, knot_file};
use matspline::hair::{self, Groom, HairRenderer, HairScene};
use matspline::spline::{bezier, spec};
use matspline::{Basis, Curve, Ends};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/usd/colour")
        .join(name)
}

fn truth(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(fixture(name)).unwrap()).unwrap()
}

fn rgb(v: &Value) -> DVec3 {
    DVec3::new(
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    )
}

fn close(a: DVec4, b: DVec4, what: &str) {
    assert!((a - b).abs().max_element() < 1e-6, "{what}: {a} != {b}");
}

/// A primvar of Pixar's truth: its interpolation and values (colours as `x, y, z`, opacities in
/// `x`).
fn primvar(p: &Value, name: &str) -> Option<(String, Vec<DVec4>)> {
    let pv = p.get(name)?;
    let values = pv["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| match v.as_f64() {
            Some(x) => DVec4::new(x, 0.0, 0.0, 0.0),
            None => rgb(v).extend(0.0),
        })
        .collect();
    Some((pv["interpolation"].as_str().unwrap().to_string(), values))
}

/// Each segment's `(start, end)` from USD's varying values of one curve of `m` points (the
/// layout `Shape::varying` documents, Pixar's `ComputeVaryingDataSize`).
fn varying_pairs(v: &[DVec4], segments: usize, linear: bool, wrap: &str) -> Vec<(DVec4, DVec4)> {
    (0..segments)
        .map(|i| match (linear, wrap) {
            (false, "periodic") => (v[i], v[(i + 1) % v.len()]),
            (false, "pinned") if i == 0 => (v[0], v[0]),
            (false, "pinned") if i + 1 == segments => (v[v.len() - 1], v[v.len() - 1]),
            (false, "pinned") => (v[i - 1], v[i]),
            _ => (v[i], v[i + 1]),
        })
        .collect()
}

/// The number of values curve `m` takes of data of `interpolation`, as Pixar sizes it.
fn per_curve(interpolation: &str, m: usize, linear: bool, wrap: &str, basis: &str) -> usize {
    let step = if basis == "bezier" { 3 } else { 1 };
    match (interpolation, linear, wrap) {
        ("constant", ..) => 0,
        ("uniform", ..) => 1,
        ("vertex", ..) => m,
        (_, true, "periodic") => m + 1,
        (_, true, _) => m,
        (_, false, "periodic") => m / step,
        _ => (m - 4) / step + 2,
    }
}

/// Every interpolation USD allows on curves (constant, uniform, vertex, varying on open, pinned,
/// periodic, linear and Bézier curves, Hermite curves, opacity alone, time samples) reads as the
/// colours Pixar's library reads: one per curve where both primvars are per curve, else one per
/// knot, per-point values at the points (through the basis) and varying values at the segment
/// ends of the exact Bézier form, linear across each segment.
#[test]
fn every_interpolation_reads_as_pixar_reads_it() {
    let t = truth("interpolations.json");
    let prims = usd::read(&fixture("interpolations.usda"), &UsdOptions::default()).unwrap();
    let mut seen = 0;
    for p in t["prims"].as_array().unwrap() {
        let path = p["path"].as_str().unwrap();
        if path == "/World/timed" {
            continue;
        }
        let ours: &UsdCurves = prims.iter().find(|u| u.path == path).unwrap();
        let colours = ours.colours.as_ref().expect(path);
        let colour = primvar(p, "displayColor");
        let opacity = primvar(p, "displayOpacity");
        let counts: Vec<usize> = p["counts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_u64().unwrap() as usize)
            .collect();
        let hermite = p["type"] == "HermiteCurves";
        let linear = p["curveType"] == "linear";
        let wrap = p["wrap"].as_str().unwrap_or("nonperiodic");
        let basis = p["basis"].as_str().unwrap_or("");
        let (mut first, mut first_c, mut first_o) = (0, 0, 0);
        for (c, &m) in counts.iter().enumerate() {
            let what = format!("{path}, curve {c}");
            // The values of this curve: (interpolation, its values).
            let take = |pv: &Option<(String, Vec<DVec4>)>, first: &mut usize| {
                pv.as_ref().map(|(i, v)| {
                    let n = per_curve(i, m, linear, wrap, basis);
                    let mine = match i.as_str() {
                        "constant" => vec![v[0]],
                        _ => v[*first..*first + n].to_vec(),
                    };
                    *first += n;
                    (i.clone(), mine)
                })
            };
            let cv = take(&colour, &mut first_c);
            let ov = take(&opacity, &mut first_o);
            first += m;
            let per = |pv: &Option<(String, Vec<DVec4>)>| {
                pv.as_ref()
                    .is_none_or(|(i, _)| i == "constant" || i == "uniform")
            };
            let at = |pv: &Option<(String, Vec<DVec4>)>, k: usize, default: DVec4| match pv {
                None => default,
                Some((i, v)) if i == "constant" || i == "uniform" => v[0],
                Some((_, v)) => v[k],
            };
            let rgba = |k: usize| {
                let c = at(&cv, k, NO_COLOUR).truncate();
                c.extend(at(&ov, k, DVec4::ONE).x)
            };
            match (&colours[c], per(&cv) && per(&ov)) {
                (Colour::Curve(got), true) => close(*got, rgba(0), &what),
                (Colour::Knots(knots), false) => {
                    let varying = |pv: &Option<(String, Vec<DVec4>)>| {
                        pv.as_ref().is_some_and(|(i, _)| i == "varying")
                    };
                    if varying(&cv) || varying(&ov) {
                        // The exact Bézier form: 3n + 1 control colours.
                        let segments = (knots.len() - 1) / 3;
                        assert_eq!(3 * segments + 1, knots.len(), "{what}");
                        for (name, pv, channel) in [("colour", &cv, 0..3), ("opacity", &ov, 3..4)] {
                            let Some((i, v)) = pv else { continue };
                            if i != "varying" {
                                continue;
                            }
                            let v: Vec<DVec4> = match name {
                                "colour" => v.clone(),
                                _ => v.iter().map(|x| DVec4::new(0.0, 0.0, 0.0, x.x)).collect(),
                            };
                            for (s, (a, b)) in varying_pairs(&v, segments, linear, wrap)
                                .into_iter()
                                .enumerate()
                            {
                                for j in 0..4 {
                                    let want = a + (b - a) * (j as f64 / 3.0);
                                    let got = knots[3 * s + j];
                                    for ch in channel.clone() {
                                        assert!(
                                            (got[ch] - want[ch]).abs() < 1e-6,
                                            "{what}: {name} of segment {s}, control {j}: {got} != {want}"
                                        );
                                    }
                                }
                            }
                        }
                        // Per point opacity through Catmull-Rom: each segment starts at its
                        // second knot.
                        if let Some((i, v)) = &ov
                            && i == "vertex"
                            && basis == "catmullRom"
                            && wrap == "nonperiodic"
                        {
                            for s in 0..segments {
                                let got = knots[3 * s].w;
                                assert!((got - v[s + 1].x).abs() < 1e-6, "{what}: {got}");
                            }
                        }
                        if let Some((i, v)) = &ov
                            && i == "constant"
                        {
                            assert!(knots.iter().all(|k| (k.w - v[0].x).abs() < 1e-6));
                        }
                    } else if hermite {
                        // P₀ T₀ P₁ T₁ …: the values at the even knots.
                        assert_eq!(knots.len(), 2 * m, "{what}");
                        for k in 0..m {
                            close(knots[2 * k], rgba(k), &what);
                        }
                    } else {
                        assert_eq!(knots.len(), m, "{what}");
                        for (k, &got) in knots.iter().enumerate() {
                            close(got, rgba(k), &format!("{what}, knot {k}"));
                        }
                    }
                }
                (other, per_curve) => panic!("{what}: {other:?}, per curve {per_curve}"),
            }
            seen += 1;
        }
        let _ = first;
    }
    assert!(seen >= 18, "{seen} curves checked");
}

/// Time samples: the stage's start time without `--time`, linear between samples with it.
#[test]
fn timed_colours_follow_the_time_asked_for() {
    let t = truth("interpolations.json");
    let timed = t["prims"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["path"] == "/World/timed")
        .unwrap();
    let at5 = rgb(&timed["displayColor"]["valuesAt5"][0]).extend(1.0);
    for (time, want) in [
        (None, DVec4::new(1.0, 0.0, 0.0, 1.0)),
        (Some(5.0), at5),
        (Some(10.0), DVec4::new(0.0, 0.0, 1.0, 1.0)),
        (Some(20.0), DVec4::new(0.0, 0.0, 1.0, 1.0)),
    ] {
        let options = UsdOptions {
            time,
            ..UsdOptions::default()
        };
        let prims = usd::read(&fixture("interpolations.usda"), &options).unwrap();
        let p = prims.iter().find(|p| p.path == "/World/timed").unwrap();
        match &p.colours.as_ref().unwrap()[0] {
            Colour::Curve(c) => close(*c, want, &format!("{time:?}")),
            other => panic!("{other:?}"),
        }
    }
}

/// Bad colours are refused by the attribute and index at fault.
#[test]
fn bad_colours_are_refused_by_attribute_and_index() {
    for (file, starts) in [
        (
            "bad/colour_uniform_wrong_count.usda",
            "/World/curves.primvars:displayColor: 3 values, uniform data needs one per curve (2)",
        ),
        (
            "bad/colour_varying_wrong_count.usda",
            "/World/curves.primvars:displayColor: 9 values, varying data needs one per segment end",
        ),
        (
            "bad/opacity_not_finite.usda",
            "/World/curves.primvars:displayOpacity: [1] is not finite",
        ),
    ] {
        let e = usd::read(&fixture(file), &UsdOptions::default()).unwrap_err();
        assert!(e.to_string().starts_with(starts), "{file}: {e}");
    }
}

/// A mesh point beyond `f32`'s range (a `point3d[]` of 1e39) is refused by mesh, attribute and
/// index where meshes are read; the curves alone still read.
#[test]
fn mesh_points_beyond_f32_are_refused() {
    let path = fixture("mesh_far.usda");
    let e = usd::read_with_meshes(&path, &UsdOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/World/far.points: [1] is (1000000000000000000000000000000000000000, 0, 0), beyond the range of f32"),
        "{e}"
    );
    assert_eq!(
        usd::read(&path, &UsdOptions::default()).unwrap()[0].path,
        "/World/strand"
    );
}

/// The curves of knot file `name` and their colours.
/// A knot file's curves, their colours, and their families' specs (what `matspline usd` records).
fn knot_curves(name: &str) -> (Vec<Curve>, Vec<Option<Colour>>, Vec<Option<String>>) {
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for fc in knot_file::load(&fixture(name)).unwrap() {
        out.1.push(fc.colour.clone());
        out.2.push(fc.family.as_ref().map(|f| f.to_spec()));
        out.0.push(fc.into_curve(None, Ends::Open).unwrap());
    }
    out
}

/// A knot file's colours, written: the stage is the committed one (`matspline usd` wrote it,
/// Pixar's library read it: `written_*.json`), Pixar reads the interpolation and the values meant
/// (per curve: the colour; per knot: the colour curve's exact Bézier control values, vertex on
/// the Bézier prim), and matspline reads back the same colours.
#[test]
fn knot_file_colours_are_written_as_pixar_reads_them() {
    for (w, interpolation) in [
        ("constant", "constant"),
        ("uniform", "uniform"),
        ("vertex", "vertex"),
    ] {
        let (curves, colours, families) = knot_curves(&format!("knots_{w}.json"));
        let prim = usd::bezier_prim_with("curves", &curves, &families)
            .unwrap()
            .with_colours(&curves, &colours)
            .unwrap();
        let text = usd::stage_usda(&[prim]).unwrap();
        let written = fixture(&format!("written_{w}.usda"));
        assert_eq!(
            text,
            std::fs::read_to_string(&written).unwrap(),
            "{w}: not the stage Pixar checked"
        );
        // What it means: per knot, each curve's colour curve in exact Bézier form.
        let meant: Vec<DVec4> = curves
            .iter()
            .zip(&colours)
            .flat_map(|(c, colour)| {
                let colour = colour.clone().unwrap_or(Colour::Curve(NO_COLOUR));
                match (interpolation, &colour) {
                    ("vertex", _) => bezier::join(
                        &bezier::curve_to_beziers(&colour.curve_like(c).unwrap()).unwrap(),
                    ),
                    (_, Colour::Curve(rgba)) => vec![*rgba],
                    _ => unreachable!(),
                }
            })
            .collect();
        let meant = if interpolation == "constant" {
            meant[..1].to_vec()
        } else {
            meant
        };
        let pixar = truth(&format!("written_{w}.json"));
        let p = &pixar["prims"][0];
        let (i, got) = primvar(p, "displayColor").unwrap();
        assert_eq!(i, interpolation, "{w}");
        assert_eq!(got.len(), meant.len(), "{w}");
        assert_eq!(
            p["displayColor"]["pixarSize"].as_u64().unwrap() as usize,
            meant.len()
        );
        for (k, (g, m)) in got.iter().zip(&meant).enumerate() {
            let what = format!("{w}: displayColor[{k}]");
            close(g.truncate().extend(0.0), m.truncate().extend(0.0), &what);
        }
        let opaque = meant.iter().all(|m| m.w == 1.0);
        match primvar(p, "displayOpacity") {
            None => assert!(opaque, "{w}: no displayOpacity"),
            Some((i, got)) => {
                assert_eq!(i, interpolation);
                for (k, (g, m)) in got.iter().zip(&meant).enumerate() {
                    assert!((g.x - m.w).abs() < 1e-6, "{w}: displayOpacity[{k}]");
                }
            }
        }
        assert!(
            pixar["colourValidationErrors"]
                .as_array()
                .unwrap()
                .is_empty()
        );
        // And matspline reads its own stage back into the same colours.
        let back = usd::read(&written, &UsdOptions::default()).unwrap();
        let back = back[0].colours.as_ref().unwrap();
        let mut k = 0;
        for (c, colour) in back.iter().enumerate() {
            match colour {
                Colour::Curve(rgba) => {
                    close(
                        *rgba,
                        meant[k.min(meant.len() - 1)],
                        &format!("{w}: curve {c}"),
                    );
                    k += 1;
                }
                Colour::Knots(knots) => {
                    for x in knots {
                        close(*x, meant[k], &format!("{w}: curve {c}"));
                        k += 1;
                    }
                }
            }
        }
    }
}

/// The hair groom of a strand file, Catmull-Rom pinned where the file names no basis.
fn groom_of(name: &str) -> Groom {
    hair::load(&fixture(name))
        .unwrap()
        .into_groom(&spec::parse_family("catmull-rom").unwrap(), Ends::Pinned)
        .unwrap()
}

/// The pixels within 2 of where `p` projects in `scene`.
fn pixels_at(img: &image::RgbaImage, scene: &HairScene, p: DVec3) -> Vec<[u8; 4]> {
    let aspect = scene.width as f64 / scene.height as f64;
    let clip = scene.camera.view_proj(aspect) * p.extend(1.0);
    let (x, y) = (clip.x / clip.w, clip.y / clip.w);
    let px = ((x + 1.0) / 2.0 * scene.width as f64) as i64;
    let py = ((1.0 - y) / 2.0 * scene.height as f64) as i64;
    let mut out = Vec::new();
    for dy in -2..=2 {
        for dx in -2..=2 {
            let (x, y) = (px + dx, py + dy);
            if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                out.push(img.get_pixel(x as u32, y as u32).0);
            }
        }
    }
    out
}

/// How many of `pixels` are mostly red (`red`) or mostly blue.
fn count(pixels: &[[u8; 4]], red: bool) -> usize {
    pixels
        .iter()
        .filter(|p| {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            if red {
                r > b + 40 && r > g + 40
            } else {
                b > r + 40 && b > g + 40
            }
        })
        .count()
}

fn render(groom: &Groom, scene: &HairScene) -> Option<image::RgbaImage> {
    let gpu = common::gpu()?;
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let r = HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).unwrap();
    Some(r.render_image(device, queue, groom, scene).unwrap())
}

/// Two strands of a stage, `uniform` red and blue: the pixels where each is drawn are its colour
/// (lit), and the same strands without the stage's colours are neither.
#[test]
fn strands_are_drawn_in_the_stages_colours() {
    let groom = groom_of("two_strands.usda");
    assert!(groom.colours.is_some());
    let scene = HairScene::framing(&groom, 160, 120, 8);
    let Some(img) = render(&groom, &scene) else {
        return;
    };
    let mut plain = groom.clone();
    plain.colours = None;
    let plain_img = render(&plain, &scene).unwrap();
    for (s, red) in [(0, true), (1, false)] {
        let mut hits = 0;
        let mut plain_hits = 0;
        for k in 1..4 {
            let p = groom.strands[s].knots[k].truncate();
            let px = pixels_at(&img, &scene, p);
            hits += count(&px, red);
            // Neither colour where the style draws it.
            plain_hits += count(&pixels_at(&plain_img, &scene, p), false);
            assert_eq!(count(&px, !red), 0, "strand {s}, knot {k}: {px:?}");
        }
        assert!(hits >= 15, "strand {s}: {hits} pixels of its colour");
        assert_eq!(plain_hits, 0, "strand {s} without colours");
    }
}

/// The same strands tessellated to a pixel tolerance (adaptive: the colours are an attribute of
/// the adaptive batch), and with normals too (the colours come after them): still their colours.
#[test]
fn adaptive_and_oriented_strands_keep_their_colours() {
    let groom = groom_of("two_strands.usda");
    let mut scene = HairScene::framing(&groom, 160, 120, 8);
    scene.tolerance = Some(0.5);
    let mut oriented = groom.clone();
    oriented.normals = Some(
        groom
            .strands
            .iter()
            .map(|s| Curve {
                knots: vec![DVec4::new(0.0, 0.0, 1.0, 0.0); s.knots.len()],
                ..s.clone()
            })
            .collect(),
    );
    for (g, what) in [(&groom, "adaptive"), (&oriented, "adaptive, oriented")] {
        let Some(img) = render(g, &scene) else {
            return;
        };
        for (s, red) in [(0, true), (1, false)] {
            let mut hits = 0;
            for k in 1..4 {
                let px = pixels_at(&img, &scene, g.strands[s].knots[k].truncate());
                hits += count(&px, red);
                assert_eq!(count(&px, !red), 0, "{what}: strand {s}, knot {k}");
            }
            assert!(
                hits >= 15,
                "{what}: strand {s}: {hits} pixels of its colour"
            );
        }
    }
}

/// A knot file's `color` is checked as hostile input: every fault named by its JSON path.
#[test]
fn knot_file_colours_are_checked() {
    let curve = |color: &str| {
        format!(
            r#"{{"curves": [{{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "bspline", "color": {color}}}]}}"#
        )
    };
    let parse = |text: &str| knot_file::parse(text, knot_file::Format::Json);
    for (color, starts) in [
        ("\"red\"", "curves[0].color: expected [r, g, b]"),
        ("[1, 0]", "curves[0].color: a colour has 3 or 4 numbers"),
        (
            "[1, 0, 0, 1, 1]",
            "curves[0].color: a colour has 3 or 4 numbers",
        ),
        ("[1, 0, 1.5]", "curves[0].color[2]: 1.5 is not from 0 to 1"),
        (
            "[1, -0.5, 1]",
            "curves[0].color[1]: -0.5 is not from 0 to 1",
        ),
        ("[1, \"x\", 1]", "curves[0].color[1]: expected a number"),
        (
            "[[1, 0, 0], [0, 1, 0]]",
            "curves[0].color: 2 colours for 4 knots",
        ),
        (
            "[[1, 0, 0], [0, 1, 0], 3, [0, 0, 1]]",
            "curves[0].color[2]: expected a colour",
        ),
        (
            "[[1, 0, 0], [0, 1, 0], [0, 2, 0], [0, 0, 1]]",
            "curves[0].color[2][1]: 2 is not from 0 to 1",
        ),
    ] {
        let e = parse(&curve(color)).unwrap_err().to_string();
        assert!(e.starts_with(starts), "{color}: {e}");
    }
    let ok = parse(&curve("[[1, 0, 0], [0, 1, 0, 0.5], [0, 0, 1], [1, 1, 1]]")).unwrap();
    assert_eq!(
        ok[0].colour,
        Some(Colour::Knots(vec![
            DVec4::new(1.0, 0.0, 0.0, 1.0),
            DVec4::new(0.0, 1.0, 0.0, 0.5),
            DVec4::new(0.0, 0.0, 1.0, 1.0),
            DVec4::ONE,
        ]))
    );
    let ok = parse(&curve("[0.25, 0.5, 0.75]")).unwrap();
    assert_eq!(
        ok[0].colour,
        Some(Colour::Curve(DVec4::new(0.25, 0.5, 0.75, 1.0)))
    );
}

/// A `vertex` colour from red at the root to blue at the tip: red near the root, blue near the
/// tip, along one strand.
#[test]
fn a_colour_runs_along_a_strand() {
    let groom = groom_of("along.usda");
    let scene = HairScene::framing(&groom, 120, 160, 8);
    let Some(img) = render(&groom, &scene) else {
        return;
    };
    let knots = &groom.strands[0].knots;
    let root = pixels_at(&img, &scene, knots[1].truncate());
    let tip = pixels_at(&img, &scene, knots[5].truncate());
    assert!(
        count(&root, true) >= 5 && count(&root, false) == 0,
        "{root:?}"
    );
    assert!(count(&tip, false) >= 5 && count(&tip, true) == 0, "{tip:?}");
}

/// Thinned until it is drawn as a line (its colours read per tessellated vertex, not per ribbon
/// vertex), the strand is still red near the root and blue near the tip.
#[test]
fn a_thin_strand_drawn_as_a_line_keeps_its_colours() {
    let mut groom = groom_of("along.usda");
    let scene = HairScene::framing(&groom, 120, 160, 8);
    let Some(gpu) = common::gpu() else {
        return;
    };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let r = HairRenderer::new(device, &gpu.tessellator, HairRenderer::png_options()).unwrap();
    let mut thinned = 0;
    let prepared = loop {
        let prepared = r.prepare(device, queue, &groom, &scene).unwrap();
        if prepared.drawn_as_lines() {
            break prepared;
        }
        // Three quarters as wide, until it is thin enough (the first width that is, so about
        // half a pixel: a line drawn strongly enough to show its colour).
        for k in &mut groom.strands[0].knots {
            k.w *= 0.75;
        }
        thinned += 1;
        assert!(thinned < 60, "never drawn as a line");
    };
    assert!(thinned > 0, "the fixture's strand was already thin");
    let img = r.image(device, queue, &prepared).unwrap();
    let knots = &groom.strands[0].knots;
    let root = pixels_at(&img, &scene, knots[1].truncate());
    let tip = pixels_at(&img, &scene, knots[5].truncate());
    // Faint (half a pixel's coverage over the dark backdrop), so a smaller margin than `count`'s.
    let faint = |pixels: &[[u8; 4]], red: bool| {
        pixels
            .iter()
            .filter(|p| {
                let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
                match red {
                    true => r > b + 20 && r > g + 20,
                    false => b > r + 20 && b > g + 20,
                }
            })
            .count()
    };
    assert!(
        faint(&root, true) >= 2 && faint(&root, false) == 0,
        "{root:?}"
    );
    assert!(faint(&tip, false) >= 2 && faint(&tip, true) == 0, "{tip:?}");
}

/// The hair camera frames the stage's meshes as well as its strands: every point of a mesh far
/// larger than the one strand is in view.
#[test]
fn the_hair_camera_frames_meshes_too() {
    let strand = Curve::new(
        (0..4)
            .map(|k| DVec4::new(0.0, 0.1 * k as f64, 0.0, 0.01))
            .collect(),
        Basis::catmull_rom(),
        Ends::Pinned,
    );
    let points = vec![
        DVec3::new(-5.0, -1.0, -3.0),
        DVec3::new(6.0, -1.0, 2.0),
        DVec3::new(0.0, 4.0, 5.0),
    ];
    let groom = Groom {
        strands: vec![strand],
        normals: None,
        colours: None,
        head: None,
        meshes: vec![matspline::formats::Triangles {
            points: points.clone(),
            triangles: vec![[0, 1, 2]],
        }],
    };
    let (lo, hi) = groom.bounds();
    assert_eq!(
        (lo, hi),
        (DVec3::new(-5.0, -1.0, -3.0), DVec3::new(6.0, 4.0, 5.0))
    );
    let scene = HairScene::framing(&groom, 200, 100, 4);
    let vp: Mat4 = scene.camera.view_proj(2.0).as_mat4();
    for p in points {
        let c = vp * p.as_vec3().extend(1.0);
        let ndc = c.truncate() / c.w;
        assert!(
            ndc.x.abs() <= 1.0 && ndc.y.abs() <= 1.0 && (0.0..=1.0).contains(&ndc.z),
            "{p} is out of view: {ndc}"
        );
    }
}
