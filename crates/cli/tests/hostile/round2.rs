//! The command line's classes of the second hostile round: each test runs the built binary as a
//! user would and checks its status and standard error.

use super::{input_error, run, stderr};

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
