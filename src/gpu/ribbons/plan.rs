//! How ribbons are cut into dispatches whose buffers each fit one storage binding, and the strand search table.

use super::{RibbonError, RibbonVertex};
use crate::gpu::records::{SEARCH_BLOCK, StrandRecord};

/// A dispatch's vertices, and the windows of the buffers they touch: whole strands for
/// [`plan`], a range of the capacity for ribbons that follow an adaptive batch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Window {
    pub(super) first_vertex: u64,
    pub(super) vertex_count: u64,
    /// Window starts, in elements of each buffer, and lengths.
    pub(super) tess: (u64, u64),
    pub(super) ribbon: (u64, u64),
    pub(super) index: (u64, u64),
}

pub(super) fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// The largest element index `≤ e` whose byte offset (`size` bytes an element) is a multiple of `align`.
pub(super) fn align_down(e: u64, size: u64, align: u64) -> u64 {
    let lcm = size / gcd(size, align) * align;
    e * size / lcm * lcm / size
}

/// Splits the strands into runs whose tessellated vertices, ribbon vertices and indices each fit
/// in `binding` bytes from an aligned start.
pub(super) fn plan(
    strands: &[StrandRecord],
    binding: u64,
    align: u64,
) -> Result<Vec<Window>, RibbonError> {
    let (ts, rs, is) = (32u64, RibbonVertex::SIZE as u64, 4u64);
    let mut out = Vec::new();
    let mut s = 0;
    while s < strands.len() {
        let fv = strands[s].first_vertex as u64;
        let fi = strands[s].first_index as u64;
        let bases = (
            align_down(fv, ts, align),
            align_down(2 * fv, rs, align),
            align_down(fi, is, align),
        );
        let fits = |end_vertex: u64, end_index: u64| {
            (end_vertex - bases.0) * ts <= binding
                && (2 * end_vertex - bases.1) * rs <= binding
                && (end_index - bases.2) * is <= binding
        };
        let end_of = |r: &StrandRecord| {
            let ev = r.first_vertex as u64 + r.vertex_count as u64;
            let restart = u64::from(r.vertex_count > 0);
            (
                ev,
                r.first_index as u64 + 2 * r.vertex_count as u64 + restart,
            )
        };
        let mut e = s;
        while e < strands.len() {
            let (ev, ei) = end_of(&strands[e]);
            if !fits(ev, ei) {
                break;
            }
            e += 1;
        }
        if e == s {
            return Err(RibbonError::StrandTooLong {
                strand: s,
                vertices: strands[s].vertex_count as u64,
                max: binding,
            });
        }
        let (ev, ei) = end_of(&strands[e - 1]);
        out.push(Window {
            first_vertex: fv,
            vertex_count: ev - fv,
            tess: (bases.0, ev - bases.0),
            ribbon: (bases.1, 2 * ev - bases.1),
            index: (bases.2, ei - bases.2),
        });
        s = e;
    }
    Ok(out)
}

/// The strand search table of `shaders/ribbons.wgsl`: for every block of [`SEARCH_BLOCK`] vertices
/// the strand that holds the block's first vertex, then the last strand. With many short strands
/// of different lengths (an adaptive groom) a vertex then searches a few strands, not all of them.
pub(super) fn search_blocks(strands: &[StrandRecord], vertices: u64) -> Vec<u32> {
    let blocks = vertices.div_ceil(SEARCH_BLOCK);
    let mut out = Vec::with_capacity(blocks as usize + 1);
    let mut s = 0usize;
    for b in 0..blocks {
        let key = b * SEARCH_BLOCK;
        while s + 1 < strands.len() && strands[s + 1].first_vertex as u64 <= key {
            s += 1;
        }
        out.push(s as u32);
    }
    out.push(strands.len().saturating_sub(1) as u32);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn strands(counts: &[u32]) -> Vec<StrandRecord> {
        let mut fv = 0;
        counts
            .iter()
            .enumerate()
            .map(|(s, &c)| {
                let r = StrandRecord {
                    first_vertex: fv,
                    vertex_count: c,
                    first_index: 2 * fv + s as u32,
                    _pad: 0,
                };
                fv += c;
                r
            })
            .collect()
    }

    #[test]
    fn the_search_table_brackets_every_vertex_strand() {
        let s = strands(&[5, 300, 1, 1, 1, 700, 2, 256, 256, 3]);
        let total: u64 = s.iter().map(|r| r.vertex_count as u64).sum();
        let table = search_blocks(&s, total);
        assert_eq!(table.len() as u64, total.div_ceil(SEARCH_BLOCK) + 1);
        for g in 0..total {
            let owner = s.iter().rposition(|r| r.first_vertex as u64 <= g).unwrap();
            let b = (g / SEARCH_BLOCK) as usize;
            assert!(
                table[b] as usize <= owner && owner <= table[b + 1] as usize,
                "vertex {g}"
            );
        }
    }

    #[test]
    fn plans_cover_every_strand_within_aligned_windows() {
        let s = strands(&[5, 17, 3, 40, 9, 9, 9, 2, 31]);
        for (binding, align) in [
            (1 << 20, 256),
            (8192, 256),
            (6144, 64),
            (5000, 16),
            (4800, 32),
        ] {
            let plan = plan(&s, binding, align).unwrap();
            let mut next = 0;
            for w in &plan {
                assert_eq!(w.first_vertex, next);
                next += w.vertex_count;
                let end = w.first_vertex + w.vertex_count;
                for ((start, len), size) in [(w.tess, 32), (w.ribbon, 48), (w.index, 4)] {
                    assert_eq!(start * size % align, 0);
                    assert!(len * size <= binding);
                }
                assert!(w.tess.0 <= w.first_vertex && w.tess.0 + w.tess.1 >= end);
                assert!(w.ribbon.0 <= 2 * w.first_vertex && w.ribbon.0 + w.ribbon.1 >= 2 * end);
            }
            assert_eq!(next, 125);
            assert!(plan.len() > 1 || binding == 1 << 20);
        }
        assert!(matches!(
            plan(&s, 1000, 256),
            Err(RibbonError::StrandTooLong { strand: 1, .. })
        ));
    }
}
