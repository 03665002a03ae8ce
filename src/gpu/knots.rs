//! Knots as the GPU takes them: `f32` 4-vectors, from whatever an app holds.

use super::GpuError;
use glam::{DVec4, Vec4};
use std::borrow::Cow;

/// A knot `(x, y, z, w)` that can be written to a batch on the GPU: [`Vec4`], `[f32; 4]`, or
/// [`DVec4`] (as [`crate::Curve`] holds them), rounded to `f32`.
///
/// Every knot written is checked: one that is not a finite `f32` (NaN, infinite, or a `DVec4`
/// beyond ±3.4e38) is [`GpuError::KnotNotFinite`], never a silent NaN on the GPU.
pub trait Knot: Copy + sealed::Sealed {
    /// The knots as `f32` 4-vectors, borrowed where they already are.
    #[doc(hidden)]
    fn to_f32(knots: &[Self]) -> Cow<'_, [Vec4]>;
    /// The knot in `f64`, for messages.
    #[doc(hidden)]
    fn to_f64(self) -> DVec4;
}

mod sealed {
    pub trait Sealed {}
    impl Sealed for glam::Vec4 {}
    impl Sealed for glam::DVec4 {}
    impl Sealed for [f32; 4] {}
}

impl Knot for Vec4 {
    fn to_f32(knots: &[Self]) -> Cow<'_, [Vec4]> {
        Cow::Borrowed(knots)
    }
    fn to_f64(self) -> DVec4 {
        self.as_dvec4()
    }
}

impl Knot for [f32; 4] {
    fn to_f32(knots: &[Self]) -> Cow<'_, [Vec4]> {
        // `Vec4` is 16-byte aligned, `[f32; 4]` only 4: borrow where the slice happens to be
        // aligned, copy where it is not.
        match bytemuck::try_cast_slice(knots) {
            Ok(v) => Cow::Borrowed(v),
            Err(_) => Cow::Owned(knots.iter().map(|&k| Vec4::from(k)).collect()),
        }
    }
    fn to_f64(self) -> DVec4 {
        Vec4::from(self).as_dvec4()
    }
}

impl Knot for DVec4 {
    fn to_f32(knots: &[Self]) -> Cow<'_, [Vec4]> {
        Cow::Owned(knots.iter().map(|k| k.as_vec4()).collect())
    }
    fn to_f64(self) -> DVec4 {
        self
    }
}

/// `knots` as `f32`, each checked finite and within `bound` (the largest coordinate the batch's
/// bases carry without overflow); errors name the knot by `first + its index`.
pub(crate) fn checked<K: Knot>(
    knots: &[K],
    first: usize,
    bound: f32,
) -> Result<Cow<'_, [Vec4]>, GpuError> {
    let f = K::to_f32(knots);
    if let Some(k) = f.iter().position(|k| !k.is_finite()) {
        return Err(GpuError::KnotNotFinite {
            knot: first + k,
            value: knots[k].to_f64(),
        });
    }
    if let Some(k) = f.iter().position(|k| k.abs().max_element() > bound) {
        return Err(GpuError::KnotOutOfRange {
            knot: first + k,
            value: knots[k].to_f64(),
            max: bound,
        });
    }
    Ok(f)
}
