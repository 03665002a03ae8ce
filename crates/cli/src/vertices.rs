//! `tessellate`'s vertex records in CSV, JSON or binary, byte for byte the same from the CPU
//! reference and from the GPU.
//!
//! The GPU's vertices come back in pieces of up to 64 MiB ([`Chunks::write`]): a binary piece is
//! written as it is, a text piece is cut into blocks formatted on every core, each from its place
//! in the numbering ([`Sites`]), and written in order as they are done ([`write_blocks`]). The
//! reference's uniform vertices are made and written the same way ([`write_reference`]). The text
//! is that of one vertex at a time ([`fn@line`]), whichever path made it.

use crate::ordered::{self, write_blocks};
use matspline::Vertex;
use matspline::spline::reference::{RefVertex, Uniform};
use std::fmt::{Debug, Write as _};
use std::io::{self, Write};

/// The vertex output formats of `tessellate --format`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Header `curve,segment,t,x,y,z,w,dx,dy,dz,u`, one line per vertex.
    Csv,
    /// The same fields, as an array of objects.
    Json,
    /// The 32-byte GPU records, nothing else.
    Bin,
}

/// The header or opening bracket.
pub fn begin(format: Format, out: &mut dyn Write) -> io::Result<()> {
    match format {
        Format::Csv => writeln!(out, "curve,segment,t,x,y,z,w,dx,dy,dz,u"),
        Format::Json => write!(out, "["),
        Format::Bin => Ok(()),
    }
}

/// The closing bracket.
pub fn end(format: Format, out: &mut dyn Write) -> io::Result<()> {
    match format {
        Format::Json => writeln!(out, "\n]"),
        _ => Ok(()),
    }
}

/// A float of the vertex formats: `f32` (the GPU's) or `f64` (the reference's).
pub trait Number: Debug + Copy + zmij::Float {
    /// Whether it is finite.
    fn finite(self) -> bool;
    /// Whether Rust's `{:?}` writes it without an exponent: zero, or a magnitude in
    /// `[1e-4, 1e16)` of its own type (`core::fmt`'s rule for `Debug`).
    fn decimal(self) -> bool;
    /// How many binary digits it has after the point, `k` for `m·2⁻ᵏ` with `m` odd (0 for
    /// whole numbers): its exact decimal expansion has just as many digits after the point.
    fn fraction_bits(self) -> u32;
}

/// `k` for the finite float `m·2^e` (`m` the significand with its hidden bit, `e` its exponent).
fn fraction_bits(m: u64, e: i32) -> u32 {
    if m == 0 {
        return 0;
    }
    (-(e + m.trailing_zeros() as i32)).max(0) as u32
}

impl Number for f32 {
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn decimal(self) -> bool {
        let a = self.abs();
        a == 0.0 || (1e-4..1e16).contains(&a)
    }
    fn fraction_bits(self) -> u32 {
        let (bits, exp) = (self.to_bits(), (self.to_bits() >> 23) & 0xff);
        let m = (bits & 0x7f_ffff) as u64;
        match exp {
            0 => fraction_bits(m, -149),
            _ => fraction_bits(m | 0x80_0000, exp as i32 - 150),
        }
    }
}

impl Number for f64 {
    fn finite(self) -> bool {
        self.is_finite()
    }
    fn decimal(self) -> bool {
        let a = self.abs();
        a == 0.0 || (1e-4..1e16).contains(&a)
    }
    fn fraction_bits(self) -> u32 {
        let (bits, exp) = (self.to_bits(), (self.to_bits() >> 52) & 0x7ff);
        let m = bits & 0xf_ffff_ffff_ffff;
        match exp {
            0 => fraction_bits(m, -1074),
            _ => fraction_bits(m | 1 << 52, exp as i32 - 1075),
        }
    }
}

/// A number in shortest round-trip form, as Rust's `{:?}` writes it; in JSON, `null` for the
/// non-finite values it cannot hold. Written by `zmij` (several times faster) where both write
/// the same form, without an exponent, and by `{:?}` elsewhere. Both write the shortest digits
/// that read back as the number, the nearest where several do; they part only on a tie, where the
/// number lies exactly halfway between the two nearest (`16.0078125f32` is `16.007812` to `zmij`,
/// which rounds to even, and `16.007813` to `{:?}`, which rounds half up). A tie needs the exact
/// expansion to end one digit past the shortest, in a 5, and a float's exact expansion has as many
/// digits after the point as it has bits there, so a number with that many goes to `{:?}`
/// (checked against `{:?}` by the tests below, and for every `f32` by the ignored one).
fn num<F: Number>(out: &mut String, x: F, format: Format) {
    if !x.finite() {
        if format == Format::Json {
            out.push_str("null");
        } else {
            let _ = write!(out, "{x:?}");
        }
        return;
    }
    if x.decimal() {
        let mut buffer = zmij::Buffer::new();
        let text = buffer.format_finite(x);
        if !text.contains('e') {
            let digits = text.find('.').map_or(0, |point| text.len() - point - 1);
            if x.fraction_bits() as usize != digits + 1 {
                out.push_str(text);
                return;
            }
        }
    }
    // Writing into a String cannot fail.
    let _ = write!(out, "{x:?}");
}

/// One vertex as text, appended to `out`: `curve`, `segment` and `t` from its place in the
/// numbering, then `x y z w dx dy dz u` in shortest round-trip form. In JSON, `first` says
/// whether it opens the array (no comma before it).
#[allow(clippy::too_many_arguments)]
fn line<F: Number>(
    out: &mut String,
    format: Format,
    first: bool,
    curve: usize,
    segment: usize,
    t: f64,
    f: [F; 8],
) {
    const CSV: [&str; 8] = [",", ",", ",", ",", ",", ",", ",", ","];
    const JSON: [&str; 8] = [
        ",\"x\":", ",\"y\":", ",\"z\":", ",\"w\":", ",\"dx\":", ",\"dy\":", ",\"dz\":", ",\"u\":",
    ];
    let names = match format {
        Format::Csv => {
            let mut n = itoa::Buffer::new();
            out.push_str(n.format(curve));
            out.push(',');
            out.push_str(n.format(segment));
            out.push(',');
            &CSV
        }
        _ => {
            let sep = if first { "\n" } else { ",\n" };
            let _ = write!(out, "{sep}{{\"curve\":{curve},\"segment\":{segment},\"t\":");
            &JSON
        }
    };
    num(out, t, format);
    for (name, x) in names.iter().zip(f) {
        out.push_str(name);
        num(out, x, format);
    }
    out.push(if format == Format::Csv { '\n' } else { '}' });
}

/// Writes the CPU reference's vertices one at a time.
pub struct RefWriter {
    format: Format,
    first: bool,
    line: String,
}

impl RefWriter {
    /// A writer for `format`.
    pub fn new(format: Format) -> RefWriter {
        RefWriter {
            format,
            first: true,
            line: String::with_capacity(256),
        }
    }

    /// One vertex of curve `curve`.
    pub fn write(&mut self, out: &mut dyn Write, curve: usize, v: &RefVertex) -> io::Result<()> {
        if self.format == Format::Bin {
            return out.write_all(bytemuck::bytes_of(&Vertex::from(v)));
        }
        self.line.clear();
        let first = std::mem::take(&mut self.first);
        ref_line(&mut self.line, self.format, first, curve, v);
        out.write_all(self.line.as_bytes())
    }
}

/// A reference vertex of curve `curve` as text ([`fn@line`]), its numbers in `f64`.
fn ref_line(out: &mut String, format: Format, first: bool, curve: usize, v: &RefVertex) {
    let (p, d) = (v.position, v.tangent);
    let f = [p.x, p.y, p.z, p.w, d.x, d.y, d.z, v.u];
    line(out, format, first, curve, v.segment, v.t, f);
}

/// Vertices in a block of the reference's uniform output: 1 MiB of records, a few of text.
const REF_BLOCK: u64 = 32 << 10;

/// The uniform reference vertices of `samplers` (one a curve, numbered from 0), made on every
/// core a block at a time and written in order: the bytes [`RefWriter`] writes one vertex after
/// another.
pub fn write_reference(
    format: Format,
    out: &mut dyn Write,
    samplers: &[Uniform<'_>],
) -> io::Result<()> {
    // Where each curve's vertices start in the output, and the total.
    let mut starts = Vec::with_capacity(samplers.len());
    let mut total = 0u64;
    for s in samplers {
        starts.push(total);
        total += s.len();
    }
    // Block `b`'s vertices, each with its curve and its number in the output.
    let each = |b: usize, visit: &mut dyn FnMut(usize, u64, RefVertex)| {
        let from = b as u64 * REF_BLOCK;
        let to = (from + REF_BLOCK).min(total);
        // The curve the block starts in (every curve has a vertex, so the starts increase).
        let mut c = starts.partition_point(|&s| s <= from) - 1;
        let mut k = from;
        while k < to {
            let end = (starts[c] + samplers[c].len()).min(to);
            for v in samplers[c].range(k - starts[c]..end - starts[c]) {
                visit(c, k, v);
                k += 1;
            }
            c += 1;
        }
    };
    let blocks = total.div_ceil(REF_BLOCK) as usize;
    if format == Format::Bin {
        let make = |b: usize, buf: &mut Vec<u8>| {
            each(b, &mut |_, _, v| {
                buf.extend_from_slice(bytemuck::bytes_of(&Vertex::from(&v)))
            })
        };
        return write_blocks(blocks, ordered::threads(), make, |buf| out.write_all(buf));
    }
    let make =
        |b: usize, buf: &mut String| each(b, &mut |c, k, v| ref_line(buf, format, k == 0, c, &v));
    write_blocks(blocks, ordered::threads(), make, |buf| {
        out.write_all(buf.as_bytes())
    })
}

/// A place in the numbering of vertices (`docs/conventions.md`): curve after curve, segment `i`
/// of a curve holding `counts[i]` vertices at `t = j / counts[i]`, and its last segment one more,
/// at `t = 1`. Moves forward a segment at a time, so that a thread can start anywhere cheaply.
#[derive(Clone, Debug)]
pub struct Sites<'a> {
    counts: &'a [Vec<u32>],
    first_curve: usize,
    curve: usize,
    segment: usize,
    j: u32,
}

impl<'a> Sites<'a> {
    /// The first vertex of `counts` (one list of per-segment sample counts a curve), whose first
    /// curve is numbered `first_curve`.
    pub fn new(counts: &'a [Vec<u32>], first_curve: usize) -> Sites<'a> {
        Sites {
            counts,
            first_curve,
            curve: 0,
            segment: 0,
            j: 0,
        }
    }

    /// Vertices in segment `segment` of the current curve.
    fn len(&self, segment: usize) -> u32 {
        let c = &self.counts[self.curve];
        c[segment] + u32::from(segment + 1 == c.len())
    }

    /// Moves `n` vertices on.
    pub fn advance(&mut self, mut n: u64) {
        while n > 0 && self.curve < self.counts.len() {
            let left = (self.len(self.segment) - self.j) as u64;
            if n < left {
                self.j += n as u32;
                return;
            }
            n -= left;
            self.step_segment();
        }
    }

    fn step_segment(&mut self) {
        self.j = 0;
        self.segment += 1;
        if self.segment == self.counts[self.curve].len() {
            self.segment = 0;
            self.curve += 1;
        }
    }

    /// The current vertex's `(curve, segment, t)`, and a move to the next.
    fn next_site(&mut self) -> (usize, usize, f64) {
        let s = self.counts[self.curve][self.segment];
        let site = (
            self.first_curve + self.curve,
            self.segment,
            self.j as f64 / s as f64,
        );
        self.j += 1;
        if self.j == self.len(self.segment) {
            self.step_segment();
        }
        site
    }
}

/// Writes the GPU's vertices a piece at a time, text formatted on every core.
pub struct Chunks {
    format: Format,
    first: bool,
    threads: usize,
    /// Vertices a block of text holds.
    block: usize,
}

/// Vertices a block of text holds: a few MB.
const BLOCK: usize = 32 << 10;

impl Chunks {
    /// A writer for `format`, formatting on every core.
    pub fn new(format: Format) -> Chunks {
        Chunks {
            format,
            first: true,
            threads: ordered::threads(),
            block: BLOCK,
        }
    }

    /// Writes `chunk`, the vertices from `sites` on, and moves `sites` past them. Text is
    /// formatted in blocks of [`BLOCK`] vertices on every core ([`write_blocks`]), each from its
    /// own place in the numbering, so that the buffers stay small whatever the piece.
    pub fn write(
        &mut self,
        out: &mut dyn Write,
        sites: &mut Sites<'_>,
        chunk: &[Vertex],
    ) -> io::Result<()> {
        if self.format == Format::Bin {
            sites.advance(chunk.len() as u64);
            // In writes of 1 MiB: one call per 64 MiB piece is slower here (the page cache takes
            // large writes in bursts: 0.3 to 2.3 s for 512 MiB, against 0.2 to 0.3 s).
            for piece in bytemuck::cast_slice::<Vertex, u8>(chunk).chunks(1 << 20) {
                out.write_all(piece)?;
            }
            return Ok(());
        }
        // Each block's first place in the numbering.
        let starts: Vec<Sites<'_>> = chunk
            .chunks(self.block)
            .map(|block| {
                let at = sites.clone();
                sites.advance(block.len() as u64);
                at
            })
            .collect();
        let first = std::mem::take(&mut self.first);
        let (format, block) = (self.format, self.block);
        let make = |b: usize, buffer: &mut String| {
            let mut at = starts[b].clone();
            let part = &chunk[b * block..((b + 1) * block).min(chunk.len())];
            for (n, v) in part.iter().enumerate() {
                let (curve, segment, t) = at.next_site();
                let (p, d) = (v.position, v.tangent);
                let f = [p[0], p[1], p[2], p[3], d[0], d[1], d[2], d[3]];
                line(
                    buffer,
                    format,
                    first && b == 0 && n == 0,
                    curve,
                    segment,
                    t,
                    f,
                );
            }
        };
        write_blocks(starts.len(), self.threads, make, |buffer| {
            out.write_all(buffer.as_bytes())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn written<F: Number>(x: F) -> String {
        let mut s = String::new();
        num(&mut s, x, Format::Csv);
        s
    }

    /// Where the forms change, the smallest and largest, subnormals, and numbers of few digits.
    #[test]
    fn numbers_at_the_edges_are_written_as_debug_writes_them() {
        let f64s = [
            0.0,
            -0.0,
            1.0,
            -2.5,
            0.1,
            1.0 / 3.0,
            1e-4,
            1e-4f64.next_down(),
            1e-5,
            1e16,
            1e16f64.next_down(),
            1e15,
            123456789012345680.0,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            f64::EPSILON,
            // A tie: 0.00048923492431640625 exactly, `{:?}` ends it ...063 where ...062 also
            // reads back.
            513.0 / 1048576.0,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
        ];
        for x in f64s {
            assert_eq!(written(x), format!("{x:?}"), "{x:e}");
        }
        let f32s = [
            0.0f32,
            -0.0,
            1.0,
            0.1,
            1e-4,
            1e-4f32.next_down(),
            1e12,
            1e13,
            1.2345678e13,
            1e16f32.next_down(),
            1e16,
            f32::MIN_POSITIVE,
            1e-45,
            f32::MAX,
            16777216.0,
            // Ties, halfway between two shortest forms (16.0078125 is 16.007812 and 16.007813 to
            // equal distance): `{:?}` rounds them up.
            16.0 + 1.0 / 128.0,
            -(16.0 + 1.0 / 128.0),
            0.5 + 1.0 / 128.0,
            1.0 + 1.0 / 1024.0,
            f32::NAN,
        ];
        for x in f32s {
            assert_eq!(written(x), format!("{x:?}"), "{x:e}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        /// Any `f64` and any `f32`, by their bits: what `{:?}` writes.
        #[test]
        fn numbers_are_written_as_debug_writes_them(a in any::<u64>(), b in any::<u32>(), c in 1e-6f64..1e17) {
            let (a, b) = (f64::from_bits(a), f32::from_bits(b));
            prop_assert_eq!(written(a), format!("{a:?}"));
            prop_assert_eq!(written(b), format!("{b:?}"));
            prop_assert_eq!(written(c), format!("{c:?}"));
            prop_assert_eq!(written(c as f32), format!("{:?}", c as f32));
        }

        /// Numbers of few bits after the point, `n/2ᵏ`, where ties are common (random bits
        /// rarely make one).
        #[test]
        fn dyadic_numbers_are_written_as_debug_writes_them(n in 1u64..1 << 53, k in 0i32..80) {
            let a = n as f64 * 2f64.powi(-k);
            let b = (n >> 29) as f32 * 2f32.powi(-k.min(60));
            prop_assert_eq!(written(a), format!("{a:?}"));
            prop_assert_eq!(written(b), format!("{b:?}"));
        }
    }

    /// Every `f32` there is: `cargo test --release -p matspline-cli every_f32 -- --ignored`.
    /// Ignored because it takes minutes even in release (430 s on two cores here, far more in
    /// the debug profile `cargo test` builds), too long for every run; the plan is to run it by
    /// hand whenever [`num`] or the `zmij` version changes (it was, for the tie rule above, and
    /// passed), while the edge cases and proptests above run every time.
    #[test]
    #[ignore = "four billion numbers, minutes in release: run by hand when num() or zmij changes"]
    fn every_f32_is_written_as_debug_writes_it() {
        let threads = ordered::threads() as u64;
        std::thread::scope(|s| {
            for t in 0..threads {
                s.spawn(move || {
                    let mut a = String::new();
                    let mut b = String::new();
                    let mut bits = t;
                    while bits <= u32::MAX as u64 {
                        let x = f32::from_bits(bits as u32);
                        a.clear();
                        b.clear();
                        num(&mut a, x, Format::Csv);
                        let _ = write!(b, "{x:?}");
                        assert_eq!(a, b, "bits {bits:#x}");
                        bits += threads;
                    }
                });
            }
        });
    }

    /// The sites of every vertex, one at a time.
    fn all(counts: &[Vec<u32>]) -> Vec<(usize, usize, f64)> {
        let total: u64 = counts
            .iter()
            .map(|c| c.iter().map(|&n| n as u64).sum::<u64>() + 1)
            .sum();
        let mut s = Sites::new(counts, 7);
        (0..total).map(|_| s.next_site()).collect()
    }

    #[test]
    fn sites_number_as_the_conventions_do_and_skip_anywhere() {
        let counts = vec![vec![2, 3], vec![1], vec![4, 1, 2]];
        let sites = all(&counts);
        assert_eq!(
            &sites[..7],
            &[
                (7, 0, 0.0),
                (7, 0, 0.5),
                (7, 1, 0.0),
                (7, 1, 1.0 / 3.0),
                (7, 1, 2.0 / 3.0),
                (7, 1, 1.0),
                (8, 0, 0.0)
            ]
        );
        assert_eq!(sites.len(), 6 + 2 + 8);
        for (k, &site) in sites.iter().enumerate() {
            let mut s = Sites::new(&counts, 7);
            s.advance(k as u64);
            assert_eq!(s.next_site(), site, "vertex {k}");
        }
    }

    /// The parallel formatting writes what one vertex at a time writes, in every format, across
    /// pieces and parts of every size.
    #[test]
    fn chunks_write_what_one_vertex_at_a_time_writes() {
        let counts: Vec<Vec<u32>> = (0..40)
            .map(|c| vec![1 + c % 5; 1 + c as usize % 7])
            .collect();
        let sites = all(&counts);
        let vertices: Vec<Vertex> = (0..sites.len())
            .map(|k| {
                let x = k as f32 * 0.37;
                Vertex {
                    position: [x, -x, 1.0 / (x + 1.0), 1.0],
                    tangent: [x.sin(), f32::NAN, 0.0, x / 9.0],
                }
            })
            .collect();
        for format in [Format::Csv, Format::Json, Format::Bin] {
            let mut want = Vec::new();
            begin(format, &mut want).unwrap();
            let mut one = String::new();
            for (k, (v, &(curve, segment, t))) in vertices.iter().zip(&sites).enumerate() {
                if format == Format::Bin {
                    want.extend_from_slice(bytemuck::bytes_of(v));
                    continue;
                }
                let (p, d) = (v.position, v.tangent);
                let f = [p[0], p[1], p[2], p[3], d[0], d[1], d[2], d[3]];
                one.clear();
                line(&mut one, format, k == 0, curve, segment, t, f);
                want.extend_from_slice(one.as_bytes());
            }
            end(format, &mut want).unwrap();
            for piece in [1, 3, 50, vertices.len()] {
                let mut chunks = Chunks::new(format);
                // Three threads however small the piece, so that blocks of every size are cut.
                chunks.threads = 3;
                chunks.block = 4;
                let mut got = Vec::new();
                begin(format, &mut got).unwrap();
                let mut s = Sites::new(&counts, 7);
                for part in vertices.chunks(piece) {
                    chunks.write(&mut got, &mut s, part).unwrap();
                }
                end(format, &mut got).unwrap();
                assert!(got == want, "{format:?}, pieces of {piece}");
            }
        }
    }
}
