//! Issue 24, classes 5 and 6: every layer of a stage read through one capped reader (regular files only, one budget for the stage, `.usdz` entries stored and within their declared sizes), and a composition arc that cannot be read an error naming it and its layer, or behind `MissingArcs::Warn` a warning per arc: never dropped silently.

use matspline::formats::knot_file::usd_curves;
use matspline::formats::usd::{self, UsdError};
use matspline::formats::{ArcWarnings, MissingArcs, UsdOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;

/// A fresh scratch folder for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir()
        .join(format!("matspline-usd-arcs-{}", std::process::id()))
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One B-spline curve prim named `name`, as `.usda` text without the header.
fn curve(name: &str) -> String {
    format!(
        "def BasisCurves \"{name}\"\n{{\n    uniform token basis = \"bspline\"\n    \
         int[] curveVertexCounts = [4]\n    \
         point3f[] points = [(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0)]\n    \
         uniform token type = \"cubic\"\n}}\n"
    )
}

/// A root layer with `metadata` in its header, the curve `/here` and `body`.
fn root(d: &Path, metadata: &str, body: &str) -> PathBuf {
    let path = d.join("root.usda");
    let text = format!("#usda 1.0\n(\n{metadata}\n)\n\n{}{body}", curve("here"));
    std::fs::write(&path, text).unwrap();
    path
}

/// A root layer whose one arc of `kind` (`sublayer`, `reference` or `payload`) names `asset`.
fn root_with(d: &Path, kind: &str, asset: &str) -> PathBuf {
    match kind {
        "sublayer" => root(d, &format!("    subLayers = [@{asset}@]"), ""),
        _ => {
            let arc = match kind {
                "reference" => "references",
                _ => "payload",
            };
            let prim = format!("def \"arc\" (\n    prepend {arc} = @{asset}@</there>\n)\n{{\n}}\n");
            root(d, "", &prim)
        }
    }
}

/// The read of `path` with the default options, on a thread: `None` where it took longer than
/// 20 s (it blocked), so that a test whose fix is missing fails instead of hanging.
fn read_in_time(path: PathBuf, limit: u64) -> Option<Result<usize, String>> {
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let read = usd_curves(&path, limit, &UsdOptions::default())
            .map(|f| f.curves.len())
            .map_err(|e| e.to_string());
        let _ = send.send(read);
    });
    receive.recv_timeout(Duration::from_secs(20)).ok()
}

/// The error of reading `path` (within 20 s), as text.
fn error_of(path: &Path, limit: u64) -> String {
    match read_in_time(path.to_path_buf(), limit) {
        None => panic!("reading {} blocked for 20 s", path.display()),
        Some(Ok(n)) => panic!("{} read with {n} curves and no error", path.display()),
        Some(Err(e)) => e,
    }
}

/// The error names the arc (its kind and asset: a sublayer as authored, a reference or payload
/// as openusd anchors it, an absolute path), the layer that holds it, and why.
fn assert_names(e: &str, arc: &str, layer: &Path, why: &str) {
    let layer = layer.canonicalize().unwrap();
    let (kind, asset) = arc.split_once(" @").unwrap();
    let asset = asset.trim_end_matches('@').trim_start_matches("./");
    let named = e.contains(arc)
        || e.contains(&format!(
            "{kind} @{}/{asset}@",
            layer.parent().unwrap().display()
        ));
    assert!(named, "{e}\n(does not name `{arc}`)");
    assert!(
        e.contains(&format!(" in {} cannot be read: ", layer.display())),
        "{e}\n(does not name the layer {})",
        layer.display()
    );
    assert!(e.contains(why), "{e}\n(does not say `{why}`)");
}

/// A FIFO at `path` (with the system's `mkfifo`: the library and its tests have no `unsafe`).
fn mkfifo(path: &Path) {
    let made = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .unwrap();
    assert!(made.success());
}

#[test]
fn a_missing_sublayer_reference_or_payload_is_an_error_naming_it_and_its_layer() {
    for kind in ["sublayer", "reference", "payload"] {
        let d = dir(&format!("missing-{kind}"));
        let root = root_with(&d, kind, "./gone.usda");
        let e = error_of(&root, 1 << 20);
        assert_names(&e, &format!("{kind} @./gone.usda@"), &root, "no such file");
        // Through the library's own reader too, not only the loaders.
        let e = usd::read(&root, &UsdOptions::default()).unwrap_err();
        assert!(matches!(e, UsdError::Arc { .. }), "{e}");
    }
}

#[test]
fn a_folder_not_usd_text_and_etc_passwd_are_errors_that_say_why() {
    let d = dir("kinds");
    std::fs::create_dir(d.join("folder.usda")).unwrap();
    let root = root_with(&d, "reference", "./folder.usda");
    assert_names(
        &error_of(&root, 1 << 20),
        "reference @./folder.usda@",
        &root,
        "a folder",
    );

    std::fs::write(d.join("text.usda"), "hello, I am not USD\n").unwrap();
    let root = root_with(&d, "sublayer", "./text.usda");
    let e = error_of(&root, 1 << 20);
    assert_names(&e, "sublayer @./text.usda@", &root, "parse");

    let root = root_with(&d, "payload", "/etc/passwd");
    let e = error_of(&root, 1 << 20);
    assert_names(&e, "payload @/etc/passwd@", &root, "cannot be read");
}

#[test]
fn a_link_to_dev_zero_is_refused_as_a_device_without_reading_it() {
    let d = dir("zero");
    std::os::unix::fs::symlink("/dev/zero", d.join("zero.usda")).unwrap();
    let root = root_with(&d, "sublayer", "./zero.usda");
    // Its canonical path has no USD extension, so openusd has no format for it and reads
    // nothing; a device under a USD name is refused by the reader itself (as the FIFO below).
    let e = error_of(&root, 1 << 30);
    assert_names(&e, "sublayer @./zero.usda@", &root, "/dev/zero");
}

#[test]
fn a_fifo_arc_is_refused_without_blocking() {
    let d = dir("fifo-arc");
    mkfifo(&d.join("pipe.usda"));
    for kind in ["sublayer", "reference"] {
        let root = root_with(&d, kind, "./pipe.usda");
        let e = error_of(&root, 1 << 20);
        assert_names(&e, &format!("{kind} @./pipe.usda@"), &root, "a FIFO");
    }
}

#[test]
fn a_fifo_root_is_refused_without_blocking() {
    let d = dir("fifo-root");
    let root = d.join("root.usda");
    mkfifo(&root);
    let e = error_of(&root, 1 << 20);
    assert!(e.contains("a FIFO"), "{e}");
}

#[test]
fn a_sparse_sublayer_beyond_the_budget_is_refused_before_it_is_read() {
    let d = dir("sparse");
    // 2 GiB of nothing on disk: `set_len` writes no bytes.
    std::fs::File::create(d.join("huge.usda"))
        .unwrap()
        .set_len(2 << 30)
        .unwrap();
    let root = root_with(&d, "sublayer", "./huge.usda");
    let e = error_of(&root, 1 << 20);
    assert_names(
        &e,
        "sublayer @./huge.usda@",
        &root,
        "read budget of 1048576 bytes",
    );
    // And under the default budget of 1 GiB.
    let e = usd::read(&root, &UsdOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("read budget of 1073741824 bytes"), "{e}");
}

/// A layer of `bytes` bytes or a little more: a curve, and a comment to pad it.
fn padded_layer(name: &str, bytes: usize) -> String {
    format!("#usda 1.0\n# {}\n{}", "x".repeat(bytes), curve(name))
}

#[test]
fn the_budget_is_for_all_the_layers_of_a_stage_together() {
    let d = dir("shared");
    std::fs::write(d.join("a.usda"), padded_layer("a", 400_000)).unwrap();
    std::fs::write(d.join("b.usda"), padded_layer("b", 400_000)).unwrap();
    let root = root(&d, "    subLayers = [@./a.usda@, @./b.usda@]", "");
    // Each fits in 600 000 bytes, both do not: the second one read is refused.
    let e = error_of(&root, 600_000);
    assert!(e.contains("read budget of 600000 bytes"), "{e}");
    assert!(e.contains("sublayer @./"), "{e}");
    // With room for both, all three curves.
    assert_eq!(read_in_time(root, 1 << 20), Some(Ok(3)));
}

/// A `.usdz` package of `entries` (name, bytes, stored or deflated), the first its root layer.
fn usdz(path: &Path, entries: &[(&str, &[u8], bool)]) {
    use zip::write::SimpleFileOptions;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, bytes, stored) in entries {
        let method = match stored {
            true => zip::CompressionMethod::Stored,
            false => zip::CompressionMethod::Deflated,
        };
        let options = SimpleFileOptions::default()
            .compression_method(method)
            .large_file(bytes.len() > u32::MAX as usize);
        zip.start_file(*name, options).unwrap();
        zip.write_all(bytes).unwrap();
    }
    zip.finish().unwrap();
}

/// The root layer of a package: the curve `/here` and a reference to `inner.usda</there>`.
fn package_root() -> String {
    format!(
        "#usda 1.0\n\n{}def \"arc\" (\n    prepend references = @./inner.usda@</there>\n)\n{{\n}}\n",
        curve("here")
    )
}

#[test]
fn a_deflated_usdz_entry_is_refused_not_inflated() {
    let d = dir("bomb");
    // 64 MB of layer (a comment pads it) deflate to some 64 kB: a zip bomb in small, which the
    // 1 MB budget does not allow once inflated.
    let inner = padded_layer("there", 64 << 20);
    let path = d.join("bomb.usdz");
    usdz(
        &path,
        &[
            ("root.usda", package_root().as_bytes(), true),
            ("inner.usda", inner.as_bytes(), false),
        ],
    );
    assert!(std::fs::metadata(&path).unwrap().len() < 1 << 20);
    let e = error_of(&path, 1 << 20);
    assert!(
        e.contains("reference @") && e.contains("bomb.usdz[inner.usda]@"),
        "{e}"
    );
    assert!(e.contains("inner.usda: it is compressed (Deflated)"), "{e}");
    // A deflated root layer is refused too.
    usdz(&path, &[("root.usda", inner.as_bytes(), false)]);
    let e = error_of(&path, 1 << 30);
    assert!(e.contains("it is compressed"), "{e}");
}

/// `bytes` with the sizes of every zip header (local and central) set to `size`.
fn lie_about_sizes(bytes: &mut [u8], size: u32) {
    let size = size.to_le_bytes();
    let mut i = 0;
    while i + 4 <= bytes.len() {
        let at = match &bytes[i..i + 4] {
            [0x50, 0x4b, 0x03, 0x04] => Some(i + 18),
            [0x50, 0x4b, 0x01, 0x02] => Some(i + 20),
            _ => None,
        };
        if let Some(at) = at {
            bytes[at..at + 4].copy_from_slice(&size);
            bytes[at + 4..at + 8].copy_from_slice(&size);
        }
        i += 1;
    }
}

#[test]
fn a_usdz_entry_that_declares_more_than_the_budget_is_refused_before_reading() {
    let d = dir("lying");
    let path = d.join("lying.usdz");
    let inner = padded_layer("there", 1000);
    usdz(
        &path,
        &[
            ("root.usda", package_root().as_bytes(), true),
            ("inner.usda", inner.as_bytes(), true),
        ],
    );
    // The package as written reads: both curves.
    assert_eq!(read_in_time(path.clone(), 1 << 20), Some(Ok(2)));
    // Every entry now says it is 3 GB: refused by what it declares, before any is read.
    let mut bytes = std::fs::read(&path).unwrap();
    lie_about_sizes(&mut bytes, 3_000_000_000);
    std::fs::write(&path, &bytes).unwrap();
    let e = error_of(&path, 1 << 20);
    assert!(e.contains("it declares 3000000000 bytes"), "{e}");
    // And an entry that declares less than it holds is read no further than it declares: the
    // layer is cut short, which is an error, not a longer read.
    usdz(
        &path,
        &[
            ("root.usda", package_root().as_bytes(), true),
            ("inner.usda", inner.as_bytes(), true),
        ],
    );
    let mut bytes = std::fs::read(&path).unwrap();
    // Only the inner entry's headers (its local one, then its central one) say 100 bytes.
    let name = |w: &[u8]| w == b"inner.usda";
    let before =
        |end: usize, sig: [u8; 4]| bytes[..end].windows(4).rposition(|w| w == sig).unwrap();
    let local = before(
        bytes.windows(10).position(name).unwrap(),
        [0x50, 0x4b, 0x03, 0x04],
    );
    let central = before(
        bytes.windows(10).rposition(name).unwrap(),
        [0x50, 0x4b, 0x01, 0x02],
    );
    lie_about_sizes(&mut bytes[local..local + 30], 100);
    lie_about_sizes(&mut bytes[central..central + 46], 100);
    std::fs::write(&path, &bytes).unwrap();
    let e = error_of(&path, 1 << 20);
    assert!(
        e.contains("reference @") && e.contains("lying.usdz[inner.usda]@"),
        "{e}"
    );
}

#[test]
fn warn_mode_reads_the_rest_and_tells_one_line_per_arc() {
    let d = dir("warn");
    std::fs::create_dir(d.join("folder.usda")).unwrap();
    let root = root(
        &d,
        "    subLayers = [@./gone.usda@]",
        "def \"arc\" (\n    prepend references = @./folder.usda@</there>\n)\n{\n}\n",
    );
    let lines = Arc::new(Mutex::new(Vec::new()));
    let told = lines.clone();
    let options = UsdOptions {
        missing_arcs: MissingArcs::Warn(ArcWarnings::new(move |l| {
            told.lock().unwrap().push(l.to_string())
        })),
        ..UsdOptions::default()
    };
    let file = usd_curves(&root, 1 << 20, &options).unwrap();
    assert_eq!(file.curves.len(), 1);
    let lines = lines.lock().unwrap();
    assert_eq!(lines.len(), 2, "{lines:?}");
    let layer = root.canonicalize().unwrap().display().to_string();
    assert!(
        lines
            .iter()
            .all(|l| l.contains(&layer) && !l.contains('\n')),
        "{lines:?}"
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("sublayer @./gone.usda@") && l.contains("no such file"))
    );
    assert!(
        lines
            .iter()
            .any(|l| l.contains("folder.usda@") && l.contains("it is a folder"))
    );
    // By default the same stage is an error that names the first and counts the other.
    let e = error_of(&root, 1 << 20);
    assert!(e.contains("(and 1 more arc that cannot be read)"), "{e}");
}

#[test]
fn an_asset_path_with_control_characters_is_escaped_in_the_error() {
    let d = dir("escape");
    let root = root_with(&d, "sublayer", "./\u{1b}[2Jgone.usda");
    let e = error_of(&root, 1 << 20);
    assert!(!e.contains('\u{1b}'), "{e:?}");
    assert!(e.contains("\\u{1b}[2Jgone.usda"), "{e}");
}

#[test]
fn sublayer_and_reference_cycles_still_read() {
    let d = dir("cycles");
    std::fs::write(
        d.join("a.usda"),
        format!(
            "#usda 1.0\n(\n    subLayers = [@./root.usda@]\n)\n{}",
            curve("a")
        ),
    )
    .unwrap();
    let root = root(
        &d,
        "    subLayers = [@./a.usda@]",
        "def \"arc\" (\n    prepend references = @./root.usda@</arc>\n)\n{\n}\n",
    );
    assert_eq!(read_in_time(root, 1 << 20), Some(Ok(2)));
}

#[test]
fn an_arc_to_a_prim_its_layer_lacks_is_an_error_too() {
    let d = dir("no-prim");
    std::fs::write(
        d.join("other.usda"),
        format!("#usda 1.0\n\n{}", curve("elsewhere")),
    )
    .unwrap();
    // A payload's or a reference's `</there>`: the layer has no such prim. (Pixar's library
    // reports both as an unresolved prim path; openusd 0.6.0 reported payloads only, and
    // composed a reference to an absent prim as an empty one.)
    for kind in ["payload", "reference"] {
        let named = root_with(&d, kind, "./other.usda");
        let e = error_of(&named, 1 << 20);
        assert!(
            e.contains(&format!("{kind} @")) && e.contains("other.usda@<"),
            "{e}"
        );
        assert_names(
            &e,
            &format!("{kind} @./other.usda@"),
            &named,
            "no prim at that path",
        );
    }
    // No prim named and no defaultPrim: the arc has nothing to bring in.
    let root = root(
        &d,
        "",
        "def \"arc\" (\n    prepend references = @./other.usda@\n)\n{\n}\n",
    );
    let e = error_of(&root, 1 << 20);
    assert!(
        e.contains("reference @") && e.contains("other.usda@"),
        "{e}"
    );
    assert!(
        e.contains("in the prim /arc cannot be read: that layer has no defaultPrim"),
        "{e}"
    );
}

#[test]
fn a_package_is_counted_once_however_its_entries_are_read() {
    let d = dir("package-once");
    let path = d.join("big.usdz");
    let inner = padded_layer("there", 600_000);
    usdz(
        &path,
        &[
            ("root.usda", package_root().as_bytes(), true),
            ("inner.usda", inner.as_bytes(), true),
        ],
    );
    // openusd reads the package whole (to list it), then each entry: within 1 MB, all once.
    let size = std::fs::metadata(&path).unwrap().len();
    assert!(size > 600_000 && size < 700_000, "{size}");
    assert_eq!(read_in_time(path.clone(), 1 << 20), Some(Ok(2)));
    // The package itself is larger than 500 000 bytes: refused as the file named.
    let e = error_of(&path, 500_000);
    assert!(e.contains("larger than the 500000 bytes"), "{e}");
}
