//! The command line's classes of the second hostile round: each test runs the built binary as a
//! user would and checks its status and standard error.

use super::{cpu_tessellate, dir, input_error, run, shell, stderr, write};
use std::path::Path;

/// Class 20: `matspline help --help` prints the help command's help, status 0, as every other
/// `--help` does; `help COMMAND` prints that command's, and an unknown one is an input error.
#[test]
fn help_of_help_is_help() {
    let o = run(&["help", "--help"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("Usage: matspline help"), "{out}");
    let o = run(&["help", "tessellate"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("Usage: matspline tessellate") && out.contains("--knots"),
        "{out}"
    );
    let o = run(&["help"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("tessellate"));
    input_error(&run(&["help", "nosuch"]), &["`nosuch` is not a command"]);
}

/// Class 16: a flag that takes a number takes a negative one (`--time -5`, `--time -inf`): its
/// value reaches the flag's own check instead of reading as an unknown flag.
#[test]
fn negative_numbers_are_values_not_flags() {
    let d = dir("negative");
    let stage = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/fixtures/usd/xforms.usda"
    );
    let spaced = run(&["tessellate", "--cpu", "--knots", stage, "--time", "-5"]);
    assert_eq!(spaced.status.code(), Some(0), "{}", stderr(&spaced));
    let joined = run(&["tessellate", "--cpu", "--knots", stage, "--time=-5"]);
    assert_eq!(spaced.stdout, joined.stdout);
    for t in ["-inf", "-nan"] {
        let o = run(&["tessellate", "--cpu", "--knots", stage, "--time", t]);
        input_error(&o, &[&format!("`{t}` is not a finite time code")]);
    }
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let o = cpu_tessellate(&knots, &["--time", "-5"]);
    input_error(&o, &["--time and --prim are for USD stages"]);
    let o = cpu_tessellate(&knots, &["--tolerance", "-.5"]);
    input_error(&o, &["`-.5` is not a tolerance"]);
    let o = cpu_tessellate(&knots, &["--samples", "-3"]);
    input_error(&o, &["`-3` is not a whole number of samples"]);
    let o = run(&["matrix", "bspline", "--knots", &knots, "--segment", "-1"]);
    input_error(&o, &["'-1'", "--segment"]);
    assert!(
        !stderr(&o).contains("unexpected argument"),
        "{}",
        stderr(&o)
    );
}

/// Class 18: an `-o` that names a folder (`trail.csv/`, `x/.`, an empty path) is an input error,
/// status 2, found before any work: even before the knot file is read, and nothing is written.
#[test]
fn an_output_that_names_a_folder_is_refused_first() {
    let d = dir("trailing");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let trail = d.join("trail.csv/");
    let dot = d.join("x/.");
    for path in [trail.to_str().unwrap(), dot.to_str().unwrap()] {
        let o = cpu_tessellate(&knots, &["-o", path]);
        input_error(&o, &["names a folder", &format!("'{path}'")]);
        // Before any work: a knot file that is not there is not even looked at.
        let o = cpu_tessellate("/no/such/knots.csv", &["-o", path]);
        input_error(&o, &["names a folder"]);
        let o = run(&["svg", "--knots", &knots, "--basis", "bspline", "-o", path]);
        input_error(&o, &["names a folder"]);
    }
    input_error(&cpu_tessellate(&knots, &["-o", ""]), &["--output"]);
    assert_eq!(super::leftovers(&d, &["k.csv"]), Vec::<String>::new());
}

/// Class 7: a message never carries a raw control character from a file: a knot file's basis
/// holding ESC and BEL is quoted escaped (`\u{1b}`), and non-ASCII text is kept as it is.
#[test]
fn messages_escape_control_characters() {
    let d = dir("controls");
    let knots = write(
        &d,
        "evil.json",
        r#"{"curves": [{"knots": [[0, 0], [1, 1], [2, 0], [3, 1]],
            "basis": "\u001b[2J\u001b[31mEVIL\u0007 été"}]}"#,
    );
    for o in [
        run(&["tessellate", "--cpu", "--knots", &knots]),
        run(&["analyze", "--knots", &knots]),
        run(&["svg", "--knots", &knots]),
    ] {
        input_error(&o, &["\\u{1b}[2J\\u{1b}[31mEVIL\\u{7} été"]);
        let raw: Vec<u8> = o.stderr.iter().copied().filter(|&b| b < 0x20).collect();
        assert_eq!(raw, b"\n", "raw control bytes in: {:?}", stderr(&o));
    }
}

/// Class 15: a standard output closed when the command starts (`>&-`) is a failure, status 1,
/// for every command that writes there; one redirected to `/dev/null` is not, nor is a command
/// that writes only its `-o` file.
#[test]
fn a_closed_standard_output_is_a_failure() {
    let d = dir("closed");
    let knots = write(&d, "k.csv", "0,0\n1,1\n2,0\n3,1\n");
    let out = d.join("v.csv");
    let cases = [
        format!("tessellate --cpu --basis bspline --knots {knots}"),
        format!("svg --basis bspline --knots {knots}"),
        "matrix catmull-rom".to_string(),
        "--help".to_string(),
    ];
    for args in &cases {
        let o = shell(&format!("exec \"$M\" {args} >&-"));
        assert_eq!(o.status.code(), Some(1), "{args}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("standard output"),
            "{args}: {}",
            stderr(&o)
        );
        let o = shell(&format!("exec \"$M\" {args} > /dev/null"));
        assert_eq!(o.status.code(), Some(0), "{args}: {}", stderr(&o));
        let o = shell(&format!("exec \"$M\" {args} 1<> /dev/null"));
        assert_eq!(o.status.code(), Some(0), "{args}: {}", stderr(&o));
    }
    let o = shell(&format!(
        "exec \"$M\" tessellate --cpu --basis bspline --knots {knots} -o {} >&-",
        out.display()
    ));
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("curve,"));
}

/// Class 17: a `--prim` that is not an absolute prim path is an input error naming the flag (it
/// once selected the whole stage and exited 0).
#[test]
fn a_malformed_prim_is_an_input_error() {
    let stage = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/usd/curves.usda");
    let stage = stage.to_str().unwrap();
    for prim in ["//", "", "/World/", "World"] {
        let o = cpu_tessellate(stage, &["--prim", prim]);
        assert_eq!(o.status.code(), Some(2), "--prim {prim:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "--prim {prim:?}");
        assert!(stderr(&o).contains("--prim"), "{}", stderr(&o));
    }
    let o = cpu_tessellate(stage, &["--prim", "/"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Class 10: `analyze --knots` with tension −1e12 at knot 2 never reports a joint C1 but not G1
/// (knot 3 once read "C1 yes, G1 no").
#[test]
fn analyze_of_a_huge_tension_keeps_c1_implying_g1() {
    let d = dir("huge-tension");
    let f = d.join("k.csv");
    std::fs::write(
        &f,
        "x,y,tension\n0,0,0\n1,2,0\n3,2.5,-1e12\n4,0,0\n6,1,0\n7,3,0\n",
    )
    .unwrap();
    let o = run(&["analyze", "--knots", f.to_str().unwrap(), "tcb", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let joints = v["curves"][0]["joints"].as_array().unwrap();
    assert!(joints.iter().any(|j| j["knot"] == 3), "{v}");
    for j in joints {
        if j["c1"] == true {
            assert_eq!(j["g1"], true, "{j}");
        }
    }
}
