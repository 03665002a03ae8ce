//! Issue 24, classes 5 and 6 on the command line: a USD composition arc that cannot be read is an input error (status 2) naming the arc and its layer, or with `--missing-arcs warn` one warning line per arc; a FIFO is never opened for reading.

use super::{dir, input_error, run, shell, stderr, write};
use std::path::{Path, PathBuf};

/// A stage with the curve `/here`, a missing sublayer and a reference to a folder.
fn stage_with_bad_arcs(d: &Path) -> (String, PathBuf) {
    std::fs::create_dir_all(d.join("folder.usda")).unwrap();
    let root = write(
        d,
        "root.usda",
        "#usda 1.0\n(\n    subLayers = [@./gone.usda@]\n)\n\n\
         def BasisCurves \"here\"\n{\n    uniform token basis = \"bspline\"\n    \
         int[] curveVertexCounts = [4]\n    \
         point3f[] points = [(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0)]\n    \
         uniform token type = \"cubic\"\n}\n\n\
         def \"arc\" (\n    prepend references = @./folder.usda@</there>\n)\n{\n}\n",
    );
    let layer = Path::new(&root).canonicalize().unwrap();
    (root, layer)
}

/// Every command that reads USD fails with status 2, naming the first arc, its layer and why,
/// and counting the other; nothing is written.
#[test]
fn an_arc_that_cannot_be_read_is_an_input_error_naming_it_and_its_layer() {
    let d = dir("arcs-error");
    let (root, layer) = stage_with_bad_arcs(&d);
    let out = d.join("out.usda");
    let out = out.to_str().unwrap();
    let png = d.join("out.png");
    let png = png.to_str().unwrap();
    let commands: [&[&str]; 6] = [
        &["tessellate", "--cpu", "--knots", &root],
        &["svg", "--knots", &root],
        &["usd", "--knots", &root, "-o", out],
        &["analyze", "--knots", &root],
        &["matrix", "--knots", &root],
        &["hair", "--strands-file", &root, "-o", png],
    ];
    let in_layer = format!(" in {} cannot be read: ", layer.display());
    for args in commands {
        let o = run(args);
        input_error(
            &o,
            &[
                "the sublayer @./gone.usda@",
                &in_layer,
                "no such file",
                "(and 1 more arc that cannot be read)",
            ],
        );
        assert!(o.stdout.is_empty(), "{args:?}");
    }
    assert!(!Path::new(out).exists() && !Path::new(png).exists());
}

/// `--missing-arcs warn`: status 0, the rest of the stage read, and one line per arc on standard
/// error, each naming the arc, its layer and why.
#[test]
fn the_warn_flag_gives_one_line_per_arc_and_reads_the_rest() {
    let d = dir("arcs-warn");
    let (root, layer) = stage_with_bad_arcs(&d);
    let o = run(&[
        "tessellate",
        "--cpu",
        "--knots",
        &root,
        "--missing-arcs",
        "warn",
    ]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    let lines: Vec<&str> = e.lines().collect();
    assert_eq!(lines.len(), 2, "{e}");
    let in_layer = format!(" in {} cannot be read: ", layer.display());
    assert!(
        lines
            .iter()
            .all(|l| l.starts_with("matspline: warning: the ") && l.contains(&in_layer)),
        "{e}"
    );
    assert!(
        lines[0].contains("sublayer @./gone.usda@") && lines[0].contains("no such file"),
        "{e}"
    );
    assert!(
        lines[1].contains("folder.usda@") && lines[1].contains("it is a folder"),
        "{e}"
    );
    // The curve `/here` is there: 16 samples of its one segment and the header.
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(out.lines().count(), 18, "{out}");
    // The flag is for USD stages only.
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let o = run(&[
        "tessellate",
        "--cpu",
        "--knots",
        &knots,
        "--missing-arcs",
        "warn",
    ]);
    input_error(&o, &["--missing-arcs is for USD stages"]);
}

/// A FIFO as the root layer or as an arc's layer is refused without opening it for reading (which
/// would block until something wrote to it).
#[test]
fn a_fifo_root_or_arc_is_refused_without_blocking() {
    let d = dir("arcs-fifo");
    let fifo = d.join("pipe.usda");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let root = write(
        &d,
        "root.usda",
        "#usda 1.0\n(\n    subLayers = [@./pipe.usda@]\n)\n",
    );
    for knots in [fifo.to_str().unwrap(), &root] {
        // `timeout` makes a run that blocks fail (status 124) instead of hanging the suite.
        let o = shell(&format!(
            "timeout 20 \"$M\" tessellate --cpu --knots '{knots}'"
        ));
        input_error(&o, &["a FIFO (named pipe), not a regular file"]);
    }
}
