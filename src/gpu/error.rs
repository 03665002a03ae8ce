//! What can go wrong on the GPU side, as one error type.

use super::batch::BatchError;

/// A GPU failure, or a request the device or the batch cannot serve.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found; on Debian or Ubuntu install the software Vulkan driver with `apt-get install -y mesa-vulkan-drivers`"
    )]
    NoAdapter,
    /// The adapter refused to create a device.
    #[error("the GPU adapter could not create a device: {0}")]
    RequestDevice(String),
    /// The device's limits are below what the crate needs ([`crate::Tessellator::required_limits`]).
    #[error(
        "this device's `{limit}` is {have}, but matspline needs {needed}: create the device with Tessellator::required_limits() (or the adapter's limits)"
    )]
    Limit {
        /// The limit's name, as in `wgpu::Limits`.
        limit: &'static str,
        /// What the crate needs.
        needed: u64,
        /// What the device has.
        have: u64,
    },
    /// The adapter lacks a capability the crate needs ([`crate::Tessellator::check_adapter`]).
    #[error("this device cannot {0}, which matspline needs")]
    Capability(&'static str),
    /// wgpu reported a validation error.
    #[error("wgpu validation error: {0}")]
    Validation(String),
    /// The device ran out of memory.
    #[error("the GPU ran out of memory: {0}")]
    OutOfMemory(String),
    /// Waiting for the device failed (device lost, timeout).
    #[error("waiting for the GPU failed: {0}")]
    Poll(String),
    /// Mapping a read-back buffer failed.
    #[error("reading back from the GPU failed: {0}")]
    Map(String),
    /// An input of the batch does not fit in one storage binding of this device.
    #[error(
        "the batch's {what} need {bytes} bytes, more than one storage binding of this device ({max} bytes)"
    )]
    InputTooLarge {
        /// `knots`, `control points`, `curve records` or `strip indices`.
        what: &'static str,
        /// Their size.
        bytes: u64,
        /// `max_storage_buffer_binding_size`.
        max: u64,
    },
    /// The output does not fit in one buffer of this device.
    #[error(
        "the output needs at least {bytes} bytes, more than this device's largest buffer ({max} bytes)"
    )]
    TooLarge {
        /// The output size.
        bytes: u64,
        /// `max_buffer_size`.
        max: u64,
    },
    /// The storage bindings (or the tessellator's binding limit) are too small to hold the
    /// largest segment an adaptive write window must take.
    #[error(
        "a storage binding of {bytes} bytes is too small for adaptive tessellation, which needs at least {needed}"
    )]
    BindingTooSmall {
        /// The binding size in use.
        bytes: u64,
        /// The least that works.
        needed: u64,
    },
    /// Knots written to a batch do not match its knots in number.
    #[error("the batch has {expected} knots, {found} were written")]
    KnotCount {
        /// The batch's (or the curve's) knot count.
        expected: usize,
        /// What was given.
        found: usize,
    },
    /// A range of knots that is not within the batch.
    #[error("knots {first}..{end} are not within the batch's {knots} knots")]
    KnotRange {
        /// The first knot written.
        first: usize,
        /// One past the last.
        end: usize,
        /// The batch's knot count.
        knots: usize,
    },
    /// A knot whose vertices this batch's bases would carry past what the GPU's `f32` holds.
    #[error(
        "knot {knot} ({value}) is too large for the GPU: through this batch's bases its vertices could pass {max:e}, beyond f32; the CPU reference computes in f64"
    )]
    KnotOutOfRange {
        /// Its index among the batch's knots.
        knot: usize,
        /// The knot as given, in f64.
        value: glam::DVec4,
        /// The largest coordinate this batch's knots may have.
        max: f32,
    },
    /// A knot that the GPU's `f32` cannot carry (NaN, infinite, or beyond ±3.4e38).
    #[error(
        "knot {knot} is not a finite f32 ({value}); the GPU computes in f32 (the CPU reference in f64)"
    )]
    KnotNotFinite {
        /// Its index among the knots written.
        knot: usize,
        /// The knot as given, in f64.
        value: glam::DVec4,
    },
    /// A curve index that is not in the batch.
    #[error("the batch has {curves} curves, there is no curve {curve}")]
    NoCurve {
        /// The index asked for.
        curve: usize,
        /// How many curves the batch has.
        curves: usize,
    },
    /// An attribute index that is not in the adaptive batch.
    #[error("the adaptive batch has {attributes} attributes, there is no attribute {attribute}")]
    NoAttribute {
        /// The index asked for.
        attribute: usize,
        /// How many attributes the batch has.
        attributes: usize,
    },
    /// A slice to read into that does not hold the output exactly.
    #[error(
        "the slice holds {found} vertices, the output {expected}; give one of the output's length"
    )]
    OutputLength {
        /// The output's vertex count.
        expected: u64,
        /// The slice's length.
        found: usize,
    },
    /// Per-curve values (such as tolerances) that are not one per curve.
    #[error("{found} {what} for {expected} curves; give one per curve")]
    PerCurve {
        /// `tolerances`.
        what: &'static str,
        /// The curve count.
        expected: usize,
        /// What was given.
        found: usize,
    },
    /// An attribute's curves differ in shape from the curves they go with.
    #[error(
        "attribute {attribute}'s curve {curve} differs from the curves' own in knot count, basis or ends"
    )]
    AttributeShape {
        /// Which attribute.
        attribute: usize,
        /// The first curve that differs (or is missing from one of the two).
        curve: usize,
    },
    /// An adaptive batch was asked for what its first run makes.
    #[error("the adaptive batch has not been tessellated yet; run or encode it first")]
    NotRun,
    /// Something only adaptive sampling has (tolerances, a capacity to grow) asked of curves
    /// uploaded for uniform sampling.
    #[error("curves sampled uniformly have no {0}; upload them with Sampling::Adaptive")]
    NotAdaptive(&'static str),
    /// An output buffer of the app's that cannot take the tessellation.
    #[error("the output buffer cannot take the tessellation: {0}")]
    Output(&'static str),
    /// The curves do not make a batch.
    #[error(transparent)]
    Batch(#[from] BatchError),
}
