//! Hostile input and faults, one test per class: no panic (exit 101), no wrong answer with exit 0,
//! no output destroyed. Every case runs the built `matspline` binary as a user would, in a
//! scratch folder of its own.

mod common;
// The second round's classes (issue 24), in a file of their own to keep this one short.
#[path = "hostile/round2.rs"]
mod round2;
// The command line's own classes of that round (8, 13, 14).
#[path = "hostile/round2_cli.rs"]
mod round2_cli;
// Classes 5 and 6 (composition arcs and the capped read of every layer).
#[path = "hostile/round2_arcs.rs"]
mod round2_arcs;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_matspline")
}

fn dir(name: &str) -> PathBuf {
    let d = common::scratch("hostile", name);
    for e in std::fs::read_dir(&d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            std::fs::remove_dir_all(p).unwrap();
        } else {
            std::fs::remove_file(p).unwrap();
        }
    }
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .output()
        .expect("the binary runs")
}

/// `tessellate --cpu` of the B-spline through `knots`, with `more` arguments.
fn cpu_tessellate(knots: &str, more: &[&str]) -> Output {
    let mut args = vec![
        "tessellate",
        "--cpu",
        "--basis",
        "bspline",
        "--knots",
        knots,
    ];
    args.extend(more);
    run(&args)
}

/// `sh -c script` with `$M` the binary: for limits, redirections and pipes.
fn shell(script: &str) -> Output {
    Command::new("sh")
        .arg("-c")
        .arg(script)
        .env("M", bin())
        .output()
        .expect("sh runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit status 2, one paragraph on stderr that contains every one of `words`, no panic.
fn input_error(o: &Output, words: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(e.trim_end().lines().count(), 1, "not one paragraph: {e}");
    for w in words {
        assert!(e.contains(w), "`{w}` not in: {e}");
    }
}

fn write(d: &Path, name: &str, text: &str) -> String {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// The files of `d`, but for `keep`: nothing a run left behind (a temporary, say).
fn leftovers(d: &Path, keep: &[&str]) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !keep.contains(&n.as_str()))
        .collect()
}

/// Class 1: Finite inputs whose matrix, phantoms or values are not finite are input errors naming the
/// parameter, knot or curve; nothing non-finite is written with exit 0.
#[test]
fn non_finite_results_are_input_errors() {
    for (spec, word) in [
        ("cardinal(c=1e308)", "cardinal"),
        ("beta-gamma(g1=1e17)", "g1"),
        ("tspline(t1=1e308,t2=1e308)", "tspline"),
        ("mspline(t=1e308, g=-1e308)", "mspline"),
    ] {
        input_error(&run(&["matrix", spec]), &[word]);
        input_error(&run(&["analyze", spec]), &[word]);
    }
    let d = dir("non-finite");
    // Pinned B-spline phantoms 2K₀ − K₁ overflow; and knots whose values overflow f64.
    let phantoms = write(&d, "p.csv", "1.5e308,0\n-1.5e308,0\n0,0\n1,1\n");
    let values = write(&d, "v.csv", "1e307,0\n-1e307,0\n1e307,0\n-1e307,0\n");
    for (knots, ends, word) in [
        (&phantoms, "pinned", "phantom"),
        (&values, "open", "overflow"),
    ] {
        for cmd in [vec!["tessellate", "--cpu", "--format", "csv"], vec!["svg"]] {
            let mut args = cmd.clone();
            args.extend(["--basis", "bspline", "--ends", ends, "--knots", knots]);
            let o = run(&args);
            input_error(&o, &[word]);
            assert!(
                o.stdout.is_empty(),
                "{}",
                String::from_utf8_lossy(&o.stdout)
            );
        }
    }
}

/// Class 2: What the GPU's f32 cannot carry (a knot at 1e39, `cardinal(c=1e39)`) is refused on the GPU
/// path, saying that `--cpu` computes it in f64; `--cpu` does.
#[test]
fn what_f32_cannot_carry_is_refused_on_the_gpu_and_computed_on_the_cpu() {
    let Some(_) = common::gpu() else { return };
    let d = dir("f32");
    let far = write(&d, "far.csv", "0,0\n1,1\n1e39,2\n3,3\n4,4\n");
    let near = write(&d, "near.csv", "0,0\n1,1\n2,2\n3,3\n4,4\n");
    for (basis, knots) in [("catmull-rom", &far), ("cardinal(c=1e39)", &near)] {
        let args = [
            "tessellate",
            "--basis",
            basis,
            "--knots",
            knots,
            "--samples",
            "2",
        ];
        input_error(&run(&args), &["f32", "--cpu"]);
        let mut cpu = args.to_vec();
        cpu.push("--cpu");
        let o = run(&cpu);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(!text.contains("inf") && !text.contains("NaN"), "{text}");
    }
}

/// Class 3: A run that fails leaves an existing output as it was and no temporary behind (here a file
/// size limit stops the write midway, as a full disk would); two runs writing the same path at
/// once leave one of their outputs whole.
#[test]
fn a_failed_run_keeps_the_old_output_and_concurrent_runs_leave_one_whole() {
    let d = dir("atomic");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n4,0\n");
    let old = d.join("old.csv");
    std::fs::write(&old, "the old output\n").unwrap();
    // 64 KiB of file at most (ulimit -f counts 512-byte blocks), SIGXFSZ ignored so the write
    // fails with EFBIG instead of killing the process.
    let o = shell(&format!(
        "ulimit -f 128; trap '' XFSZ; \"$M\" tessellate --cpu --basis bspline --knots {knots} --samples 100000 -o {}",
        old.display()
    ));
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("left as it was"), "{e}");
    assert_eq!(std::fs::read_to_string(&old).unwrap(), "the old output\n");
    assert_eq!(leftovers(&d, &["k.csv", "old.csv"]), Vec::<String>::new());
    // Two writers of one path: the file is one of their outputs, byte for byte.
    let out = d.join("both.csv");
    let args = |samples: &'static str| {
        [
            "tessellate",
            "--cpu",
            "--basis",
            "bspline",
            "--knots",
            &knots,
            "--samples",
            samples,
        ]
        .map(String::from)
    };
    let spawn = |samples| {
        Command::new(bin())
            .args(args(samples))
            .args(["-o", out.to_str().unwrap()])
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("3000"), spawn("3001"));
    for child in [a, b] {
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
    let got = std::fs::read(&out).unwrap();
    let want = |samples| cpu_tessellate(&knots, &["--samples", samples]).stdout;
    assert!(got == want("3000") || got == want("3001"));
    assert_eq!(
        leftovers(&d, &["k.csv", "old.csv", "both.csv"]),
        Vec::<String>::new()
    );
}

/// Class 3 (paths): a symbolic link is followed and stays a link, a replaced file keeps its
/// permissions, and what is not a regular file (a FIFO, `/dev/stdout`) is written in place, never
/// renamed over (a rename over `/dev/null` would replace the device with a file).
#[test]
fn links_permissions_and_devices_survive_an_output() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let d = dir("kinds");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let tess = |out: &str| cpu_tessellate(&knots, &["-o", out]);
    let want = cpu_tessellate(&knots, &[]).stdout;
    // A link to a file, and a dangling link: the file it names is written, the link stays.
    let real = d.join("real.csv");
    std::fs::write(&real, "old").unwrap();
    std::os::unix::fs::symlink("real.csv", d.join("link.csv")).unwrap();
    std::os::unix::fs::symlink("later.csv", d.join("dangling.csv")).unwrap();
    for (link, file) in [("link.csv", "real.csv"), ("dangling.csv", "later.csv")] {
        let o = tess(d.join(link).to_str().unwrap());
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(
            std::fs::symlink_metadata(d.join(link))
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(std::fs::read(d.join(file)).unwrap(), want);
    }
    // A private file stays private.
    let private = d.join("private.csv");
    std::fs::write(&private, "old").unwrap();
    std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
    assert_eq!(tess(private.to_str().unwrap()).status.code(), Some(0));
    let mode = std::fs::metadata(&private).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600);
    // A FIFO with a reader, and /dev/stdout: written in place.
    let fifo = d.join("fifo");
    let o = shell(&format!(
        "cd {}; mkfifo fifo && {{ cat fifo > got & }} && \"$M\" tessellate --cpu --basis bspline --knots {knots} -o fifo; s=$?; wait; exit $s",
        d.display()
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        std::fs::symlink_metadata(&fifo)
            .unwrap()
            .file_type()
            .is_fifo()
    );
    assert_eq!(std::fs::read(d.join("got")).unwrap(), want);
    let o = shell(&format!(
        "\"$M\" tessellate --cpu --basis bspline --knots {knots} -o /dev/stdout | cat"
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(o.stdout, want);
    assert_eq!(
        leftovers(
            &d,
            &[
                "k.csv",
                "real.csv",
                "link.csv",
                "dangling.csv",
                "later.csv",
                "private.csv",
                "fifo",
                "got"
            ]
        ),
        Vec::<String>::new()
    );
}

/// Class 4: A reader that closes the pipe early ends the command quietly; a full standard output is an
/// error (status 1), never a panic (101).
#[test]
fn closed_and_full_outputs_never_panic() {
    let d = dir("pipes");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n4,0\n");
    // A closed pipe: `head` takes a line and goes.
    let o = shell(&format!(
        "set -e; \"$M\" tessellate --cpu --basis bspline --knots {knots} --samples 200000 | head -c 10 > /dev/null; echo done"
    ));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("done"));
    let o = shell("\"$M\" matrix catmull-rom | true; echo \"status ${PIPESTATUS:-}\"");
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    // A full stdout: an error with its own status.
    let o = shell("\"$M\" matrix catmull-rom > /dev/full");
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"));
    let o = shell(&format!(
        "\"$M\" tessellate --cpu --basis bspline --knots {knots} > /dev/full"
    ));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // A full stderr does not turn an input error into a panic.
    let o = shell("\"$M\" matrix nurbs 2> /dev/full");
    assert_eq!(o.status.code(), Some(2));
    if common::gpu().is_some() {
        // The PNG is written, then printing "wrote …" fails: status 1, not 101.
        let png = d.join("f.png");
        let o = shell(&format!(
            "\"$M\" figure1 --width 200 --height 150 -o {} > /dev/full",
            png.display()
        ));
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(png.exists());
    }
}

/// Class 5: Counts from files are summed and allocated with checks: a strand file whose counts wrap a
/// u64 is an input error naming the field.
#[test]
fn crafted_counts_are_input_errors() {
    let Some(_) = common::gpu() else { return };
    let d = dir("counts");
    for (name, text) in [
        (
            "wrap.json",
            r#"{"curveVertexCounts": [18446744073709551615, 2], "points": [[0,0,0],[1,1,1]]}"#,
        ),
        (
            "widths.json",
            r#"{"curveVertexCounts": [18446744073709551615, 2], "points": [[0,0,0],[1,1,1]], "widths": [1, 2]}"#,
        ),
    ] {
        let p = write(&d, name, text);
        let out = d.join("never.png");
        input_error(
            &run(&["hair", "--strands-file", &p, "-o", out.to_str().unwrap()]),
            &["curveVertexCounts"],
        );
        assert!(!out.exists());
    }
}

/// Class 6: What the device cannot make is one paragraph, status 2, naming the flag or key: huge
/// canvases, and a scene whose lines do not fit one binding.
#[test]
fn what_the_device_cannot_make_is_an_input_error() {
    let Some(_) = common::gpu() else { return };
    let d = dir("device");
    let out = d.join("never.png");
    let o = out.to_str().unwrap();
    // (A hair picture of 16384 × 16384 is drawn one sample a pixel, which lavapipe can make; a
    // groom whose ribbons no buffer holds it cannot.)
    for (args, word) in [
        (
            vec!["figure1", "--width", "16384", "--height", "16384", "-o", o],
            "16384",
        ),
        (
            vec!["hair", "--strands", "10000000", "-o", o],
            "largest buffer",
        ),
    ] {
        let r = run(&args);
        input_error(&r, &[word]);
        assert!(!out.exists());
    }
    // Text the atlas cannot hold: one title wider than any texture, and 1 000 titles at ui_scale 8.
    let curve = r#"{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "bspline"}"#;
    let wide = format!(
        r#"{{"ui_scale": 8, "panels": [{{"title": "{}", "curves": [{curve}]}}]}}"#,
        "W".repeat(3000)
    );
    let tall = format!(
        r#"{{"columns": 64, "ui_scale": 8, "panels": [{}]}}"#,
        (0..1000)
            .map(|i| format!(
                r#"{{"title": "panel number {i} with a long title", "curves": [{curve}]}}"#
            ))
            .collect::<Vec<_>>()
            .join(",")
    );
    for (name, scene, word) in [("wide.json", wide, "label 0"), ("tall.json", tall, "atlas")] {
        let s = write(&d, name, &scene);
        let started = std::time::Instant::now();
        input_error(&run(&["render", &s, "-o", o]), &[word, "largest texture"]);
        assert!(started.elapsed().as_secs_f64() < 20.0);
        assert!(!out.exists());
    }
    // 300 000 curves at 512 samples: 154 M line vertices, more than one 128 MiB binding.
    let mut scene = String::from(r#"{"samples": 512, "basis": "bspline", "curves": ["#);
    for n in 0..300_000 {
        if n > 0 {
            scene.push(',');
        }
        scene.push_str(r#"{"knots": [[0,0],[1,1],[2,0],[3,1]]}"#);
    }
    scene.push_str("]}");
    let s = write(&d, "big.json", &scene);
    input_error(&run(&["render", &s, "-o", o]), &["binding"]);
    assert!(!out.exists());
}

/// Class 7: The memory budget respects the process's own limits: under `ulimit -v` a request larger
/// than it is refused at once, with the size it needed, instead of crashing in the driver.
#[test]
fn the_memory_budget_respects_the_address_space_limit() {
    let d = dir("budget");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n4,0\n");
    // 2 GB of address space; 100 M vertices are 3.2 GB of output.
    let o = shell(&format!(
        "ulimit -v 2000000; \"$M\" tessellate --cpu --basis bspline --knots {knots} --samples 50000000 --format bin -o {}",
        d.join("never.bin").display()
    ));
    input_error(&o, &["--samples 50000000", "memory"]);
    if common::gpu().is_some() {
        // A groom whose ribbons exceed the device's largest buffer is refused before it grows.
        let started = std::time::Instant::now();
        let o = run(&[
            "hair",
            "--strands",
            "2000000",
            "--samples",
            "8",
            "-o",
            d.join("n.png").to_str().unwrap(),
        ]);
        input_error(&o, &["--strands 2000000"]);
        assert!(started.elapsed().as_secs_f64() < 10.0);
    }
}

/// Class 8: Reads are capped: an endless file is refused with the limit, not read until memory runs out.
#[test]
fn endless_inputs_are_capped() {
    let o = shell("ulimit -v 4000000; \"$M\" svg --basis bspline --knots /dev/zero");
    input_error(&o, &["/dev/zero", "larger than"]);
    let o = shell("\"$M\" tessellate --cpu --basis bspline --knots /dev/zero");
    input_error(&o, &["larger than"]);
}

/// Class 9: Every documented key of every file format is accepted: a scene with all of them renders.
#[test]
fn every_documented_scene_key_is_accepted() {
    let Some(_) = common::gpu() else { return };
    let d = dir("keys");
    write(&d, "k.csv", "0,0\n1,2\n3,2\n4,0\n");
    let scene = write(
        &d,
        "all.json",
        r##"{
        "width": 320, "height": 240, "background": "#ffffffff", "tolerance": 0.5,
        "basis": "catmull-rom", "ends": "pinned", "columns": 2, "ui_scale": 1,
        "panels": [
          {"title": "a", "show": ["knots", "polygon", "frame"],
           "curves": [{"knots": [[0,0],[1,2],[3,2],[4,0]], "widths": [1,1,1,1],
                       "basis": "tspline(t1=0.25)", "ends": "open",
                       "colour": [0.1, 0.2, 0.3], "line_width": 2.5, "dash": [8, 4], "label": "t"}]},
          {"title": "b", "curves": [{"knot_file": "k.csv", "basis": "bspline", "ends": "pinned",
                                     "colour": "#2040a0", "dash": [2, 1, 4, 1]}]}
        ]}"##,
    );
    let out = d.join("all.png");
    let o = run(&["render", &scene, "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(out.exists());
    // `tolerance` with `samples` is refused, naming both.
    let both = write(
        &d,
        "both.json",
        r#"{"samples": 8, "tolerance": 0.5, "curves": [{"knots": [[0,0],[1,1],[2,0],[3,1]], "basis": "bspline"}]}"#,
    );
    input_error(
        &run(&["render", &both, "-o", out.to_str().unwrap()]),
        &["tolerance", "samples"],
    );
}

/// Class 10: Errors quote at most a short, printable excerpt of a file (a scene may name any file), and
/// a UTF-8 byte order mark is no character of the file.
#[test]
fn errors_do_not_echo_files_and_a_bom_is_accepted() {
    let d = dir("excerpts");
    let secret = write(
        &d,
        "secret.txt",
        "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin\n",
    );
    let o = run(&["svg", "--basis", "bspline", "--knots", &secret]);
    input_error(&o, &["line 1"]);
    assert!(!stderr(&o).contains("/root:/bin/bash"), "{}", stderr(&o));
    let bom = write(&d, "bom.csv", "\u{feff}0,0\n1,1\n2,0\n3,1\n");
    let o = cpu_tessellate(&bom, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let control = write(&d, "ctl.csv", "0,\u{1b}[2J\n");
    let o = run(&["svg", "--basis", "bspline", "--knots", &control]);
    input_error(&o, &["\\u{1b}"]);
}

/// Class 11: README's console examples print what README says.
#[test]
fn readme_console_examples_are_what_the_program_prints() {
    let readme = std::fs::read_to_string(common::root().join("README.md")).unwrap();
    let mut checked = 0;
    for block in readme.split("```console\n").skip(1) {
        let block = &block[..block.find("```").expect("a closed block")];
        let mut lines = block.lines().peekable();
        while let Some(line) = lines.next() {
            let Some(command) = line.strip_prefix("$ matspline ") else {
                continue;
            };
            let mut want = String::new();
            while let Some(l) = lines.peek().filter(|l| !l.starts_with("$ ")) {
                want.push_str(l);
                want.push('\n');
                lines.next();
            }
            let o = shell(&format!("\"$M\" {command}"));
            assert_eq!(o.status.code(), Some(0), "{command}: {}", stderr(&o));
            assert_eq!(String::from_utf8_lossy(&o.stdout), want, "{command}");
            checked += 1;
        }
    }
    assert!(checked >= 2, "{checked} examples");
}

/// Class 12: An output path that cannot be written (a missing folder, a read-only place, a folder) is
/// the user's input: status 2, naming the path.
#[test]
fn unwritable_output_paths_are_input_errors() {
    let d = dir("paths");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let missing = d.join("no/such/folder/out.csv");
    let folder = d.to_str().unwrap().to_string();
    for path in [missing.to_str().unwrap(), "/proc/out.csv", &folder] {
        input_error(&cpu_tessellate(&knots, &["-o", path]), &[path]);
    }
}

/// Six knots zigzagging along x, the curves of the library tests below.
fn six_knots() -> Vec<glam::DVec4> {
    (0..6)
        .map(|i| glam::DVec4::new(i as f64, (i % 2) as f64, 0.0, 1.0))
        .collect()
}

/// Also: a library user gets errors, not panics, for bad arguments: no samples, mismatched steps,
/// non-finite parameters and knots, writes of the wrong size or out of range (sizes near
/// `usize::MAX` too), slices of the wrong length, attributes that do not exist, tolerances that
/// are not tolerances, limits of zero, and canvases of no pixels. First the mathematics.
#[test]
fn the_library_returns_errors_for_bad_mathematics() {
    use glam::DVec4;
    use matspline::spline::{Tolerance, lerp, reference};
    use matspline::{Basis, Curve, Ends};

    assert!(lerp(&Basis::bspline(), &Basis::bezier(), 0.5).is_err());
    assert!(Basis::cardinal(f64::NAN).is_err());
    assert!(Basis::cardinal(f64::INFINITY).is_err());
    let knots = six_knots();
    let curve = Curve::new(knots.clone(), Basis::catmull_rom(), Ends::Open);
    assert!(reference::uniform(&curve, 0).is_err());
    assert!(reference::adaptive(&curve, Tolerance::World(f64::NAN)).is_err());
    assert!(reference::adaptive(&curve, Tolerance::World(-1.0)).is_err());
    let mut nan = knots.clone();
    nan[2].y = f64::NAN;
    let nan = Curve::new(nan, Basis::bspline(), Ends::Pinned);
    assert!(reference::uniform(&nan, 4).is_err());
    assert!(
        Curve::new(vec![DVec4::ZERO; 2], Basis::bspline(), Ends::Open)
            .segment_count()
            .is_err()
    );
}

/// Batches of no samples, of non-finite knots, or under limits of zero.
#[test]
fn the_library_returns_errors_for_bad_batches() {
    use matspline::gpu::BatchLimits;
    use matspline::{Basis, Batch, Curve, Ends};

    let curve = Curve::new(six_knots(), Basis::catmull_rom(), Ends::Open);
    let mut nan = six_knots();
    nan[2].y = f64::NAN;
    let nan = Curve::new(nan, Basis::bspline(), Ends::Pinned);
    assert!(Batch::uniform(std::slice::from_ref(&curve), 0).is_err());
    assert!(Batch::uniform(std::slice::from_ref(&nan), 4).is_err());
    let none = BatchLimits {
        binding: 0,
        buffer: 0,
    };
    assert!(Batch::split(std::slice::from_ref(&curve), 4, none).is_err());

    let Some(gpu) = common::gpu() else { return };
    let t = &gpu.tessellator;
    let small = t.clone().with_binding_limit(0);
    assert!(Batch::split(std::slice::from_ref(&curve), 4, small.batch_limits()).is_err());
}

/// Knot writes of the wrong size, non-finite or out of range, and read-backs into slices of the
/// wrong length, all refused without harm to the uploaded batch.
#[test]
fn the_library_returns_errors_for_bad_writes() {
    use glam::{DVec4, Vec4};
    use matspline::gpu::UploadOptions;
    use matspline::{Basis, Batch, Curve, Ends};

    let curve = Curve::new(six_knots(), Basis::catmull_rom(), Ends::Open);
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let t = &gpu.tessellator;

    let batch = Batch::uniform(std::slice::from_ref(&curve), 4).unwrap();
    let up = t.upload(device, &batch, &UploadOptions::uniform()).unwrap();
    let k = batch.knots().len();
    assert!(up.write_knots(queue, &vec![Vec4::ONE; k + 1]).is_err());
    assert!(up.write_knots(queue, &vec![Vec4::NAN; k]).is_err());
    assert!(up.write_knots(queue, &vec![DVec4::splat(1e39); k]).is_err());
    assert!(up.write_curve_knots(queue, 1, &vec![Vec4::ONE; k]).is_err());
    assert!(
        up.write_knot_range(queue, usize::MAX, &[Vec4::ONE])
            .is_err()
    );
    assert!(up.write_knot_range(queue, k, &[Vec4::ONE]).is_err());
    let mut wrong = vec![matspline::Vertex::default(); 3];
    assert!(up.read_vertices_into(device, queue, &mut wrong).is_err());
    // The batch is unharmed by the refused writes.
    let back = t.tessellate(device, queue, &batch).unwrap();
    assert!(
        back.iter()
            .all(|v| v.position.iter().all(|x| x.is_finite()))
    );
}

/// Adaptive runs: tolerances that are not tolerances or of the wrong count, attributes of another
/// shape, and attributes that do not exist.
#[test]
fn the_library_returns_errors_for_bad_adaptive_arguments() {
    use glam::Vec4;
    use matspline::gpu::UploadOptions;
    use matspline::spline::Tolerance;
    use matspline::{Basis, Batch, Curve, Ends};

    let knots = six_knots();
    let curve = Curve::new(knots.clone(), Basis::catmull_rom(), Ends::Open);
    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let t = &gpu.tessellator;
    let batch = Batch::uniform(std::slice::from_ref(&curve), 4).unwrap();

    let one = std::slice::from_ref(&curve);
    let per_curve = UploadOptions::adaptive_per_curve;
    let bad = [Tolerance::World(0.0)];
    assert!(t.upload(device, &batch, &per_curve(&bad)).is_err());
    assert!(t.upload(device, &batch, &per_curve(&[])).is_err());
    let shorter = Curve::new(knots[..5].to_vec(), Basis::catmull_rom(), Ends::Open);
    let good = [Tolerance::World(0.01)];
    let attrs: &[&[Curve]] = &[std::slice::from_ref(&shorter)];
    assert!(
        t.upload(device, &batch, &per_curve(&good).with_attributes(attrs))
            .is_err()
    );
    let mut a = t
        .upload(device, &batch, &UploadOptions::adaptive(good[0]))
        .unwrap();
    assert!(a.write_tolerances(queue, &[]).is_err());
    assert!(
        a.write_tolerances(queue, &[Tolerance::World(f64::INFINITY)])
            .is_err()
    );
    assert!(a.write_attribute_knots(queue, 0, &[Vec4::ONE]).is_err());
    assert!(a.read_attribute_vertices(device, queue, 7).is_err());
    assert!(a.attribute(7).is_none());
    t.run(device, queue, &mut a).unwrap();
    assert!(matspline::gpu::adaptive_vertex_count(one, &[Tolerance::World(f64::NAN)]).is_err());
}

/// Pictures of no pixels, and of more than any texture.
#[test]
fn the_library_returns_errors_for_pictures_it_cannot_make() {
    use matspline::render::{Picture, Renderer, RendererOptions};

    let Some(gpu) = common::gpu() else { return };
    let (device, queue) = (&gpu.headless.device, &gpu.headless.queue);
    let t = &gpu.tessellator;
    let blank = |width, height| Picture {
        width,
        height,
        background: [1.0; 4],
        samples: 8,
        tolerance: None,
        panels: Vec::new(),
    };
    let renderer = Renderer::new(device, t, RendererOptions::png()).unwrap();
    for (w, h) in [(0, 10), (10, 0), (u32::MAX, 1)] {
        assert!(
            renderer.render_image(device, queue, &blank(w, h)).is_err(),
            "{w}×{h}"
        );
    }
    // A renderer for another target format cannot make an RGBA8 image.
    let bgra = RendererOptions::new(matspline::wgpu::TextureFormat::Bgra8Unorm);
    let renderer = Renderer::new(device, t, bgra).unwrap();
    assert!(matches!(
        renderer.render_image(device, queue, &blank(32, 32)),
        Err(matspline::render::RenderError::ImageFormat(_))
    ));
}

/// SIGINT and SIGTERM mid-write: the run ends with status 130, its temporary is removed, and the
/// file it would have replaced is as it was. A link planted at a temporary-looking name beside
/// the output is never followed (temporaries are created exclusively, at unpredictable names).
#[test]
fn signals_mid_write_leave_no_temporary_and_planted_links_are_not_followed() {
    let d = dir("signals");
    let knots: String = (0..300_000)
        .map(|k| format!("{},{}\n", k as f64 * 0.01, (k as f64 * 0.1).sin()))
        .collect();
    let knots = write(&d, "many.csv", &knots);
    let victim = d.join("victim.txt");
    std::fs::write(&victim, "untouched").unwrap();
    // Names an earlier build would have used for this run's temporary, planted as links.
    for n in 0..4 {
        let planted = d.join(format!(".out.csv.{}.{n}.tmp", std::process::id() + 1));
        std::os::unix::fs::symlink(&victim, planted).unwrap();
    }
    for signal in ["INT", "TERM"] {
        let out = d.join("out.csv");
        std::fs::write(&out, "old").unwrap();
        let mut child = Command::new(bin())
            .args([
                "tessellate",
                "--cpu",
                "--basis",
                "bspline",
                "--knots",
                &knots,
                "-o",
            ])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the temporary exists: the run is writing.
        let started = std::time::Instant::now();
        let writing = || {
            std::fs::read_dir(&d).unwrap().any(|e| {
                let e = e.unwrap();
                let name = e.file_name().to_string_lossy().into_owned();
                name.ends_with(".tmp") && !e.file_type().unwrap().is_symlink()
            })
        };
        while !writing() {
            assert!(
                child.try_wait().unwrap().is_none(),
                "the run ended before writing"
            );
            assert!(started.elapsed().as_secs() < 60, "no temporary appeared");
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(130), "SIG{signal}: {status:?}");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "old", "SIG{signal}");
        let left: Vec<String> = leftovers(&d, &["many.csv", "victim.txt", "out.csv"])
            .into_iter()
            .filter(|n| !std::fs::symlink_metadata(d.join(n)).unwrap().is_symlink())
            .collect();
        assert!(left.is_empty(), "SIG{signal} left {left:?}");
    }
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "untouched");
}
