//! Cem Yuksel's binary `.hair` files, read into strands with bounds-checked parsing and errors that name the field.
//!
//! The format (<http://www.cemyuksel.com/research/hairmodels/>, the format in which many public
//! hair models are distributed) is little-endian throughout: a 128-byte header, then up to five
//! arrays, each present only if its bit is set in the header's `arrays` field, in this order:
//!
//! | bytes | header field |
//! | --- | --- |
//! | 0–3 | the signature `HAIR` |
//! | 4–7 | the number of strands (`u32`) |
//! | 8–11 | the number of points of all strands together (`u32`) |
//! | 12–15 | which arrays follow: bit 0 segments, 1 points, 2 thickness, 3 transparency, 4 colour (other bits are reserved and ignored) |
//! | 16–19 | the default number of segments per strand (`u32`), used without a segments array |
//! | 20–23 | the default thickness (`f32`), used without a thickness array |
//! | 24–27 | the default transparency (`f32`), used without a transparency array |
//! | 28–39 | the default colour (3 × `f32`), used without a colour array |
//! | 40–127 | file information: 88 bytes of text, NUL-padded |
//!
//! | array | bit | per | holds |
//! | --- | --- | --- | --- |
//! | segments | 0 | strand | `u16`: that strand's segments, so it has one point more |
//! | points | 1 | point | 3 × `f32`: `x, y, z` |
//! | thickness | 2 | point | `f32` |
//! | transparency | 3 | point | `f32` |
//! | colour | 4 | point | 3 × `f32`: `r, g, b` |
//!
//! Every number in the file is hostile until checked. Sizes are computed in `u64` (a `u32` count
//! times 12 overflows a 32-bit `usize`), and the file must be long enough for every array its
//! header announces before anything is allocated, so that a header claiming four billion points in
//! a 200-byte file fails at once; what is then allocated is bounded by the file's length. The
//! strands' point counts must add up to the header's. Values must be finite and thicknesses not
//! negative; transparency and colour are passed through as they are (they need not lie in
//! `[0, 1]`). A header default is checked only where its array is absent, since a writer that gives
//! an array has no reason to fill in its default. Bytes after the last array are ignored, as the
//! reference reader (`cyHairFile.h`) ignores them. A file without a points array is refused: it has
//! no geometry (the reference reader accepts it, with no points). A file of no strands and no
//! points is valid, and gives no strands: the caller decides whether that is an error.
//!
//! What is allocated is about 64 bytes per point (four `f64` values and two `DVec3`s), 2 to 5 times
//! the file's 12 to 32 bytes per point, plus 96 bytes per strand: the limit of [`load_limited`]
//! bounds it.
//!
//! Errors ([`HairFileError`]) name the field and, for an array, the index, but not the file: the
//! caller knows its name and puts it in front, as the command line does for every file.
//!
//! ```
//! use matspline::formats::hair_file::{self, HairFileError};
//!
//! // One strand of two segments (three points), its thickness the header's default.
//! let mut bytes = Vec::new();
//! bytes.extend(b"HAIR");
//! bytes.extend(1u32.to_le_bytes()); // strands
//! bytes.extend(3u32.to_le_bytes()); // points
//! bytes.extend(0b10u32.to_le_bytes()); // arrays: points only
//! bytes.extend(2u32.to_le_bytes()); // default segments
//! bytes.extend(0.25f32.to_le_bytes()); // default thickness
//! bytes.extend(1.0f32.to_le_bytes()); // default transparency
//! bytes.extend([0.5f32; 3].iter().flat_map(|c| c.to_le_bytes())); // default colour
//! bytes.resize(128, 0); // file information
//! for p in [[0.0f32, 0.0, 0.0], [0.0, 1.0, 0.0], [0.5, 2.0, 0.0]] {
//!     bytes.extend(p.iter().flat_map(|x| x.to_le_bytes()));
//! }
//! let file = hair_file::parse(&bytes)?;
//! assert_eq!(file.strands.len(), 1);
//! let knots = file.strands[0].knots();
//! assert_eq!(knots.len(), 3);
//! assert_eq!((knots[2].x, knots[2].y, knots[2].w), (0.5, 2.0, 0.25));
//!
//! // A header that promises more points than the file holds is refused before any allocation.
//! bytes[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
//! assert!(hair_file::parse(&bytes).is_err());
//! assert!(matches!(hair_file::parse(b"HAIR"), Err(HairFileError::TruncatedHeader { len: 4 })));
//! # Ok::<(), HairFileError>(())
//! ```

use super::options::READ_LIMIT;
use glam::{DVec3, DVec4};
use std::io::Read;
use std::path::Path;

/// The first four bytes of every `.hair` file.
pub const SIGNATURE: [u8; 4] = *b"HAIR";

/// The length of the header in bytes; the arrays start after it.
pub const HEADER_LEN: usize = 128;

/// The length of the header's file information field in bytes.
pub const INFO_LEN: usize = 88;

const SEGMENTS_BIT: u32 = 1 << 0;
const POINTS_BIT: u32 = 1 << 1;
const THICKNESS_BIT: u32 = 1 << 2;
const TRANSPARENCY_BIT: u32 = 1 << 3;
const COLOUR_BIT: u32 = 1 << 4;

/// A `.hair` file's strands, every per-point value filled in (from the file's array, or the
/// header's default where the file has none).
#[derive(Clone, Debug, PartialEq)]
pub struct HairFile {
    /// The strands in the file's order.
    pub strands: Vec<Strand>,
    /// The header's file information: the text before the first NUL, as UTF-8 (an invalid
    /// sequence becomes U+FFFD). It is the file's own text, so escape it before printing it.
    pub info: String,
    /// Which per-point arrays the file gave, for a caller that prefers its own default to the
    /// header's (a file's default thickness of 1, say, may be far too thick for its scale).
    pub arrays: Arrays,
}

/// Which optional arrays a `.hair` file has. The points array is not listed: a file without it is
/// refused.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Arrays {
    /// Each strand's segment count came from the file (otherwise every strand has the header's
    /// default).
    pub segments: bool,
    /// Each point's thickness came from the file.
    pub thickness: bool,
    /// Each point's transparency came from the file.
    pub transparency: bool,
    /// Each point's colour came from the file.
    pub colour: bool,
}

/// One strand: its points from root to tip, and one thickness, transparency and colour per point.
///
/// The four vectors have the same length, at least 1. A strand of 0 segments has a single point;
/// it is kept (a caller that draws curves may need to skip or refuse it).
#[derive(Clone, Debug, PartialEq)]
pub struct Strand {
    /// The points, finite.
    pub points: Vec<DVec3>,
    /// The thickness at each point, finite and not negative.
    pub thickness: Vec<f64>,
    /// The transparency at each point (0 is opaque in the reference renderer), finite.
    pub transparency: Vec<f64>,
    /// The colour at each point, `(r, g, b)`, finite.
    pub colour: Vec<DVec3>,
}

impl Strand {
    /// The strand as matspline knots: `(x, y, z, w)` with the thickness as the width `w`.
    pub fn knots(&self) -> Vec<DVec4> {
        self.points
            .iter()
            .zip(&self.thickness)
            .map(|(p, &w)| p.extend(w))
            .collect()
    }
}

/// What is wrong with a `.hair` file. The messages name the field (and index) at fault, not the
/// file, which the caller puts in front.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HairFileError {
    /// The file cannot be read.
    #[error("cannot read it: {0}")]
    Io(#[from] std::io::Error),
    /// The file is larger than the loader may read.
    #[error("it is larger than the {limit} bytes it may be (is it a .hair file?)")]
    TooLarge {
        /// The most that was read.
        limit: u64,
    },
    /// The file does not start with `HAIR` (or, shorter than 4 bytes, with the start of it).
    #[error("header: the signature is \"{found}\", not \"HAIR\"")]
    Signature {
        /// The first (up to) four bytes, with anything but printable ASCII escaped.
        found: String,
    },
    /// The file is shorter than the 128-byte header.
    #[error("header: the file has {len} bytes, a .hair header needs 128")]
    TruncatedHeader {
        /// The file's length.
        len: usize,
    },
    /// The header's `arrays` field does not have the points bit.
    #[error(
        "header: the arrays field ({arrays:#x}) has no points array (bit 1), so the file has no geometry"
    )]
    NoPoints {
        /// The header's `arrays` field.
        arrays: u32,
    },
    /// The file ends before an array that its header announces.
    #[error("the {array} array needs {needs} bytes after byte {offset}, the file has {has}")]
    Truncated {
        /// `segments`, `points`, `thickness`, `transparency` or `colour`.
        array: &'static str,
        /// The bytes the array needs.
        needs: u64,
        /// Where the array starts in the file.
        offset: u64,
        /// The bytes the file has from `offset` on.
        has: u64,
    },
    /// The segments array's strands do not have the header's number of points.
    #[error("the segments add up to {points} points, the header says {header}")]
    SegmentsMismatch {
        /// The points of all strands: the sum of each strand's segments + 1.
        points: u64,
        /// The header's number of points.
        header: u32,
    },
    /// Without a segments array, the header's strands of its default segment count do not have
    /// its number of points.
    #[error(
        "header: {strands} strands × (the default {segments} segments + 1) = {points} points, the header says {header}"
    )]
    DefaultSegmentsMismatch {
        /// The header's number of strands.
        strands: u32,
        /// The header's default number of segments per strand.
        segments: u32,
        /// `strands × (segments + 1)`.
        points: u64,
        /// The header's number of points.
        header: u32,
    },
    /// A value is NaN or infinite.
    #[error("{at} is not finite, found {value}")]
    NotFinite {
        /// The value: `points[17].y`, `thickness[3]`, `colour[0].g`, `header: default thickness`.
        at: String,
        /// What the file holds.
        value: f32,
    },
    /// A thickness is negative.
    #[error("{at} is negative, found {value}")]
    NegativeThickness {
        /// `thickness[3]` or `header: default thickness`.
        at: String,
        /// What the file holds.
        value: f32,
    },
}

/// Reads and parses a `.hair` file, reading at most [`READ_LIMIT`] bytes.
pub fn load(path: &Path) -> Result<HairFile, HairFileError> {
    load_limited(path, READ_LIMIT)
}

/// [`load`], reading at most `limit` bytes: a larger file (or an endless one, such as `/dev/zero`)
/// is [`HairFileError::TooLarge`], found without reading more than `limit + 1` bytes.
pub fn load_limited(path: &Path, limit: u64) -> Result<HairFile, HairFileError> {
    parse(&read_bytes(path, limit)?)
}

/// The bytes of `path`, at most `limit` of them: the byte counterpart of [`read_text`](super::read_text).
fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>, HairFileError> {
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    // One byte more than the limit tells a file of exactly `limit` bytes from a larger one.
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(HairFileError::TooLarge { limit });
    }
    Ok(bytes)
}

/// Parses the bytes of a `.hair` file.
pub fn parse(bytes: &[u8]) -> Result<HairFile, HairFileError> {
    let header = Header::read(bytes)?;
    let arrays = Sections::of(&header, bytes)?;
    check_counts(&header, &arrays)?;
    check_values(&header, &arrays)?;
    let has = |bit: u32| header.arrays & bit != 0;
    Ok(HairFile {
        arrays: Arrays {
            segments: arrays.segments.is_some(),
            thickness: has(THICKNESS_BIT),
            transparency: has(TRANSPARENCY_BIT),
            colour: has(COLOUR_BIT),
        },
        strands: strands(&header, arrays),
        info: header.info,
    })
}

/// The bytes of every array the header announces (`None` for one it does not).
struct Sections<'a> {
    segments: Option<&'a [u8]>,
    points: &'a [u8],
    thickness: Option<&'a [u8]>,
    transparency: Option<&'a [u8]>,
    colour: Option<&'a [u8]>,
}

impl<'a> Sections<'a> {
    /// Every array's bytes, checked against the file's length before anything is allocated (the
    /// header is there: `Header::read` checked).
    fn of(header: &Header, bytes: &'a [u8]) -> Result<Sections<'a>, HairFileError> {
        let mut rest = Rest {
            bytes: &bytes[HEADER_LEN..],
            offset: HEADER_LEN as u64,
        };
        let has = |bit: u32| header.arrays & bit != 0;
        let segments = if has(SEGMENTS_BIT) {
            Some(rest.take("segments", header.strands, 2)?)
        } else {
            None
        };
        let points = rest.take("points", header.points, 12)?;
        let mut optional = |bit, name, size| match has(bit) {
            true => rest.take(name, header.points, size).map(Some),
            false => Ok(None),
        };
        let thickness = optional(THICKNESS_BIT, "thickness", 4)?;
        let transparency = optional(TRANSPARENCY_BIT, "transparency", 4)?;
        let colour = optional(COLOUR_BIT, "colour", 12)?;
        // Whatever is left in `rest` is ignored, as the reference reader ignores it.
        Ok(Sections {
            segments,
            points,
            thickness,
            transparency,
            colour,
        })
    }
}

/// The strands must have the header's points.
fn check_counts(header: &Header, arrays: &Sections) -> Result<(), HairFileError> {
    // Sums in u64: 2³² strands of 2¹⁶ points fit.)
    match arrays.segments {
        Some(s) => {
            let total: u64 = u16s(s).map(|n| u64::from(n) + 1).sum();
            if total != u64::from(header.points) {
                return Err(HairFileError::SegmentsMismatch {
                    points: total,
                    header: header.points,
                });
            }
        }
        None => {
            // Below 2⁶⁴: (2³² − 1) · 2³².
            let total = u64::from(header.strands) * (u64::from(header.segments) + 1);
            if total != u64::from(header.points) {
                return Err(HairFileError::DefaultSegmentsMismatch {
                    strands: header.strands,
                    segments: header.segments,
                    points: total,
                    header: header.points,
                });
            }
        }
    }

    Ok(())
}

/// Every value, array by array in the file's order, before any strand is built.
fn check_values(header: &Header, arrays: &Sections) -> Result<(), HairFileError> {
    for (i, p) in f32x3s(arrays.points).enumerate() {
        finite(p, || format!("points[{i}]"), ["x", "y", "z"])?;
    }
    match arrays.thickness {
        Some(t) => {
            for (i, t) in f32s(t).enumerate() {
                check_thickness(t, || format!("thickness[{i}]"))?;
            }
        }
        None => check_thickness(header.thickness, || "header: default thickness".into())?,
    }
    match arrays.transparency {
        Some(t) => {
            for (i, t) in f32s(t).enumerate() {
                finite([t], || format!("transparency[{i}]"), [""])?;
            }
        }
        None => finite(
            [header.transparency],
            || "header: default transparency".into(),
            [""],
        )?,
    }
    match arrays.colour {
        Some(c) => {
            for (i, c) in f32x3s(c).enumerate() {
                finite(c, || format!("colour[{i}]"), ["r", "g", "b"])?;
            }
        }
        None => finite(
            header.colour,
            || "header: default colour".into(),
            ["r", "g", "b"],
        )?,
    }

    Ok(())
}

/// The strands, from arrays whose counts and values are checked.
fn strands(header: &Header, arrays: Sections) -> Vec<Strand> {
    // The strands. Every count is now bounded by the file's length: a strand has at least one
    // point, and each point took 12 bytes of the points array.
    let strand_count = usize::try_from(header.strands).expect("fewer strands than file bytes");
    let lengths: Box<dyn Iterator<Item = usize>> = match arrays.segments {
        Some(s) => Box::new(u16s(s).map(|n| usize::from(n) + 1)),
        // With no strands the default may be anything (it is never used): saturate, not overflow.
        None => Box::new(std::iter::repeat_n(
            usize::try_from(u64::from(header.segments) + 1).unwrap_or(usize::MAX),
            strand_count,
        )),
    };
    let mut points = f32x3s(arrays.points).map(dvec3);
    let mut thickness = arrays.thickness.map(f32s);
    let mut transparency = arrays.transparency.map(f32s);
    let mut colour = arrays.colour.map(|c| f32x3s(c).map(dvec3));
    let mut strands = Vec::with_capacity(strand_count);
    for n in lengths {
        strands.push(Strand {
            points: points.by_ref().take(n).collect(),
            thickness: match &mut thickness {
                Some(t) => t.take(n).map(f64::from).collect(),
                None => vec![f64::from(header.thickness); n],
            },
            transparency: match &mut transparency {
                Some(t) => t.take(n).map(f64::from).collect(),
                None => vec![f64::from(header.transparency); n],
            },
            colour: match &mut colour {
                Some(c) => c.take(n).collect(),
                None => vec![dvec3(header.colour); n],
            },
        });
    }
    strands
}

/// The header's fields.
struct Header {
    strands: u32,
    points: u32,
    arrays: u32,
    segments: u32,
    thickness: f32,
    transparency: f32,
    colour: [f32; 3],
    info: String,
}

impl Header {
    fn read(bytes: &[u8]) -> Result<Header, HairFileError> {
        // The signature first, even in a short file: a file that is not a `.hair` file at all
        // should be told so, not that its header is short.
        let start = &bytes[..bytes.len().min(4)];
        if start != &SIGNATURE[..start.len()] {
            return Err(HairFileError::Signature {
                found: start.escape_ascii().to_string(),
            });
        }
        let Some(h) = bytes.first_chunk::<HEADER_LEN>() else {
            return Err(HairFileError::TruncatedHeader { len: bytes.len() });
        };
        let u32_at = |o: usize| u32::from_le_bytes([h[o], h[o + 1], h[o + 2], h[o + 3]]);
        let f32_at = |o: usize| f32::from_bits(u32_at(o));
        let arrays = u32_at(12);
        if arrays & POINTS_BIT == 0 {
            return Err(HairFileError::NoPoints { arrays });
        }
        let info = &h[HEADER_LEN - INFO_LEN..];
        let info = info.split(|&b| b == 0).next().unwrap_or_default();
        Ok(Header {
            strands: u32_at(4),
            points: u32_at(8),
            arrays,
            segments: u32_at(16),
            thickness: f32_at(20),
            transparency: f32_at(24),
            colour: [f32_at(28), f32_at(32), f32_at(36)],
            info: String::from_utf8_lossy(info).into_owned(),
        })
    }
}

/// The bytes after the arrays taken so far, and where they start in the file.
struct Rest<'a> {
    bytes: &'a [u8],
    offset: u64,
}

impl<'a> Rest<'a> {
    /// The next `count` items of `size` bytes each, for the array `array`.
    fn take(
        &mut self,
        array: &'static str,
        count: u32,
        size: u64,
    ) -> Result<&'a [u8], HairFileError> {
        // In u64, where a u32 count times 12 cannot overflow (it can in a 32-bit usize).
        let needs = u64::from(count) * size;
        let taken = usize::try_from(needs)
            .ok()
            .and_then(|n| self.bytes.split_at_checked(n));
        let Some((taken, rest)) = taken else {
            return Err(HairFileError::Truncated {
                array,
                needs,
                offset: self.offset,
                has: self.bytes.len() as u64,
            });
        };
        self.bytes = rest;
        self.offset += needs;
        Ok(taken)
    }
}

/// The little-endian `u16`s of `bytes` (whose length is even: the caller takes whole items).
fn u16s(bytes: &[u8]) -> impl Iterator<Item = u16> + '_ {
    bytes
        .chunks_exact(2)
        .map(|c| u16::from_le_bytes([c[0], c[1]]))
}

/// The little-endian `f32`s of `bytes`.
fn f32s(bytes: &[u8]) -> impl Iterator<Item = f32> + '_ {
    bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
}

/// The little-endian `f32` triples of `bytes` (a point or a colour each).
fn f32x3s(bytes: &[u8]) -> impl Iterator<Item = [f32; 3]> + '_ {
    bytes.chunks_exact(12).map(|c| {
        let f = |o: usize| f32::from_le_bytes([c[o], c[o + 1], c[o + 2], c[o + 3]]);
        [f(0), f(4), f(8)]
    })
}

fn dvec3(v: [f32; 3]) -> DVec3 {
    DVec3::from(v.map(f64::from))
}

/// Each of `v` finite, or an error naming it `at().name` (or `at()` for a nameless single value).
fn finite<const N: usize>(
    v: [f32; N],
    at: impl Fn() -> String,
    names: [&str; N],
) -> Result<(), HairFileError> {
    for (x, name) in v.into_iter().zip(names) {
        if !x.is_finite() {
            let at = match name {
                "" => at(),
                _ => format!("{}.{name}", at()),
            };
            return Err(HairFileError::NotFinite { at, value: x });
        }
    }
    Ok(())
}

/// A thickness finite and not negative (−0 is not negative), or an error naming it by `at`.
fn check_thickness(t: f32, at: impl Fn() -> String) -> Result<(), HairFileError> {
    finite([t], &at, [""])?;
    if t < 0.0 {
        return Err(HairFileError::NegativeThickness { at: at(), value: t });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A header with the given counts and arrays, defaults 1, 0 and (1, 1, 1) as the reference
    /// writer leaves them, and `info`.
    fn header(strands: u32, points: u32, arrays: u32, segments: u32, info: &[u8]) -> Vec<u8> {
        let mut h = Vec::with_capacity(HEADER_LEN);
        h.extend_from_slice(&SIGNATURE);
        for v in [strands, points, arrays, segments] {
            h.extend_from_slice(&v.to_le_bytes());
        }
        for v in [1.0f32, 0.0, 1.0, 1.0, 1.0] {
            h.extend_from_slice(&v.to_le_bytes());
        }
        let mut field = [0u8; INFO_LEN];
        field[..info.len()].copy_from_slice(info);
        h.extend_from_slice(&field);
        h
    }

    #[test]
    fn info_stops_at_the_first_nul_and_may_fill_the_field() {
        let h = header(0, 0, POINTS_BIT, 0, b"made by hand\0garbage");
        assert_eq!(parse(&h).unwrap().info, "made by hand");
        let h = header(0, 0, POINTS_BIT, 0, &[b'x'; INFO_LEN]);
        assert_eq!(parse(&h).unwrap().info, "x".repeat(INFO_LEN));
        let h = header(0, 0, POINTS_BIT, 0, b"caf\xe9");
        assert_eq!(parse(&h).unwrap().info, "caf\u{fffd}");
    }

    #[test]
    fn a_short_file_is_judged_by_its_signature_first() {
        assert!(matches!(
            parse(b""),
            Err(HairFileError::TruncatedHeader { len: 0 })
        ));
        assert!(matches!(
            parse(b"HA"),
            Err(HairFileError::TruncatedHeader { len: 2 })
        ));
        assert_eq!(
            parse(b"PK\x03\x04 a zip file").unwrap_err().to_string(),
            r#"header: the signature is "PK\x03\x04", not "HAIR""#
        );
        assert_eq!(
            parse(b"{").unwrap_err().to_string(),
            r#"header: the signature is "{", not "HAIR""#
        );
    }

    #[test]
    fn no_strands_take_no_default_segments() {
        // With no strands any default segment count gives 0 points, even u32::MAX (whose + 1
        // would overflow a 32-bit usize if it were ever used).
        let f = parse(&header(0, 0, POINTS_BIT, u32::MAX, b"")).unwrap();
        assert!(f.strands.is_empty());
        let e = parse(&header(1, 0, POINTS_BIT, u32::MAX, b"")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "header: 1 strands × (the default 4294967295 segments + 1) = 4294967296 points, the header says 0"
        );
    }

    #[test]
    fn array_sizes_do_not_overflow() {
        // u32::MAX points × 12 bytes is above 2³², which a 32-bit usize would wrap.
        let e = parse(&header(1, u32::MAX, POINTS_BIT, 0, b"")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the points array needs 51539607540 bytes after byte 128, the file has 0"
        );
    }
}
