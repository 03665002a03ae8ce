//! The command line on USD stages and `.hair` files: `tessellate`, `hair` and `usd`.

mod common;

use glam::DVec4;
use matspline::Curve;
use matspline::formats::UsdOptions;
use matspline::formats::usd;
use matspline::spline::reference;
use std::path::{Path, PathBuf};

/// Segment `i` of `curve` at `t`, by the `f64` reference.
fn at(curve: &Curve, i: usize, t: f64) -> DVec4 {
    let points = curve.control_points().unwrap();
    reference::eval(
        &curve.basis,
        reference::window(&points, i * curve.basis.step()).unwrap(),
        t,
    )
}

fn fixture(name: &str) -> PathBuf {
    common::root().join("tests/fixtures/usd").join(name)
}

/// `tessellate --knots STAGE`: the GPU's vertices are the `f64` reference's, every basis and wrap
/// of a binary stage; a bad stage is exit 2 naming its prim and attribute; `--time` asks for USD.

#[test]
fn tessellate_reads_stages_on_the_gpu_and_the_cpu() {
    let dir = common::scratch("usd", "tessellate");
    let stage = fixture("curves.usdc");
    let run = |cpu: bool| {
        let out = dir.join(if cpu { "cpu.csv" } else { "gpu.csv" });
        let mut args = vec![
            "tessellate",
            "--knots",
            stage.to_str().unwrap(),
            "--samples",
            "5",
        ];
        args.extend(["-o", out.to_str().unwrap()]);
        if cpu {
            args.push("--cpu");
        }
        let o = common::matspline(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out).unwrap()
    };
    let cpu = run(true);
    let lines = cpu.lines().count();
    assert!(lines > 1000, "{lines} lines");
    if common::gpu().is_some() {
        let gpu = run(false);
        assert_eq!(gpu.lines().count(), lines);
        for (k, (g, c)) in gpu.lines().zip(cpu.lines()).enumerate().skip(1) {
            let parse =
                |l: &str| -> Vec<f64> { l.split(',').map(|x| x.parse().unwrap()).collect() };
            let (g, c) = (parse(g), parse(c));
            assert_eq!(g[..3], c[..3], "line {k}: curve, segment, t");
            for (a, b) in g[3..].iter().zip(&c[3..]) {
                assert!(
                    (a - b).abs() <= 1e-4 * (1.0 + b.abs()),
                    "line {k}: {a} against {b}"
                );
            }
        }
    }
    let bad = fixture("bad/widths_vertex_wrong_count.usda");
    let o = common::matspline(&["tessellate", "--knots", bad.to_str().unwrap(), "--cpu"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("/World/vertexWidthsWrongCount.widths"),
        "{err}"
    );
    let knots = dir.join("k.csv");
    std::fs::write(&knots, "0,0\n1,0\n2,1\n3,1\n").unwrap();
    let o = common::matspline(&[
        "tessellate",
        "--knots",
        knots.to_str().unwrap(),
        "--basis",
        "bspline",
        "--time",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--time and --prim are for USD"));
    // At a time, the animated prim moves.
    let xforms = fixture("xforms.usda");
    let at = |t: &str| {
        let o = common::matspline(&[
            "tessellate",
            "--knots",
            xforms.to_str().unwrap(),
            "--prim",
            "/World/animated",
            "--time",
            t,
            "--cpu",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    assert_ne!(at("1"), at("2"));
}

/// `hair --strands-file` draws a USD stage and a `.hair` file.

#[test]
fn hair_draws_usd_stages_and_hair_files() {
    if common::gpu().is_none() {
        return;
    }
    let dir = common::scratch("usd", "hair");
    let hair_file = common::root().join("tests/fixtures/hair/two_strands.hair");
    for (name, file) in [("usd", fixture("hermite.usda")), ("hair", hair_file)] {
        let out = dir.join(format!("{name}.png"));
        let o = common::matspline(&[
            "hair",
            "--strands-file",
            file.to_str().unwrap(),
            "--width",
            "160",
            "--height",
            "120",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let img = image::open(&out).unwrap().to_rgba8();
        // Something is drawn over the backdrop's gradient: not every row is one colour.
        let varied = img
            .rows()
            .filter(|row| {
                let first = row.clone().next().unwrap();
                row.clone().any(|p| p != first)
            })
            .count();
        assert!(varied > 0, "{name}: nothing drawn");
    }
}

/// `matspline usd` writes `.usda`, `.usdc`, `.usd` and `.usdz` stages that read back as the same
/// curves, and refuses another extension saying why.

#[test]
fn the_usd_command_writes_text_stages() {
    let dir = common::scratch("usd", "command");
    let knots = dir.join("k.csv");
    std::fs::write(
        &knots,
        "0,0,0,0.1\n1,1,0,0.2\n2,0,0.5,0.3\n3,1,0,0.2\n4,0,1,0.1\n",
    )
    .unwrap();
    let out = dir.join("t.usda");
    let args = |o: &Path| {
        common::matspline(&[
            "usd",
            "--basis",
            "cardinal(c=0.3)",
            "--ends",
            "pinned",
            "--knots",
            knots.to_str().unwrap(),
            "-o",
            o.to_str().unwrap(),
        ])
    };
    let o = args(&out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = usd::read(&out, &UsdOptions::default()).unwrap();
    assert_eq!(back[0].curves[0].segment_count().unwrap(), 4);
    for ext in ["usdc", "usd", "usdz"] {
        let path = dir.join(format!("t.{ext}"));
        let o = args(&path);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let bytes = std::fs::read(&path).unwrap();
        let magic: &[u8] = if ext == "usdz" { b"PK" } else { b"PXR-USDC" };
        assert!(bytes.starts_with(magic), "{ext}");
        let binary = usd::read(&path, &UsdOptions::default()).unwrap();
        assert_eq!(binary, back, "{ext}");
    }
    let o = args(&dir.join("t.txt"));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("a USD stage is written as .usda"));
    assert!(!dir.join("t.txt").exists());
}

/// The stage metadata flags: written where given, USD's fallbacks otherwise; a bad value, a
/// format that disagrees with the extension, the flags on vertex formats and a binary stage to a
/// terminal-less standard output.

#[test]
fn stage_metadata_flags_and_binary_standard_output() {
    let dir = common::scratch("usd", "metadata");
    let knots = dir.join("k.csv");
    std::fs::write(&knots, "0,0,0,0.1\n1,1,0,0.2\n2,0,0.5,0.3\n3,1,0,0.2\n").unwrap();
    let k = knots.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut a = vec!["tessellate", "--cpu", "--basis", "bspline", "--knots", k];
        a.extend_from_slice(extra);
        common::matspline(&a)
    };
    let text = |path: &Path| String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned();
    let a = dir.join("d.usda");
    let o = run(&["--format", "usda", "-o", a.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = text(&a);
    assert!(t.contains("upAxis = \"Y\""), "{t}");
    assert!(t.contains("metersPerUnit = 0.01"), "{t}");
    assert!(t.contains("defaultPrim = \"World\""), "{t}");
    let o = run(&[
        "--format",
        "usda",
        "--up-axis",
        "Z",
        "--meters-per-unit",
        "1",
        "-o",
        a.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = text(&a);
    assert!(
        t.contains("upAxis = \"Z\"") && t.contains("metersPerUnit = 1"),
        "{t}"
    );
    for bad in ["0", "-1", "nan", "inf", "x"] {
        let o = run(&["--format", "usda", "--meters-per-unit", bad, "-o", "x.usda"]);
        assert_eq!(o.status.code(), Some(2), "{bad}");
    }
    let o = run(&["--format", "usda", "--up-axis", "X", "-o", "x.usda"]);
    assert_eq!(o.status.code(), Some(2));
    let o = run(&["--format", "csv", "--up-axis", "Z"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("for USD stages"));
    let c = dir.join("c.usda");
    let o = run(&["--format", "usdc", "-o", c.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--format says .usdc"));
    assert!(!c.exists());
    // Standard output is a pipe here, not a terminal: the crate file goes there whole.
    let o = run(&["--format", "usdc"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stdout.starts_with(b"PXR-USDC"));
    let piped = dir.join("piped.usdc");
    std::fs::write(&piped, &o.stdout).unwrap();
    let back = usd::read(&piped, &UsdOptions::default()).unwrap();
    assert_eq!(back[0].curves.len(), 1);
}

/// `tessellate --format usda` writes the vertices as linear curves that read back through their
/// vertices, GPU and CPU alike.

#[test]
fn tessellated_vertices_are_written_as_linear_curves() {
    let dir = common::scratch("usd", "linear");
    let stage = fixture("hermite.usda");
    let csv = dir.join("v.csv");
    let o = common::matspline(&[
        "tessellate",
        "--knots",
        stage.to_str().unwrap(),
        "--samples",
        "3",
        "--cpu",
        "-o",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let mut paths = vec![(dir.join("cpu.usda"), true)];
    if common::gpu().is_some() {
        paths.push((dir.join("gpu.usda"), false));
    }
    for (out, cpu) in paths {
        let mut args = vec![
            "tessellate",
            "--knots",
            stage.to_str().unwrap(),
            "--samples",
            "3",
        ];
        args.extend(["--format", "usda", "-o", out.to_str().unwrap()]);
        if cpu {
            args.push("--cpu");
        }
        let o = common::matspline(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        // One prim per input prim, as the input has them.
        let back = usd::read(&out, &UsdOptions::default()).unwrap();
        assert_eq!(back.len(), 2, "{out:?}");
        let curves: Vec<&Curve> = back.iter().flat_map(|p| &p.curves).collect();
        let mut k = 0;
        for (c, &curve) in curves.iter().enumerate() {
            // A linear curve's segment ends are the vertices, in order.
            let n = curve.segment_count().unwrap();
            for i in 0..=n {
                let p = if i < n {
                    at(curve, i, 0.0)
                } else {
                    at(curve, n - 1, 1.0)
                };
                let r = &rows[k];
                assert_eq!(r[0] as usize, c);
                let want = DVec4::new(r[3], r[4], r[5], r[6]);
                assert!(
                    (p - want).abs().max_element() <= 1e-5 * (1.0 + want.abs().max_element()),
                    "{out:?} curve {c} vertex {i}: {p} against {want}"
                );
                k += 1;
            }
        }
        assert_eq!(k, rows.len());
    }
}

/// `matspline usd` then `tessellate` of the stage is `tessellate` of the knot file itself, vertex
/// for vertex, CPU and GPU: every family at every end mode it draws, per-knot Kochanek–Bartels
/// keys, a curve taking `--basis`, widths a family overshoots below 0 on. And the stage's prims
/// are named after the input's, `tessellate --format usda`'s linear prims have no `basis`.
#[test]
fn a_stage_matspline_wrote_tessellates_as_its_knot_file() {
    use matspline::spline::spec;
    use serde_json::json;
    let dir = common::scratch("usd", "round_trip");
    let knots: Vec<[f64; 4]> = (0..10)
        .map(|k| {
            let a = k as f64 * 0.7;
            let w = [0.1, 0.1, 0.05, 1.0, 0.02, 0.3, 0.0, 0.6, 0.1, 0.25][k];
            [a.cos() * 2.0, a.sin() / 3.0, 0.3 * a, w]
        })
        .collect();
    let specs = [
        "bspline",
        "beta(b1=1.5, b2=2)",
        "beta-gamma(g1=0.3, g2=0.7)",
        "tense-bspline(g2=4)",
        "cardinal(c=0.3)",
        "catmull-rom",
        "ease",
        "skew-left",
        "skew-right",
        "left",
        "right",
        "tspline(t1=0.2, t2=0.6)",
        "dspline(d1=0.4, d2=0.1)",
        "mspline(i=0.1, s=0.4, g=0.6, t=0.9, d=0.3)",
        "kochanek-bartels(tension=0.3, continuity=-0.2, bias=0.1)",
        "bezier",
        "matrix(0.1, 0.2, 0.3, 0.4, -1, 3, -3, 1, 3, -6, 3, 0, 1, 4, 1, 0, step=2)",
    ];
    let mut curves = Vec::new();
    for s in specs {
        let basis = spec::parse(s).unwrap();
        for ends in [
            matspline::Ends::Open,
            matspline::Ends::Pinned,
            matspline::Ends::Closed,
        ] {
            let k: Vec<DVec4> = knots.iter().map(|&k| DVec4::from_array(k)).collect();
            if Curve::new(k, basis, ends).segment_count().is_ok() {
                curves.push(json!({"knots": knots, "basis": s, "ends": ends.name()}));
            }
        }
    }
    for ends in ["open", "pinned", "closed"] {
        curves.push(json!({"knots": [[0,0,0,0.1],[1,1,0,0.1],[2,0,1,0.05],[3,1,0,1],[4,0,0,0.2]],
            "basis": "tcb(bias=0.5)", "ends": ends,
            "params": [{}, {"tension": 0.5}, {"continuity": -0.3, "bias": 0}, {"tension": -0.25}, {}]}));
    }
    // No basis of its own: `--basis`, per-knot keys of that family.
    curves.push(
        json!({"knots": knots, "params": [{"c": 0.1}, {}, {}, {}, {"c": 0.9}, {}, {}, {}, {}, {}]}),
    );
    let file = dir.join("k.json");
    std::fs::write(&file, json!({ "curves": curves }).to_string()).unwrap();
    let stage = dir.join("s.usda");
    let run = |args: &[&str]| {
        let o = common::matspline(args);
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    let (file_s, stage_s) = (file.to_str().unwrap(), stage.to_str().unwrap());
    let basis = ["--basis", "cardinal(c=0.2)", "--ends", "pinned"];
    run(&[&["usd", "--knots", file_s, "-o", stage_s][..], &basis[..]].concat());
    let mut modes = vec![true];
    if common::gpu().is_some() {
        modes.push(false);
    }
    for cpu in modes {
        let out = |name: &str, knots: &str, extra: &[&str]| {
            let path = dir.join(format!("{name}-{cpu}.csv"));
            let mut args = vec!["tessellate", "--knots", knots, "--samples", "5"];
            args.extend(extra);
            args.extend(["-o", path.to_str().unwrap()]);
            if cpu {
                args.push("--cpu");
            }
            run(&args);
            std::fs::read_to_string(path).unwrap()
        };
        let want = out("file", file_s, &basis);
        let got = out("stage", stage_s, &[]);
        assert!(want.lines().count() > 1000, "{}", want.lines().count());
        assert!(
            want == got,
            "cpu {cpu}: the stage's vertices are not the knot file's"
        );
    }
    // The stage's curves as the library reads them: those the file made, exactly.
    let back = usd::read(&stage, &UsdOptions::default()).unwrap();
    assert_eq!(back.len(), 1);
    assert_eq!(back[0].curves.len(), curves.len());
    assert_eq!(back[0].families[0].as_deref(), Some("bspline"));
    assert_eq!(
        back[0].families.last().unwrap().as_deref(),
        Some("cardinal(c=0.2)")
    );
    // Tessellated as linear curves: one prim, named as the input's, and no basis.
    let linear = dir.join("linear.usda");
    run(&[
        "tessellate",
        "--knots",
        stage_s,
        "--samples",
        "5",
        "--cpu",
        "--format",
        "usda",
        "-o",
        linear.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&linear).unwrap();
    assert!(text.contains("def BasisCurves \"curves\""), "{text:.400}");
    assert!(text.contains("uniform token type = \"linear\""));
    assert!(!text.contains("basis"), "a linear prim with a basis");
    let lines = usd::read(&linear, &UsdOptions::default()).unwrap();
    assert_eq!(lines[0].path, "/World/curves");
    assert_eq!(lines[0].curves.len(), curves.len());
}
