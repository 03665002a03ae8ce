//! `tessellate`'s vertex records in CSV, JSON or binary, byte for byte the same from the CPU
//! reference and from the GPU.
//!
//! The GPU's vertices come back in pieces of up to 64 MiB ([`Chunks::write`]): a binary piece is
//! written as it is, a text piece is cut into one part per core, each part formatted on its own
//! thread into a buffer of its own from its place in the numbering ([`Sites`]), and the buffers
//! written in order. The text is that of one vertex at a time ([`fn@line`]), whichever path made it.

use matspline::Vertex;
use matspline::spline::reference::RefVertex;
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

/// A number in shortest round-trip form; in JSON, `null` for the non-finite values it cannot hold.
fn num<F: Debug + Into<f64> + Copy>(out: &mut String, x: F, format: Format) {
    if format == Format::Json && !x.into().is_finite() {
        out.push_str("null");
    } else {
        // Writing into a String cannot fail.
        let _ = write!(out, "{x:?}");
    }
}

/// One vertex as text, appended to `out`: `curve`, `segment` and `t` from its place in the
/// numbering, then `x y z w dx dy dz u` in shortest round-trip form. In JSON, `first` says
/// whether it opens the array (no comma before it).
#[allow(clippy::too_many_arguments)]
fn line<F: Debug + Into<f64> + Copy>(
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
            let _ = write!(out, "{curve},{segment},");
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
        let (p, d) = (v.position, v.tangent);
        let f = [p.x, p.y, p.z, p.w, d.x, d.y, d.z, v.u];
        self.line.clear();
        let first = std::mem::take(&mut self.first);
        line(&mut self.line, self.format, first, curve, v.segment, v.t, f);
        out.write_all(self.line.as_bytes())
    }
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
    /// One per thread.
    buffers: Vec<String>,
    /// Rounds shorter than this are formatted on one thread.
    parallel_from: usize,
    /// Vertices a thread formats in one round.
    round: usize,
}

/// Vertices below which a round is formatted on one thread (a thread costs more than it saves).
const PARALLEL_FROM: usize = 16 << 10;

/// Vertices a thread formats in one round: a few MB of text.
const ROUND: usize = 32 << 10;

impl Chunks {
    /// A writer for `format`, with one text buffer per core.
    pub fn new(format: Format) -> Chunks {
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get().min(16));
        Chunks {
            format,
            first: true,
            buffers: vec![String::new(); threads],
            parallel_from: PARALLEL_FROM,
            round: ROUND,
        }
    }

    /// Writes `chunk`, the vertices from `sites` on, and moves `sites` past them. Text is
    /// formatted in rounds of at most `round` ([`ROUND`]) vertices a thread, so that the buffers stay small
    /// whatever the piece.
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
        let threads = self.buffers.len();
        for round in chunk.chunks(self.round * threads) {
            let parts = if round.len() < self.parallel_from {
                1
            } else {
                threads
            };
            let per = round.len().div_ceil(parts);
            let first = std::mem::take(&mut self.first);
            let format = self.format;
            std::thread::scope(|scope| {
                let mut start = sites.clone();
                for (k, (part, buffer)) in round.chunks(per).zip(&mut self.buffers).enumerate() {
                    let mut at = start.clone();
                    start.advance(part.len() as u64);
                    let mut work = move || {
                        buffer.clear();
                        for (n, v) in part.iter().enumerate() {
                            let (curve, segment, t) = at.next_site();
                            let (p, d) = (v.position, v.tangent);
                            let f = [p[0], p[1], p[2], p[3], d[0], d[1], d[2], d[3]];
                            let first = first && k == 0 && n == 0;
                            line(buffer, format, first, curve, segment, t, f);
                        }
                    };
                    if parts == 1 {
                        work();
                    } else {
                        scope.spawn(work);
                    }
                }
            });
            sites.advance(round.len() as u64);
            for buffer in &self.buffers[..round.len().div_ceil(per)] {
                out.write_all(buffer.as_bytes())?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
                // Three threads however small the piece, so that parts of every size are cut.
                chunks.buffers = vec![String::new(); 3];
                chunks.parallel_from = 0;
                chunks.round = 4;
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
