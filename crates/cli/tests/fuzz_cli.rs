//! The tool itself on fuzzed arguments and files (the inputs are the library fuzzers').

mod common;
#[path = "../../../tests/common/inputs.rs"]
mod inputs;

use inputs::*;
use proptest::prelude::*;

/// A command of the tool and the file it reads.
fn command() -> impl Strategy<Value = (Vec<String>, String)> {
    let spec = || specs().prop_filter("an argument has no NUL", |s| !s.contains('\0'));
    prop_oneof![
        spec().prop_map(|s| (vec!["matrix".into(), s], String::new())),
        spec().prop_map(|s| (vec!["matrix".into(), s, "--as-m".into()], String::new())),
        spec().prop_map(|s| (vec!["analyze".into(), s, "--json".into()], String::new())),
        (spec(), csv_text(), any::<bool>()).prop_map(|(s, f, cpu)| {
            let mut a: Vec<String> = ["tessellate", "--basis", &s, "--samples", "3"]
                .map(String::from)
                .into();
            if cpu {
                a.push("--cpu".into());
            }
            (a, f)
        }),
        (spec(), json_text())
            .prop_map(|(s, f)| { (["svg", "--basis", &s].map(String::from).into(), f) }),
        scene_text().prop_map(|f| (vec!["render".into()], f)),
        strand_text().prop_map(|f| {
            let a = [
                "hair",
                "--width",
                "64",
                "--height",
                "48",
                "--samples",
                "2",
                "--strands-file",
            ];
            (a.map(String::from).into(), f)
        }),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: config().cases / 6, ..config() })]

    /// The tool itself on fuzzed arguments and files: status 0 with finite output, or an input
    /// error (status 2) in one paragraph; never a panic (101) nor a machine failure (1).
    #[test]
    fn the_tool_on_fuzzed_inputs(case in command()) {
        let (mut args, file) = case;
        let dir = common::scratch("fuzz", "cli");
        let input = dir.join(if args[0] == "tessellate" { "in.csv" } else { "in.json" });
        std::fs::write(&input, &file).unwrap();
        let out = dir.join("out.png");
        let _ = std::fs::remove_file(&out);
        match args[0].as_str() {
            "tessellate" | "svg" => args.extend(["--knots".into(), input.display().to_string()]),
            "render" => args.extend([input.display().to_string(), "-o".into(), out.display().to_string()]),
            "hair" => args.extend([input.display().to_string(), "-o".into(), out.display().to_string()]),
            _ => {}
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = common::matspline(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        let stdout = String::from_utf8_lossy(&o.stdout);
        match o.status.code() {
            Some(0) => {
                let lower = stdout.to_lowercase();
                prop_assert!(!lower.contains("nan") && !lower.contains("inf"), "{args:?}: {stdout}");
            }
            Some(2) => prop_assert_eq!(stderr.trim_end().lines().count(), 1, "{:?}: {}", args, stderr),
            code => prop_assert!(false, "{:?} ended with {:?}: {}", args, code, stderr),
        }
    }
}
