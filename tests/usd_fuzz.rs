//! A byte-level fuzzer of the USD reader: Pixar-written `.usdc`, `.usda` and `.usdz` fixtures, mutated (byte flips, hostile 4- and 8-byte counts, insertions, deletions, truncations, splices), each read through `usd::read` on a watched thread: it must give `Ok` or `Err` within a time limit, never panic, hang or abort.
//!
//! `cargo test` runs [`DEFAULT_CASES`] cases; `MATSPLINE_USD_FUZZ_CASES=N` runs `N`, as a long
//! run would (`cargo test --release -p matspline --features usd --test usd_fuzz`). An abort (a
//! failed allocation, a stack overflow) ends the whole process, which fails the run too.

use matspline::formats::UsdOptions;
use matspline::formats::usd;
use proptest::prelude::*;
use proptest::sample::Index;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

/// Cases in a plain `cargo test` (a few seconds in a debug build).
const DEFAULT_CASES: u32 = 256;

/// How long one read may take before the case fails as a hang.
const WATCHDOG: Duration = Duration::from_secs(10);

/// The Pixar-written stages the mutations start from (and splice from).
const SEEDS: [&str; 12] = [
    "curves.usdc",
    "xforms.usdc",
    "written/pixar_few.usdc",
    "written/pixar_few_linear.usdc",
    "written/pixar_many.usdc",
    "written/pixar_some.usdc",
    "written/pixar_some_linear.usdc",
    "curves.usda",
    "composed.usda",
    "written/pixar_some.usda",
    "curves.usdz",
    "composed.usdz",
];

fn cases() -> u32 {
    std::env::var("MATSPLINE_USD_FUZZ_CASES")
        .ok()
        .and_then(|n| n.parse().ok())
        .unwrap_or(DEFAULT_CASES)
}

fn seed(index: usize) -> (&'static str, Vec<u8>) {
    let name = SEEDS[index];
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/usd")
        .join(name);
    (name, std::fs::read(path).unwrap())
}

/// Counts that break a reader that trusts them: zero, one, around powers of two, the largest.
const HOSTILE: [u64; 12] = [
    0,
    1,
    7,
    0xff,
    0xffff,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_ffff,
    0x1_0000_0000,
    0x7fff_ffff_ffff_ffff,
    0x8000_0000_0000_0000,
    u64::MAX,
];

/// One change to a file's bytes.
#[derive(Debug, Clone)]
enum Mutation {
    /// The byte at a position set to a value.
    Flip(Index, u8),
    /// A little-endian count of 4 or 8 bytes at a position overwritten with a hostile value.
    Count(Index, bool, usize),
    /// Bytes inserted at a position.
    Insert(Index, Vec<u8>),
    /// Up to `n` bytes removed at a position.
    Delete(Index, usize),
    /// The file cut at a position.
    Truncate(Index),
    /// A run of another seed's bytes copied over a position.
    Splice(Index, usize, Index, usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<Index>(), any::<u8>()).prop_map(|(at, b)| Mutation::Flip(at, b)),
        3 => (any::<Index>(), any::<bool>(), 0..HOSTILE.len())
            .prop_map(|(at, wide, v)| Mutation::Count(at, wide, v)),
        1 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(at, bytes)| Mutation::Insert(at, bytes)),
        1 => (any::<Index>(), 1..64usize).prop_map(|(at, n)| Mutation::Delete(at, n)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
        1 => (any::<Index>(), 0..SEEDS.len(), any::<Index>(), 1..256usize)
            .prop_map(|(at, other, from, n)| Mutation::Splice(at, other, from, n)),
    ]
}

fn apply(bytes: &mut Vec<u8>, change: &Mutation) {
    if bytes.is_empty() {
        return;
    }
    match change {
        Mutation::Flip(at, b) => {
            let i = at.index(bytes.len());
            bytes[i] = *b;
        }
        Mutation::Count(at, wide, v) => {
            let value = HOSTILE[*v].to_le_bytes();
            let width = if *wide { 8 } else { 4 };
            let i = at.index(bytes.len());
            let end = (i + width).min(bytes.len());
            bytes[i..end].copy_from_slice(&value[..end - i]);
        }
        Mutation::Insert(at, new) => {
            let i = at.index(bytes.len() + 1);
            bytes.splice(i..i, new.iter().copied());
        }
        Mutation::Delete(at, n) => {
            let i = at.index(bytes.len());
            let end = (i + n).min(bytes.len());
            bytes.drain(i..end);
        }
        Mutation::Truncate(at) => bytes.truncate(at.index(bytes.len())),
        Mutation::Splice(at, other, from, n) => {
            let (_, source) = seed(*other);
            let start = from.index(source.len());
            let run = &source[start..(start + n).min(source.len())];
            let i = at.index(bytes.len());
            let end = (i + run.len()).min(bytes.len());
            bytes[i..end].copy_from_slice(&run[..end - i]);
        }
    }
}

/// The folder of the cases, holding the layers `composed.usda` composes (its sublayer, reference
/// and payload), so that a mutated `composed.usda` composes them as the fixture does.
fn case_dir() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("matspline-usd-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/usd");
        for layer in [
            "composed_sublayer.usda",
            "strand_asset.usda",
            "strand_payload.usda",
        ] {
            std::fs::copy(fixtures.join(layer), dir.join(layer)).unwrap();
        }
        dir
    })
}

/// A fresh temp file for one case, with the seed's extension (the reader picks the format by it).
fn case_file(name: &str, bytes: &[u8]) -> PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let dir = case_dir();
    let ext = Path::new(name).extension().unwrap().to_str().unwrap();
    let path = dir.join(format!(
        "case{}.{ext}",
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Reads `path` on a thread with an 8 MiB stack (as the command line's main thread has): `Ok`
/// or `Err` passes, a panic or a read past [`WATCHDOG`] fails the case.
fn read_watched(path: &Path) -> Result<(), String> {
    let (send, receive) = mpsc::channel();
    let owned = path.to_path_buf();
    std::thread::Builder::new()
        .stack_size(8 << 20)
        .spawn(move || {
            let ok = usd::read(&owned, &UsdOptions::default()).is_ok();
            let _ = send.send(ok);
        })
        .unwrap();
    match receive.recv_timeout(WATCHDOG) {
        Ok(_) => Ok(()),
        Err(mpsc::RecvTimeoutError::Timeout) => {
            Err(format!("the read did not end within {WATCHDOG:?}"))
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => Err("the read panicked".into()),
    }
}

/// The harness reads what it fuzzes: every seed, unmutated, reads to at least one curve prim.
#[test]
fn every_seed_reads() {
    for which in 0..SEEDS.len() {
        let (name, bytes) = seed(which);
        let path = case_file(name, &bytes);
        let prims = usd::read(&path, &UsdOptions::default());
        let _ = std::fs::remove_file(&path);
        assert!(
            matches!(&prims, Ok(p) if !p.is_empty()),
            "{name}: {:?}",
            prims.map(|p| p.len())
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: cases(),
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..ProptestConfig::default()
    })]

    /// Every mutated stage reads to `Ok` or `Err`, without a panic, a hang or an abort.
    #[test]
    fn mutated_stages_never_panic_or_hang(
        which in 0..SEEDS.len(),
        changes in prop::collection::vec(mutation(), 1..5),
    ) {
        let (name, mut bytes) = seed(which);
        for change in &changes {
            apply(&mut bytes, change);
        }
        let path = case_file(name, &bytes);
        let read = read_watched(&path);
        let _ = std::fs::remove_file(&path);
        prop_assert!(read.is_ok(), "{name} with {changes:?}: {}", read.unwrap_err());
    }
}
