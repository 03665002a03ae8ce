//! What the command line writes: vertex records in CSV, JSON or binary, and its text tables.

use matspline::spline::analysis::Analysis;
use matspline::spline::reference::RefVertex;
use matspline::{Basis, Vertex};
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

/// Writes vertices one at a time in one of the three formats.
pub struct VertexWriter {
    format: Format,
    first: bool,
}

impl VertexWriter {
    /// A writer for `format`.
    pub fn new(format: Format) -> Self {
        VertexWriter {
            format,
            first: true,
        }
    }

    /// The header or opening bracket.
    pub fn begin(&mut self, out: &mut dyn Write) -> io::Result<()> {
        match self.format {
            Format::Csv => writeln!(out, "curve,segment,t,x,y,z,w,dx,dy,dz,u"),
            Format::Json => write!(out, "["),
            Format::Bin => Ok(()),
        }
    }

    /// One vertex of the f64 reference, numbers in shortest round-trip form.
    pub fn write_ref(
        &mut self,
        out: &mut dyn Write,
        curve: usize,
        v: &RefVertex,
    ) -> io::Result<()> {
        if self.format == Format::Bin {
            return out.write_all(bytemuck::bytes_of(&Vertex::from(v)));
        }
        let (p, d) = (v.position, v.tangent);
        let fields = [p.x, p.y, p.z, p.w, d.x, d.y, d.z, v.u].map(|x| num(x, self.format));
        self.write_fields(out, curve, v.segment, v.t, &fields)
    }

    /// One GPU vertex on `segment` at `t`, its `f32` numbers in shortest round-trip form.
    pub fn write_gpu(
        &mut self,
        out: &mut dyn Write,
        curve: usize,
        (segment, t): (usize, f64),
        v: &Vertex,
    ) -> io::Result<()> {
        if self.format == Format::Bin {
            return out.write_all(bytemuck::bytes_of(v));
        }
        let (p, d) = (v.position, v.tangent);
        let fields = [p[0], p[1], p[2], p[3], d[0], d[1], d[2], d[3]].map(|x| num(x, self.format));
        self.write_fields(out, curve, segment, t, &fields)
    }

    fn write_fields(
        &mut self,
        out: &mut dyn Write,
        curve: usize,
        segment: usize,
        t: f64,
        f: &[String; 8],
    ) -> io::Result<()> {
        let t = num(t, self.format);
        match self.format {
            Format::Csv => writeln!(
                out,
                "{curve},{segment},{t},{},{},{},{},{},{},{},{}",
                f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]
            ),
            _ => {
                let sep = if std::mem::take(&mut self.first) {
                    "\n"
                } else {
                    ",\n"
                };
                write!(
                    out,
                    r#"{sep}{{"curve":{curve},"segment":{segment},"t":{t},"x":{},"y":{},"z":{},"w":{},"dx":{},"dy":{},"dz":{},"u":{}}}"#,
                    f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7]
                )
            }
        }
    }

    /// The closing bracket.
    pub fn end(&mut self, out: &mut dyn Write) -> io::Result<()> {
        match self.format {
            Format::Json => writeln!(out, "\n]"),
            _ => Ok(()),
        }
    }
}

/// A number in shortest round-trip form; in JSON, `null` for the non-finite values it cannot hold.
fn num<F: std::fmt::Debug + Into<f64> + Copy>(x: F, format: Format) -> String {
    if format == Format::Json && !x.into().is_finite() {
        "null".into()
    } else {
        format!("{x:?}")
    }
}

/// The matrix as an aligned table under a one-line comment.
pub fn matrix_table(spec: &str, b: &Basis) -> String {
    let cells: Vec<Vec<String>> = b
        .matrix()
        .iter()
        .map(|r| r.iter().map(|x| format!("{x:?}")).collect())
        .collect();
    let width = cells.iter().flatten().map(String::len).max().unwrap_or(1);
    let mut s = format!(
        "# {spec}: rows multiply [t³ t² t 1], columns weigh K_(i·step) … K_(i·step+3); step {}\n",
        b.step()
    );
    for row in cells {
        let line: Vec<String> = row.iter().map(|c| format!("{c:>width$}")).collect();
        s.push_str(&line.join("  "));
        s.push('\n');
    }
    s.pop();
    s
}

/// The analysis as `key value` lines, in the order of `docs/cli.md`.
pub fn analysis_table(a: &Analysis) -> String {
    let opt = |x: Option<String>| x.unwrap_or_else(|| "null".into());
    let rows = [
        ("translation_invariant", a.translation_invariant.to_string()),
        ("c0", a.c0.to_string()),
        ("c1", a.c1.to_string()),
        ("c2", a.c2.to_string()),
        ("g1", a.g1.to_string()),
        ("g1_ratio", opt(a.g1_ratio.map(|x| format!("{x:?}")))),
        ("g2", a.g2.to_string()),
        (
            "beta",
            opt(a.beta.map(|[b1, b2]| format!("[{b1:?}, {b2:?}]"))),
        ),
        ("interpolating", a.interpolating.to_string()),
        ("convex_hull", a.convex_hull.to_string()),
        ("m_spline", opt(a.m_spline.map(|p| p.to_spec()))),
    ];
    rows.iter()
        .map(|(k, v)| format!("{k:<22}{v}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// One benchmark row as a line of text.
pub fn bench_line(r: &crate::bench::Row) -> String {
    format!(
        "{:<22} {:<12} {:>10} segments {:>9.1} M vertices/s {:>6.2} GB/s ({}){}",
        r.name,
        r.basis,
        r.segments,
        r.vertices_per_s / 1e6,
        r.bytes_per_s / 1e9,
        r.timing,
        tolerance_note(r)
    )
}

/// The benchmark as a table, each row's bandwidth also as a fraction of the memory bound.
pub fn bench_table(report: &crate::bench::Report) -> String {
    let mut s = format!(
        "adapter: {} ({})\nmemory write bandwidth: {:.2} GB/s (2 threads), {:.2} GB/s (1 thread)\n\n",
        report.adapter,
        report.driver.trim(),
        report.memory_write_bytes_per_s / 1e9,
        report.memory_write_bytes_per_s_one_thread / 1e9
    );
    s.push_str("row                    basis          segments   M vertices/s     GB/s  of memory  timing\n");
    for r in &report.rows {
        s.push_str(&format!(
            "{:<22} {:<12} {:>10} {:>14.1} {:>8.2} {:>9.1}%  {}\n",
            r.name,
            r.basis,
            r.segments,
            r.vertices_per_s / 1e6,
            r.bytes_per_s / 1e9,
            100.0 * r.bytes_per_s / report.memory_write_bytes_per_s,
            r.timing
        ));
        s.pop();
        s.push_str(&tolerance_note(r));
        s.push('\n');
    }
    s.pop();
    s
}

/// `, tolerance 1.000e-2: 1234567 vertices` for adaptive rows.
fn tolerance_note(r: &crate::bench::Row) -> String {
    r.tolerance
        .map(|t| format!(", tolerance {t:.3e}: {} vertices", r.vertices))
        .unwrap_or_default()
}
