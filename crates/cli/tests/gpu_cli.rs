//! `matspline tessellate` on the GPU (the default) agrees with `--cpu` on the same files, in every format.

mod common;

use std::path::{Path, PathBuf};

fn run(args: &[&str]) -> std::process::Output {
    common::matspline(args)
}

fn dir(name: &str) -> PathBuf {
    common::scratch("gpu_cli", name)
}

fn floats(bytes: &[u8]) -> Vec<f32> {
    assert_eq!(bytes.len() % 32, 0, "whole 32-byte records");
    bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// GPU and CPU `bin` outputs of the same file agree within `1e-5 · (1 + max |K|)`.
fn agree(knots: &Path, args: &[&str], scale: f32) {
    let path = knots.to_str().unwrap();
    let mut gpu_args = vec!["tessellate", "--knots", path, "--format", "bin"];
    gpu_args.extend_from_slice(args);
    let gpu = run(&gpu_args);
    assert!(
        gpu.status.success(),
        "{}",
        String::from_utf8_lossy(&gpu.stderr)
    );
    gpu_args.push("--cpu");
    let cpu = run(&gpu_args);
    assert!(
        cpu.status.success(),
        "{}",
        String::from_utf8_lossy(&cpu.stderr)
    );
    let (g, c) = (floats(&gpu.stdout), floats(&cpu.stdout));
    assert_eq!(g.len(), c.len());
    let tol = 1e-5 * (1.0 + scale);
    for (n, (a, b)) in g.iter().zip(&c).enumerate() {
        assert!(
            (a - b).abs() <= tol,
            "float {n} (vertex {}): gpu {a}, cpu {b}",
            n / 8
        );
    }
}

#[test]
fn gpu_and_cpu_agree_on_a_mixed_file() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("mixed");
    let f = d.join("k.json");
    std::fs::write(
        &f,
        r#"{"curves": [
            {"knots": [[0,0],[1,2],[3,3],[4,1],[6,0]], "basis": "tspline(t1=0.3, t2=0.8)", "ends": "pinned"},
            {"knots": [[0,0,1],[1,1,2],[2,0,3],[3,1,4],[4,0,5],[5,1,6],[6,0,7]], "basis": "bezier"},
            {"knots": [[0,0],[1,0],[1,1],[0,1]], "widths": [1,2,3,4], "ends": "closed"}
        ]}"#,
    )
    .unwrap();
    agree(&f, &["--basis", "bspline", "--samples", "7"], 7.0);
    // csv from the GPU has the CPU's header and numbering.
    let out = run(&[
        "tessellate",
        "--knots",
        f.to_str().unwrap(),
        "--basis",
        "bspline",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    let cpu = run(&[
        "tessellate",
        "--knots",
        f.to_str().unwrap(),
        "--basis",
        "bspline",
        "--cpu",
    ]);
    let cpu_text = String::from_utf8(cpu.stdout).unwrap();
    assert_eq!(text.lines().count(), cpu_text.lines().count());
    for (g, c) in text.lines().zip(cpu_text.lines()) {
        let key = |l: &str| l.split(',').take(3).collect::<Vec<_>>().join(",");
        assert_eq!(key(g), key(c));
    }
}

/// An output larger than lavapipe's 128 MiB storage binding: 300 001 B-spline segments × 16 samples
/// = 4.8 M vertices, 154 MB.
/// Knots with their own parameters, in JSON `params` and CSV columns, every end mode, uniform and
/// adaptive: the GPU's per-segment matrices are the reference's.
#[test]
fn gpu_and_cpu_agree_on_per_knot_parameters() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("per_knot");
    let f = d.join("k.json");
    std::fs::write(
        &f,
        r#"{"curves": [
            {"knots": [[0,0],[1,2],[3,3],[4,1],[6,0],[7,2]], "basis": "tcb", "ends": "pinned",
             "params": [{"tension": 0.3}, {"continuity": 0.7}, {"bias": -0.6}, {}, {"tension": -0.5, "bias": 0.4}, {}]},
            {"knots": [[0,0,1],[1,1,2],[2,0,3],[3,1,4],[4,0,5]], "basis": "cardinal", "ends": "closed",
             "params": [{"c": 0.1}, {"c": 0.9}, {}, {"c": 0.3}, {}]},
            {"knots": [[0,0],[1,0],[1,1],[0,1],[0,2]], "basis": "mspline(i=0.2)",
             "params": [{}, {"g": 0.3, "t": 1}, {"i": 0.5, "s": 0.2}, {"d": 0.8}, {}]},
            {"knots": [[0,0],[2,0],[2,2],[0,2]], "basis": "bspline", "ends": "closed"}
        ]}"#,
    )
    .unwrap();
    agree(&f, &["--samples", "9"], 7.0);
    agree(&f, &["--tolerance", "0.01"], 7.0);
    let csv = d.join("k.csv");
    std::fs::write(
        &csv,
        "x,y,tension,continuity,bias\n0,0,0,0,0\n1,2,0.5,0,0\n3,2,0,-0.5,0\n4,0,0,0,0.5\n6,1,0,0,0\n",
    )
    .unwrap();
    agree(
        &csv,
        &["--basis", "tcb", "--ends", "pinned", "--samples", "5"],
        6.0,
    );
}

#[test]
fn gpu_and_cpu_agree_beyond_one_binding() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("large");
    let f = d.join("k.csv");
    let mut text = String::new();
    for k in 0..300_004 {
        let a = k as f64 * 1e-4;
        text.push_str(&format!("{a},{},{}\n", (a * 5.0).sin(), (a * 2.0).cos()));
    }
    std::fs::write(&f, text).unwrap();
    agree(&f, &["--basis", "bspline"], 30.0);
}

/// `matspline bench --quick --json` prints the documented shape: `adapter`, the memory bound of the same
/// run and rows with `name`, `segments`, `samples`, `vertices_per_s` and `bytes_per_s`, including
/// the GPU, store-ceiling, read-back, CPU-reference and hair rows. (It times nothing the test checks.)
#[test]
fn bench_prints_designs_json() {
    if common::gpu().is_none() {
        return;
    }
    let out = run(&["bench", "--quick", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert!(report["adapter"].as_str().is_some_and(|a| !a.is_empty()));
    assert!(report["memory_write_bytes_per_s"].as_f64().unwrap() > 0.0);
    let rows = report["rows"].as_array().unwrap();
    for name in [
        "gpu",
        "gpu+readback",
        "gpu-store-ceiling",
        "cpu-reference",
        "hair",
    ] {
        assert!(rows.iter().any(|r| r["name"] == name), "no {name} row");
    }
    for r in rows {
        for key in ["segments", "vertices_per_s", "bytes_per_s"] {
            assert!(r[key].as_f64().is_some_and(|x| x > 0.0), "{key} in {r}");
        }
        // Uniform rows have their samples; adaptive rows their tolerance instead (samples 0).
        let adaptive = r["tolerance"].as_f64().is_some_and(|t| t > 0.0);
        assert!(
            adaptive || r["samples"].as_f64().is_some_and(|s| s > 0.0),
            "samples in {r}"
        );
        let (v, b) = (
            r["vertices_per_s"].as_f64().unwrap(),
            r["bytes_per_s"].as_f64().unwrap(),
        );
        if r["name"] == "hair" {
            // A tessellated vertex, its two ribbon vertices and two indices, and a restart a strand.
            assert!(
                (136.0..137.0).contains(&(b / v)),
                "the hair row must count 136 bytes a vertex and a restart index a strand: {r}"
            );
        } else if r["name"].as_str().unwrap().starts_with("gpu") || r["name"] == "cpu-reference" {
            assert!(
                (b / v - 32.0).abs() < 1e-6,
                "our rows count 32 bytes a vertex: {r}"
            );
        }
    }
    assert!(
        rows.iter().any(|r| r["name"] == "gpu-adaptive"),
        "no adaptive row"
    );
}

/// `tessellate --tolerance` on the GPU and with `--cpu`: the same vertices in the same order (the
/// same per-segment counts), values within the documented tolerance, and bad tolerances refused.
#[test]
fn tolerance_on_gpu_and_cpu_agree() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("tolerance");
    let f = d.join("k.json");
    std::fs::write(
        &f,
        r#"{"curves": [
            {"knots": [[0,0],[1,2],[3,3],[4,1],[6,0],[7,4]], "basis": "catmull-rom", "ends": "pinned"},
            {"knots": [[0,0,1],[2,1,2],[3,0,3],[5,1,4],[6,3,5],[8,1,6],[9,0,7]], "basis": "bezier"},
            {"knots": [[0,0],[3,0],[3,3],[0,3]], "basis": "bspline", "ends": "closed"}
        ]}"#,
    )
    .unwrap();
    let path = f.to_str().unwrap();
    let gpu = run(&["tessellate", "--knots", path, "--tolerance", "0.001"]);
    let cpu = run(&[
        "tessellate",
        "--knots",
        path,
        "--tolerance",
        "0.001",
        "--cpu",
    ]);
    assert!(gpu.status.success() && cpu.status.success());
    let (g, c) = (
        String::from_utf8(gpu.stdout).unwrap(),
        String::from_utf8(cpu.stdout).unwrap(),
    );
    assert!(
        g.lines().count() > 100,
        "a tight tolerance needs many vertices"
    );
    assert_eq!(g.lines().count(), c.lines().count());
    for (a, b) in g.lines().zip(c.lines()).skip(1) {
        let (a, b): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
        assert_eq!(a[..3], b[..3], "curve, segment and t agree");
        for (x, y) in a[3..].iter().zip(&b[3..]) {
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!((x - y).abs() <= 1e-5 * 10.0, "{x} vs {y}");
        }
    }
    for bad in ["0", "-1", "nan", "inf", "x"] {
        let out = run(&["tessellate", "--knots", path, "--tolerance", bad]);
        assert_eq!(out.status.code(), Some(2), "--tolerance {bad}");
    }
}
