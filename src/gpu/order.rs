//! Knot writes in an app's own curve order onto curves that lie in another order on the GPU (a renderer's back-to-front sort): the permutation, and the writes through it.

use super::inputs::Inputs;
use super::knots::{Knot, checked};
use super::{GpuCurves, GpuError};
use std::ops::Range;

/// Where an app's curves lie in a batch: app curve `a` is batch curve `place[a]`, and the app
/// numbers knots curve after curve in its own order.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct CurveOrder {
    /// App curve `a`'s knots, in the app's numbering.
    app_knots: Vec<Range<usize>>,
    /// App curve `a`'s place in the batch.
    place: Vec<usize>,
}

/// One run of knots that lie together in both numberings.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Piece {
    /// The batch curve.
    curve: usize,
    /// The run's first knot within the curve.
    offset: usize,
    /// The run's knots within the slice written.
    within: Range<usize>,
}

impl CurveOrder {
    /// The order in which batch curve `k` is app curve `order[k]` (a permutation of
    /// `0..knot_counts.len()`), whose app curve `a` has `knot_counts[a]` knots. `None` where
    /// `order` is not a permutation.
    pub(crate) fn new(knot_counts: &[usize], order: &[usize]) -> Option<CurveOrder> {
        let n = knot_counts.len();
        let mut place = vec![usize::MAX; n];
        for (k, &a) in order.iter().enumerate() {
            if a >= n || place[a] != usize::MAX {
                return None;
            }
            place[a] = k;
        }
        if order.len() != n {
            return None;
        }
        let mut app_knots = Vec::with_capacity(n);
        let mut next = 0usize;
        for &c in knot_counts {
            let end = next.checked_add(c)?;
            app_knots.push(next..end);
            next = end;
        }
        Some(CurveOrder { app_knots, place })
    }

    /// How many knots the app's curves have.
    pub(crate) fn knot_count(&self) -> usize {
        self.app_knots.last().map_or(0, |r| r.end)
    }

    /// App curve `curve`'s place in the batch.
    pub(crate) fn place(&self, curve: usize) -> Result<usize, GpuError> {
        self.place.get(curve).copied().ok_or(GpuError::NoCurve {
            curve,
            curves: self.place.len(),
        })
    }

    /// The runs of app knots `first..first + count`, curve by curve.
    fn pieces(&self, first: usize, count: usize) -> Result<Vec<Piece>, GpuError> {
        let knots = self.knot_count();
        let end = match first.checked_add(count) {
            Some(end) if end <= knots => end,
            _ => {
                return Err(GpuError::KnotRange {
                    first,
                    end: first.saturating_add(count),
                    knots,
                });
            }
        };
        // The app curve holding knot `first`: the last whose knots start at or before it.
        let mut a = self.app_knots.partition_point(|r| r.start <= first);
        a = a.saturating_sub(1);
        let mut pieces = Vec::new();
        let mut at = first;
        while at < end {
            let r = &self.app_knots[a];
            let stop = r.end.min(end);
            if stop > at {
                pieces.push(Piece {
                    curve: self.place[a],
                    offset: at - r.start,
                    within: at - first..stop - first,
                });
            }
            at = stop.max(at);
            a += 1;
        }
        Ok(pieces)
    }
}

impl GpuCurves {
    /// Replaces app knots `first..` (numbered as `order` says) in `inputs`: every knot checked
    /// before any is written, so that a bad one leaves the curves as they were.
    fn write_through<K: Knot>(
        inputs: &Inputs,
        queue: &wgpu::Queue,
        order: &CurveOrder,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        let pieces = order.pieces(first, knots.len())?;
        checked(knots, first, inputs.knot_bound)?;
        for p in pieces {
            let start = inputs.curve_knots[p.curve].start as usize + p.offset;
            inputs.write_range(queue, start, &knots[p.within])?;
        }
        Ok(())
    }

    /// Replaces app knots `first..` of the curves (numbered as `order` says).
    pub(crate) fn write_ordered<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        order: &CurveOrder,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        Self::write_through(self.inputs(), queue, order, first, knots)
    }

    /// Replaces app knots `first..` of attribute `a` (numbered as `order` says).
    pub(crate) fn write_attribute_ordered<K: Knot>(
        &self,
        queue: &wgpu::Queue,
        a: usize,
        order: &CurveOrder,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        Self::write_through(self.attribute_inputs(a)?, queue, order, first, knots)
    }

    /// Records the same write as [`GpuCurves::write_ordered`] into the caller's encoder through
    /// its staging belt.
    pub(crate) fn encode_ordered<K: Knot>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        belt: &mut wgpu::util::StagingBelt,
        order: &CurveOrder,
        first: usize,
        knots: &[K],
    ) -> Result<(), GpuError> {
        let inputs = self.inputs();
        let pieces = order.pieces(first, knots.len())?;
        checked(knots, first, inputs.knot_bound)?;
        for p in pieces {
            let start = inputs.curve_knots[p.curve].start as usize + p.offset;
            inputs.encode_range(encoder, belt, start, &knots[p.within])?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_follow_the_permutation() {
        // App curves of 3, 2 and 4 knots, lying in the batch as 2, 0, 1.
        let order = CurveOrder::new(&[3, 2, 4], &[2, 0, 1]).unwrap();
        assert_eq!(order.knot_count(), 9);
        let places: Vec<usize> = (0..3).map(|a| order.place(a).unwrap()).collect();
        assert_eq!(places, [1, 2, 0]);
        // Knots 2..7: the last of curve 0, all of curve 1, the first two of curve 2.
        let p = order.pieces(2, 5).unwrap();
        assert_eq!(
            p,
            [
                Piece {
                    curve: 1,
                    offset: 2,
                    within: 0..1
                },
                Piece {
                    curve: 2,
                    offset: 0,
                    within: 1..3
                },
                Piece {
                    curve: 0,
                    offset: 0,
                    within: 3..5
                },
            ]
        );
        assert!(order.pieces(0, 9).is_ok());
        assert!(matches!(
            order.pieces(8, 2),
            Err(GpuError::KnotRange {
                first: 8,
                end: 10,
                knots: 9
            })
        ));
        assert!(order.pieces(9, 0).unwrap().is_empty());
        assert!(matches!(
            order.place(3),
            Err(GpuError::NoCurve {
                curve: 3,
                curves: 3
            })
        ));
        // Not permutations.
        assert!(CurveOrder::new(&[1, 1], &[0, 0]).is_none());
        assert!(CurveOrder::new(&[1, 1], &[0]).is_none());
        assert!(CurveOrder::new(&[1, 1], &[0, 2]).is_none());
    }
}
