//! The command line's own classes of the second hostile round (8, 13, 14): failures after loading
//! that name their file and curve, memory estimates that hold, and a GPU start-up refused with a
//! message of ours under an address-space limit.

use super::{common, dir, input_error, run, shell, stderr, write};
use std::path::Path;

/// A `.hair` file (Cem Yuksel's layout: a 128-byte header, then the points) of `strands`, each of
/// four points.
fn hair_bytes(strands: &[[[f32; 3]; 4]]) -> Vec<u8> {
    let mut out = b"HAIR".to_vec();
    let n = strands.len() as u32;
    // Strands, points, arrays (points only), default segments (three: four points a strand).
    for v in [n, 4 * n, 2, 3] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    // Default thickness, transparency and colour.
    for v in [1.0f32, 0.0, 1.0, 1.0, 1.0] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.resize(128, 0);
    for x in strands.iter().flatten().flatten() {
        out.extend_from_slice(&x.to_le_bytes());
    }
    out
}

/// A stage whose second curve a 1e30 scale carries past `f32` (its points themselves are fine).
const FAR_STAGE: &str = r#"#usda 1.0
def Xform "World"
{
    def BasisCurves "groom"
    {
        double3 xformOp:scale = (1e30, 1e30, 1e30)
        uniform token[] xformOpOrder = ["xformOp:scale"]
        uniform token type = "cubic"
        uniform token basis = "catmullRom"
        int[] curveVertexCounts = [4, 4]
        point3f[] points = [(0, 0, 0), (0, 1, 0), (0, 2, 0), (0, 3, 0), (0, 0, 0), (1e10, 1, 0), (0, 2, 0), (0, 3, 0)]
    }
}
"#;

/// Class 8: an error the GPU stages raise (batching, ribbons, rendering) names the file and the
/// curve as the file has it (line, key, prim and curve, strand), never a bare `curve 0`; and
/// `tessellate` writes nothing to standard output before it.
#[test]
fn gpu_stage_errors_name_the_file_and_the_curve() {
    let Some(_) = common::gpu() else { return };
    let d = dir("gpu-stage-names");
    let csv = write(&d, "far.csv", "0,0\n1,1\n1e39,2\n3,3\n4,4\n");
    let json = write(
        &d,
        "far.json",
        r#"{"curves": [{"knots": [[0,0],[1,1],[2,2],[3,3]]}, {"knots": [[0,0],[1,1],[1e39,2],[3,3],[4,4]]}]}"#,
    );
    let stage = write(&d, "far.usda", FAR_STAGE);
    let big = 3e38f32;
    let hair = d.join("far.hair");
    std::fs::write(
        &hair,
        hair_bytes(&[
            [[0.0; 3], [0.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.0, 3.0, 0.0]],
            // A pinned end's phantom, 2·K₀ − K₁, is 9e38: beyond f32.
            [
                [big, 0.0, 0.0],
                [-big, 1.0, 0.0],
                [0.0, 2.0, 0.0],
                [0.0, 3.0, 0.0],
            ],
        ]),
    )
    .unwrap();
    let hair = hair.to_str().unwrap().to_string();
    let scene = write(
        &d,
        "scene.json",
        r#"{"basis": "catmull-rom", "panels": [{"title": "near", "curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]]}]},
            {"title": "far", "curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]]}, {"knot_file": "far.json"}]}]}"#,
    );
    let png = d.join("never.png");
    let png = png.to_str().unwrap();
    let tess = |knots: &str| {
        let o = run(&["tessellate", "--basis", "catmull-rom", "--knots", knots]);
        assert!(
            o.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
        o
    };
    let hair_of = |file: &str| run(&["hair", "--strands-file", file, "-o", png]);
    let usd_of = |knots: &str| {
        let out = d.join("never.usda");
        let o = run(&[
            "tessellate",
            "--basis",
            "catmull-rom",
            "--knots",
            knots,
            "--format",
            "usda",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(!out.exists());
        o
    };
    let cases = [
        (
            tess(&csv),
            vec![csv.as_str(), "the curve at line 1", "f32", "--cpu"],
        ),
        (
            tess(&json),
            vec![json.as_str(), "curves[1]", "f32", "--cpu"],
        ),
        (
            tess(&stage),
            vec![stage.as_str(), "/World/groom, curve 1", "f32", "--cpu"],
        ),
        (
            usd_of(&stage),
            vec![stage.as_str(), "/World/groom, curve 1", "--cpu"],
        ),
        (hair_of(&json), vec![json.as_str(), "curves[1]", "f32"]),
        (
            hair_of(&stage),
            vec![stage.as_str(), "/World/groom, curve 1", "f32"],
        ),
        (
            hair_of(&hair),
            vec![hair.as_str(), "strand 1", "phantom", "f32"],
        ),
        (
            run(&["render", &scene, "-o", png]),
            // far.json's two curves are the panel's curves 1 and 2.
            vec![scene.as_str(), "panel 1 (`far`), curve 2", "f32"],
        ),
    ];
    for (o, words) in cases {
        input_error(&o, &words);
        let e = stderr(&o);
        assert!(!e.contains("matspline: curve "), "{e}");
    }
    assert!(!Path::new(png).exists());
}

/// The bytes a refusal says the process may take: `… more than the 322.4 MB this process may take`.
fn budget_of(message: &str) -> u64 {
    let (_, rest) = message.split_once("more than the ").expect(message);
    let mut words = rest.split_whitespace();
    let x: f64 = words.next().and_then(|w| w.parse().ok()).expect(message);
    let unit = match words.next() {
        Some("KB") => 1e3,
        Some("MB") => 1e6,
        Some("GB") => 1e9,
        _ => panic!("no size in: {message}"),
    };
    (x * unit) as u64
}

/// Class 13: `tessellate --format usda|usdc|usdz` is refused before any work where the stage does
/// not fit the address-space limit, naming the memory it needs and the budget; at the largest
/// size the estimate lets through, it is written (the estimate holds what the run takes).
#[test]
fn usd_outputs_fit_their_memory_estimate() {
    let d = dir("usd-memory");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    // 400 MB of address space; the estimates are 200, 100 and 140 bytes a vertex.
    let limit_kib = 400_000u64;
    for (format, per_vertex) in [("usda", 200u64), ("usdc", 100), ("usdz", 140)] {
        let out = d.join(format!("o.{format}"));
        let tess = |samples: u64| {
            shell(&format!(
                "ulimit -v {limit_kib}; exec \"$M\" tessellate --cpu --basis bspline --knots {knots} \
                 --format {format} --samples {samples} -o {}",
                out.display()
            ))
        };
        let started = std::time::Instant::now();
        let o = tess(4_000_000);
        input_error(
            &o,
            &[
                "--samples 4000000",
                "as a USD stage",
                "needs about",
                "this process may take",
            ],
        );
        assert!(started.elapsed().as_secs_f64() < 5.0, "not refused at once");
        assert!(!out.exists());
        // Nine tenths of what the estimate lets through (the budget the refusal names, less
        // 96 MB: what the process has mapped varies from run to run by a malloc arena, 64 MB): it
        // runs to the end, never an allocation abort (status 134) or a refusal.
        let fits = (budget_of(&stderr(&o)) - (96 << 20)) / per_vertex * 9 / 10;
        let o = tess(fits);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{format}, {fits} vertices: {}",
            stderr(&o)
        );
        assert!(
            std::fs::metadata(&out).unwrap().len() > fits * 12,
            "{format}"
        );
    }
}

/// Class 14: under an address-space limit below what lavapipe needs to start, `tessellate`, `hair`
/// and `figure1` say so (status 2: memory the run cannot have), `tessellate` suggesting `--cpu`,
/// instead of dying of SIGSEGV in `vkCreateDevice` or an LLVM abort.
#[test]
fn gpu_start_under_a_low_address_space_limit_is_our_message() {
    let Some(gpu) = common::gpu() else { return };
    if !gpu.headless.info.name.contains("llvmpipe") {
        eprintln!("not lavapipe: its start-up need is not known, nothing to check");
        return;
    }
    let d = dir("gpu-start");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let png = d.join("never.png");
    let png = png.display();
    // 200 MB: no adapter is found; 600 MB: lavapipe is found, and its device would crash.
    for limit in [200_000, 600_000] {
        for (command, cpu) in [
            (format!("tessellate --basis bspline --knots {knots}"), true),
            (format!("hair --strands 10 -o {png}"), false),
            (format!("figure1 -o {png}"), false),
        ] {
            let o = shell(&format!("ulimit -v {limit}; exec \"$M\" {command}"));
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{command} under {limit} KiB: {e}");
            for w in ["needs about", "of address space to start", "ulimit -v"] {
                assert!(e.contains(w), "`{w}` not in: {e}");
            }
            assert_eq!(e.contains("pass --cpu"), cpu, "{e}");
            assert!(o.stdout.is_empty(), "{command}");
        }
    }
    assert!(!d.join("never.png").exists());
}
