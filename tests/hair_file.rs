//! Cem Yuksel's `.hair` files: every array, the header's defaults, round trips through a writer of
//! our own, the committed fixture, every error, and hostile headers that must fail without
//! allocating (a counting allocator watches the largest allocation).
//!
//! `MATSPLINE_BLESS=1 cargo test --test hair_file` rewrites `tests/fixtures/hair/two_strands.hair`
//! from [`two_strands`].

// The counting allocator implements `GlobalAlloc`, which is `unsafe` by definition.
#![allow(unsafe_code)]

use glam::DVec3;
use matspline::formats::hair_file::{self, Arrays, HairFile, HairFileError, Strand};
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------------
// The largest single allocation of this thread, so that a test can tell that parsing a hostile
// header allocated nothing of the size it claims (tests run on several threads at once).

struct Counting;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn note(size: usize) {
    // `try_with`: an allocation while the thread is being torn down must not panic.
    let _ = LARGEST.try_with(|l| l.set(l.get().max(size)));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(new_size);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// `f()` and the largest allocation it made on this thread.
fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let out = f();
    (out, LARGEST.with(Cell::get))
}

// ---------------------------------------------------------------------------------------------
// A writer, for tests only: it writes what it is given, consistent or not.

const SEGMENTS: u32 = 1;
const POINTS: u32 = 2;
const THICKNESS: u32 = 4;
const TRANSPARENCY: u32 = 8;
const COLOUR: u32 = 16;
const ALL: u32 = SEGMENTS | POINTS | THICKNESS | TRANSPARENCY | COLOUR;

/// A `.hair` file's fields as they are written, without any check.
#[derive(Clone, Debug)]
struct Raw {
    signature: [u8; 4],
    strands: u32,
    points: u32,
    arrays: u32,
    default_segments: u32,
    default_thickness: f32,
    default_transparency: f32,
    default_colour: [f32; 3],
    info: Vec<u8>,
    segments: Vec<u16>,
    xyz: Vec<[f32; 3]>,
    thickness: Vec<f32>,
    transparency: Vec<f32>,
    colour: Vec<[f32; 3]>,
}

impl Raw {
    /// A consistent file of these strands with every array: thickness, transparency and colour
    /// made up from the point's index.
    fn of(strands: &[Vec<[f32; 3]>]) -> Raw {
        let xyz: Vec<[f32; 3]> = strands.concat();
        let n = xyz.len();
        Raw {
            signature: *b"HAIR",
            strands: strands.len() as u32,
            points: n as u32,
            arrays: ALL,
            default_segments: 0,
            default_thickness: 1.0,
            default_transparency: 0.0,
            default_colour: [1.0; 3],
            info: b"written by tests/hair_file.rs".to_vec(),
            segments: strands.iter().map(|s| s.len() as u16 - 1).collect(),
            thickness: (0..n).map(|i| 0.5 + i as f32).collect(),
            transparency: (0..n).map(|i| i as f32 / 8.0).collect(),
            colour: (0..n).map(|i| [i as f32, 0.5, 0.25]).collect(),
            xyz,
        }
    }

    fn without(mut self, bits: u32) -> Raw {
        self.arrays &= !bits;
        self
    }
}

/// The bytes of `raw`: the header, then each array whose bit is set, whatever its length.
fn write_hair(raw: &Raw) -> Vec<u8> {
    let mut out = Vec::new();
    out.extend_from_slice(&raw.signature);
    for v in [raw.strands, raw.points, raw.arrays, raw.default_segments] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let defaults = [raw.default_thickness, raw.default_transparency];
    for v in defaults.iter().chain(&raw.default_colour) {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let mut info = raw.info.clone();
    info.resize(88, 0);
    out.extend_from_slice(&info);
    assert_eq!(out.len(), 128);
    if raw.arrays & SEGMENTS != 0 {
        raw.segments
            .iter()
            .for_each(|s| out.extend_from_slice(&s.to_le_bytes()));
    }
    let floats = |out: &mut Vec<u8>, vs: &[f32]| {
        vs.iter()
            .for_each(|v| out.extend_from_slice(&v.to_le_bytes()))
    };
    if raw.arrays & POINTS != 0 {
        floats(&mut out, raw.xyz.as_flattened());
    }
    if raw.arrays & THICKNESS != 0 {
        floats(&mut out, &raw.thickness);
    }
    if raw.arrays & TRANSPARENCY != 0 {
        floats(&mut out, &raw.transparency);
    }
    if raw.arrays & COLOUR != 0 {
        floats(&mut out, raw.colour.as_flattened());
    }
    out
}

/// What the reader should make of a consistent `raw` (defaults where an array is absent).
fn expected(raw: &Raw) -> HairFile {
    let has = |bit| raw.arrays & bit != 0;
    let lengths: Vec<usize> = match has(SEGMENTS) {
        true => raw.segments.iter().map(|&s| s as usize + 1).collect(),
        false => vec![raw.default_segments as usize + 1; raw.strands as usize],
    };
    let v3 = |v: [f32; 3]| DVec3::from(v.map(f64::from));
    let mut start = 0;
    let strands = lengths
        .iter()
        .map(|&n| {
            let r = start..start + n;
            start += n;
            Strand {
                points: raw.xyz[r.clone()].iter().copied().map(v3).collect(),
                thickness: match has(THICKNESS) {
                    true => raw.thickness[r.clone()].iter().map(|&t| t.into()).collect(),
                    false => vec![raw.default_thickness.into(); n],
                },
                transparency: match has(TRANSPARENCY) {
                    true => raw.transparency[r.clone()]
                        .iter()
                        .map(|&t| t.into())
                        .collect(),
                    false => vec![raw.default_transparency.into(); n],
                },
                colour: match has(COLOUR) {
                    true => raw.colour[r].iter().copied().map(v3).collect(),
                    false => vec![v3(raw.default_colour); n],
                },
            }
        })
        .collect();
    let info = raw.info.split(|&b| b == 0).next().unwrap();
    HairFile {
        strands,
        info: String::from_utf8_lossy(&info[..info.len().min(88)]).into_owned(),
        arrays: Arrays {
            segments: has(SEGMENTS),
            thickness: has(THICKNESS),
            transparency: has(TRANSPARENCY),
            colour: has(COLOUR),
        },
    }
}

fn err(bytes: &[u8]) -> String {
    match hair_file::parse(bytes) {
        Ok(f) => panic!("parsed, {} strands", f.strands.len()),
        Err(e) => e.to_string(),
    }
}

/// The fixture's content: two strands of 3 and 2 points, every array, values exact in `f32`.
fn two_strands() -> Raw {
    Raw {
        signature: *b"HAIR",
        strands: 2,
        points: 5,
        arrays: ALL,
        // Not used: the file has a segments array.
        default_segments: 7,
        default_thickness: 1.0,
        default_transparency: 0.0,
        default_colour: [1.0, 1.0, 1.0],
        info: b"two strands: matspline test fixture".to_vec(),
        segments: vec![2, 1],
        xyz: vec![
            [0.0, 0.0, 0.0],
            [0.0, -1.0, 0.5],
            [0.25, -2.0, 1.0],
            [1.0, 0.0, 0.0],
            [1.5, -1.0, -0.5],
        ],
        thickness: vec![0.5, 0.25, 0.125, 0.75, 0.375],
        transparency: vec![0.0, 0.25, 0.5, 0.0, 1.0],
        colour: vec![
            [1.0, 0.5, 0.25],
            [0.5, 0.5, 0.5],
            [0.0, 0.0, 0.0],
            [0.25, 0.75, 1.0],
            [1.0, 1.0, 1.0],
        ],
    }
}

fn fixture_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/hair/two_strands.hair")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("matspline-hair-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

// ---------------------------------------------------------------------------------------------
// Reading.

#[test]
fn every_array_is_read() {
    // Three strands, the second of 0 segments: a single point, kept.
    let raw = Raw::of(&[
        vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]],
        vec![[-4.0, 5.5, 1e-3]],
        vec![[7.0, 8.0, 9.0], [10.0, 11.0, 12.0], [13.0, 14.0, 15.0]],
    ]);
    let f = hair_file::parse(&write_hair(&raw)).unwrap();
    assert_eq!(f, expected(&raw));
    assert_eq!(f.info, "written by tests/hair_file.rs");
    let lengths: Vec<usize> = f.strands.iter().map(|s| s.points.len()).collect();
    assert_eq!(lengths, [2, 1, 3]);
    let s = &f.strands[2];
    assert_eq!(s.points[1], DVec3::new(10.0, 11.0, 12.0));
    assert_eq!(s.thickness, [3.5, 4.5, 5.5]);
    assert_eq!(s.transparency, [3.0 / 8.0, 4.0 / 8.0, 5.0 / 8.0]);
    assert_eq!(s.colour[2], DVec3::new(5.0, 0.5, 0.25));
    assert_eq!(f.strands[1].points, [DVec3::new(-4.0, 5.5, 1e-3f32 as f64)]);
    assert_eq!(
        f.arrays,
        Arrays {
            segments: true,
            thickness: true,
            transparency: true,
            colour: true
        }
    );
    assert_eq!(
        s.knots()[1],
        glam::DVec4::new(10.0, 11.0, 12.0, 4.5),
        "knots carry the thickness as the width"
    );
}

#[test]
fn points_alone_take_every_default() {
    // Two strands of the default 2 segments (3 points each), and the header's defaults.
    let mut raw = Raw::of(&[vec![[0.0; 3]; 3], vec![[1.0; 3]; 3]]).without(ALL & !POINTS);
    raw.default_segments = 2;
    raw.default_thickness = 0.25;
    raw.default_transparency = 0.5;
    raw.default_colour = [0.125, 0.5, 0.75];
    let bytes = write_hair(&raw);
    assert_eq!(bytes.len(), 128 + 6 * 12);
    let f = hair_file::parse(&bytes).unwrap();
    assert_eq!(f, expected(&raw));
    assert_eq!(f.arrays, Arrays::default());
    assert_eq!(f.strands.len(), 2);
    for s in &f.strands {
        assert_eq!(s.points.len(), 3);
        assert_eq!(s.thickness, [0.25; 3]);
        assert_eq!(s.transparency, [0.5; 3]);
        assert_eq!(s.colour, [DVec3::new(0.125, 0.5, 0.75); 3]);
    }
    assert_eq!(f.strands[1].points, [DVec3::ONE; 3]);
}

#[test]
fn each_array_can_be_left_out() {
    let raw = Raw::of(&[
        vec![[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]],
        vec![[6.0, 7.0, 8.0], [9.0, 10.0, 11.0]],
    ]);
    for mask in 0..32u32 {
        let raw = raw.clone().without(mask & !POINTS);
        let raw = Raw {
            default_segments: 1,
            ..raw
        };
        assert_eq!(
            hair_file::parse(&write_hair(&raw)).unwrap(),
            expected(&raw),
            "arrays {:#07b}",
            raw.arrays
        );
    }
}

#[test]
fn an_empty_file_has_no_strands() {
    let raw = Raw::of(&[]);
    let f = hair_file::parse(&write_hair(&raw)).unwrap();
    assert!(f.strands.is_empty());
}

#[test]
fn reserved_bits_are_ignored() {
    let raw = Raw::of(&[vec![[0.0; 3], [1.0; 3]], vec![[2.0; 3]]]);
    let plain = hair_file::parse(&write_hair(&raw)).unwrap();
    for reserved in [1 << 5, 1 << 31, !ALL] {
        let mut noisy = raw.clone();
        noisy.arrays |= reserved;
        assert_eq!(hair_file::parse(&write_hair(&noisy)).unwrap(), plain);
    }
}

#[test]
fn trailing_bytes_are_ignored() {
    let raw = Raw::of(&[vec![[0.0; 3], [1.0; 3]]]);
    let mut bytes = write_hair(&raw);
    let plain = hair_file::parse(&bytes).unwrap();
    bytes.extend_from_slice(b"\xff\xff\xff\xff anything at all");
    assert_eq!(hair_file::parse(&bytes).unwrap(), plain);
}

#[test]
fn unused_defaults_are_not_checked() {
    // A writer that gives every array need not fill in the defaults.
    let mut raw = Raw::of(&[vec![[0.0; 3], [1.0; 3]]]);
    raw.default_thickness = -1.0;
    raw.default_transparency = f32::NAN;
    raw.default_colour = [f32::INFINITY; 3];
    raw.default_segments = u32::MAX;
    assert_eq!(hair_file::parse(&write_hair(&raw)).unwrap(), expected(&raw));
}

#[test]
fn negative_zero_thickness_is_allowed() {
    let mut raw = Raw::of(&[vec![[0.0; 3], [1.0; 3]]]);
    raw.thickness = vec![-0.0, 0.0];
    let f = hair_file::parse(&write_hair(&raw)).unwrap();
    assert_eq!(f.strands[0].thickness, [0.0, 0.0]);
}

/// The committed fixture, read value by value. `MATSPLINE_BLESS=1` rewrites it from
/// [`two_strands`] first (as the golden images are blessed).
#[test]
fn the_fixture_is_read_value_by_value() {
    if std::env::var("MATSPLINE_BLESS").as_deref() == Ok("1") {
        std::fs::create_dir_all(fixture_path().parent().unwrap()).unwrap();
        std::fs::write(fixture_path(), write_hair(&two_strands())).unwrap();
    }
    let bytes = std::fs::read(fixture_path()).unwrap();
    assert!(bytes.len() < 1024);
    assert_eq!(
        bytes,
        write_hair(&two_strands()),
        "the fixture is what `two_strands` writes"
    );
    let f = hair_file::load_limited(&fixture_path(), 1024).unwrap();
    assert_eq!(f.info, "two strands: matspline test fixture");
    assert_eq!(f.strands.len(), 2);
    let [a, b] = &f.strands[..] else {
        unreachable!()
    };
    assert_eq!(
        a.points,
        [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, -1.0, 0.5),
            DVec3::new(0.25, -2.0, 1.0)
        ]
    );
    assert_eq!(a.thickness, [0.5, 0.25, 0.125]);
    assert_eq!(a.transparency, [0.0, 0.25, 0.5]);
    assert_eq!(
        a.colour,
        [
            DVec3::new(1.0, 0.5, 0.25),
            DVec3::new(0.5, 0.5, 0.5),
            DVec3::new(0.0, 0.0, 0.0)
        ]
    );
    assert_eq!(
        b.points,
        [DVec3::new(1.0, 0.0, 0.0), DVec3::new(1.5, -1.0, -0.5)]
    );
    assert_eq!(b.thickness, [0.75, 0.375]);
    assert_eq!(b.transparency, [0.0, 1.0]);
    assert_eq!(
        b.colour,
        [DVec3::new(0.25, 0.75, 1.0), DVec3::new(1.0, 1.0, 1.0)]
    );
    assert!(f.arrays.segments && f.arrays.thickness && f.arrays.transparency && f.arrays.colour);
}

#[test]
fn loads_are_capped() {
    let dir = temp_dir("cap");
    let p = dir.join("a.hair");
    let bytes = write_hair(&two_strands());
    std::fs::write(&p, &bytes).unwrap();
    let n = bytes.len() as u64;
    assert!(hair_file::load_limited(&p, n).is_ok());
    assert!(hair_file::load(&p).is_ok());
    let e = hair_file::load_limited(&p, n - 1).unwrap_err();
    assert!(matches!(e, HairFileError::TooLarge { limit } if limit == n - 1));
    assert_eq!(
        e.to_string(),
        format!(
            "it is larger than the {} bytes it may be (is it a .hair file?)",
            n - 1
        )
    );
    if Path::new("/dev/zero").exists() {
        // Endless: the read stops at limit + 1 bytes, and allocates no more than a few times that.
        let (e, largest) =
            largest_allocation(|| hair_file::load_limited(Path::new("/dev/zero"), 1 << 16));
        assert!(matches!(e, Err(HairFileError::TooLarge { .. })));
        assert!(largest <= 4 << 16, "{largest} bytes allocated");
    }
    let e = hair_file::load_limited(&dir.join("missing.hair"), 1024).unwrap_err();
    assert!(matches!(e, HairFileError::Io(_)));
    assert!(e.to_string().starts_with("cannot read it: "));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Errors.

#[test]
fn a_bad_signature_is_named() {
    let mut raw = two_strands();
    raw.signature = *b"HAIX";
    assert_eq!(
        err(&write_hair(&raw)),
        r#"header: the signature is "HAIX", not "HAIR""#
    );
    raw.signature = *b"\0\x01\xffR";
    assert_eq!(
        err(&write_hair(&raw)),
        r#"header: the signature is "\x00\x01\xffR", not "HAIR""#
    );
    assert!(matches!(
        hair_file::parse(b"GIF89a"),
        Err(HairFileError::Signature { .. })
    ));
}

#[test]
fn a_truncated_header_is_named() {
    let bytes = write_hair(&two_strands());
    for len in [0, 3, 4, 40, 127] {
        assert_eq!(
            err(&bytes[..len]),
            format!("header: the file has {len} bytes, a .hair header needs 128")
        );
    }
}

#[test]
fn each_truncated_array_is_named() {
    // Header 128; segments 2 × 2 = 4; points 5 × 12 = 60; thickness and transparency 5 × 4 = 20
    // each; colour 5 × 12 = 60.
    let bytes = write_hair(&two_strands());
    assert_eq!(bytes.len(), 292);
    let arrays = [
        ("segments", 128, 4),
        ("points", 132, 60),
        ("thickness", 192, 20),
        ("transparency", 212, 20),
        ("colour", 232, 60),
    ];
    for (array, offset, needs) in arrays {
        for has in [0, 1, needs - 1] {
            assert_eq!(
                err(&bytes[..offset + has]),
                format!(
                    "the {array} array needs {needs} bytes after byte {offset}, the file has {has}"
                )
            );
        }
    }
    assert!(hair_file::parse(&bytes).is_ok());
}

#[test]
fn counts_that_do_not_add_up_are_named() {
    let mut raw = two_strands();
    raw.points = 4;
    raw.xyz.pop();
    raw.thickness.pop();
    raw.transparency.pop();
    raw.colour.pop();
    assert_eq!(
        err(&write_hair(&raw)),
        "the segments add up to 5 points, the header says 4"
    );
    let mut raw = two_strands();
    raw.segments = vec![2, 3];
    assert_eq!(
        err(&write_hair(&raw)),
        "the segments add up to 7 points, the header says 5"
    );
    // Without a segments array: 2 strands of the default 7 segments are 16 points, not 5.
    let raw = two_strands().without(SEGMENTS);
    assert_eq!(
        err(&write_hair(&raw)),
        "header: 2 strands × (the default 7 segments + 1) = 16 points, the header says 5"
    );
    // More strands than points, each of at least one point.
    let mut raw = Raw::of(&[vec![[0.0; 3]]]).without(SEGMENTS);
    raw.strands = 2;
    assert_eq!(
        err(&write_hair(&raw)),
        "header: 2 strands × (the default 0 segments + 1) = 2 points, the header says 1"
    );
}

#[test]
fn the_missing_points_array_is_named() {
    let raw = two_strands().without(POINTS);
    assert_eq!(
        err(&write_hair(&raw)),
        "header: the arrays field (0x1d) has no points array (bit 1), so the file has no geometry"
    );
    let raw = Raw::of(&[]).without(ALL);
    assert!(matches!(
        hair_file::parse(&write_hair(&raw)),
        Err(HairFileError::NoPoints { arrays: 0 })
    ));
}

#[test]
fn huge_counts_in_a_tiny_file_fail_without_allocating() {
    let tiny = |strands: u32, points: u32, arrays: u32, default_segments: u32| {
        let mut raw = Raw::of(&[]);
        raw.strands = strands;
        raw.points = points;
        raw.arrays = arrays;
        raw.default_segments = default_segments;
        let mut bytes = write_hair(&raw);
        bytes.resize(200, 0);
        bytes
    };
    let cases = [
        (
            tiny(1, 4_000_000_000, POINTS, 3_999_999_999),
            "the points array needs 48000000000 bytes after byte 128, the file has 72",
        ),
        (
            tiny(u32::MAX, u32::MAX, ALL, 0),
            "the segments array needs 8589934590 bytes after byte 128, the file has 72",
        ),
        (
            tiny(5, 5, ALL, 0),
            "the thickness array needs 20 bytes after byte 198, the file has 2",
        ),
        (
            tiny(u32::MAX, 0, POINTS, u32::MAX),
            "header: 4294967295 strands × (the default 4294967295 segments + 1) = 18446744069414584320 points, the header says 0",
        ),
        (
            tiny(36, 0, SEGMENTS | POINTS, 0),
            "the segments add up to 36 points, the header says 0",
        ),
    ];
    // The counter sees what is allocated.
    let (v, largest) = largest_allocation(|| vec![1u8; 4096]);
    assert!(v.len() == 4096 && largest >= 4096);
    for (bytes, message) in cases {
        let (result, largest) = largest_allocation(|| hair_file::parse(&bytes));
        assert_eq!(result.unwrap_err().to_string(), message);
        assert!(largest < 1024, "{largest} bytes allocated for {message}");
    }
}

/// A change that makes a valid file invalid.
type Spoil = fn(&mut Raw);

#[test]
fn non_finite_values_are_named_by_array_and_index() {
    let cases: [(Spoil, &str); 7] = [
        (
            |r| r.xyz[3][1] = f32::NAN,
            "points[3].y is not finite, found NaN",
        ),
        (
            |r| r.xyz[0][2] = f32::NEG_INFINITY,
            "points[0].z is not finite, found -inf",
        ),
        (
            |r| r.thickness[4] = f32::INFINITY,
            "thickness[4] is not finite, found inf",
        ),
        (
            |r| r.transparency[2] = f32::NAN,
            "transparency[2] is not finite, found NaN",
        ),
        (
            |r| r.colour[1][1] = f32::NAN,
            "colour[1].g is not finite, found NaN",
        ),
        (
            |r| r.colour[4][0] = f32::INFINITY,
            "colour[4].r is not finite, found inf",
        ),
        // The first bad value in the file's order is the one named.
        (
            |r| {
                r.colour[0][0] = f32::NAN;
                r.xyz[4][0] = f32::NAN;
            },
            "points[4].x is not finite, found NaN",
        ),
    ];
    for (spoil, message) in cases {
        let mut raw = two_strands();
        spoil(&mut raw);
        assert_eq!(err(&write_hair(&raw)), message);
    }
    // A default is checked where it is used.
    let cases: [(Spoil, &str); 3] = [
        (
            |r| r.default_thickness = f32::NAN,
            "header: default thickness is not finite, found NaN",
        ),
        (
            |r| r.default_transparency = f32::INFINITY,
            "header: default transparency is not finite, found inf",
        ),
        (
            |r| r.default_colour[2] = f32::NAN,
            "header: default colour.b is not finite, found NaN",
        ),
    ];
    for (spoil, message) in cases {
        let mut raw = two_strands().without(THICKNESS | TRANSPARENCY | COLOUR);
        spoil(&mut raw);
        assert_eq!(err(&write_hair(&raw)), message);
    }
}

#[test]
fn negative_thickness_is_named() {
    let mut raw = two_strands();
    raw.thickness[3] = -0.5;
    assert_eq!(
        err(&write_hair(&raw)),
        "thickness[3] is negative, found -0.5"
    );
    let mut raw = two_strands().without(THICKNESS);
    raw.default_thickness = -2.0;
    assert_eq!(
        err(&write_hair(&raw)),
        "header: default thickness is negative, found -2"
    );
}

// ---------------------------------------------------------------------------------------------
// Properties.

fn finite_f32() -> impl Strategy<Value = f32> {
    use prop::num::f32::*;
    POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO
}

fn thickness_f32() -> impl Strategy<Value = f32> {
    use prop::num::f32::*;
    POSITIVE | NORMAL | SUBNORMAL | ZERO
}

/// A consistent file: 0 to 4 strands of 1 to 5 points, any optional arrays (with equal strands
/// where there is no segments array), any defaults and info.
fn any_raw() -> impl Strategy<Value = Raw> {
    let point = (
        [finite_f32(), finite_f32(), finite_f32()],
        thickness_f32(),
        finite_f32(),
        [finite_f32(), finite_f32(), finite_f32()],
    );
    (
        prop::collection::vec(prop::collection::vec(point, 1..6), 0..5),
        0..32u32,
        (
            thickness_f32(),
            finite_f32(),
            [finite_f32(), finite_f32(), finite_f32()],
        ),
        prop::collection::vec(any::<u8>(), 0..100),
    )
        .prop_map(|(mut strands, mask, defaults, info)| {
            let arrays = POINTS | (mask & !POINTS);
            if arrays & SEGMENTS == 0
                && let Some(n) = strands.first().map(Vec::len)
            {
                strands.iter_mut().for_each(|s| s.resize(n, s[0]));
            }
            let flat: Vec<_> = strands.concat();
            Raw {
                signature: *b"HAIR",
                strands: strands.len() as u32,
                points: flat.len() as u32,
                arrays,
                default_segments: strands.first().map_or(3, |s| s.len() as u32 - 1),
                default_thickness: defaults.0,
                default_transparency: defaults.1,
                default_colour: defaults.2,
                info,
                segments: strands.iter().map(|s| s.len() as u16 - 1).collect(),
                xyz: flat.iter().map(|p| p.0).collect(),
                thickness: flat.iter().map(|p| p.1).collect(),
                transparency: flat.iter().map(|p| p.2).collect(),
                colour: flat.iter().map(|p| p.3).collect(),
            }
        })
}

/// What a parse that succeeds promises: equal lengths of at least one, finite values, thickness
/// not negative.
fn check_usable(f: &HairFile) {
    for s in &f.strands {
        let n = s.points.len();
        assert!(n >= 1);
        assert_eq!(s.thickness.len(), n);
        assert_eq!(s.transparency.len(), n);
        assert_eq!(s.colour.len(), n);
        assert!(s.points.iter().all(|p| p.is_finite()));
        assert!(s.thickness.iter().all(|t| t.is_finite() && *t >= 0.0));
        assert!(s.transparency.iter().all(|t| t.is_finite()));
        assert!(s.colour.iter().all(|c| c.is_finite()));
    }
}

proptest! {
    // 256 cases each by default; `PROPTEST_CASES=N` runs N.
    #[test]
    fn written_files_read_back(raw in any_raw()) {
        let f = hair_file::parse(&write_hair(&raw)).unwrap();
        check_usable(&f);
        prop_assert_eq!(f, expected(&raw));
    }

    #[test]
    fn random_bytes_never_panic(
        bytes in prop::collection::vec(any::<u8>(), 0..400),
        signed in any::<bool>(),
    ) {
        let mut bytes = bytes;
        if signed && bytes.len() >= 4 {
            bytes[..4].copy_from_slice(b"HAIR");
        }
        if let Ok(f) = hair_file::parse(&bytes) {
            check_usable(&f);
        }
    }

    #[test]
    fn mutated_files_never_panic(
        raw in any_raw(),
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..6),
        field in prop::option::of((0..10usize, any::<u32>())),
        cut in prop::option::of(any::<prop::sample::Index>()),
    ) {
        let mut bytes = write_hair(&raw);
        for (at, byte) in flips {
            let i = at.index(bytes.len());
            bytes[i] = byte;
        }
        // A whole header word (counts, arrays, defaults) replaced, as a hostile writer would.
        if let Some((word, value)) = field {
            let at = 4 + 4 * word;
            bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
        }
        if let Some(cut) = cut {
            bytes.truncate(cut.index(bytes.len() + 1));
        }
        let (result, largest) = largest_allocation(|| hair_file::parse(&bytes));
        if let Ok(f) = result {
            check_usable(&f);
        }
        // What is allocated is bounded by the file: at most 16 strands or points per 12 bytes
        // (a DVec3 is 24 bytes, a Strand 96), never what a hostile count claims.
        prop_assert!(
            largest <= 16 * bytes.len() + 1024,
            "{} bytes for a file of {}",
            largest,
            bytes.len()
        );
    }
}

/// A strand file that is a bad `.hair` file is the formats layer's `Problem::Hair`, holding the
/// reader's own typed error, and its message is the reader's, after the file's name.
#[cfg(feature = "hair")]
#[test]
fn a_bad_strand_file_keeps_the_readers_typed_error() {
    use matspline::formats::Problem;
    let dir = temp_dir("typed");
    let path = dir.join("bad.hair");
    let mut raw = two_strands();
    raw.signature = *b"HAIX";
    std::fs::write(&path, write_hair(&raw)).unwrap();
    let e = matspline::hair::load(&path).unwrap_err();
    assert!(
        matches!(
            &e.problem,
            Problem::Hair(HairFileError::Signature { found }) if found == "HAIX"
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        format!(
            r#"{}: header: the signature is "HAIX", not "HAIR""#,
            path.display()
        )
    );
    // `?` turns the reader's error into the layer's.
    let layer = || -> Result<HairFile, Problem> { Ok(hair_file::parse(b"HAIR")?) };
    assert!(matches!(
        layer(),
        Err(Problem::Hair(HairFileError::TruncatedHeader { len: 4 }))
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}
