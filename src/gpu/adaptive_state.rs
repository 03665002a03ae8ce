//! What an adaptively tessellated batch holds on the GPU: its targets, counts, scan, draws, status and the bindings of one capacity.
//!
//! The records alone, so that the passes that make them (`adaptive.rs`) and bind them
//! (`adaptive_bind.rs`) each depend on this file and not on each other.

use super::inputs::Inputs;
use super::pipelines::Pipelines;
use super::records::CurveRecord;
use super::scan::Scan;
use super::scope::Deferred;
use crate::spline::Vertex;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64};

/// An adaptively tessellated batch resident on the GPU.
#[derive(Debug)]
pub(crate) struct AdaptiveCurves {
    pub(crate) pipelines: Pipelines,
    pub(crate) errors: Deferred,
    /// The curves' own output first, then each attribute's (`UploadOptions::attributes`).
    pub(crate) targets: Vec<Target>,
    pub(crate) segments: u64,
    /// Each curve's first segment, and the segment count after the last curve.
    pub(crate) curve_segments: Vec<u32>,
    /// The curves' records as uploaded, for rewriting their tolerances.
    pub(crate) records: Vec<CurveRecord>,
    pub(crate) counts: wgpu::Buffer,
    /// Its level 0 holds the spans, then the offsets (`segments + 1` values: the last is the total).
    pub(crate) scan: Scan,
    pub(crate) count_group: wgpu::BindGroup,
    pub(crate) count_shape: [u32; 3],
    pub(crate) _count_params: wgpu::Buffer,
    /// One `DrawIndirectArgs` per curve.
    pub(crate) curve_draws: wgpu::Buffer,
    /// One `DrawIndirectArgs` for every drawn vertex.
    pub(crate) batch_draw: wgpu::Buffer,
    /// One `DrawIndexedIndirectArgs` for the strip indices.
    pub(crate) batch_strips: wgpu::Buffer,
    pub(crate) status: wgpu::Buffer,
    pub(crate) strip_indices: Option<wgpu::Buffer>,
    pub(crate) capacity: u64,
    /// The bindings of the write and finish passes for the current buffers.
    pub(crate) bound: Option<Bound>,
    /// The drawn vertices of the last run whose status the CPU has seen (0 before): shared with
    /// the status read-backs it was copied into, and new when the buffers are.
    pub(crate) seen: Arc<AtomicU64>,
    /// Whether a run was recorded since the buffers were made.
    pub(crate) ran: AtomicBool,
}

/// Control points tessellated at the batch's counts into a vertex buffer of their own: the curves'
/// positions, or an attribute's.
#[derive(Debug)]
pub(crate) struct Target {
    pub(crate) inputs: Inputs,
    pub(crate) vertices: wgpu::Buffer,
}

/// The bind groups of the write and finish passes, for one capacity.
#[derive(Debug)]
pub(crate) struct Bound {
    /// The pass that plans the windows from the offsets, and its workgroups.
    pub(crate) plan: (wgpu::BindGroup, [u32; 3]),
    /// Per target, one bind group per write window.
    pub(crate) writes: Vec<Vec<wgpu::BindGroup>>,
    /// The windows' indirect workgroup grids (`x, y, z` each), written by the plan.
    pub(crate) window_groups: wgpu::Buffer,
    pub(crate) finish: (wgpu::BindGroup, [u32; 3]),
    pub(crate) _params: Vec<wgpu::Buffer>,
}

pub(crate) fn vertex_buffer(
    device: &wgpu::Device,
    vertices: u64,
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("matspline adaptive vertices"),
        size: (vertices.max(1) * Vertex::SIZE as u64).next_multiple_of(256),
        usage,
        mapped_at_creation: false,
    })
}
