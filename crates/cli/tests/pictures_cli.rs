//! The command line's `hair` (procedural grooms and strand files) and `render` (scene files).

mod common;

use matspline::hair::{self, GroomOptions, HairScene};
use matspline::spline::flatten;
use std::path::PathBuf;

fn run(args: &[&str]) -> std::process::Output {
    common::matspline(args)
}

fn dir(name: &str) -> PathBuf {
    common::scratch("hair", name)
}

#[test]
fn hair_command_writes_a_png_of_a_groom_or_a_strand_file() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("ok");
    // A 400-strand groom at 160 × 120, into `png`, with `extra` flags.
    let groom_png = |png: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["hair", "-o", png.to_str().unwrap(), "--strands", "400"];
        args.extend(["--seed", "3", "--width", "160", "--height", "120"]);
        args.extend_from_slice(extra);
        run(&args)
    };
    let png = d.join("groom.png");
    let out = groom_png(&png, &[]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("400 strands, seed 3"));
    assert_eq!(
        image::open(&png).unwrap().to_rgba8().dimensions(),
        (160, 120)
    );
    // The same groom within half a pixel: its own vertex count, and the tolerance in world units.
    let adaptive = d.join("adaptive.png");
    let out = groom_png(&adaptive, &["--tolerance", "0.5"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("at --tolerance 0.5 ("), "{stdout}");
    let groom = hair::procedural(&GroomOptions {
        strands: 400,
        seed: 3,
        ..Default::default()
    });
    let mut scene = HairScene::framing(&groom, 160, 120, 4);
    scene.tolerance = Some(0.5);
    let ts = scene.world_tolerances(&groom.strands).unwrap().unwrap();
    let vertices: u32 = groom
        .strands
        .iter()
        .zip(ts)
        .map(|(c, t)| flatten::counts(c, t).unwrap().iter().sum::<u32>() + 1)
        .sum();
    assert!(
        stdout.contains(&format!(" {vertices} vertices at")),
        "{stdout}"
    );
    assert!(image::open(&adaptive).is_ok());
    // A USD-like file with normals (oriented ribbons), and a knot file.
    let usd = d.join("strands.json");
    std::fs::write(
        &usd,
        r#"{"curveVertexCounts": [4, 3], "points": [[0,0,0],[0.2,-0.5,0],[0.1,-1,0.1],[0.3,-1.5,0],
            [1,0,0],[1.1,-0.5,0],[1.2,-1,0]], "widths": [0.05, 0.02],
            "normals": [[0,0,1],[0,0,1],[0,0.2,1],[0,0,1],[0,0,1],[0,0,1],[1,0,1]], "basis": "catmullRom", "wrap": "pinned"}"#,
    )
    .unwrap();
    let knots = d.join("knots.csv");
    std::fs::write(&knots, "0,0,0,0.05\n0,-1,0,0.03\n0.5,-2,0,0.01\n").unwrap();
    for (file, tolerance) in [(&usd, None), (&knots, None), (&usd, Some("0.5"))] {
        let png = file.with_extension("png");
        let mut args = vec![
            "hair",
            "--strands-file",
            file.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--width",
            "64",
            "--height",
            "48",
        ];
        if let Some(t) = tolerance {
            args.extend(["--tolerance", t]);
        }
        let out = run(&args);
        assert!(
            out.status.success(),
            "{}: {}",
            file.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(png.exists());
    }
}

/// A strand file that is not one (counts and points that disagree, short points, widths of
/// the wrong count or sign, curves too short, text where numbers go, a cut-off file) exits 2,
/// naming the fault and the file, and writes nothing.
#[test]
fn bad_strand_files_exit_2_naming_the_fault() {
    let d = dir("bad-files");
    let never = d.join("never.png");
    let files = [
        (
            r#"{"curveVertexCounts": [3, 2], "points": [[0,0,0],[0,1,0],[0,2,0],[1,0,0]]}"#,
            "curveVertexCounts: the counts add up to 5 points, but `points` has 4",
        ),
        (
            r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1]]}"#,
            "points[1]: a point has 3 numbers",
        ),
        (
            r#"{"curveVertexCounts": [2, 2], "points": [[0,0,0],[0,1,0],[1,0,0],[1,1,0]], "widths": [1, 2, 3]}"#,
            "widths: 3 widths for 2 curves of 4 points",
        ),
        (
            r#"{"curveVertexCounts": [2, 1], "points": [[0,0,0],[0,1,0],[1,0,0]]}"#,
            "curveVertexCounts[1]: pinned curves need at least 2 knots",
        ),
        (
            r#"{"curveVertexCounts": [2], "points": [[0,0,0],[0,1,0]], "widths": [0.1, -1]}"#,
            "widths[1]: a width cannot be negative",
        ),
        (
            r#"{"curves": [{"knots": [[0,0,0],[0,"y",0]]}]}"#,
            "curves[0].knots[1][1]",
        ),
        (
            r#"{"curves": [{"knots": [[0,0,0],[1,1,1]]}, {"knots": [[0,0,0]]}]}"#,
            "curves[1]: pinned curves need at least 2 knots",
        ),
        (
            r#"{"curveVertexCounts": [2], "points": [[0,0,0],"#,
            "line 1",
        ),
    ];
    for (n, (text, want)) in files.iter().enumerate() {
        let path = d.join(format!("bad{n}.json"));
        std::fs::write(&path, text).unwrap();
        let out = run(&[
            "hair",
            "--strands-file",
            path.to_str().unwrap(),
            "-o",
            never.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(
            err.contains(want),
            "{text}: message does not say `{want}`: {err}"
        );
        assert!(err.contains(&format!("bad{n}.json")), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!never.exists());
}

/// Bad `hair` flags (counts of zero, tolerances that are not, flags that exclude each other,
/// unknown bases and ends, a missing strand file) exit 2, naming the flag, and write nothing.
#[test]
fn bad_hair_flags_exit_2_naming_the_flag() {
    let d = dir("bad-flags");
    let never = d.join("never.png");
    let flags: [(&[&str], &str); 12] = [
        (&["--strands", "0"], "--strands"),
        (&["--strands", "many"], "--strands"),
        (&["--samples", "0"], "--samples"),
        (&["--tolerance", "0"], "--tolerance"),
        (&["--tolerance=-1"], "--tolerance"),
        (&["--tolerance", "1e39"], "--tolerance"),
        (&["--tolerance", "1e20"], "--tolerance"),
        (
            &["--tolerance", "0.5", "--samples", "4"],
            "cannot be used with",
        ),
        (&["--basis", "nurbs"], "nurbs"),
        (&["--ends", "loop"], "loop"),
        (
            &["--strands", "10", "--strands-file", "x.json"],
            "cannot be used with",
        ),
        (
            &["--strands-file", "no/such/file.json"],
            "no/such/file.json",
        ),
    ];
    for (args, want) in flags {
        let mut all = vec!["hair", "-o", never.to_str().unwrap()];
        all.extend_from_slice(args);
        let out = run(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!never.exists());
}

/// A groom too big for memory exits 2 at once, before anything is grown or allocated.
#[test]
fn a_groom_too_big_exits_2_at_once() {
    let d = dir("too-big");
    let never = d.join("never.png");
    // Too much for memory: refused at once, before anything is grown or allocated.
    let started = std::time::Instant::now();
    let out = run(&[
        "hair",
        "--strands",
        "10000000",
        "--samples",
        "64",
        "-o",
        never.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    // Refused on the device's largest buffer (checked before anything is grown), or the memory.
    assert!(
        err.contains("--strands 10000000")
            && (err.contains("largest buffer") || err.contains("of memory")),
        "{err}"
    );
    assert!(started.elapsed().as_secs_f64() < 5.0);
    assert!(!never.exists());
}

/// The hair renderer and its prepared grooms are `Send + Sync` (checked at compile time).

#[test]
fn bad_scene_files_exit_2_naming_the_field() {
    let dir = common::scratch("render", "bad-scenes");
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            r#"{"basis": "bspline", "curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "colour": "blue"}]}"#,
            "curves[0].colour",
        ),
        (
            r#"{"basis": "bspline", "curves": [{"knots": [[0,0],[1,1]]}]}"#,
            "curves[0]",
        ),
        (
            r#"{"basis": "bspline", "panels": [{"curves": [], "style": 1}]}"#,
            "panels[0].style",
        ),
        (
            r#"{"basis": "bspline", "curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]]}], "height": 1e9}"#,
            "height",
        ),
        (
            r#"{"curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "cardinal(c=inf)"}]}"#,
            "curves[0].basis",
        ),
        (r#"{"curves": [ }"#, "line 1"),
    ];
    for (n, (text, want)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{n}.json"));
        std::fs::write(&path, text).unwrap();
        let out = std::process::Command::new(common::bin())
            .args(["render", path.to_str().unwrap(), "-o"])
            .arg(dir.join("never.png"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{text}: {err}");
        assert!(
            err.contains(want),
            "{text}: message does not name {want}: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.join("never.png").exists());
    }
    let missing = std::process::Command::new(common::bin())
        .args(["render", "no/such/scene.json"])
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(2));
}

/// The colour fixtures of the library (`tests/fixtures/usd/colour/`).
fn colour_fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/usd/colour")
        .join(name)
}

/// Pixels of `png` that are mostly red, and mostly blue.
fn red_and_blue(png: &std::path::Path) -> (usize, usize) {
    let img = image::open(png).unwrap().to_rgba8();
    let mostly = |p: &image::Rgba<u8>, c: usize| {
        let v = p.0.map(|x| x as i32);
        (0..3).all(|o| o == c || v[c] > v[o] + 40)
    };
    (
        img.pixels().filter(|p| mostly(p, 0)).count(),
        img.pixels().filter(|p| mostly(p, 2)).count(),
    )
}

/// `hair` draws a stage's `displayColor` (two strands, red and blue), and `render` draws a scene's
/// `knot_file` curves in the knot file's `color` (red, blue, grey) where the entry has no `colour`
/// of its own, and in the entry's where it has.
#[test]
fn pictures_draw_the_files_colours() {
    if common::gpu().is_none() {
        return;
    }
    let d = dir("colour");
    let png = d.join("two.png");
    let stage = colour_fixture("two_strands.usda");
    let out = run(&[
        "hair",
        "--strands-file",
        stage.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--width",
        "160",
        "--height",
        "120",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (red, blue) = red_and_blue(&png);
    assert!(red > 30 && blue > 30, "{red} red and {blue} blue pixels");
    for (style, want_red) in [("", true), (r##", "colour": "#00ff00""##, false)] {
        let scene = d.join("scene.json");
        let knots = colour_fixture("knots_uniform.json");
        std::fs::write(
            &scene,
            format!(
                r#"{{"width": 200, "height": 150, "curves": [{{"knot_file": {}{style}}}]}}"#,
                serde_json::to_string(knots.to_str().unwrap()).unwrap()
            ),
        )
        .unwrap();
        let png = d.join("scene.png");
        let out = run(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let (red, blue) = red_and_blue(&png);
        assert_eq!(red > 50, want_red, "{style}: {red} red pixels");
        assert_eq!(blue > 50, want_red, "{style}: {blue} blue pixels");
    }
}
