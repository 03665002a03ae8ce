//! Hostile USD that openusd's readers once crashed, looped or overflowed on (issue 24, classes 1–4): each read is now an error that names what was wrong, within a time (and, in a child process under `ulimit -v`, a memory) limit.
//!
//! The inputs are built here: single bytes changed in the Pixar-written fixtures, `.usda` texts
//! for the recursion cases, and the costly but valid stages of `tests/fixtures/usd/hostile/`
//! (written by Pixar's library, `make_hostile.py`).

use matspline::formats::UsdOptions;
use matspline::formats::usd;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/usd")
        .join(name)
}

/// A fresh file holding `bytes`, named after `tag` (unique per test and process).
fn temp_file(tag: &str, ext: &str, bytes: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("matspline-hostile-crate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{tag}.{ext}"));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// The fixture `name` with the byte at `at` set to `byte` (it must differ), as a temp file.
fn flipped(name: &str, at: usize, byte: u8) -> PathBuf {
    let mut bytes = std::fs::read(fixture(name)).unwrap();
    assert_ne!(bytes[at], byte, "{name} already holds {byte:#x} at {at}");
    bytes[at] = byte;
    let tag = format!("{}-{at}-{byte:02x}", name.replace('/', "_"));
    temp_file(&tag, "usdc", &bytes)
}

/// Reads `path` through `usd::read` on a thread, failing the test if it takes longer than
/// `limit` (a read that loops forever) and returning what it gave: a panic fails the test.
fn read_within(path: &Path, limit: Duration) -> Result<usize, String> {
    let (send, receive) = mpsc::channel();
    let owned = path.to_path_buf();
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let got = usd::read(&owned, &UsdOptions::default())
                .map(|prims| prims.len())
                .map_err(|e| e.to_string());
            let _ = send.send(got);
        })
        .unwrap();
    let start = Instant::now();
    match receive.recv_timeout(limit) {
        Ok(got) => got,
        Err(mpsc::RecvTimeoutError::Timeout) => {
            panic!("reading {} did not end within {limit:?}", path.display())
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!(
            "reading {} panicked after {:?}",
            path.display(),
            start.elapsed()
        ),
    }
}

/// The error reading `path` gives, within `limit`; it must be an error whose message holds
/// `says`.
fn assert_refused(path: &Path, limit: Duration, says: &str) {
    match read_within(path, limit) {
        Ok(n) => panic!(
            "{} read as {n} prims; expected an error saying `{says}`",
            path.display()
        ),
        Err(message) => assert!(
            message.contains(says),
            "{}: the error `{message}` does not say `{says}`",
            path.display()
        ),
    }
}

/// Runs the test `name` of this binary again in a child process under `ulimit -v kib` (with
/// `MATSPLINE_HOSTILE_CHILD` set, so that the child does the work) and asserts that it passed:
/// an allocation that the limit refuses aborts the child (status 134) instead of failing it.
/// Returns false in the child, where the caller does the work itself.
fn in_child_under_ulimit(name: &str, kib: u64) -> bool {
    if std::env::var_os("MATSPLINE_HOSTILE_CHILD").is_some() {
        return false;
    }
    let exe = std::env::current_exe().unwrap();
    let out = std::process::Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {kib} && exec \"$0\" --exact {name} --nocapture --test-threads 1"
        ))
        .arg(&exe)
        .env("MATSPLINE_HOSTILE_CHILD", "1")
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success() && text.contains("1 passed"),
        "{name} under ulimit -v {kib}: {:?}\n{text}",
        out.status
    );
    true
}

const QUICK: Duration = Duration::from_secs(20);

// ---------------------------------------------------------------------------------------------
// Class 1: a corrupt `.usdc` crashed inside openusd.

/// Single-byte changes of Pixar's fixtures that panicked in openusd's crate reader (each with
/// where it panicked before, in openusd 0.6.0's `src/usdc/`) are errors naming the fault, or,
/// where the changed byte leaves a readable stage, a stage.
#[test]
fn corrupt_crate_files_are_errors_not_panics() {
    let cases: [(&str, usize, u8, Option<&str>); 12] = [
        // reader.rs:1501, `todo!("Support lz4 chunked decompression")`.
        (
            "xforms.usdc",
            5498,
            0x7b,
            Some("LZ4 chunked compression (123 chunks) is not supported"),
        ),
        (
            "written/pixar_some.usdc",
            1729,
            0x84,
            Some("LZ4 chunked compression"),
        ),
        // coding.rs:48, a slice beyond the decompressed buffer.
        (
            "written/pixar_some.usdc",
            2452,
            0x7c,
            Some("31753 encoded integers need 7943 bytes of codes, only 8 present"),
        ),
        // reader.rs:404 and 406, PATHS indexes out of bounds.
        (
            "xforms.usdc",
            5737,
            0xa7,
            Some("Invalid token index 144 (the file has 89 tokens)"),
        ),
        (
            "xforms.usdc",
            5674,
            0x8d,
            Some("Corrupt PATHS section: path index 4294938149 is beyond its 184 paths"),
        ),
        // reader.rs:519, a token index out of bounds.
        (
            "written/pixar_some.usdc",
            2236,
            0xc9,
            Some("Invalid token index 201 (the file has 31 tokens)"),
        ),
        // reader.rs:687, a compressed float's table index out of bounds.
        (
            "written/pixar_some.usdc",
            1776,
            0x63,
            Some("Compressed array index 110 beyond its 29-entry table"),
        ),
        // reader.rs:757, a token array's index out of bounds.
        (
            "xforms.usdc",
            2911,
            0x56,
            Some("Invalid token index 1442840622"),
        ),
        ("curves.usdc", 365, 0x0d, None),
        // Capacity overflow (`count * N`).
        (
            "curves.usdc",
            9023,
            0x5c,
            Some("array values overflow the address space"),
        ),
        // Debug assertions on a value rep and on the fields' count.
        (
            "written/pixar_some.usdc",
            2265,
            0xd5,
            Some("Corrupt crate file"),
        ),
        ("xforms.usdc", 4356, 0x4d, Some("Crate file claims")),
    ];
    for (name, at, byte, says) in cases {
        let path = flipped(name, at, byte);
        match says {
            Some(says) => assert_refused(&path, QUICK, says),
            None => {
                let _ = read_within(&path, QUICK);
            }
        }
    }
}

/// Counts read from a corrupt file no longer allocate what the file could never hold: the
/// changes that aborted the process (`memory allocation of 131730289100587164 bytes failed`)
/// are errors, even under a 1 GiB address-space limit.
#[test]
fn counts_beyond_the_file_are_errors_even_under_ulimit() {
    if in_child_under_ulimit(
        "counts_beyond_the_file_are_errors_even_under_ulimit",
        1 << 20,
    ) {
        return;
    }
    for (at, byte) in [(531, 0x24), (1158, 0x27), (7421, 0x07), (10620, 0x96)] {
        assert_refused(
            &flipped("curves.usdc", at, byte),
            QUICK,
            "remain in the file",
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Class 2: a corrupt `.usdc` looped forever.

/// One changed byte (a prim's child count, 1 → 8) made the traversal of Pixar's files endless:
/// the children it names include the parent itself. Now an error naming the bad child.
#[test]
fn a_child_that_names_its_parent_ends_the_traversal() {
    for name in ["xforms.usdc", "written/pixar_few.usdc"] {
        assert_refused(
            &flipped(name, 96, 0x08),
            QUICK,
            "does not name a prim below it",
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Class 3: unbounded recursion.

/// An `inherits` cycle A ↔ B overflowed the stack while composing: now the cycle is found (as
/// Pixar's library finds it, an arc-cycle composition error) and the read ends.
#[test]
fn an_inherits_cycle_is_detected_not_recursed() {
    let text = "#usda 1.0\n\
                class \"A\" ( inherits = </B> ) { }\n\
                class \"B\" ( inherits = </A> ) { }\n\
                def BasisCurves \"C\" ( inherits = </A> ) { }\n";
    let path = temp_file("inherits-cycle", "usda", text.as_bytes());
    let _ = read_within(&path, QUICK);
    let stage = openusd::usd::Stage::open(path.to_str().unwrap()).unwrap();
    let _ = stage.traverse(openusd::usd::PrimPredicate::DEFAULT, |_| {});
    let errors = stage.composition_errors();
    assert!(
        errors
            .iter()
            .any(|e| matches!(e, openusd::pcp::Error::ArcCycle(_))),
        "no arc cycle reported: {errors:?}"
    );
}

/// 10 000 nested prims, and dictionaries nested 20 000 deep, in `.usda`: the parser recursed once
/// per level until the stack overflowed (status 134). Now errors naming the nesting limit.
#[test]
fn deep_usda_nesting_is_an_error() {
    let n = 10_000;
    let prims = format!(
        "#usda 1.0\n{}{}",
        "def Xform \"P\" {\n".repeat(n),
        "}\n".repeat(n)
    );
    let path = temp_file("deep-prims", "usda", prims.as_bytes());
    assert_refused(&path, QUICK, "prims nested deeper than 128 levels");

    let n = 20_000;
    let dicts = format!(
        "#usda 1.0\n(\n customLayerData = {{\n{}{}}}\n)\n",
        "dictionary d = {\n".repeat(n),
        "}\n".repeat(n)
    );
    let path = temp_file("deep-dicts", "usda", dicts.as_bytes());
    assert_refused(&path, QUICK, "dictionaries nested deeper than 128 levels");
}

/// The limits leave room: prims nested 128 deep, and a dictionary nested 127 deep in the layer's
/// metadata (one level is the metadata's own), each read on a thread with a 2 MiB stack (a test
/// thread's, a quarter of a main thread's).
#[test]
fn nesting_at_the_limit_reads_on_a_small_stack() {
    let n = 128;
    let prims = format!(
        "#usda 1.0\n{}{}",
        "def Xform \"P\" {\n".repeat(n),
        "}\n".repeat(n)
    );
    let n = 127;
    let dicts = format!(
        "#usda 1.0\n(\n customLayerData = {{\n{}{}}}\n)\ndef Xform \"P\" {{ }}\n",
        "dictionary d = {\n".repeat(n - 1),
        "}\n".repeat(n - 1)
    );
    for (tag, text) in [("prims-at-limit", prims), ("dicts-at-limit", dicts)] {
        let path = temp_file(tag, "usda", text.as_bytes());
        let read = std::thread::Builder::new()
            .stack_size(2 << 20)
            .spawn(move || {
                usd::read(&path, &UsdOptions::default())
                    .map(|p| p.len())
                    .map_err(|e| e.to_string())
            })
            .unwrap()
            .join()
            .unwrap();
        assert_eq!(read, Ok(0), "{tag}");
    }
}

/// A `.usdc` whose `customLayerData` nests dictionaries 100 deep (Pixar's library wrote it): the
/// crate reader recursed once per level without a limit; now it reads 64 and says so.
#[test]
fn deep_crate_dictionaries_are_an_error() {
    let path = fixture("hostile/deep_dict.usdc");
    let stage = openusd::usd::Stage::open(path.to_str().unwrap()).unwrap();
    let message = format!("{:#}", stage.custom_layer_data().unwrap_err());
    assert!(
        message.contains("nested deeper than 64 levels"),
        "{message}"
    );
}

// ---------------------------------------------------------------------------------------------
// Class 4: composition cost beyond the stage's size.

/// 2 000 nested Xforms in a `.usdc` of a few hundred bytes took minutes (time ≈ depth³): now the
/// walk stops at 128 levels, an error within seconds.
#[test]
fn a_deep_namespace_is_refused_quickly() {
    let start = Instant::now();
    assert_refused(
        &fixture("hostile/deep_xforms.usdc"),
        QUICK,
        "the stage's namespace is deeper than 128 prims",
    );
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
}

/// 1 000 references to a 1 000-child prototype: about 2 000 specs that compose a million prims
/// (3 GB and minutes). The walk's budget (16 composed prims per spec, at least 100 000) ends it
/// with an error, quickly and within 2 GiB of address space.
#[test]
fn a_composition_bomb_is_refused_within_its_budget() {
    if in_child_under_ulimit("a_composition_bomb_is_refused_within_its_budget", 2 << 20) {
        return;
    }
    let start = Instant::now();
    assert_refused(
        &fixture("hostile/wide_refs.usdc"),
        Duration::from_secs(60),
        "the stage composes more than 100000 prims",
    );
    eprintln!("refused in {:?}", start.elapsed());
}
