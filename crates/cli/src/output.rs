//! The command line's text tables: matrices, analyses and the benchmark's report (vertex
//! records are `vertices.rs`').

use matspline::Basis;
use matspline::spline::analysis::Analysis;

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
pub fn bench_line(r: &matspline_bench::Row) -> String {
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
pub fn bench_table(report: &matspline_bench::Report) -> String {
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

/// `, tolerance 1.000e-2: 1234567 vertices` for adaptive rows, `, 2.10 s, peak 671 MB` for whole
/// commands.
fn tolerance_note(r: &matspline_bench::Row) -> String {
    let tolerance = r
        .tolerance
        .map(|t| format!(", tolerance {t:.3e}: {} vertices", r.vertices))
        .unwrap_or_default();
    let peak = r
        .peak_rss_bytes
        .map(|b| format!(", {:.2} s, peak {:.0} MB", r.median_s, b as f64 / 1e6))
        .unwrap_or_default();
    tolerance + &peak
}
