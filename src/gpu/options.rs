//! How [`crate::Tessellator::upload`] makes a batch's buffers: the sampling, the attributes and the index options in one struct.

use crate::spline::Curve;
use crate::spline::flatten::Tolerance;
#[cfg(doc)]
use crate::{Batch, GpuCurves, gpu::Draws};

/// The tolerances of adaptive sampling: one for every curve, or one each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerances<'a> {
    /// The same tolerance for every curve.
    One(Tolerance),
    /// `tolerances[c]` for curve `c` of the batch ([`crate::spline::flatten::counts`] with the
    /// same tolerance is the CPU's count of that curve): a groom whose strands lie at different
    /// depths from the camera.
    PerCurve(&'a [Tolerance]),
}

/// How the curves' segments are sampled.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum Sampling<'a> {
    /// Every segment at the batch's samples ([`Batch::samples`]).
    #[default]
    Uniform,
    /// Each segment at the fewest samples that keep its polyline within the tolerance of the
    /// curve, chosen on the GPU every run (the batch's samples are not used: lay it out with 1).
    Adaptive {
        /// Within what (each must be [`Tolerance::is_valid`]).
        tolerances: Tolerances<'a>,
        /// The vertices the output buffers hold. `None`: one, for [`crate::Tessellator::run`] to grow on
        /// its first run. An app that records runs into its own frames gives one
        /// ([`crate::gpu::adaptive_vertex_count`] is the CPU's exact count), since a recorded
        /// run cannot grow the buffers it is writing.
        capacity: Option<u64>,
    },
}

/// How [`crate::Tessellator::upload`] makes a batch's buffers: the sampling, the attributes and the
/// index options, in the manner of lyon's options structs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct UploadOptions<'a> {
    /// Uniform or adaptive.
    pub sampling: Sampling<'a>,
    /// Further sets of curves of the batch's shape (knot counts, bases and ends, curve by curve)
    /// whose knots carry something else, such as a groom's normals. Each is tessellated at the
    /// curves' own counts, so its vertex `k` lies at the same segment and `t` as the curves'
    /// vertex `k` ([`GpuCurves::attribute`]); its own shape does not change the counts.
    pub attributes: &'a [&'a [Curve]],
    /// Also make an index buffer that draws every curve as one line strip, ended by
    /// [`crate::gpu::RESTART`] ([`Draws::strip_indices`]).
    pub strip_indices: bool,
    /// Tessellate uniformly sampled curves into a buffer of the app's, where they are drawn with
    /// the app's own content and no copy: `None`, a buffer of their own.
    pub output: Option<OutputBuffer<'a>>,
}

/// A buffer of the app's that uniformly sampled curves are tessellated into
/// ([`UploadOptions::output`]): their vertices from byte `offset` on, every run.
///
/// It must have `STORAGE` usage (and whatever the app draws or copies it with), `offset` a
/// multiple of the device's `min_storage_buffer_offset_alignment` (256 on most devices), and
/// room for the batch's vertices past it ([`Batch::output_bytes`]); each is checked at upload
/// ([`crate::GpuError::Output`], [`crate::GpuError::TooLarge`]). The draws
/// ([`crate::GpuCurves::draws`]) count vertices from the buffer's start, so they draw with the
/// whole buffer bound; [`crate::GpuCurves::curve_ranges`] count them from `offset`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OutputBuffer<'a> {
    /// The buffer.
    pub buffer: &'a wgpu::Buffer,
    /// Where the vertices start, bytes.
    pub offset: u64,
}

impl<'a> UploadOptions<'a> {
    /// Uniform sampling at the batch's samples, no attributes, no strip indices.
    pub fn uniform() -> UploadOptions<'a> {
        UploadOptions::default()
    }

    /// Adaptive sampling within `tolerance` for every curve.
    pub fn adaptive(tolerance: Tolerance) -> UploadOptions<'a> {
        UploadOptions {
            sampling: Sampling::Adaptive {
                tolerances: Tolerances::One(tolerance),
                capacity: None,
            },
            ..UploadOptions::default()
        }
    }

    /// Adaptive sampling within `tolerances[c]` for curve `c`.
    pub fn adaptive_per_curve(tolerances: &'a [Tolerance]) -> UploadOptions<'a> {
        UploadOptions {
            sampling: Sampling::Adaptive {
                tolerances: Tolerances::PerCurve(tolerances),
                capacity: None,
            },
            ..UploadOptions::default()
        }
    }

    /// These options with adaptive buffers of `vertices` vertices (uniform sampling ignores it:
    /// its output holds the batch's vertices exactly).
    pub fn with_capacity(mut self, vertices: u64) -> UploadOptions<'a> {
        if let Sampling::Adaptive { capacity, .. } = &mut self.sampling {
            *capacity = Some(vertices);
        }
        self
    }

    /// These options with `attributes` ([`UploadOptions::attributes`]).
    pub fn with_attributes(mut self, attributes: &'a [&'a [Curve]]) -> UploadOptions<'a> {
        self.attributes = attributes;
        self
    }

    /// These options with strip indices.
    pub fn with_strip_indices(mut self) -> UploadOptions<'a> {
        self.strip_indices = true;
        self
    }

    /// These options tessellating into `buffer` from byte `offset` ([`OutputBuffer`]).
    pub fn with_output(mut self, buffer: &'a wgpu::Buffer, offset: u64) -> UploadOptions<'a> {
        self.output = Some(OutputBuffer { buffer, offset });
        self
    }
}
